"""The paws' pads against MuJoCo's own heightfield contacts, on the same rough floors.

The rough floor's paws stand on pads, planes on the floor's tangent plane under each
paw (docs/decisions.md, "Off flat ground"); `Terrain.contact="heightfield"` lets every
geom meet the heightfield itself instead, at 3-4 times the cost. This runs the same
seeded trials (the same floors, start positions and noise) of `rough_random_psl_n6`
with the `cpg` controller (no learning: each trial is independent) both ways at each
roughness, and prints per way: the clean share, the clean share of the trials whose
gap at the reflex fell in the window always clean on the plane, the gap's spread, the
mean and SD of the strides, falls and time-outs, and the cost per simulated second.

  python benchmarks/terrain_contacts.py [--roughness=0.0005,0.001,0.002] [--trials=40]
      [--seed=7003]
"""

import time

import numpy as np
import pandas as pd
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import calibration
from stepover_suite.common import timing
from stepover_suite.studies import reproduce

_ROUGHNESS = flags.DEFINE_list("roughness", ["0.0005", "0.001", "0.002"],
                               "RMS heights, m.")
_TRIALS = flags.DEFINE_integer("trials", 40, "Obstacle trials per roughness and way.")
_SEED = flags.DEFINE_integer("seed", 7003, "Task seed (a tuning seed).")
_BASE = reproduce.default_base_distance()   # m: the reproduce's start


def run(rms, contact, trials, seed):
  """(trials table, strides lengths, wall s per simulated s) of one way."""
  env = suite.load("stepover", "rough_random_psl_n6", task_kwargs={
      "random": seed, "num_trials": trials, "base_distance": _BASE, "time_limit": 60.0,
      "terrain": {"roughness_m": rms, "contact": contact}})
  ctrl = controllers.make("cpg", env)
  rows, strides, wall, sim = [], [], 0.0, 0.0
  for _ in range(trials + 1):
    start = time.perf_counter()
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    wall += time.perf_counter() - start
    record = env.task.trial_record()
    sim += record["sim_time_s"]
    rows.append(record)
    strides += [s["stride_length_m"] for s in env.task.stride_records()
                if s["stride"] >= 3]
  return pd.DataFrame(rows[1:]), np.array(strides), 1000 * wall / sim


def main(argv):
  del argv
  low, high = calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP)
  print(f"{'RMS':>6s} {'contact':12s} {'clean':>6s} {'in window':>10s} {'gap SD':>7s} "
        f"{'stride':>7s} {'SD':>6s} {'falls':>5s} {'t-outs':>6s} {'ms/sim s':>9s}")
  for rms in (float(r) for r in _ROUGHNESS.value):
    for contact in ("pads", "heightfield"):
      t, s, cost = run(rms, contact, _TRIALS.value, _SEED.value)
      inside = t[(t["gap_at_reflex_m"] >= low) & (t["gap_at_reflex_m"] <= high)]
      print(f"{1000 * rms:4.1f}mm {contact:12s} "
            f"{100 * (t['outcome'] == 'clean').mean():5.0f}% "
            f"{100 * (inside['outcome'] == 'clean').mean():5.0f}% ({len(inside):2d}) "
            f"{100 * t['gap_at_reflex_m'].std():5.2f}cm {100 * s.mean():5.2f}cm "
            f"{100 * s.std():4.2f}cm {int((t['outcome'] == 'fall').sum()):5d} "
            f"{int((t['outcome'] == 'timeout').sum()):6d} {cost:9.1f}", flush=True)


if __name__ == "__main__":
  app.run(main)
