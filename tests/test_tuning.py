"""Parameters reach the place they act; metrics are losses of the trials."""

import numpy as np
import pytest

from stepover_suite.studies import tuning


def test_names_plain_or_qualified_and_refusals():
  assert tuning.parameter("alpha_stm").qualified == "learning.alpha_stm"
  assert tuning.parameter("cpg.reflex_knee_factor").group == "cpg"
  assert tuning.parameter("d_trig").group == "task"
  with pytest.raises(ValueError, match="Unknown parameter 'cpg.th'"):
    tuning.parameter("cpg.th")
  with pytest.raises(ValueError, match="Unknown parameter 'speed'"):
    tuning.parameter("speed")


def test_configure_routes_every_group():
  task, ctrl = tuning.configure({"th": 0.02, "reflex_knee_factor": 1.5, "hip_rad": 0.01,
                                 "d_trig": 0.1, "ir_far": 0.4, "column_rule": "normalize"})
  assert ctrl["params"].th == 0.02 and ctrl["params"].column_rule == "normalize"
  assert ctrl["cpg_params"].reflex_knee_factor == 1.5
  assert task["noise"].hip_rad == 0.01 and task["d_trig"] == 0.1
  np.testing.assert_allclose(task["ir_hit_distances"], np.linspace(0.08, 0.4, 10))
  assert tuning.configure({})[0]["ir_hit_distances"] is None
  with pytest.raises(ValueError, match="ir_near < ir_far"):
    tuning.configure({"ir_near": 0.5})
  with pytest.raises(ValueError, match="gain_a must be a positive number"):
    tuning.configure({"gain_a": -1.0})


@pytest.mark.slow
def test_an_evaluation_gives_every_metric_as_a_loss():
  losses, wall = tuning.evaluate({}, list(tuning.METRICS), seed=1, scale=tuning.QUICK)
  assert set(losses) == set(tuning.METRICS) and wall > 0
  assert 0 <= losses["single_ap_failed"] <= tuning.QUICK.single_ap_trials
  assert 0 <= losses["single_ap_unclean_after"] <= 1
  assert 0 <= losses["random_unclean_last"] <= 1 and losses["false_per_100"] >= 0
  assert tuning.objective(losses, {"single_ap_failed": 2.0}) == 2 * losses[
      "single_ap_failed"]
  with pytest.raises(ValueError, match="metric=weight"):
    tuning.parse_weights("fun=1")
