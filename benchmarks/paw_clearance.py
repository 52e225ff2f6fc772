"""How high and how far the LF paw goes in a swing, and in the trunk's rocking.

The tasks' lift-off rule (`tasks.paws.PawTracker`, docs/decisions.md "Strides and the
reflex swing") must tell a swing from a standing paw that the rigid trunk rocks off
the floor. For each μ (and each gait at μ = 100) this walks the `cpg` controller with
noise for `--seconds` s and prints, for the LF paw's stretches off the floor (no sole
load, lowest corner above z = 0) after the first 2 s: those during the CPG's commanded
swing and those during its stance, their peak height, forward travel and duration;
then whether the rule's thresholds (3 mm or 1 cm) separate them, and the task's stride
count against the CPG's.

  python benchmarks/paw_clearance.py [--seconds=15] [--seed=0]
"""



import numpy as np
from absl import app
from absl import flags

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.tasks import paws

_SECONDS = flags.DEFINE_float("seconds", 15.0, "Simulated seconds per walk.")
_SEED = flags.DEFINE_integer("seed", 0, "Environment seed.")
_LF = names.LEFT_FORE_INDEX


def _stretches(mask):
  out, k = [], 0
  while k < len(mask):
    if mask[k]:
      j = k
      while j < len(mask) and mask[j]:
        j += 1
      out.append((k, j))
      k = j
    else:
      k += 1
  return out


def measure(gait, mu, seconds, seed):
  env = suite.load("stepover", "walk", task_kwargs={"random": seed, "gait": gait,
                                                    "distance": 100.0})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  ctrl.cpg.reset(mu=mu)
  walker, physics = env.task.walker, env.physics
  rows = []
  for _ in range(int(seconds / env.control_timestep())):
    ts = env.step(ctrl.step(ts))
    rows.append((walker.paw_height(physics, _LF), walker.sole_load(physics, _LF),
                 walker.toe_x(physics, _LF), bool(ctrl.cpg.in_swing[_LF])))
  height, sole, toe, swing = (np.array(c) for c in zip(*rows))
  skip = int(2.0 / env.control_timestep())
  off = (sole <= paws.TOUCH_THRESHOLD) & (height > paws.AIR_HEIGHT)
  found = {"swing": [], "stance": []}
  for a, b in _stretches(off[skip:]):
    a, b = a + skip, b + skip
    kind = "swing" if swing[a:b].any() else "stance"
    found[kind].append((height[a:b].max(), toe[a:b].max() - toe[a],
                        (b - a) * env.control_timestep()))
  return found, len(env.task.stride_records()), ctrl.cpg.stride


def main(argv):
  del argv
  print(f"LF paw off the floor, {_SECONDS.value:g} s walks, seed {_SEED.value}: peak "
        f"height mm / forward travel cm / duration s (min-max over stretches)")
  ok = True
  for gait, mu in [("default", m) for m in (16, 36, 64, 100, 144)] + [
      ("fast", 100), ("slow", 100)]:
    found, strides, cpg_strides = measure(gait, mu, _SECONDS.value, _SEED.value)
    line = f"{gait:8s} mu {mu:4d}:"
    for kind in ("swing", "stance"):
      v = np.array(found[kind]) if found[kind] else np.full((1, 3), np.nan)
      line += (f"  {kind} ({len(found[kind])}) {1000 * v[:, 0].min():.1f}-"
               f"{1000 * v[:, 0].max():.1f} mm / {100 * v[:, 1].min():.1f}-"
               f"{100 * v[:, 1].max():.1f} cm / {v[:, 2].max():.2f} s")
    swings = np.array(found["swing"])
    rocks = np.array(found["stance"]) if found["stance"] else np.zeros((0, 3))
    lift = lambda v: (v[:, 0] > paws.LIFT_HEIGHT) | (v[:, 1] >= paws.SWING_TRAVEL)
    separated = bool(lift(swings).all() and not lift(rocks).any())
    ok &= separated and abs(strides - cpg_strides) <= 1
    print(line + f"  separated: {'yes' if separated else 'NO'}; task strides "
          f"{strides}, CPG cycles {cpg_strides}")
  print(f"{'PASS' if ok else 'FAIL'}  the lift-off rule counts every swing and no rock")


if __name__ == "__main__":
  app.run(main)
