"""Where a run's numbers came from: package versions and the git revision."""

import os
import subprocess
import sys
from importlib import metadata

import numpy as np
import pandas as pd


def _distribution_version(name, fallback=None):
  try:
    return metadata.version(name)
  except metadata.PackageNotFoundError:
    return fallback or "unknown"


def versions():
  import dm_control  # pylint: disable=g-import-not-at-top
  import mujoco  # pylint: disable=g-import-not-at-top
  return {"stepover_suite": _distribution_version("stepover_suite"), "mujoco": mujoco.__version__,
          "dm_control": _distribution_version("dm-control",
                                              getattr(dm_control, "__version__", None)),
          "numpy": np.__version__, "pandas": pd.__version__,
          "python": sys.version.split()[0]}


def git_revision():
  try:
    return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                          cwd=os.path.dirname(__file__), check=True).stdout.strip()
  except (OSError, subprocess.CalledProcessError):
    return None
