"""Gait table of the walking quadruped (targets below).

For μ = 16, 36, 64, 100, 144 at the default gait and for the `fast` and `slow` gaits at
μ = 100, walks 2 m on the `walk` task with the `cpg` controller (one walk per seed) and
prints the figures of `stepover_suite.studies.gait_report.measure`: stride length, speed,
lateral drift and final yaw over the 2 m, falls, swing and stance durations and duty
factor, and each leg's swing-onset lag behind LF. Then it checks its targets
(PASS/FAIL each; drift and falls over every seed).

  python benchmarks/gait.py                         # 4 ms physics (the suite's default)
  python benchmarks/gait.py --physics_timestep=0.002
  python benchmarks/gait.py --compare_timesteps     # 1 ms and 4 ms, and the differences
"""

from stepover_suite.common import timing


import sys

import numpy as np
from absl import app
from absl import flags

from stepover_suite.studies import gait_report

_TIMESTEP = flags.DEFINE_float("physics_timestep", timing.DEFAULT_PHYSICS_TIMESTEP,
                                "MuJoCo step, s.")
_COMPARE = flags.DEFINE_bool("compare_timesteps", False,
                             "Run at 1 ms and at --physics_timestep and compare.")
_SEEDS = flags.DEFINE_integer("seeds", 3, "Walks (seeds 0..n-1) per configuration.")
_NOISE = flags.DEFINE_bool("noise", True, "Sensor and actuator noise (task default).")
_DISTANCE = flags.DEFINE_float("distance", 2.0, "Walked distance, m.")

CONFIGS = (("default", 16.0), ("default", 36.0), ("default", 64.0), ("default", 100.0),
           ("default", 144.0), ("fast", 100.0), ("slow", 100.0))
TARGET_LAGS = np.array([0.0, 0.5, 0.75, 0.25])

def check(rows):
  """Prints each target with PASS/FAIL; returns the number failed."""
  by = {(r["gait"], r["mu"]): r for r in rows}
  default = [by[("default", m)]["stride_cm"] for m in (16.0, 36.0, 64.0, 100.0, 144.0)]
  checks = [
      ("stride 7.0 +- 0.5 cm at mu=100", abs(by[("default", 100.0)]["stride_cm"] - 7.0) <= 0.5),
      ("stride within 25% of 2.7 cm at mu=16",
       abs(by[("default", 16.0)]["stride_cm"] / 2.7 - 1) <= 0.25),
      ("stride within 25% of 8.8 cm at mu=144",
       abs(by[("default", 144.0)]["stride_cm"] / 8.8 - 1) <= 0.25),
      ("stride strictly increasing in mu", bool(np.all(np.diff(default) > 0))),
      ("no fall (any seed)", not any(r["fell_any"] for r in rows)),
      ("drift < 10 cm over 2 m (every seed)",
       all(max(r["drift_all"]) < 10 for r in rows)),
      ("duty factor 0.75 +- 0.03", all(abs(r["duty"] - 0.75) <= 0.03 for r in rows)),
      ("swing-onset lags within 0.03 of LF 0, RF 0.5, LH 0.75, RH 0.25",
       all(np.all(np.abs((r["lags"] - TARGET_LAGS + 0.5) % 1 - 0.5) <= 0.03) for r in rows)),
  ]
  failed = 0
  for label, ok in checks:
    print(f"  {'PASS' if ok else 'FAIL'}  {label}")
    failed += not ok
  return failed


def run_table(physics_timestep):
  """Seed 0's row per configuration, printed; plus every seed's drift and fall."""
  rows = []
  for gait, mu in CONFIGS:
    walks = [gait_report.measure(gait, mu, physics_timestep, seed, _NOISE.value,
                                 _DISTANCE.value) for seed in range(_SEEDS.value)]
    rows.append(dict(walks[0], drift_all=[w["drift_cm"] for w in walks],
                     fell_any=any(w["fell"] for w in walks),
                     stride_all=[w["stride_cm"] for w in walks]))
  gait_report.print_table(rows, physics_timestep)
  print(f"\nOver seeds 0..{_SEEDS.value - 1}: stride (cm) and lateral drift (cm)")
  for r in rows:
    strides = " ".join(f"{v:5.2f}" for v in r["stride_all"])
    drifts = " ".join(f"{v:5.1f}" for v in r["drift_all"])
    print(f"  {r['gait']:8s} mu {r['mu']:5.0f}   stride {strides}   drift {drifts}"
          f"   fell: {'yes' if r['fell_any'] else 'no'}")
  return rows


def main(argv):
  del argv
  steps = [0.001, _TIMESTEP.value] if _COMPARE.value else [_TIMESTEP.value]
  tables = {dt: run_table(dt) for dt in steps}
  failed = 0
  for dt, rows in tables.items():
    print(f"\nTargets at {dt * 1000:g} ms:")
    failed += check(rows)
  if len(tables) == 2:
    a, b = tables.values()
    diff = max(abs(r1["stride_cm"] - r2["stride_cm"]) for r1, r2 in zip(a, b))
    ddiff = max(abs(r1["duty"] - r2["duty"]) for r1, r2 in zip(a, b))
    ldiff = max(np.max(np.abs((r1["lags"] - r2["lags"] + 0.5) % 1 - 0.5))
                for r1, r2 in zip(a, b))
    print(f"\n1 ms vs {steps[1] * 1000:g} ms: largest stride difference {diff:.2f} cm, "
          f"duty {ddiff:.3f}, lag {ldiff:.3f}")
  return 1 if failed else 0


if __name__ == "__main__":
  sys.exit(app.run(main))
