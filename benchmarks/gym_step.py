"""What gymnasium costs per step: one gymnasium `step` against one composer `env.step`
on the same task, replaying the same actions (the `cpg` controller's), dict and flat
observations.

  python benchmarks/gym_step.py [--task=random_psl_n6] [--steps=3000] [--rounds=5]

Each round times the three paths one after another over the same action sequence, in
one process; it prints the per-step time of each and the ratios to composer's, the
median and the mean over rounds, against the target (≤ 1.2).
"""

import time

import gymnasium
import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.suite import gymnasium_envs

_TASK = flags.DEFINE_string("task", "random_psl_n6", "Task of the stepover domain.")
_STEPS = flags.DEFINE_integer("steps", 3000, "Control steps per path and round.")
_ROUNDS = flags.DEFINE_integer("rounds", 5, "Rounds.")
TARGET = 1.2


def _actions(steps):
  env = suite.load("stepover", _TASK.value, task_kwargs={"random": 0})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  out = []
  while len(out) < steps:
    action = ctrl.step(ts)
    out.append(action)
    ts = env.step(action)
    if ts.last():
      ts = env.reset()
      ctrl.begin_trial()
  return out


def _composer(actions):
  env = suite.load("stepover", _TASK.value, task_kwargs={"random": 0})
  env.reset()
  start = time.perf_counter()
  for a in actions:
    if env.step(a).last():
      env.reset()
  return (time.perf_counter() - start) / len(actions)


def _gym(actions, flat):
  env = gymnasium.make(gymnasium_envs.gym_id(_TASK.value), flat_observation=flat)
  env.reset(seed=0)
  start = time.perf_counter()
  for a in actions:
    _, _, terminated, truncated, _ = env.step(a)
    if terminated or truncated:
      env.reset()
  elapsed = (time.perf_counter() - start) / len(actions)
  env.close()
  return elapsed


def main(argv):
  del argv
  actions = _actions(_STEPS.value)
  rows = []
  for _ in range(_ROUNDS.value):
    c = _composer(actions)
    rows.append((c, _gym(actions, False), _gym(actions, True)))
  rows = np.array(rows)
  print(f"{_TASK.value}: {_STEPS.value} control steps per path, {_ROUNDS.value} rounds")
  print(f"composer env.step      {1e6 * np.median(rows[:, 0]):7.1f} us per step (median)")
  failed = 0
  for k, name in ((1, "gymnasium, dict obs"), (2, "gymnasium, flat obs")):
    ratio = rows[:, k] / rows[:, 0]
    ok = np.median(ratio) <= TARGET and ratio.mean() <= TARGET
    failed += not ok
    print(f"{name:22s} {1e6 * np.median(rows[:, k]):7.1f} us per step; ratio median "
          f"{np.median(ratio):.3f}, mean {ratio.mean():.3f} (rounds {ratio.min():.3f}-"
          f"{ratio.max():.3f}; target <= {TARGET}): {'PASS' if ok else 'FAIL'}")
  return failed


if __name__ == "__main__":
  app.run(main)
