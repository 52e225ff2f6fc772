"""The arena: the obstacle is placed and resized without recompiling."""

import mujoco
import numpy as np
import pytest
from dm_control.composer.variation import distributions

from dm_control import composer

from stepover_suite.entities import arena as arena_lib
from stepover_suite.entities import ir_array
from stepover_suite.entities import quadruped
from stepover_suite import suite
from stepover_suite.tasks import walk


def _env():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  env.reset()
  return env


def test_place_obstacle_moves_and_resizes_in_the_compiled_model():
  env = _env()
  physics, arena = env.physics, env.task.arena
  ptr = physics.model.ptr
  placed = arena.place_obstacle(physics, np.random.RandomState(0), x=1.25, height=0.01,
                                depth=0.004)
  geom = physics.bind(arena.obstacle_geom)
  physics.forward()
  assert physics.model.ptr == ptr   # not recompiled
  np.testing.assert_allclose(geom.size, [0.002, arena_lib.DEFAULT_WIDTH / 2, 0.005])
  np.testing.assert_allclose(geom.xpos, [1.25 + 0.002, arena_lib.RIGHT_TRACK_Y, 0.005])
  assert geom.rbound == pytest.approx(np.linalg.norm(geom.size))
  assert placed["height"] == 0.01 and arena.obstacle["x"] == 1.25


def test_obstacle_is_where_it_was_placed():
  env = _env()
  physics, arena = env.physics, env.task.arena
  arena.place_obstacle(physics, np.random.RandomState(0), x=0.5, height=0.0085)
  physics.forward()
  # A ray straight down onto the obstacle's top hits it at its height.
  geomid = np.array([-1], dtype=np.int32)
  dist = mujoco.mj_ray(physics.model.ptr, physics.data.ptr,
                       np.array([0.5015, -0.075, 0.5]), np.array([0.0, 0.0, -1.0]),
                       None, 1, -1, geomid)
  assert dist == pytest.approx(0.5 - 0.0085, abs=1e-6)


def test_no_obstacle_parks_it_without_collisions():
  env = _env()
  physics, arena = env.physics, env.task.arena
  arena.place_obstacle(physics, np.random.RandomState(0), height=0.0)
  geom = physics.bind(arena.obstacle_geom)
  assert geom.contype == 0 and geom.conaffinity == 0
  physics.forward()
  assert geom.xpos[0] > arena.floor_x_range[1]


def test_obstacle_parameters_may_be_variations():
  arena = arena_lib.StepOverArena(obstacle_height=distributions.Uniform(0.005, 0.01),
                                  obstacle_x=distributions.Uniform(1.0, 2.0))
  task = walk.Walk(quadruped.Quadruped(), ir_array.IRArray(), arena)
  env = composer.Environment(task, random_state=0)
  env.reset()
  placed = [arena.place_obstacle(env.physics, np.random.RandomState(s)) for s in range(5)]
  heights = {p["height"] for p in placed}
  assert len(heights) == 5 and all(0.005 <= h <= 0.01 for h in heights)
  assert all(1.0 <= p["x"] <= 2.0 for p in placed)
  # The same random state gives the same obstacle.
  again = arena.place_obstacle(env.physics, np.random.RandomState(3))
  assert again == placed[3]


def test_bad_obstacle_values_are_refused():
  env = _env()
  with pytest.raises(ValueError, match="height"):
    env.task.arena.place_obstacle(env.physics, np.random.RandomState(0), height=-0.01)
  with pytest.raises(ValueError, match="Unknown obstacle parameters"):
    env.task.arena.place_obstacle(env.physics, np.random.RandomState(0), colour=1)


def test_floor_outlasts_the_approach():
  x0, x1 = arena_lib.StepOverArena().floor_x_range
  # Start at 0, obstacle up to 2 m + one stride ahead, beams reach 0.6 m further.
  assert x0 <= -1.0 and x1 >= 3.5
