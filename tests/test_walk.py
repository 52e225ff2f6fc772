"""The walk task with the CPG controller: forward, upright, reproducible, strict actions."""

import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite


def _walk(seed, seconds, **task_kwargs):
  env = suite.load("stepover", "walk", task_kwargs=dict(random=seed, **task_kwargs))
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  positions, actions = [], []
  for _ in range(int(round(seconds / env.control_timestep()))):
    action = ctrl.step(ts)
    actions.append(action)
    ts = env.step(action)
    positions.append(env.physics.data.qpos[:3].copy())
  return env, np.array(positions), np.array(actions)


def test_short_walk_moves_forward_and_stays_upright():
  env, pos, _ = _walk(0, 8.0)
  assert not env.task.fallen
  assert pos[-1, 0] - pos[0, 0] > 0.3           # ≈ 6 cm/s for 8 s
  assert np.all(pos[:, 2] > 0.12)                # trunk stays up
  assert abs(pos[-1, 1]) < 0.05                  # and roughly straight
  lengths = env.task.completed_stride_lengths()[2:]
  assert lengths.size >= 4
  assert np.all((lengths > 0.06) & (lengths < 0.085))   # ≈ 7 cm at μ = 100


def test_same_seed_same_trajectory_other_seed_other():
  _, a, acts_a = _walk(3, 2.0)
  _, b, acts_b = _walk(3, 2.0)
  _, c, _ = _walk(4, 2.0)
  np.testing.assert_array_equal(a, b)
  np.testing.assert_array_equal(acts_a, acts_b)
  assert not np.array_equal(a, c)   # noise is on by default: seeds differ


def test_walk_episode_ends_after_its_distance_with_a_record():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "distance": 0.4})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  record = env.task.trial_record()
  assert env.physics.data.qpos[0] >= 0.4
  assert record["outcome"] == "none" and record["contact"] == "none"
  assert record["obstacle_height_m"] == 0.0 and record["gait"] == "default"
  assert 0.06 < record["approach_stride_m"] < 0.085
  assert record["sim_time_s"] == pytest.approx(env.physics.time())
  rows = env.task.stride_records()
  assert [r["stride"] for r in rows] == list(range(len(rows)))


@pytest.mark.parametrize("action, message", [
    (np.zeros(11), "12 joint position targets"),
    (np.zeros((12, 1)), "12 joint position targets"),
    (np.full(12, np.nan), "finite"),
    (np.r_[np.zeros(11), np.inf], "finite"),
])
def test_bad_actions_raise_before_reaching_the_physics(action, message):
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  env.reset()
  env.step(env.physics.data.ctrl.copy())
  qpos, ctrl, time = env.physics.data.qpos.copy(), env.physics.data.ctrl.copy(), env.physics.time()
  with pytest.raises(ValueError, match=message):
    env.step(action)
  np.testing.assert_array_equal(env.physics.data.qpos, qpos)
  np.testing.assert_array_equal(env.physics.data.ctrl, ctrl)
  assert env.physics.time() == time


def test_a_fall_ends_the_episode():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  ts = env.reset()
  # Fold every leg: the trunk drops to the floor.
  folded = np.tile([0.0, 1.2, 1.4], 4)
  folded[7:12:3] = -1.2
  folded[8:12:3] = -1.4
  steps = 0
  while not ts.last() and steps < 500:
    ts = env.step(folded)
    steps += 1
  assert ts.last() and env.task.fallen
  assert ts.discount == 0.0
