"""Records: the tables' columns derive from them; rows hold plain values."""

import math

import numpy as np

from stepover_suite.common import records


def test_trial_columns_are_the_record_fields_in_order():
  assert records.TRIAL_COLUMNS == (
      "task", "repeat", "seed", "trial", "psl", "obstacle_height_m", "gait", "outcome",
      "contact", "gap_at_reflex_m", "approach_stride_m", "sim_time_s",
      "obstacle_depth_m", "obstacle_shape", "delta",
      "n_detections", "approach_mu", "approach_bl", "wall_time_s")


def test_rows_hold_plain_python_values():
  record = records.TrialRecord(np.float64(0.5), 0.0085, "default",
                               records.Outcome.CLEAN, records.Contact.NONE,
                               np.float32(0.06), np.float64(0.07), 33.456000000003215)
  row = record.as_row()
  assert row["outcome"] == "clean" and type(row["outcome"]) is str
  assert type(row["psl"]) is float and type(row["gap_at_reflex_m"]) is float
  assert records.ControllerRecord(np.int64(-1), 3, 100.0, 0.0).as_row()["delta"] == -1
  assert type(records.ControllerRecord(np.int64(-1)).as_row()["delta"]) is int


def test_times_round_to_the_physics_step():
  assert records.round_time(33.456000000003215, 0.004) == 33.456
  assert records.round_time(0.1 + 0.2, 0.002) == 0.3
  assert math.isnan(records.round_time(float("nan"), 0.004))


def test_outcomes_compare_as_their_strings():
  assert records.Outcome("collision") is records.Outcome.COLLISION
  assert records.Outcome.CLEAN == "clean"
