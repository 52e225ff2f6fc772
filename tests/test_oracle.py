"""The oracle planner: from the bar's exact distance, the reflex starts in the clean
window."""

import numpy as np

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.common import calibration
from stepover_suite.common import constants
from stepover_suite.runner import experiment


def test_the_oracle_steps_over_cleanly_from_random_starts():
  env = suite.load("stepover", "random_psl_n10000", task_kwargs=dict(
      random=5, num_trials=4, base_distance=0.5, oracle=True))
  assert constants.OBS_ORACLE_GAP in env.observation_spec()
  ctrl = controllers.make("oracle", env)
  rows, _ = experiment.run_trials(env, ctrl, task_name="random_psl_n10000")
  obstacle = [r for r in rows if r["obstacle_height_m"] > 0]
  low, high = calibration.reflex_clean_window(0.004)
  gaps = np.array([r["gap_at_reflex_m"] for r in obstacle])
  assert len(obstacle) == 4
  assert np.all((gaps > low) & (gaps < high)), gaps
  assert all(r["outcome"] == "clean" for r in obstacle)
  assert ctrl.planned   # it planned strides, not only the nominal one
