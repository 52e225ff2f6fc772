"""Real-time factor of the suite against bare MuJoCo, for a walk and a learning trial.

Prints, in one run, the real-time factor (simulated s per wall s, one core) of
  (a) bare `mujoco.mj_step` on the suite's own compiled `walk` model at the suite's
      physics timestep, replaying the controls of a recorded walk (the same physics
      work as (b) without any Python: the limit); for reference also (a0) with the
      controls held at the standing pose;
  (b) a full `walk` episode through `suite.load` with the `cpg` controller;
  (c) bare `mj_step` on the `single_ap` model replaying the controls of one recorded
      obstacle trial of the `learning` controller (after its opening walk), and
  (d) that trial through `suite.load` with the `learning` controller (its learned
      state restored before each run, so that every run is the same trial),
and the ratios (b)/(a) and (d)/(c). Targets: walk ≥ 0.6, learning trial ≥ 0.5. Each
figure is the best of `--repeats` runs, interleaved so that all see the same machine.
For reference also (b0): (b) with composer's own one-substep-at-a-time stepping
(`environment_kwargs={"fuse_substeps": False}`).

  python benchmarks/throughput.py [--physics_timestep=0.004] [--repeats=3]
"""

from stepover_suite.common import timing


import os
import tempfile

import time

import mujoco
import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite

_TIMESTEP = flags.DEFINE_float("physics_timestep", timing.DEFAULT_PHYSICS_TIMESTEP,
                                "MuJoCo step, s.")
_REPEATS = flags.DEFINE_integer("repeats", 3, "Runs of each measurement; best kept.")
_SIM_SECONDS = flags.DEFINE_float("sim_seconds", 20.0, "Simulated seconds per run.")


def record(env, ctrl, sim_seconds=None):
  """Initial state and the applied controls of each control step of an episode (the
  first `sim_seconds` of it, if given)."""
  ts = env.reset()
  ctrl.begin_trial()
  model = env.physics.model._model  # pylint: disable=protected-access
  start = mujoco.MjData(model)
  mujoco.mj_copyData(start, model, env.physics.data._data)  # pylint: disable=protected-access
  steps = (np.inf if sim_seconds is None
           else int(round(sim_seconds / env.control_timestep())))
  controls = []
  while len(controls) < steps and not ts.last():
    ts = env.step(ctrl.step(ts))
    controls.append(env.physics.data.ctrl.copy())
  return start, np.array(controls)


def bare_mujoco(env, start, controls=None, sim_seconds=None):
  """RTF of mj_step from `start`, replaying `controls` (or holding the start's)."""
  model = env.physics.model._model  # pylint: disable=protected-access
  data = mujoco.MjData(model)
  mujoco.mj_copyData(data, model, start)
  n_sub = int(round(env.control_timestep() / model.opt.timestep))
  if controls is None:
    n = int(round(sim_seconds / model.opt.timestep))
    begin = time.perf_counter()
    mujoco.mj_step(model, data, n)
    return n * model.opt.timestep / (time.perf_counter() - begin)
  begin = time.perf_counter()
  for u in controls:
    data.ctrl[:] = u
    mujoco.mj_step(model, data, n_sub)
  return len(controls) * env.control_timestep() / (time.perf_counter() - begin)


def composer_walk(env, ctrl, sim_seconds):
  """RTF of stepping the composer environment with the CPG controller."""
  ts = env.reset()
  ctrl.begin_trial()
  steps = int(round(sim_seconds / env.control_timestep()))
  start = time.perf_counter()
  for _ in range(steps):
    ts = env.step(ctrl.step(ts))
    if ts.last():
      ts = env.reset()
      ctrl.begin_trial()
  wall = time.perf_counter() - start
  return sim_seconds / wall


def _walk_env(fuse=True):
  env = suite.load("stepover", "walk", task_kwargs=dict(
      random=0, physics_timestep=_TIMESTEP.value, distance=100.0),
                   environment_kwargs={"fuse_substeps": fuse})
  ctrl = controllers.make("cpg", env)
  env.reset()
  composer_walk(env, ctrl, 1.0)   # warm-up (numba compilation, caches)
  return env, ctrl


def _learning_trial():
  """The single_ap env after its opening walk, a learner saved at that point, and the
  physics state and controls of the first obstacle trial."""
  env = suite.load("stepover", "single_ap", task_kwargs=dict(
      random=0, physics_timestep=_TIMESTEP.value, num_trials=50))
  ctrl = controllers.make("learning", env)
  ctrl.reset_learning()
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last():   # the opening walk trains the forward model
    ts = env.step(ctrl.step(ts))
  saved = os.path.join(tempfile.mkdtemp(), "learner.npz")
  ctrl.save(saved)
  start, controls = record(env, ctrl)
  return env, ctrl, saved, start, controls, len(controls) * env.control_timestep()


def learning_trial(env, ctrl, saved):
  """RTF of one obstacle trial with the learning controller (same learned start)."""
  ctrl.load(saved)
  ts = env.reset()
  ctrl.begin_trial()
  steps = 0
  begin = time.perf_counter()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    steps += 1
  return steps * env.control_timestep() / (time.perf_counter() - begin)


def main(argv):
  del argv
  lenv, lctrl, saved, lstart, lcontrols, lsim = _learning_trial()
  env, ctrl = _walk_env()
  env0, ctrl0 = _walk_env(fuse=False)
  start, controls = record(env, ctrl, _SIM_SECONDS.value)
  stand = max(bare_mujoco(env, start, sim_seconds=_SIM_SECONDS.value)
              for _ in range(_REPEATS.value))
  bare, full, unfused, lbare, lfull = 0.0, 0.0, 0.0, 0.0, 0.0
  for _ in range(_REPEATS.value):   # interleaved, so that all see the same machine
    bare = max(bare, bare_mujoco(env, start, controls))
    full = max(full, composer_walk(env, ctrl, _SIM_SECONDS.value))
    unfused = max(unfused, composer_walk(env0, ctrl0, _SIM_SECONDS.value))
    lbare = max(lbare, bare_mujoco(lenv, lstart, lcontrols))
    lfull = max(lfull, learning_trial(lenv, lctrl, saved))
  ctrl_step = env.control_timestep()
  print(f"physics timestep {_TIMESTEP.value * 1000:g} ms, control step "
        f"{ctrl_step * 1000:g} ms, {_SIM_SECONDS.value:g} s simulated per run, best of "
        f"{_REPEATS.value}")
  print(f"(a0) bare mj_step, standing  RTF {stand:7.1f}  "
        f"({1e6 * ctrl_step / stand:6.1f} us per control step)")
  print(f"(a) bare mj_step, walk replay RTF {bare:7.1f}  "
        f"({1e6 * ctrl_step / bare:6.1f} us per control step)")
  print(f"(b) suite walk + cpg policy   RTF {full:7.1f}  "
        f"({1e6 * ctrl_step / full:6.1f} us per control step)")
  print(f"(b0) (b), composer stepping  RTF {unfused:7.1f}  "
        f"({1e6 * ctrl_step / unfused:6.1f} us per control step); fused/composer "
        f"{full / unfused:.2f}x")
  print(f"(c) bare mj_step, single_ap trial replay ({lsim:.1f} s) RTF {lbare:7.1f}  "
        f"({1e6 * ctrl_step / lbare:6.1f} us per control step)")
  print(f"(d) single_ap trial + learning  RTF {lfull:7.1f}  "
        f"({1e6 * ctrl_step / lfull:6.1f} us per control step)")
  ratio, lratio = full / bare, lfull / lbare
  print(f"ratio (b)/(a) walk = {ratio:.2f}  (target >= 0.6: "
        f"{'PASS' if ratio >= 0.6 else 'FAIL'})")
  print(f"ratio (d)/(c) learning trial = {lratio:.2f}  (target >= 0.5: "
        f"{'PASS' if lratio >= 0.5 else 'FAIL'})")


if __name__ == "__main__":
  app.run(main)
