"""The rough ground: its statistics as asked, seeded, and flat where the robot starts."""

import mujoco
import numpy as np
import pytest

from stepover_suite import suite
from stepover_suite.entities import ground


def _field(rms, corr, seed):
  return ground.rough_field(rms, corr, np.random.RandomState(seed))


def test_same_seed_same_field_other_seed_other_field():
  a, b, c = _field(0.002, 0.04, 1), _field(0.002, 0.04, 1), _field(0.002, 0.04, 2)
  np.testing.assert_array_equal(a, b)
  assert np.abs(a - c).max() > 0.001


def test_start_is_flat_and_rough_part_has_the_rms():
  x, _ = ground.grid_axes()
  f = _field(0.003, 0.04, 0)
  assert np.all(f[:, x < ground.START_PAD] == 0.0)
  rough = f[:, x >= ground.START_PAD + ground.BLEND]
  assert np.sqrt(np.mean(rough ** 2)) == pytest.approx(0.003, rel=1e-6)


@pytest.mark.parametrize("corr", [0.02, 0.08])
def test_correlation_length_as_asked(corr):
  # The covariance at lag ℓ along x is rms² / e (the field's definition).
  f = _field(0.002, corr, 3)
  x, _ = ground.grid_axes()
  rough = f[:, x >= ground.START_PAD + ground.BLEND]
  lag = int(round(corr / ground.CELL))
  c = np.mean(rough[:, :-lag] * rough[:, lag:]) / np.mean(rough ** 2)
  assert c == pytest.approx(np.exp(-1.0), abs=0.08)


def test_ground_at_interpolates_the_grid():
  h = np.array([[0.0, 1.0], [2.0, 3.0]])
  assert ground.ground_at(h, 0.0, 0.0, 1.0, 0.5, 0.5) == pytest.approx(1.5)
  assert ground.ground_at(h, 0.0, 0.0, 1.0, 1.0, 0.0) == pytest.approx(1.0)
  assert ground.ground_at(h, 0.0, 0.0, 1.0, -5.0, 9.0) == pytest.approx(2.0)   # edge


def _ray_heights(physics, xs, ys):
  """The floor's height under each (x, y), from a ray cast down from 0.5 m (what the
  simulator sees, not the arena's own grid)."""
  out = np.empty(len(xs))
  geomid = np.zeros(1, dtype=np.int32)
  for k, (x, y) in enumerate(zip(xs, ys)):
    d = mujoco.mj_ray(physics.model.ptr, physics.data.ptr, np.array([x, y, 0.5]),
                      np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
    out[k] = 0.5 - d
  return out


def test_simulated_floor_has_the_asked_rms_and_changes_every_episode():
  env = suite.load("stepover", "rough_random_psl_n6",
                   task_kwargs={"random": 4, "num_trials": 3,
                                "terrain": {"roughness_m": 0.004}})
  rng = np.random.default_rng(0)
  xs, ys = rng.uniform(0.6, 6.0, 3000), rng.uniform(-0.25, 0.25, 3000)
  seen = []
  for _ in range(2):
    env.reset()
    h = _ray_heights(env.physics, xs, ys)
    assert np.sqrt(np.mean((h - h.mean()) ** 2)) == pytest.approx(0.004, rel=0.1)
    grid = [env.task.arena.ground_height(x, y) for x, y in zip(xs, ys)]
    np.testing.assert_allclose(h, grid, atol=2e-4)   # the arena's lookup is the floor
    seen.append(h)
  assert np.abs(seen[0] - seen[1]).max() > 0.002


def test_same_task_seed_same_floor():
  def floor(seed):
    env = suite.load("stepover", "rough_random_psl_n6", task_kwargs={"random": seed})
    env.reset()
    return env.task.arena.ground.heights.copy()
  np.testing.assert_array_equal(floor(5), floor(5))
  assert not np.array_equal(floor(5), floor(6))
