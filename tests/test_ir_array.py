"""The IR array: beams hit the floor where designed; no hit reads the maximum range."""

import numpy as np
import pytest
from dm_control import mjcf

from stepover_suite.entities import ir_array
from stepover_suite import suite


def test_map_ranges_maps_no_hit_and_too_far_to_max_range():
  raw = np.array([-1.0, 0.3, 0.95, 0.0])
  np.testing.assert_allclose(ir_array.map_ranges(raw, 0.8), [0.8, 0.3, 0.8, 0.0])


def test_beam_that_hits_nothing_reads_max_range():
  # The IR array alone, in empty space: every beam misses.
  array = ir_array.IRArray(max_range=0.6)
  physics = mjcf.Physics.from_mjcf_model(array.mjcf_model)
  physics.forward()
  np.testing.assert_allclose(array.ranges(physics), 0.6)


def test_standing_beams_hit_floor_8_to_30_cm_ahead_in_order():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  ts = env.reset()
  ranges = ts.observation["ir_ranges"]
  physics = env.physics
  sites = physics.bind(env.task.ir_array.sites)
  origin = sites.xpos
  beams = sites.xmat.reshape(-1, 3, 3)[:, :, 2]
  hits = origin + ranges[:, None] * beams
  np.testing.assert_allclose(hits[:, 2], 0.0, atol=2e-3)        # on the floor
  ahead = hits[:, 0] - origin[:, 0]
  assert np.all(np.diff(ahead) > 0)                              # sensor 1 nearest
  assert ahead[0] == pytest.approx(0.08, abs=0.01)
  assert ahead[-1] == pytest.approx(0.30, abs=0.02)
  # On a line in front of the right foreleg (y of the right legs).
  np.testing.assert_allclose(hits[:, 1], -0.075, atol=0.005)


def test_hit_distances_reaim_the_beams():
  d = np.linspace(0.2, 0.6, 10)
  axes = ir_array.beam_axes(d, mount_height=0.175)
  np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0)
  # Following each axis down 0.175 m lands d ahead.
  np.testing.assert_allclose(0.175 * axes[:, 0] / -axes[:, 2], d)
  with pytest.raises(ValueError, match="10 values"):
    ir_array.IRArray(hit_distances=d[:5])
  with pytest.raises(ValueError, match="positive"):
    ir_array.beam_axes([0.1, -0.2])


def test_bar_shortening_is_the_floor_distance_minus_the_box_distance():
  down45 = np.array([[np.sqrt(0.5), 0.0, -np.sqrt(0.5)]])
  origin = np.array([[0.0, 0.0, 0.1]])   # floor hit 0.1 m ahead, 0.1414 m along
  lo, hi = np.array([0.09, -0.04, 0.0]), np.array([0.093, 0.04, 0.0085])
  got = ir_array.bar_shortening(origin, down45, lo, hi)
  # The beam enters the box's near face (x = 0.09) at z = 0.01 > 0.0085: it misses;
  # it meets the top (z = 0.0085) at x = 0.0915, inside the box.
  np.testing.assert_allclose(got, [0.1 * np.sqrt(2) - 0.0915 * np.sqrt(2)], atol=1e-12)
  beyond = ir_array.bar_shortening(origin, down45, lo + [0.02, 0, 0], hi + [0.02, 0, 0])
  aside = ir_array.bar_shortening(origin, down45, lo + [0, 0.1, 0], hi + [0, 0.1, 0])
  np.testing.assert_array_equal(beyond, [0.0])   # behind the floor hit
  np.testing.assert_array_equal(aside, [0.0])    # off the beam's line


def _reference_shortening(o, d, lo, hi):
  """The slab test written with numpy arrays (the kernel's reference)."""
  with np.errstate(divide="ignore", invalid="ignore"):
    inv = 1.0 / d
    t1, t2 = (lo - o) * inv, (hi - o) * inv
  t1, t2 = np.nan_to_num(t1, nan=-np.inf), np.nan_to_num(t2, nan=np.inf)
  t_near = np.max(np.minimum(t1, t2), axis=1)
  t_far = np.min(np.maximum(t1, t2), axis=1)
  down = d[:, 2] < 0
  t_floor = np.where(down, -o[:, 2] / np.where(down, d[:, 2], -1.0), np.inf)
  hit = (t_far >= np.maximum(t_near, 0.0)) & (t_near < t_floor) & down
  return np.where(hit, t_floor - np.maximum(t_near, 0.0), 0.0)


def test_bar_shortening_matches_the_slab_test_on_random_beams_and_boxes():
  rng = np.random.default_rng(0)
  for _ in range(200):
    o = rng.uniform([-0.1, -0.05, 0.05], [0.1, 0.05, 0.2], (10, 3))
    pitch = rng.uniform(-0.2, 1.2, 10)
    d = np.stack([np.cos(pitch), np.zeros(10), -np.sin(pitch)], axis=1)
    d[rng.random(10) < 0.1, 0] = 0.0     # zero components too
    x = rng.uniform(0.0, 0.5)
    lo = np.array([x, -0.2, 0.0])
    hi = lo + [0.003, 0.4, rng.uniform(0.002, 0.02)]
    np.testing.assert_array_equal(ir_array.bar_shortening(o, d, lo, hi),
                                  _reference_shortening(o, d, lo, hi))
