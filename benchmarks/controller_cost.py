"""Cost of one control step of the learning controller (docs/decisions.md, "The per-step path").

Walks the `walk` task with the `learning` controller (after a 2 m warm-up that trains
the forward model) and times every `ctrl.step(timestep)` and every `env.step(action)`
of the next `--steps` control steps. Prints median and mean of each and the
controller's share of a full control step (controller + environment). Target: ≤ 25%.
A phase update (every ≈ 9 control steps) costs more than a plain step, so the mean is
the figure that matters for throughput; the median is a plain step.

  python benchmarks/controller_cost.py [--steps=5000] [--controller=learning]
"""



import time

import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite

_STEPS = flags.DEFINE_integer("steps", 5000, "Timed control steps.")
_CONTROLLER = flags.DEFINE_enum("controller", "learning", ["learning", "cpg"],
                                "Controller to time.")


def main(argv):
  del argv
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "distance": 100.0})
  ctrl = controllers.make(_CONTROLLER.value, env)
  ts = env.reset()
  ctrl.begin_trial()
  while env.physics.data.qpos[0] < 2.0:   # warm-up: numba, caches, a trained FIM
    ts = env.step(ctrl.step(ts))
  t_ctrl = np.empty(_STEPS.value)
  t_env = np.empty(_STEPS.value)
  clock = time.perf_counter_ns
  for k in range(_STEPS.value):
    t0 = clock()
    action = ctrl.step(ts)
    t1 = clock()
    ts = env.step(action)
    t2 = clock()
    t_ctrl[k], t_env[k] = (t1 - t0) / 1e3, (t2 - t1) / 1e3
  share_med = np.median(t_ctrl) / (np.median(t_ctrl) + np.median(t_env))
  share_mean = t_ctrl.mean() / (t_ctrl.mean() + t_env.mean())
  print(f"{_CONTROLLER.value} controller, {_STEPS.value} control steps of 8 ms "
        "(2 ms physics)")
  print(f"  controller step:  median {np.median(t_ctrl):6.1f} us   mean "
        f"{t_ctrl.mean():6.1f} us   p99 {np.percentile(t_ctrl, 99):6.1f} us")
  print(f"  environment step: median {np.median(t_env):6.1f} us   mean "
        f"{t_env.mean():6.1f} us")
  print(f"  controller share of a control step: median {100 * share_med:4.1f}%, mean "
        f"{100 * share_mean:4.1f}%  (target <= 25%: "
        f"{'PASS' if share_mean <= 0.25 else 'FAIL'})")


if __name__ == "__main__":
  app.run(main)
