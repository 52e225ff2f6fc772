"""`walk`: the robot walks on flat ground, no obstacle (paper §5.1).

Used to measure the gait (stride length, speed, drift, duty factor) and, in the
experiments, as the opening no-obstacle trial that trains the forward internal model.
An episode ends when the trunk has walked `distance` metres, on a fall, or at the
environment's time limit.
"""

import math

import numpy as np

from stepover_suite.common import records
from stepover_suite.tasks import base


class Walk(base.StepOverTask):
  """Walk `distance` metres straight ahead on a flat floor."""

  def __init__(self, walker, ir_array, arena, distance=2.0, **kwargs):
    """Builds the task.

    Args:
      walker, ir_array, arena: the entities (see `base.StepOverTask`).
      distance: how far the trunk walks before the episode ends, m.
      **kwargs: `gait`, `noise`, `physics_timestep`, `control_timestep`, `start_x`.
    """
    if not (isinstance(distance, (int, float)) and math.isfinite(distance)
            and distance > 0):
      raise ValueError(f"distance must be a positive number of metres, got {distance!r}.")
    super().__init__(walker, ir_array, arena, **kwargs)
    self._distance = float(distance)
    self._done = False

  @property
  def distance(self):
    return self._distance

  # A one-trial schedule, so that runners treat `walk` like the other tasks.
  num_trials = 1
  next_trial = None

  def initialize_episode(self, physics, random_state):
    super().initialize_episode(physics, random_state)
    self._arena.place_obstacle(physics, random_state, height=0.0)
    self._done = False
    self._sim_time = 0.0

  def after_step(self, physics, random_state):
    super().after_step(physics, random_state)
    self._sim_time = self._mjdata.time   # rounded in the record
    if self._xpos[self._trunk_body, 0] - self._start_x >= self._distance:
      self._done = True

  def should_terminate_episode(self, physics):
    return self._done or super().should_terminate_episode(physics)

  def get_discount(self, physics):
    """0 once the walk is done or fallen (terminal), else 1."""
    return 0.0 if self._done or self._fallen else 1.0

  def trial_result(self):
    """The simulator's record of the episode, a `records.TrialRecord`."""
    lengths = self.completed_stride_lengths()[base.TRANSIENT_STRIDES:]
    return records.TrialRecord(
        psl=0.0, obstacle_height_m=0.0, gait=self._gait.name,
        outcome=records.Outcome.FALL if self._fallen else records.Outcome.NONE,
        contact=records.Contact.NONE, gap_at_reflex_m=float("nan"),
        approach_stride_m=float(np.mean(lengths)) if lengths.size else float("nan"),
        sim_time_s=records.round_time(self._sim_time, self.physics_timestep))

  def trial_record(self):
    """`trial_result()` as a dict of plain values (a row of the trials table)."""
    return self.trial_result().as_row()
