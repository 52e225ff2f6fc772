"""The step-over trial protocol (paper §5, SPEC "Step-over reflex", "Experiments").

One episode is one trial of the task's schedule. The robot starts in the same pose and
CPG phase every trial, with the right fore toe at base_distance + psl · sl from the
obstacle's near face (sl: the nominal stride of the trial's gait, measured by
`nominal_stride`). The task raises `stepover_cue` once the right fore paw stands (its
sole loaded) with its toe within the constant trigger distance `d_trig` of the
obstacle; the controller's next right-fore swing is the reflex swing, which the task
sees begin when that paw leaves the ground (gap at the reflex: where it stood). The episode ends `settle_time` after that swing
(its paw placed), on a fall, or at the time limit. Trials without obstacle are 2 m
walks.

The simulator's record (`trial_record`): outcome (`clean`: the reflex paw placed beyond
the obstacle without touching it; `collision`: the right fore paw touched the obstacle;
`short`: placed before it untouched; `fall`; `timeout`; `none` without obstacle), the
first RF-obstacle contact (`none | fore | back | sole`, from the contact point in the
paw's frame, the same regions as the paw's touch sites), the gap between toe and near
face at the reflex swing's onset, the mean stride of the approach (the strides that
began within `APPROACH_DISTANCE` of the obstacle), psl, obstacle height, gait.
Reward: +1 on a clean step-over, −1 on a collision, 0 otherwise (at the last step).
"""

import functools
import math

import numpy as np

from stepover_suite import constants as names
from stepover_suite.tasks import base
from stepover_suite.tasks import schedules as schedules_lib

# m: at least the longest adapted stride (9.27 cm at μ = 144), so that no ordinary
# swing reaches the bar, and within the held reflex swing's reach, so that no gap
# ends short (benchmarks/reflex_calibration.py).
DEFAULT_D_TRIG = 0.093
DEFAULT_SETTLE = 0.4         # s after the reflex swing
APPROACH_DISTANCE = 0.40     # m: strides that begin this close are the approach
WALK_DISTANCE = 2.0          # m: trials without obstacle
LIFT_HEIGHT = 0.003          # m: a paw whose lowest corner is this high has lifted
TOUCH_THRESHOLD = 0.05       # N: a sole reading above this is a standing paw
_SIDE_X = 0.0085             # m: |x| beyond this (paw frame) is a fore or back contact
_SOLE_Z = -0.0085            # m: z below this (paw frame) is a sole contact


@functools.lru_cache(maxsize=None)
def nominal_stride(gait="default", physics_timestep=base.DEFAULT_PHYSICS_TIMESTEP):
  """The measured stride of the `cpg` controller at nominal μ, m (noise off; cached).

  Walks 12 strides on the `walk` task and averages the trunk's advance over the
  strides after the first two.
  """
  from stepover_suite import controllers  # pylint: disable=g-import-not-at-top
  from stepover_suite import suite  # pylint: disable=g-import-not-at-top
  env = suite.load("stepover", "walk", task_kwargs=dict(
      random=0, gait=gait, noise=False, distance=100.0,
      physics_timestep=physics_timestep))
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  while len(env.task.stride_records()) < 12:
    ts = env.step(ctrl.step(ts))
  return float(np.mean(env.task.completed_stride_lengths()[base.TRANSIENT_STRIDES:]))


class StepOver(base.StepOverTask):
  """Trials of a schedule: approach, step-over reflex, outcome."""

  def __init__(self, walker, ir_array, arena, schedule, base_distance=2.0,
               d_trig=DEFAULT_D_TRIG, settle_time=DEFAULT_SETTLE, **kwargs):
    """Builds the task.

    Args:
      walker, ir_array, arena: the entities (see `base.StepOverTask`).
      schedule: a tuple of `schedules.Trial`, one per episode (cycled).
      base_distance: distance of the toe from the obstacle at psl = 0, m.
      d_trig: trigger distance of `stepover_cue`, m.
      settle_time: how long after the reflex swing the episode goes on, s.
      **kwargs: `noise`, `physics_timestep`, `control_timestep`, `start_x`.
    """
    for key, value, low in (("base_distance", base_distance, 0.0),
                            ("d_trig", d_trig, 0.0), ("settle_time", settle_time, 0.0)):
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
        raise ValueError(f"{key} must be a positive number, got {value!r}.")
    schedule = tuple(schedule)
    if not schedule or not all(isinstance(t, schedules_lib.Trial) for t in schedule):
      raise ValueError("schedule must be a non-empty sequence of schedules.Trial.")
    super().__init__(walker, ir_array, arena, gait=schedule[0].gait, **kwargs)
    self._schedule = schedule
    self._base_distance = float(base_distance)
    self._d_trig = float(d_trig)
    self._settle = float(settle_time)
    self._index = -1
    self._physics_timestep = kwargs.get("physics_timestep",
                                        base.DEFAULT_PHYSICS_TIMESTEP)

  # -- Schedule --------------------------------------------------------------------

  @property
  def schedule(self):
    return self._schedule

  @property
  def d_trig(self):
    """Trigger distance of the step-over cue, m."""
    return self._d_trig

  @property
  def num_trials(self):
    return len(self._schedule)

  @property
  def trial_index(self):
    """Index in the schedule of the current (last reset) episode."""
    return self._index

  @property
  def current_trial(self):
    return self._schedule[self._index % len(self._schedule)]

  @property
  def next_trial(self):
    """The trial the next reset will run (the runner resets the learner on it)."""
    return self._schedule[(self._index + 1) % len(self._schedule)]

  # -- Episode -----------------------------------------------------------------------

  def initialize_episode(self, physics, random_state):
    self._index += 1
    trial = self.current_trial
    self.set_gait(trial.gait)
    super().initialize_episode(physics, random_state)
    self._paw_geom = int(self._walker.indices(physics).paw_geoms[names.RIGHT_FORE_INDEX])
    self._obstacle_geom = int(physics.bind(self._arena.obstacle_geom).element_id)
    physics.forward()
    toe = self._toe_x(physics)
    if trial.has_obstacle:
      self._sl = nominal_stride(trial.gait, self._physics_timestep)
      start_gap = self._base_distance + trial.psl * self._sl
      self._arena.place_obstacle(physics, random_state, x=toe + start_gap,
                                 height=trial.obstacle_height)
    else:
      self._sl = float("nan")
      self._arena.place_obstacle(physics, random_state, height=0.0)
    self._obstacle = self._arena.obstacle
    self._walk_end_x = float(physics.data.xpos[self._trunk_body, 0]) + WALK_DISTANCE
    self._rf_prev = None
    self._rf_rising = False
    self._phase = "approach"   # approach → cued → reflex → settle → done
    self._gap_at_reflex = float("nan")
    self._reflex_toe = float("nan")
    self._standing_gap = float("nan")
    self._standing_toe = float("nan")
    self._reflex_step = float("nan")
    self._reflex_end_time = None
    self._contact = "none"
    self._contact_in_air = False
    self._outcome = None
    self._reward = 0.0
    self._approach_lengths = []

  def _toe_x(self, physics):
    return self._walker.toe_x(physics, names.RIGHT_FORE_INDEX)

  def gap(self, physics):
    """Distance from the right fore toe to the obstacle's near face, m."""
    return self._obstacle["x"] - self._toe_x(physics)

  def before_step(self, physics, action, random_state):
    super().before_step(physics, action, random_state)
    self._track_rf_swing(physics, action[3 * names.RIGHT_FORE_INDEX + 1])

  def _track_rf_swing(self, physics, rf_pitch):
    """The reflex swing: it begins when the RF paw leaves the ground after the cue
    (the gap is the one it stood at), and ends when RF's commanded hip pitch stops
    rising (the end of the swing: the paw is being placed)."""
    prev = self._rf_prev
    self._rf_prev = rf_pitch
    if self._phase == "cued":
      if self._rf_sole(physics) > TOUCH_THRESHOLD:
        self._standing_gap = self.gap(physics)
        self._standing_toe = self._toe_x(physics)
      elif self._paw_height(physics) > LIFT_HEIGHT:
        self._phase = "reflex"
        self._gap_at_reflex = self._standing_gap
        self._reflex_toe = self._standing_toe
    if prev is None:
      return
    rising = rf_pitch > prev
    if not rising and self._rf_rising and self._phase == "reflex":
      self._phase = "settle"
      self._reflex_end_time = float(physics.time())
    self._rf_rising = rising

  def _rf_sole(self, physics):
    return float(self._walker.touch(physics, "sole")[names.RIGHT_FORE_INDEX])

  def _paw_height(self, physics):
    return self._walker.paw_height(physics, names.RIGHT_FORE_INDEX)

  def _close_stride(self, physics):
    super()._close_stride(physics)
    row = self._strides[-1]
    if self.current_trial.has_obstacle:
      row["in_approach"] = bool(row.get("gap_start_m", np.inf) <= APPROACH_DISTANCE
                                and self._phase in ("approach", "cued"))
      if row["in_approach"]:
        self._approach_lengths.append(row["stride_length_m"])
    else:
      row["in_approach"] = False

  def _open_stride(self, physics):
    super()._open_stride(physics)
    if self.current_trial.has_obstacle:
      self._strides[-1]["gap_start_m"] = self.gap(physics)

  def after_step(self, physics, random_state):
    super().after_step(physics, random_state)
    self._sim_time = float(physics.time())
    trial = self.current_trial
    if self._fallen:
      self._finish("fall")
      return
    if not trial.has_obstacle:
      if physics.data.xpos[self._trunk_body, 0] >= self._walk_end_x:
        self._finish("none")
      return
    gap = self.gap(physics)
    if (self._phase == "approach" and gap <= self._d_trig
        and self._rf_sole(physics) > TOUCH_THRESHOLD):
      self._phase = "cued"
      self._cue[0] = 1.0
      self._standing_gap = gap
      self._standing_toe = self._toe_x(physics)
    if gap < 0.05 or self._phase in ("reflex", "settle"):
      self._check_contact(physics)
    if self._phase == "settle" and (
        physics.time() - self._reflex_end_time >= self._settle):
      self._finish(self._placement_outcome(physics))

  def _check_contact(self, physics):
    if self._contact != "none":
      return
    contact = physics.data.contact
    if not contact.geom.shape[0]:
      return
    g = contact.geom
    hits = np.flatnonzero(((g[:, 0] == self._paw_geom) & (g[:, 1] == self._obstacle_geom))
                          | ((g[:, 1] == self._paw_geom) & (g[:, 0] == self._obstacle_geom)))
    if not hits.size:
      return
    pos = contact.pos[hits[0]]
    # Contact point in the paw body's frame (the touch sites' frame).
    body = physics.model.geom_bodyid[self._paw_geom]
    local = physics.data.xmat[body].reshape(3, 3).T @ (pos - physics.data.xpos[body])
    if local[2] < _SOLE_Z:
      self._contact = "sole"
    elif local[0] > _SIDE_X:
      self._contact = "fore"
    elif local[0] < -_SIDE_X:
      self._contact = "back"
    else:
      self._contact = "sole"
    self._contact_in_air = self._phase in ("approach", "cued", "reflex")

  @property
  def reflex_step(self):
    """How far the reflex swing carried the toe, m (NaN before the trial's end)."""
    return self._reflex_step

  def _placement_outcome(self, physics):
    self._reflex_step = self._toe_x(physics) - self._reflex_toe
    if self._contact != "none":
      return "collision"
    heel = self._toe_x(physics) - self._walker.paw_length(physics,
                                                          names.RIGHT_FORE_INDEX)
    far_face = self._obstacle["x"] + self._obstacle["depth"]
    return "clean" if heel > far_face else "short"

  def _finish(self, outcome):
    if self._outcome is None:
      self._outcome = outcome
      self._reward = {"clean": 1.0, "collision": -1.0}.get(outcome, 0.0)

  def should_terminate_episode(self, physics):
    return self._outcome is not None

  def get_reward(self, physics):
    return self._reward if self._outcome is not None else 0.0

  # -- Records -----------------------------------------------------------------------

  def trial_record(self):
    """The simulator's record of the trial (SPEC "Interfaces")."""
    trial = self.current_trial
    outcome = self._outcome or "timeout"
    lengths = (self._approach_lengths if trial.has_obstacle else
               list(self.completed_stride_lengths()[base.TRANSIENT_STRIDES:]))
    return {
        "psl": float(trial.psl),
        "obstacle_height_m": float(trial.obstacle_height),
        "gait": trial.gait,
        "outcome": outcome,
        "contact": self._contact,
        "gap_at_reflex_m": float(self._gap_at_reflex),
        "approach_stride_m": float(np.mean(lengths)) if lengths else float("nan"),
        "sim_time_s": float(self._sim_time),
    }

  def stride_records(self):
    """One row per completed stride: stride, stride_length_m, in_approach, ..."""
    return [dict(r) for r in self._strides if "stride_length_m" in r]

  @property
  def contact_in_air(self):
    """Whether the first obstacle contact happened before the reflex paw was placed."""
    return self._contact_in_air
