r"""Throughput of the drive ids and of PPO training on them, on this machine's cores.

  python benchmarks/drive_throughput.py [--task=random_psl_n10000] [--steps=3000]

Prints, in one run:
1. environment steps (drive decisions) per second and control steps per second of
   `SubprocVecEnv` with 1 and with 2 worker processes (the drive held at 0), and the
   ratio 2 : 1 (the target: ≥ 1.7);
2. the whole PPO training loop (stable-baselines3 defaults, torch with one thread)
   with `n_envs` = 2 in `SubprocVecEnv`: environment and control steps per second
   (the target: ≥ 2,000 control steps/s);
3. the same loop as the comparison runs it: two single-environment runs at once, one
   per core: their summed steps per second.
The decision rate is one action per CPG phase (≈ 9.4 control steps of 8 ms).
Needs the `rl` extra.
"""

import multiprocessing
import time

from absl import app
from absl import flags
import numpy as np

from stepover_suite.studies import reproduce
from stepover_suite.suite import drive_env

_TASK = flags.DEFINE_string("task", "random_psl_n10000", "A one-leg task.")
_STEPS = flags.DEFINE_integer("steps", 3000, "Environment steps per worker to time.")
_TRAIN_STEPS = flags.DEFINE_integer("train_steps", 16384, "PPO steps to time.")


def _make(task):
  return drive_env.DriveEnv(task, task_kwargs={
      "base_distance": reproduce.default_base_distance()})


def _vec(task, n, subprocess=True):
  import functools  # pylint: disable=g-import-not-at-top
  from stable_baselines3.common import vec_env  # pylint: disable=g-import-not-at-top
  make = functools.partial(_make, task)
  return vec_env.SubprocVecEnv([make] * n) if subprocess else vec_env.DummyVecEnv([make])


def _time_env(task, n, steps):
  env = _vec(task, n)
  env.seed(0)
  env.reset()
  actions = np.zeros((n, 1), np.float32)
  for _ in range(50):   # warm: the workers' first trials compile nothing more
    env.step(actions)
  control = 0
  start = time.perf_counter()
  for _ in range(steps):
    _, _, _, infos = env.step(actions)
    control += sum(i["control_steps"] for i in infos)
  wall = time.perf_counter() - start
  env.close()
  return n * steps / wall, control / wall


def _train(task, n_envs, steps, seed=0, subprocess=True):
  import torch  # pylint: disable=g-import-not-at-top
  from stable_baselines3 import PPO  # pylint: disable=g-import-not-at-top
  from stable_baselines3.common import callbacks  # pylint: disable=g-import-not-at-top
  torch.set_num_threads(1)
  env = _vec(task, n_envs, subprocess)
  counter = {"control": 0}

  class _Count(callbacks.BaseCallback):
    def _on_step(self):
      counter["control"] += sum(i.get("control_steps", 0) for i in self.locals["infos"])
      return True

  model = PPO("MlpPolicy", env, seed=seed, device="cpu", n_steps=2048)
  model.learn(2048 * n_envs)   # warm-up rollout, not timed
  counter["control"] = 0
  start = time.perf_counter()
  model.learn(steps, callback=_Count(), reset_num_timesteps=False)
  wall = time.perf_counter() - start
  env.close()
  return steps / wall, counter["control"] / wall


def _train_in_child(args):
  return _train(*args)


def main(argv):
  del argv
  task, steps = _TASK.value, _STEPS.value
  one = _time_env(task, 1, steps)
  two = _time_env(task, 2, steps)
  print(f"SubprocVecEnv, 1 worker : {one[0]:7.0f} env steps/s, {one[1]:7.0f} control steps/s")
  print(f"SubprocVecEnv, 2 workers: {two[0]:7.0f} env steps/s, {two[1]:7.0f} control steps/s")
  print(f"ratio 2 : 1 workers: {two[0] / one[0]:.2f} (target >= 1.7)")
  loop = _train(task, 2, _TRAIN_STEPS.value)
  print(f"PPO training, n_envs=2 SubprocVecEnv: {loop[0]:.0f} env steps/s, "
        f"{loop[1]:.0f} control steps/s (target >= 2000 control steps/s)")
  ctx = multiprocessing.get_context("forkserver")
  with ctx.Pool(2) as pool:
    start = time.perf_counter()
    runs = pool.map(_train_in_child, [(task, 1, _TRAIN_STEPS.value // 2, s, False)
                                      for s in (1, 2)])
    del start
  print(f"PPO training, two n_envs=1 runs at once: {sum(r[0] for r in runs):.0f} env "
        f"steps/s, {sum(r[1] for r in runs):.0f} control steps/s in all")
  print("decision rate: one action per CPG phase (75 ms at the default gait, "
        "≈ 9.4 control steps)")


if __name__ == "__main__":
  app.run(main)
