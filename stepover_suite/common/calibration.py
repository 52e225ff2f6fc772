"""Calibration tables shipped with the suite (`calibration.json` beside this module).

Shared below tasks and controllers. Two tables: the reflex's clean window (the gaps
at the reflex swing that end clean, at the defaults; `benchmarks/reflex_calibration.py
--write`; the report shades it), and psl's unit: the nominal stride of each gait, the trunk's mean advance per stride of the `cpg` controller at
μ = 100 on flat ground without noise, per physics timestep. It is written by
`benchmarks/nominal_stride.py --write`, which re-measures it
(`gait_report.nominal_stride`); `tests/test_calibration.py` checks that the shipped
table matches a fresh measurement. A task's `nominal_stride` option overrides it.
"""

import functools
import json
import os

TABLE_PATH = os.path.join(os.path.dirname(__file__), "calibration.json")


@functools.lru_cache(maxsize=None)
def load_table(path=TABLE_PATH):
  """The whole calibration table (a dict), read once."""
  with open(path) as f:
    return json.load(f)


def timestep_key(physics_timestep):
  """The table's key of a physics timestep, e.g. `"0.004"`."""
  return f"{float(physics_timestep):.6g}"


def nominal_stride(gait, physics_timestep):
  """The nominal stride of `gait` (a name) at `physics_timestep` (s), m.

  Raises:
    ValueError: the table has no entry for this gait or timestep (pass the task's
      `nominal_stride` option, or add it with `benchmarks/nominal_stride.py`).
  """
  table = load_table()["nominal_stride_m"]
  key = timestep_key(physics_timestep)
  if key not in table or gait not in table[key]:
    have = {k: sorted(v) for k, v in table.items()}
    raise ValueError(
        f"No calibrated nominal stride for gait {gait!r} at physics_timestep {key} s; "
        f"the table has {have}. Pass the task option nominal_stride=<m>, or measure "
        "it: python benchmarks/nominal_stride.py --physics_timesteps=... --write.")
  return float(table[key][gait])


def reflex_clean_window(physics_timestep):
  """(lowest, highest) gap at the reflex swing that ended clean at the defaults, m;
  None if the table has no entry for this timestep."""
  window = load_table().get("reflex_clean_window_m", {}).get(timestep_key(physics_timestep))
  return None if window is None else (float(window[0]), float(window[1]))
