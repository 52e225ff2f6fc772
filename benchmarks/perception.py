"""Perception benchmark: does the attention layer see every bar at every gait?

For each gait (slow, default, fast), a fresh `learning` controller on a `walk`
environment with the default noise, no cue (so no reflex, no δ, W = 0: attention
only, μ nominal):

1. flat-ground learning: `--warmup_walks` 2 m walks (the FIM and g adapt);
2. flat ground: `--flat_walks` more 2 m walks; a *false-detection stride* is a stride
   with any cell o ≠ 0;
3. approaches: for each bar height (0.5, 0.85, 1 cm), `--approaches` walks toward the
   bar placed at 0.8 m + U(0, 1) stride (seeded), each ended when the right fore toe is
   1.5 cm from the bar (where the step-over starts). An approach's *detections* are the
   cells fired in the strides that begin with the toe within 40 cm of the bar.

Targets (at every height and gait): ≥ 95% of approaches with ≥ 3 cells, and ≤ 1
false-detection stride per 100 flat strides (every stride counts; the controller's
first stride detects nothing, `LearningParams.start_strides`). With `--diagnose` it
also prints, per sensor, the flat-ground |g d| of the strides that detect (99th
percentile) against the bar's peak |g d| per approach (median): the margin each beam
has over th.

  python benchmarks/perception.py [--seed=60] [--approaches=20] [--th=...]
      [--sigma_f_ratio=...] [--lms_step=...] [--far_hit=0.30] [--diagnose]
"""



import dataclasses
import multiprocessing
import sys

import numpy as np
from absl import app
from absl import flags

from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.common import gaits as gaits_lib
from stepover_suite import suite
from stepover_suite.controllers import params as params_lib

HEIGHTS = (0.005, 0.0085, 0.01)
GAITS = ("slow", "default", "fast")
WINDOW = 0.40        # m: strides beginning this close to the bar are the approach
STOP_GAP = 0.015     # m: the approach ends with the toe this close to the bar
MIN_CELLS = 3        # target: an approach is detected with at least this many cells
TARGET_DETECTED = 0.95
TARGET_FALSE = 1.0   # false-detection strides per 100 flat strides
_BAR_X = 0.8         # m: + U(0, 1) stride

_PARAM_FLAGS = ("th", "sigma_f_ratio", "lms_step", "alpha_g", "g_max", "touch_scale")
for _name in _PARAM_FLAGS:
  flags.DEFINE_float(_name, None, f"LearningParams.{_name} (default: the shipped value).")
_NEAR = flags.DEFINE_float("near_hit", None, "Nearest beam's floor hit, m ahead of the "
                           "bracket (default: the MJCF's beams).")
_FAR = flags.DEFINE_float("far_hit", None, "Farthest beam's floor hit, m (default: the "
                          "MJCF's beams).")
_SEED = flags.DEFINE_integer("seed", 60, "First environment seed; gait k uses seed + k "
                            "(60: the report seeds; 50: the tuning seeds).")
_WARMUP = flags.DEFINE_integer("warmup_walks", 2, "Flat 2 m walks of learning.")
_FLAT = flags.DEFINE_integer("flat_walks", 4, "Flat 2 m walks counted.")
_APPROACHES = flags.DEFINE_integer("approaches", 20, "Approaches per bar height.")
_GAITS = flags.DEFINE_list("gaits", list(GAITS), "Gaits measured.")
_HEIGHTS = flags.DEFINE_list("heights", [str(h) for h in HEIGHTS], "Bar heights, m.")
_WORKERS = flags.DEFINE_integer("workers", 2, "Processes (one gait each).")
_DIAGNOSE = flags.DEFINE_bool("diagnose", False, "Per-sensor margins over th.")


@dataclasses.dataclass(frozen=True)
class Setup:
  """One gait's measurement: the controller's params and the beams."""
  gait: str
  seed: int
  params: params_lib.LearningParams
  hit_distances: tuple = None
  heights: tuple = HEIGHTS
  warmup_walks: int = 2
  flat_walks: int = 4
  approaches: int = 20


def _environment(setup):
  return suite.load("stepover", "walk", task_kwargs={
      "random": setup.seed, "distance": 100.0, "gait": setup.gait, "time_limit": 300.0,
      "ir_hit_distances": setup.hit_distances})


def _walk(env, ctrl, distance=2.0, bar=None):
  """One walk; returns [(toe x at the stride's start, trace of the stride)]."""
  ts = env.reset()
  ctrl.begin_trial()
  physics, walker = env.physics, env.task.walker
  if bar is not None:
    env.task.arena.place_obstacle(physics, env.random_state, x=bar[0], height=bar[1])
  starts = [walker.toe_x(physics, names.RIGHT_FORE_INDEX)]
  done = 0
  while True:
    ts = env.step(ctrl.step(ts))
    n = len(ctrl._trace_rows)   # pylint: disable=protected-access
    if n > done:
      starts.append(walker.toe_x(physics, names.RIGHT_FORE_INDEX))
      done = n
    if bar is None and physics.data.qpos[0] >= distance:
      break
    if bar is not None and bar[0] - walker.toe_x(physics, names.RIGHT_FORE_INDEX) < STOP_GAP:
      break
    if env.task.fallen:
      raise RuntimeError(f"The robot fell during the perception benchmark ({env.task.gait.name}).")
  # The stride in progress counts too: its cells so far are in the controller's buffer.
  rows = ctrl.trace_records() + [ctrl._trace_stride]   # pylint: disable=protected-access
  return list(zip(starts, rows))


def _gd(row):
  return np.nan_to_num(np.abs(row["g"] * row["d"]))


def measure(setup):
  """One gait: flat false detections and, per height, detections per approach."""
  env = _environment(setup)
  ctrl = controllers.make("learning", env, params=setup.params, trace=True)
  rng = np.random.default_rng(setup.seed)
  stride = calibration.nominal_stride(setup.gait, env.physics.timestep())
  for _ in range(setup.warmup_walks):
    _walk(env, ctrl)
  flat_strides = flat_false = 0
  flat_gd = []
  for _ in range(setup.flat_walks):
    for k, (_, row) in enumerate(_walk(env, ctrl)[:-1]):   # every complete stride
      flat_strides += 1
      flat_false += bool(np.any(np.nan_to_num(row["o"]) != 0))
      if k >= setup.params.start_strides:   # the margins of the strides that detect
        flat_gd.append(_gd(row))
  out = {"gait": setup.gait, "flat_strides": flat_strides,
         "false_per_100": 100.0 * flat_false / max(flat_strides, 1),
         "flat_gd_p99": np.percentile(np.concatenate(flat_gd, axis=1), 99, axis=1),
         "heights": {}}
  for height in setup.heights:
    cells, peaks = [], []
    for _ in range(setup.approaches):
      bar_x = _BAR_X + rng.uniform(0.0, stride)
      strides = _walk(env, ctrl, bar=(bar_x, height))
      near = [row for start, row in strides if bar_x - start <= WINDOW]
      cells.append(int(sum(np.count_nonzero(np.nan_to_num(r["o"])) for r in near)))
      peaks.append(np.max(np.stack([_gd(r) for r in near]), axis=(0, 2)) if near
                   else np.zeros(setup.params.n_sensors))
    cells = np.array(cells)
    out["heights"][height] = {
        "cells_median": float(np.median(cells)), "cells_min": int(cells.min()),
        "detected": float(np.mean(cells >= MIN_CELLS)),
        "seen": float(np.mean(cells >= 1)),
        "peak_gd_median": np.median(np.stack(peaks), axis=0)}
  return out


def _meets(out):
  return out["false_per_100"] <= TARGET_FALSE and all(
      h["detected"] >= TARGET_DETECTED for h in out["heights"].values())


def report(results, params, diagnose=False, stream=sys.stdout):
  """Prints the table; returns True if every gait and height meets the targets."""
  p = lambda s="": print(s, file=stream)
  p(f"th {params.th * 100:.2f} cm, sigma_F {params.sigma_f * 100:.2f} cm, LMS step "
    f"{params.lms_step}, alpha_g {params.alpha_g}, g_max {params.g_max}")
  p(f"targets: >= {TARGET_DETECTED:.0%} of approaches with >= {MIN_CELLS} cells, "
    f"<= {TARGET_FALSE:g} false-detection strides per 100 flat strides")
  p(f"{'gait':8s} {'false/100':>9s} {'strides':>7s}   " + "   ".join(
      f"{h * 100:.2f} cm: cells med/min, >=3, >=1" for h in results[0]["heights"]))
  ok = True
  for out in results:
    cols = []
    for h in out["heights"].values():
      cols.append(f"{h['cells_median']:5.1f}/{h['cells_min']:<3d} {h['detected']:5.0%} "
                  f"{h['seen']:5.0%}      ")
    met = _meets(out)
    ok &= met
    p(f"{out['gait']:8s} {out['false_per_100']:9.1f} {out['flat_strides']:7d}   "
      + "   ".join(cols) + ("  ok" if met else "  MISSED"))
  if diagnose:
    for out in results:
      p(f"\n{out['gait']}: per sensor (1 nearest .. 10 farthest), |g d| in mm: flat p99"
        " | bar peak (median over approaches) per height")
      for i in range(params.n_sensors):
        peaks = "  ".join(f"{h['peak_gd_median'][i] * 1e3:5.1f}"
                          for h in out["heights"].values())
        p(f"  ir{i + 1:02d}  {out['flat_gd_p99'][i] * 1e3:5.1f} | {peaks}")
  p("PASS  every gait and height meets the targets" if ok else
    "MISSED  at least one gait or height misses a target")
  return ok


def params_from_flags():
  overrides = {n: flags.FLAGS[n].value for n in _PARAM_FLAGS
               if flags.FLAGS[n].value is not None}
  return params_lib.LearningParams(**overrides)


def hit_distances_from_flags():
  if _NEAR.value is None and _FAR.value is None:
    return None
  near = 0.08 if _NEAR.value is None else _NEAR.value
  far = 0.30 if _FAR.value is None else _FAR.value
  return tuple(np.linspace(near, far, names.NUM_IR_SENSORS))


def main(argv):
  del argv
  for g in _GAITS.value:
    if g not in gaits_lib.GAITS:
      raise app.UsageError(f"--gaits: unknown gait {g!r}; allowed: {list(gaits_lib.GAITS)}")
  params = params_from_flags()
  setups = [Setup(g, _SEED.value + k, params, hit_distances_from_flags(),
                  tuple(float(h) for h in _HEIGHTS.value), _WARMUP.value, _FLAT.value,
                  _APPROACHES.value) for k, g in enumerate(_GAITS.value)]
  if _WORKERS.value > 1:
    with multiprocessing.get_context("spawn").Pool(_WORKERS.value) as pool:
      results = pool.map(measure, setups)
  else:
    results = [measure(s) for s in setups]
  ok = report(results, params, _DIAGNOSE.value)
  return 0 if ok else 1


if __name__ == "__main__":
  app.run(main)
