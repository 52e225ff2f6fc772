"""The shared task machinery: noise settings and the stride bookkeeping."""

import math

import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.tasks import base


def test_noise_settings():
  assert base.make_noise(True) == base.Noise()
  assert base.make_noise(False) == base.NO_NOISE
  assert base.make_noise({"ir_m": 0.002}).ir_m == 0.002
  with pytest.raises(ValueError, match="Unknown noise fields"):
    base.make_noise({"imu": 1.0})
  with pytest.raises(ValueError, match="noise must be"):
    base.make_noise("loud")


def test_ir_noise_has_the_documented_level():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": {"ir_m": 0.001}})
  ts = env.reset()
  stand = env.physics.data.ctrl.copy()
  readings = []
  for _ in range(200):
    ts = env.step(stand)
    readings.append(ts.observation["ir_ranges"] - env.task.ir_array.ranges(env.physics))
  assert np.std(readings) == pytest.approx(0.001, rel=0.1)


def test_no_noise_gives_clean_readings():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  ts = env.reset()
  np.testing.assert_array_equal(ts.observation["ir_ranges"],
                                env.task.ir_array.ranges(env.physics))


def test_strides_are_counted_at_lf_swing_onset_like_the_cpg():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  for _ in range(int(6.0 / env.control_timestep())):
    ts = env.step(ctrl.step(ts))
  rows = env.task.stride_records()
  # The task's completed strides match the CPG's count of LF swing onsets (± the
  # one in progress), and last one commanded period each.
  assert abs(len(rows) - ctrl.cpg.stride) <= 1
  durations = [r["t_end_s"] - r["t_start_s"] for r in rows[1:]]
  np.testing.assert_allclose(durations, ctrl.cpg.gait.period, rtol=0.03)
  assert math.isfinite(rows[-1]["stride_length_m"])


def test_block_drawn_noise_is_seeded_independent_and_at_its_level():
  streams = [base._GaussianStream(0.002, 4, block=64) for _ in range(2)]  # pylint: disable=protected-access
  rngs = [np.random.RandomState(7), np.random.RandomState(7)]
  a = np.array([streams[0].draw(rngs[0]) for _ in range(1000)])   # across 16 blocks
  b = np.array([streams[1].draw(rngs[1]) for _ in range(1000)])
  np.testing.assert_array_equal(a, b)   # same seed, same noise
  assert np.std(a) == pytest.approx(0.002, rel=0.05) and abs(np.mean(a)) < 2e-4
  assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.1   # no repeats between steps
  with pytest.raises(ValueError):
    streams[0].draw(rngs[0])[0] = 1.0   # a read-only view: readers add, never write
