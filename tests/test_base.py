"""The shared task machinery: strides from the paws' physics, whoever commands them."""

import math

import numpy as np
import pytest

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.common import gaits
from stepover_suite import suite
from stepover_suite.tasks import paws

LF = names.LEFT_FORE_INDEX


def _walk_env():
  return suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False,
                                                     "distance": 100.0})


@pytest.fixture(scope="module")
def cpg_actions():
  """The actions of 8 s of a `cpg` walk (noise off)."""
  env = _walk_env()
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  actions = []
  for _ in range(int(8.0 / env.control_timestep())):
    actions.append(ctrl.step(ts))
    ts = env.step(actions[-1])
  return np.array(actions)


def _floor_liftoffs(env, actions):
  """Replays `actions`; returns the task's stride starts and, from the contact list,
  the times at which the LF paw left the floor for a swing (a stretch without
  LF-floor contact in which it rises above 3 mm)."""
  env.reset()
  physics, walker = env.physics, env.task.walker
  paw = int(walker.indices(physics).paw_geoms[LF])
  floor = int(physics.bind(env.task.arena.floor).element_id)
  left, liftoffs = None, []
  for action in actions:
    env.step(action)
    g = physics.data.contact.geom
    touching = bool(np.any(((g[:, 0] == paw) & (g[:, 1] == floor))
                           | ((g[:, 1] == paw) & (g[:, 0] == floor))))
    if touching:
      left = None
      continue
    if left is None:
      left = [float(physics.data.time), False]
    if walker.paw_height(physics, LF) > paws.LIFT_HEIGHT and not left[1]:
      left[1] = True
      liftoffs.append(left[0])
  return [r["t_start_s"] for r in env.task.stride_records()], liftoffs


def test_a_cpg_walk_has_one_stride_per_cpg_cycle():
  env = _walk_env()
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  for _ in range(int(12.0 / env.control_timestep())):
    ts = env.step(ctrl.step(ts))
  rows = env.task.stride_records()
  assert abs(len(rows) - ctrl.cpg.stride) <= 1
  # On average a stride lasts one period of the gait; after the start-up (the first
  # six strides vary by ±5%), each one does.
  durations = np.array([r["t_end_s"] - r["t_start_s"] for r in rows])
  assert np.mean(durations[2:]) == pytest.approx(ctrl.cpg.gait.period, rel=0.01)
  np.testing.assert_allclose(durations[6:], ctrl.cpg.gait.period, rtol=0.03)
  assert all(math.isfinite(r["stride_length_m"]) for r in rows)


def test_hips_oscillating_too_little_to_lift_a_paw_give_no_strides(cpg_actions):
  posture = gaits.start_posture()
  faint = posture + 0.05 * (cpg_actions - posture)   # the CPG's rhythm, 5% amplitude
  env = _walk_env()
  env.reset()
  for action in faint:
    env.step(action)
  assert env.task.stride_records() == []


def test_strides_begin_at_the_lf_liftoffs_seen_in_the_contacts(cpg_actions):
  offset = cpg_actions.copy()
  offset[:, 3 * LF + 1] += 0.05   # LF hip pitch target 2.9° further forward
  starts, liftoffs = _floor_liftoffs(_walk_env(), offset)
  assert len(starts) >= 4
  for t in starts:
    assert min(abs(np.array(liftoffs) - t)) <= 0.0081, (t, liftoffs)


def test_bad_actions_are_refused_by_the_walker_with_what_is_allowed():
  env = _walk_env()
  env.reset()
  with pytest.raises(ValueError, match="12 joint position targets"):
    env.step(np.zeros(11))
  with pytest.raises(ValueError, match="must be finite"):
    env.step(np.full(12, np.nan))
  with pytest.raises(ValueError, match="actuator noise"):
    env.task.walker.set_actuator_noise(-1.0)
