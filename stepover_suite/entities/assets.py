"""Where the MJCF files in the top-level `xml/` folder are found.

`setup.cfg` installs `xml/` as the data-only package `stepover_suite.xml` (also in
editable installs). It has no `__init__.py` on purpose: a regular package named `xml`
at the top of a checkout would shadow the standard library's `xml` whenever Python runs
from there. Running from a source checkout without installing falls back to the
checkout's `xml/`.
"""

import importlib.util
import os

_CHECKOUT_XML = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "xml")


def _xml_dir():
  try:
    spec = importlib.util.find_spec("stepover_suite.xml")
  except ImportError:
    spec = None
  if spec is not None and spec.submodule_search_locations:
    for location in spec.submodule_search_locations:
      if os.path.exists(os.path.join(location, "quadruped.xml")):
        return location
  return _CHECKOUT_XML


XML_DIR = _xml_dir()


def xml_path(filename):
  """Absolute path of one MJCF file of the suite, e.g. `xml_path("quadruped.xml")`."""
  path = os.path.join(XML_DIR, filename)
  if not os.path.exists(path):
    raise FileNotFoundError(
        f"MJCF asset {filename!r} not found in {XML_DIR}; is stepover_suite installed "
        "with its xml/ folder (pip install .)?")
  return path
