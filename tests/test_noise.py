"""Noise levels and the seeded block-drawn streams behind the corruptors."""

import numpy as np
import pytest

from stepover_suite.common import noise
from stepover_suite import suite


def test_noise_settings():
  assert noise.make_noise(True) == noise.Noise()
  assert noise.make_noise(False) == noise.NO_NOISE
  assert noise.make_noise({"ir_m": 0.002}).ir_m == 0.002
  with pytest.raises(ValueError, match="Unknown noise fields"):
    noise.make_noise({"imu": 1.0})
  with pytest.raises(ValueError, match="noise must be"):
    noise.make_noise("loud")
  with pytest.raises(ValueError, match="Noise.hip_rad must be a finite number"):
    noise.Noise(hip_rad=float("nan"))


def test_ir_noise_has_the_documented_level():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": {"ir_m": 0.001}})
  ts = env.reset()
  stand = env.physics.data.ctrl.copy()
  readings = []
  for _ in range(200):
    ts = env.step(stand)
    readings.append(ts.observation["ir_ranges"] - env.task.ir_array.ranges(env.physics))
  assert np.std(readings) == pytest.approx(0.001, rel=0.1)


def test_noise_is_the_entities_corruptor_not_a_second_observable():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  ts = env.reset()
  walker, ir = env.task.walker, env.task.ir_array
  assert walker.observables.hip_angles.corruptor is not None
  assert ir.observables.ir_ranges.corruptor is not None
  # Each reading appears once, under its fixed name (no prefixed twin).
  assert "hip_angles" in ts.observation and "quadruped/hip_angles" not in ts.observation
  assert "ir_ranges" in ts.observation and "ir_array/ir_ranges" not in ts.observation
  assert not any(k.endswith("/hip_angles") for k in env.task.observables)


def test_no_noise_gives_clean_readings():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  ts = env.reset()
  np.testing.assert_array_equal(ts.observation["ir_ranges"],
                                env.task.ir_array.ranges(env.physics))
  assert env.task.walker.observables.hip_angles.corruptor is None


def test_block_drawn_noise_is_seeded_independent_and_at_its_level():
  streams = [noise.GaussianStream(0.002, 4, block=64) for _ in range(2)]
  rngs = [np.random.RandomState(7), np.random.RandomState(7)]
  a = np.array([streams[0].draw(rngs[0]) for _ in range(1000)])   # across 16 blocks
  b = np.array([streams[1].draw(rngs[1]) for _ in range(1000)])
  np.testing.assert_array_equal(a, b)   # same seed, same noise
  assert np.std(a) == pytest.approx(0.002, rel=0.05) and abs(np.mean(a)) < 2e-4
  assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.1   # no repeats between steps
  with pytest.raises(ValueError):
    streams[0].draw(rngs[0])[0] = 1.0   # a read-only view: readers add, never write


def test_the_draws_are_the_random_states_blocks_row_by_row():
  rng, twin = np.random.RandomState(3), np.random.RandomState(3)
  stream = noise.GaussianStream(0.002, 4, block=64)
  drawn = np.array([stream.draw(rng) for _ in range(150)])   # into the third block
  blocks = np.concatenate([twin.normal(0.0, 0.002, (64, 4)) for _ in range(3)])
  np.testing.assert_array_equal(drawn, blocks[:150])
  other = np.random.RandomState(4)   # another random state: a block of its own
  np.testing.assert_array_equal(stream.draw(other),
                                np.random.RandomState(4).normal(0.0, 0.002, (64, 4))[0])


def test_a_noisy_view_is_the_corruptor_on_its_copy_in_one_call():
  view = np.arange(12.0)[1:10:3]   # a strided view, as of qpos
  fused, plain = (noise.GaussianStream(0.01, 3, block=8) for _ in range(2))
  rngs = [np.random.RandomState(5), np.random.RandomState(5)]
  read, corrupt = fused.noisy(view, rngs[0]), plain.corruptor()
  for step in range(20):   # across blocks
    view += 0.5   # the physics moves on
    got = read()
    np.testing.assert_array_equal(got, corrupt(view.copy(), rngs[1]))
    got += 1.0   # a new array
  assert view[0] == 1.0 + 20 * 0.5


def _faulty_readings(faults, episodes=3, seed=0):
  env = suite.load("stepover", "random_psl_n6", task_kwargs={
      "random": seed, "noise": False, "sensor_faults": faults})
  out = []
  for _ in range(episodes):
    ts = env.reset()
    out.append((ts.observation["ir_ranges"], env.task.ir_array.ranges(env.physics)))
  return env, out


def test_sensor_faults_are_per_beam_gains_and_offsets_fixed_over_a_run():
  env, rows = _faulty_readings({"gain_sd": 0.1, "offset_m": 0.005})
  gauge = env.task.sensor_gauge
  for seen, true in rows:
    np.testing.assert_allclose(seen, np.minimum(gauge.gains * true + gauge.offsets(),
                                                env.task.ir_array.max_range))
  assert np.std(gauge.gains) > 0.02 and np.std(gauge.offsets()) > 0.001
  _, again = _faulty_readings({"gain_sd": 0.1, "offset_m": 0.005})
  np.testing.assert_array_equal(rows[0][0], again[0][0])   # the seed fixes them


def test_sensor_drift_grows_one_step_per_episode():
  env, _ = _faulty_readings({"drift_m": 0.01}, episodes=1)
  gauge = env.task.sensor_gauge
  first = gauge.offsets().copy()
  for _ in range(4):
    env.reset()
  np.testing.assert_allclose(gauge.offsets(), first + 4 * gauge.state()["rate"])
  assert np.all(first == 0.0)   # drift only: no offset at the first episode


def test_no_faults_no_gauge():
  env = suite.load("stepover", "random_psl_n6", task_kwargs={"random": 0})
  assert env.task.sensor_gauge is None
