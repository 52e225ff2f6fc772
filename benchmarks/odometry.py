"""The trailing legs' odometry against the simulator's trunk, per gait.

For each gait and seed: a `--distance` walk on flat ground with the `cpg` controller;
`memory.Odometry` (gain 1) integrates the stance paws' backward motion in the trunk
frame from the noisy hip and knee readings; it prints the ratio of that sum to the
trunk's real travel, and the ratio after `body_schema.ODOMETRY_GAIN`, and the worst
error of the gained odometry over any 0.5 m of the walk (the span a memory is carried).

  python benchmarks/odometry.py [--seeds=50,51,52] [--distance=1.5]
"""



import numpy as np
from absl import app
from absl import flags

from stepover_suite.common import body_schema
from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.common import gaits
from stepover_suite import suite
from stepover_suite.controllers import memory

_SEEDS = flags.DEFINE_list("seeds", ["50", "51", "52"], "Seeds (50-52: tuning).")
_DISTANCE = flags.DEFINE_float("distance", 1.5, "Walk length, m.")


def walk(gait, seed, distance):
  """(odometry with gain 1, true trunk x) per control step, m."""
  env = suite.walk(random=seed, distance=distance, gait=gait)
  walker = env.task.walker
  walker.observables.knee_angles.enabled = True
  ctrl = controllers.make("cpg", env)
  odo = memory.Odometry(gain=1.0)
  ts = env.reset()
  ctrl.begin_trial()
  trunk = walker.indices(env.physics).trunk_body
  x0 = float(env.physics.data.xpos[trunk, 0])
  out = []
  while not ts.last():
    obs = ts.observation
    odo.update(obs[names.OBS_HIP_ANGLES], obs[f"{names.QUADRUPED_MODEL}/knee_angles"],
               obs[names.OBS_SOLE_TOUCH])
    out.append((odo.x, float(env.physics.data.xpos[trunk, 0]) - x0))
    ts = env.step(ctrl.step(ts))
  return np.array(out)


def main(argv):
  del argv
  gain = body_schema.ODOMETRY_GAIN
  print(f"{'gait':8s} {'seed':>4s} {'raw ratio':>9s} {'gained':>7s} "
        f"{'worst err /0.5 m':>16s}")
  ratios = []
  for gait in gaits.GAITS:
    for seed in (int(s) for s in _SEEDS.value):
      track = walk(gait, seed, _DISTANCE.value)
      odo, true = track[:, 0], track[:, 1]
      ratio = odo[-1] / true[-1]
      ratios.append(ratio)
      err = gain * odo - true
      half = np.searchsorted(true, true - 0.5)
      ok = true >= 0.5
      worst = float(np.max(np.abs(err[ok] - err[half[ok]]))) if ok.any() else np.nan
      print(f"{gait:8s} {seed:4d} {ratio:9.4f} {gain * ratio:7.4f} {1000 * worst:13.1f} mm")
  print(f"raw ratio over all: {min(ratios):.4f}-{max(ratios):.4f}, mean "
        f"{np.mean(ratios):.4f}; ODOMETRY_GAIN = 1 / {1 / gain:.4f}")


if __name__ == "__main__":
  app.run(main)
