"""The arena: the obstacle is placed and resized without recompiling."""

import mujoco
import numpy as np
import pytest
from dm_control.composer.variation import distributions

from dm_control import composer
from dm_control import mjcf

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


def _down_ray(physics, x, y, z=0.5):
  geomid = np.zeros(1, dtype=np.int32)
  d = mujoco.mj_ray(physics.model.ptr, physics.data.ptr, np.array([x, y, z]),
                    np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
  return z - d, int(geomid[0])


def _rough_env(seed=3, rms=0.004):
  env = suite.load("stepover", "rough_random_psl_n6",
                   task_kwargs={"random": seed, "terrain": {"roughness_m": rms}})
  env.reset()
  return env


@pytest.mark.parametrize("height", [0.003, 0.0085, 0.015])
def test_bar_top_stands_the_asked_height_above_the_local_ground(height):
  env = _rough_env()
  physics, arena = env.physics, env.task.arena
  placed = arena.place_obstacle(physics, np.random.RandomState(0), x=2.0, height=height)
  physics.forward()
  y = placed["y"]
  top, geom = _down_ray(physics, 2.0 + placed["depth"] / 2, y)
  assert geom == physics.bind(arena.obstacle_geom).element_id
  # The local ground: the floor under the bar's footprint, seen just before and after.
  xs = np.linspace(2.0, 2.0 + placed["depth"], 5)
  ys = np.linspace(y - placed["width"] / 2, y + placed["width"] / 2, 17)
  under = np.mean([arena.ground_height(x, yy) for x in xs for yy in ys])
  assert top - under == pytest.approx(height, abs=2e-4)
  lo, hi = arena.obstacle_box()
  assert hi[2] == pytest.approx(top, abs=1e-6)
  assert lo[2] < min(arena.ground_height(x, yy) for x in xs for yy in ys)


def test_pole_is_a_round_bar_of_the_asked_diameter():
  env = _rough_env(rms=0.0001)
  physics, arena = env.physics, env.task.arena
  placed = arena.place_obstacle(physics, np.random.RandomState(0), x=2.0, height=0.01,
                                shape="pole")
  physics.forward()
  assert placed["depth"] == 0.01
  geom = physics.bind(arena.obstacle_geom)
  assert geom.type == mujoco.mjtGeom.mjGEOM_CYLINDER
  top, _ = _down_ray(physics, 2.005, placed["y"])
  edge, _ = _down_ray(physics, 2.001, placed["y"])
  assert top - placed["base"] == pytest.approx(0.01, abs=2e-4)
  # Round: 4 mm off its axis it is r + sqrt(r² − (4 mm)²) high.
  assert edge - placed["base"] == pytest.approx(0.005 + 0.003, abs=3e-4)
  arena.place_obstacle(physics, np.random.RandomState(0), x=2.0, height=0.01)
  assert physics.bind(arena.obstacle_geom).type == mujoco.mjtGeom.mjGEOM_BOX


@pytest.mark.parametrize("slope", [-5.0, 2.0, 5.0])
def test_slope_tilts_gravity_by_the_asked_angle(slope):
  env = suite.load("stepover", "slope_random_psl_n6",
                   task_kwargs={"random": 0, "terrain": {"slope_deg": slope}})
  env.reset()
  g = env.physics.model.opt.gravity
  assert np.linalg.norm(g) == pytest.approx(9.81)
  # Uphill (slope > 0): gravity pulls back along the walking direction.
  assert np.degrees(np.arctan2(-g[0], -g[2])) == pytest.approx(slope)


def test_flat_tasks_keep_the_plane():
  env = _env()
  assert env.task.arena.ground is None
  assert env.task.arena.ground_height(1.0, 0.0) == 0.0
  assert np.allclose(env.physics.model.opt.gravity, [0, 0, -9.81])


@pytest.mark.parametrize("contact", ["pads", "heightfield"])
def test_standing_paws_touch_the_pads_or_the_heightfield(contact):
  env = suite.load("stepover", "rough_random_psl_n6", task_kwargs={
      "random": 0, "terrain": {"roughness_m": 0.002, "contact": contact}})
  env.reset()
  physics, arena = env.physics, env.task.arena
  stand = physics.data.ctrl.copy()
  for _ in range(20):
    env.step(stand)
  model = physics.model
  touched = {model.id2name(g, "geom") for c in physics.data.contact[:physics.data.ncon]
             for g in (c.geom1, c.geom2)}
  assert arena.pads == (contact == "pads")
  if contact == "pads":
    assert any(name.startswith("paw_pad_") for name in touched if name)
    assert "terrain" not in touched
  else:
    assert "terrain" in touched


def test_set_collides_switches_a_bar_and_leaves_a_lowered_one_off():
  arena = arena_lib.StepOverArena(num_obstacles=2)
  physics = mjcf.Physics.from_mjcf_model(arena.mjcf_model)
  rs = np.random.RandomState(0)
  for k in range(2):
    arena.place_obstacle(physics, rs, index=k, x=1.0 + k, height=0.01)
  geoms = [physics.bind(g).element_id for g in arena.obstacle_geoms]
  arena.set_collides(physics, 1, False)
  assert physics.model.geom_contype[geoms[1]] == 0 < physics.model.geom_contype[geoms[0]]
  arena.set_collides(physics, 1, True)
  assert physics.model.geom_contype[geoms[1]] == physics.model.geom_contype[geoms[0]]
  arena.lower_obstacle(physics, 0)
  arena.set_collides(physics, 0, True)
  assert physics.model.geom_contype[geoms[0]] == 0
  assert physics.model.geom_conaffinity[geoms[0]] == 0
