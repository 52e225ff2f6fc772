"""Detection benchmark of the attention layer (issue "learning controller").

On the `walk` task with the default sensor and actuator noise and the `learning`
controller (no cue, so no reflex, no δ and W = 0: attention only, μ stays nominal):

1. warm-up: `--warmup_trials` flat 2 m walks (the experiments' opening trial);
2. flat ground: `--flat_trials` more 2 m walks, counting false detections (any cell
   with o ≠ 0) per 100 strides;
3. approaches: `--approaches` walks toward the 0.85 cm bar placed at 1 m + U(0, 1)
   stride ahead (seeded), each ended when the right fore toe is within 1.5 cm of the
   bar's near face (where the step-over would start); an approach counts as detected
   if any cell fired in its last 5 strides;
4. gait switch: after (1)-(3) at the default gait, `fast` gait on flat ground: false
   detections in the first 20 strides (the FIM must re-adapt).

  python benchmarks/detection.py [--th=0.01] [--lms_step=0.1] [--seed=0]
"""

from stepover_suite import rendering

rendering.quiet_default()   # before dm_control is imported: no display, no GL warnings

# pylint: disable=g-import-not-at-top,wrong-import-position
import numpy as np
from absl import app
from absl import flags

from stepover_suite import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import params as params_lib

_TH = flags.DEFINE_float("th", None, "Novelty threshold, m (default: LearningParams).")
_LMS = flags.DEFINE_float("lms_step", None, "NLMS step (default: LearningParams).")
_TOUCH = flags.DEFINE_float("touch_scale", None, "Sole touch input scale, 1/N.")
_SEED = flags.DEFINE_integer("seed", 0, "Environment seed.")
_WARMUP = flags.DEFINE_integer("warmup_trials", 1, "Flat 2 m warm-up walks.")
_FLAT = flags.DEFINE_integer("flat_trials", 4, "Flat 2 m walks counted.")
_APPROACHES = flags.DEFINE_integer("approaches", 20, "Approaches to the bar.")
_LAST_STRIDES = 5
_STOP_GAP = 0.015     # m: the approach ends with the toe this close to the bar
_NOMINAL_STRIDE = 0.0737


class Bench:
  """An environment and a learning controller, and the walks of the benchmark."""

  def __init__(self, params, seed):
    self.env = suite.load("stepover", "walk", task_kwargs={"random": seed,
                                                           "distance": 100.0})
    self.ctrl = controllers.make("learning", self.env, params=params)
    self.env.reset()
    self.rng = np.random.default_rng(seed)

  def toe_x(self):
    return self.env.task.walker.toe_x(self.env.physics, names.RIGHT_FORE_INDEX)

  def walk(self, distance=2.0, bar_x=None, max_strides=None):
    """One trial; returns the controller's stride records."""
    env, ctrl = self.env, self.ctrl
    ts = env.reset()
    ctrl.begin_trial()
    if bar_x is not None:
      env.task.arena.place_obstacle(env.physics, env.random_state, x=bar_x,
                                    height=0.0085)
    physics = env.physics
    while True:
      ts = env.step(ctrl.step(ts))
      if bar_x is None and physics.data.qpos[0] >= distance:
        break
      if bar_x is not None and bar_x - self.toe_x() < _STOP_GAP:
        break
      if max_strides is not None and len(ctrl.stride_records()) >= max_strides:
        break
      if env.task.fallen:
        raise RuntimeError("The robot fell during the detection benchmark.")
    return ctrl.stride_records()


def run(params, seed, warmup, flat, approaches):
  bench = Bench(params, seed)
  for _ in range(warmup):
    bench.walk()
  flat_strides = flat_false = 0
  for _ in range(flat):
    rows = bench.walk()
    flat_strides += len(rows)
    flat_false += sum(r["n_detections"] > 0 for r in rows)
  detected, first_seen = 0, []
  for _ in range(approaches):
    bar = 1.0 + bench.rng.uniform(0, _NOMINAL_STRIDE)
    rows = bench.walk(bar_x=bar)
    last = rows[-_LAST_STRIDES:]
    detected += any(r["n_detections"] > 0 for r in last)
    fired = [k for k, r in enumerate(rows) if r["n_detections"] > 0]
    first_seen.append(len(rows) - fired[0] if fired else 0)
  bench.env.task.set_gait("fast")
  rows = bench.walk(max_strides=20)
  switch_false = sum(r["n_detections"] > 0 for r in rows)
  switch_cells = sum(r["n_detections"] for r in rows)
  return {
      "flat_strides": flat_strides,
      "false_per_100": 100.0 * flat_false / max(flat_strides, 1),
      "detected_share": detected / max(approaches, 1),
      "first_seen_strides_before": float(np.median(first_seen)) if first_seen else 0.0,
      "switch_false_strides": switch_false,
      "switch_false_cells": switch_cells,
  }


def main(argv):
  del argv
  overrides = {k: f.value for k, f in (("th", _TH), ("lms_step", _LMS),
                                       ("touch_scale", _TOUCH)) if f.value is not None}
  params = params_lib.LearningParams(**overrides)
  out = run(params, _SEED.value, _WARMUP.value, _FLAT.value, _APPROACHES.value)
  print(f"th {params.th * 100:.2f} cm, sigma_F {params.sigma_f * 100:.2f} cm, "
        f"LMS step {params.lms_step}, touch scale {params.touch_scale}/N, seed "
        f"{_SEED.value}")
  print(f"  false detections on flat ground: {out['false_per_100']:.1f} strides with a "
        f"detection per 100 strides ({out['flat_strides']} strides)  (target < 1)")
  print(f"  approaches detected in the last {_LAST_STRIDES} strides: "
        f"{100 * out['detected_share']:.0f}%  (target >= 95%); first detection a median "
        f"{out['first_seen_strides_before']:.0f} strides before the bar")
  print(f"  after the switch to the fast gait: {out['switch_false_strides']} of the first "
        f"20 strides with a false detection ({out['switch_false_cells']} cells)")


if __name__ == "__main__":
  app.run(main)
