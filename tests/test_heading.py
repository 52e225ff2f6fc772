"""The heading keeper: ψ is the yaw the gyro integrates to, and the hips' gains turn
the robot back towards the corridor."""

import math

import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import heading as heading_lib
from stepover_suite.controllers import params as params_lib


def test_psi_integrates_the_yaw_rate():
  h = heading_lib.Heading(1.0, 0.2, 0.008)
  for _ in range(100):
    h.sense(np.array([0.3, -0.2, 0.5]))
  assert h.psi == pytest.approx(0.4)
  h.begin_trial()
  assert h.psi == 0.0


def test_turned_left_the_left_legs_stride_longer_within_the_cap():
  h = heading_lib.Heading(2.0, 0.2, 0.008)
  h.psi = 0.05
  assert h.side_gains(False) == pytest.approx((1.1, 0.9))
  h.psi = -1.0
  assert h.side_gains(False) == pytest.approx((0.8, 1.2))


def test_no_steering_while_a_bar_is_crossed():
  h = heading_lib.Heading(2.0, 0.2, 0.008)
  h.psi = 0.05
  assert h.side_gains(True) == (1.0, 1.0)
  assert h.side_gains(True) is None   # unchanged: nothing to write


@pytest.mark.parametrize("gain, cap, match", [(-1.0, 0.2, "steer_gain"),
                                              (1.0, 1.0, "steer_max"),
                                              (math.nan, 0.2, "steer_gain")])
def test_bad_parameters_are_refused_in_one_line(gain, cap, match):
  with pytest.raises(ValueError, match=match):
    heading_lib.Heading(gain, cap, 0.008)


def test_the_controllers_psi_is_the_trunks_yaw_and_steering_turns_it_back():
  turned = {}
  for gain in (0.0, 1.0):
    env = suite.load("stepover", "course", task_kwargs={"random": 3, "num_trials": 1})
    ctrl = controllers.make("crossing", env,
                            crossing_params=params_lib.CrossingParams(steer_gain=gain))
    ctrl.reset_learning()
    ts = env.reset()   # the opening walk: no bar
    ctrl.begin_trial()
    ctrl.heading.psi = math.radians(10.0)   # as if turned 10° left
    while not ts.last() and env.physics.data.time < 25.0:
      ts = env.step(ctrl.step(ts))
    q = env.physics.data.qpos
    yaw = 2.0 * math.atan2(q[6], q[3])
    # The estimate follows the trunk's yaw (noise 0.01 rad/s per reading).
    assert ctrl.heading.psi - math.radians(10.0) == pytest.approx(yaw,
                                                                 abs=math.radians(1.0))
    turned[gain] = math.degrees(yaw)
  assert abs(turned[0.0]) < 3.0
  assert -15.0 < turned[1.0] < -6.0   # turned right, towards ψ = 0


@pytest.mark.parametrize("in_sight", [True, False])
def test_steer_in_sight_false_keeps_the_hips_nominal_while_a_seen_bar_is_ahead(in_sight):
  env = suite.load("stepover", "course", task_kwargs={"random": 3, "num_trials": 1})
  ctrl = controllers.make("crossing", env, crossing_params=params_lib.CrossingParams(
      steer_in_sight=in_sight))
  ctrl.reset_learning()
  ts = env.reset()
  ctrl.begin_trial()
  ctrl.heading.psi = 0.1
  ctrl.trailing.memory.remember(1.0, 0.01, 0.0, stepped=False)   # seen, 1 m ahead
  assert ctrl.trailing.bar_ahead
  ts = env.step(ctrl.step(ts))
  gains = ctrl.lead.cpg.hip_gains
  if in_sight:
    np.testing.assert_allclose(gains, [1.1, 0.9, 1.1, 0.9], atol=0.01)
  else:
    np.testing.assert_array_equal(gains, [1.0] * 4)
  ctrl.trailing.memory.forget()   # no bar ahead: it steers
  ts = env.step(ctrl.step(ts))
  np.testing.assert_allclose(ctrl.lead.cpg.hip_gains, [1.1, 0.9, 1.1, 0.9], atol=0.01)
