"""Calibration sweep of the step-over reflex (outcome and δ against the gap).

Sweeps where the right fore paw stands when the cue comes, i.e. the gap between toe and
obstacle at the reflex swing, across a whole stride in `--step` steps (≤ 5 mm), by
moving the start distance. For each run it prints the gap at the reflex, the outcome,
the simulator's first RF-obstacle contact (and whether the paw was still in the air),
and the δ the `learning` controller raises from its touch sensors ("air": the contact
came before the RF paw's touchdown, in the task's physics-only view). Then: the clean
window's width (share of a stride), whether every collision from closer than the window
gave δ = −1 and every one from farther δ = +1 (a sole landing on the bar's top included:
the controller's raised-landing rule), the δ = 0 collisions left, and whether any run
ended `short`.

  python benchmarks/reflex_calibration.py [--d_trig=0.095] [--step=0.003] [--noise]
      [--write]
"""

from stepover_suite.common import timing


import json

import numpy as np
from absl import app
from absl import flags

from stepover_suite.common import calibration
from stepover_suite.common import constants
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.tasks import schedules

_D_TRIG = flags.DEFINE_float("d_trig", constants.DEFAULT_D_TRIG, "Trigger distance, m.")
_STEP = flags.DEFINE_float("step", 0.003, "Start-distance step, m (<= 5 mm).")
_BASE = flags.DEFINE_float("base_distance", 0.5, "Shortest start distance, m.")
_NOISE = flags.DEFINE_bool("noise", False, "Sensor and actuator noise.")
_HEIGHT = flags.DEFINE_float("height", schedules.PAPER_HEIGHT, "Obstacle height, m.")
_KNEE = flags.DEFINE_float("reflex_knee_factor", None,
                           "Knee flexion of the reflex swing in units of theta_sw.")
_MU_REFLEX = flags.DEFINE_float("mu_reflex", None, "RF mu during the reflex swing.")
_WRITE = flags.DEFINE_bool("write", False, "Write the clean window into the calibration "
                           "table (the report shades it in its Fig. 5); only with the "
                           "defaults.")


def sweep(d_trig, step, base, noise, height, cpg_params=None):
  sl = calibration.nominal_stride("default", timing.DEFAULT_PHYSICS_TIMESTEP)
  rows = []
  for offset in np.arange(0.0, sl + 1e-9, step):
    env = suite.stepover_environment(
        (schedules.Trial(0.0, height),), random=0, base_distance=base + offset,
        noise=noise, d_trig=d_trig, start_jitter=0.0)
    ctrl = controllers.make("learning", env, cpg_params=cpg_params)
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    rec = env.task.trial_record()
    rows.append(dict(offset=offset, gap=rec["gap_at_reflex_m"], outcome=rec["outcome"],
                     contact=rec["contact"], in_air=env.task.contact_in_air,
                     delta=ctrl.trial_record()["delta"], step=env.task.reflex_step))
  return sl, sorted(rows, key=lambda r: r["gap"])


def main(argv):
  del argv
  overrides = {k: f.value for k, f in (("reflex_knee_factor", _KNEE),
                                       ("mu_reflex", _MU_REFLEX)) if f.value is not None}
  cpg_params = cpg_lib.CPGParams(**overrides) if overrides else None
  sl, rows = sweep(_D_TRIG.value, _STEP.value, _BASE.value, _NOISE.value, _HEIGHT.value,
                   cpg_params)
  if overrides:
    print(f"CPG overrides: {overrides}")
  print(f"d_trig {_D_TRIG.value * 100:.1f} cm, nominal stride {sl * 100:.2f} cm, "
        f"obstacle {_HEIGHT.value * 100:.2f} cm, noise {'on' if _NOISE.value else 'off'}")
  print(f"{'gap cm':>8s} {'outcome':>10s} {'contact':>8s} {'when':>7s} {'delta':>6s} "
        f"{'reflex step cm':>15s}")
  for r in rows:
    when = "" if r["contact"] == "none" else ("air" if r["in_air"] else "placed")
    print(f"{r['gap'] * 100:8.2f} {r['outcome']:>10s} {r['contact']:>8s} {when:>7s} "
          f"{r['delta']:6d} {r['step'] * 100:15.2f}")
  gaps = np.array([r["gap"] for r in rows])
  clean = gaps[[r["outcome"] == "clean" for r in rows]]
  width = (clean.max() - clean.min() + _STEP.value) if clean.size else 0.0
  # The signal's sign by the side of the clean window the gap is on: too close,
  # shorten (−1); too far, lengthen (+1).
  low, high = (clean.min(), clean.max()) if clean.size else (np.inf, -np.inf)
  collisions = [r for r in rows if r["outcome"] == "collision"]
  close_minus = all(r["delta"] == -1 for r in collisions if r["gap"] < low)
  far_plus = all(r["delta"] == 1 for r in collisions if r["gap"] > high)
  zero = sum(r["delta"] == 0 for r in collisions)
  shorts = sum(r["outcome"] == "short" for r in rows)
  print(f"\nclean window: {clean.min() * 100 if clean.size else float('nan'):.2f}-"
        f"{clean.max() * 100 if clean.size else float('nan'):.2f} cm, width "
        f"{width * 100:.2f} cm = {width / sl:.2f} of a stride (target <= 0.25)")
  print(f"collisions closer than the window all gave delta = -1: "
        f"{'yes' if close_minus else 'NO'}; farther, +1: {'yes' if far_plus else 'NO'}; "
        f"collisions with delta = 0: {zero} of {len(collisions)}")
  print(f"'short' outcomes: {shorts} (target 0)")
  if _WRITE.value:
    if overrides or _NOISE.value or _HEIGHT.value != schedules.PAPER_HEIGHT or (
        _D_TRIG.value != constants.DEFAULT_D_TRIG) or not clean.size:
      raise app.UsageError("--write records the defaults' window: drop the overrides.")
    key = calibration.timestep_key(timing.DEFAULT_PHYSICS_TIMESTEP)
    table = json.loads(json.dumps(calibration.load_table()))
    table.setdefault("reflex_clean_window_m", {})[key] = [round(float(low), 5),
                                                          round(float(high), 5)]
    with open(calibration.TABLE_PATH, "w") as f:
      json.dump(table, f, indent=2, sort_keys=True)
      f.write("\n")
    print(f"wrote the clean window into {calibration.TABLE_PATH}")


if __name__ == "__main__":
  app.run(main)
