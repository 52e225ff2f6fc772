"""The shipped calibration table: psl's unit per gait, as a fresh measurement gives it."""

import pytest

from stepover_suite.common import calibration
from stepover_suite.studies import gait_report
from stepover_suite.common import gaits
from stepover_suite import suite
from stepover_suite.tasks import schedules


@pytest.mark.parametrize("timestep", [0.004, 0.002])
@pytest.mark.parametrize("gait", sorted(gaits.GAITS))
def test_the_shipped_nominal_stride_matches_a_fresh_measurement(gait, timestep):
  shipped = calibration.nominal_stride(gait, timestep)
  assert shipped == pytest.approx(gait_report.nominal_stride(gait, timestep), abs=1e-6)


def test_a_missing_calibration_says_what_to_do():
  with pytest.raises(ValueError, match="nominal_stride=<m>"):
    calibration.nominal_stride("default", 0.003)
  with pytest.raises(ValueError, match="No calibrated nominal stride"):
    suite.load("stepover", "single_ap", task_kwargs={"physics_timestep": 0.001})


def test_the_task_option_overrides_the_table_per_gait_or_for_all():
  start = {}
  for option in (None, 0.08, {"default": 0.06}):
    env = suite.stepover_environment(schedules.repeat_psl(1.0, 1), random=0,
                                     base_distance=0.3, nominal_stride=option,
                                     start_jitter=0.0)
    env.reset()
    start[str(option)] = env.task.gap(env.physics)
  table = calibration.nominal_stride("default", 0.004)
  assert start["None"] == pytest.approx(0.3 + table, abs=1e-9)
  assert start["0.08"] == pytest.approx(0.38, abs=1e-9)
  assert start["{'default': 0.06}"] == pytest.approx(0.36, abs=1e-9)
  with pytest.raises(ValueError, match="nominal_stride must be a stride in metres"):
    suite.stepover_environment(schedules.repeat_psl(1.0, 1), nominal_stride=-1.0)
