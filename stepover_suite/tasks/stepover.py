"""The step-over trial protocol (paper §5).

One episode is one trial of the task's schedule. The robot starts in the same pose and
phase every trial, with the right fore toe at base_distance + psl · sl from the
obstacle's near face (sl: the nominal stride of the trial's gait, from the shipped
calibration table, `calibration.nominal_stride`, or the task's `nominal_stride`
option), give or take a seeded placement error of up to `start_jitter` (3 mm). The
task raises `stepover_cue` once the right fore paw stands (its sole
loaded) with its toe within the constant trigger distance `d_trig` of the obstacle.
The reflex swing is the task's view of what follows, from physics only: it begins
when the RF paw lifts off after the cue (the gap at the reflex: where it stood) and
ends when it touches down (a sole load, on the floor or on the obstacle). The episode
ends `settle_time` after that touchdown, on a fall, or at the time limit. Trials
without obstacle are 2 m walks.

The record (`trial_record`, `records.TrialRecord`): the outcome (`records.Outcome`:
`clean`, the RF paw placed beyond the obstacle without touching it; `collision`, it
touched the obstacle; `short`, placed before it untouched; `fall`; `timeout`; `none`
without obstacle), the first RF-obstacle contact (`records.Contact`, from the contact
point in the paw's frame: the same regions as the paw's touch sites), the gap at the
reflex, the mean stride of the approach (the strides that began within
`APPROACH_DISTANCE` of the obstacle), psl, obstacle height, gait.
Reward: +1 on a clean step-over, −1 on a collision, 0 otherwise (at the last step).
"""

import enum
import math

import numpy as np

from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite.entities import ir_array as ir_array_lib
from stepover_suite.entities import observables as observables_lib
from stepover_suite.common import records
from stepover_suite.tasks import base
from stepover_suite.tasks import paws
from stepover_suite.tasks import schedules as schedules_lib

DEFAULT_SETTLE = 0.4         # s after the reflex paw's touchdown
# m: half-width of the uniform error of the start placement (docs/decisions.md,
# "Repeats that vary").
DEFAULT_START_JITTER = 0.003
APPROACH_DISTANCE = 0.40     # m: strides that begin this close are the approach
WALK_DISTANCE = 2.0          # m: trials without obstacle
_REWARD = {records.Outcome.CLEAN: 1.0, records.Outcome.COLLISION: -1.0}


class TrialPhase(enum.Enum):
  """Where a trial with an obstacle is, from the simulator's view."""
  APPROACH = "approach"   # walking towards the obstacle
  CUED = "cued"           # the cue is up; the RF paw still stands
  REFLEX = "reflex"       # the RF paw is in the air (lift-off to touchdown)
  SETTLE = "settle"       # the RF paw has touched down; the outcome comes after


def _nominal_strides(nominal_stride):
  """{gait: m} overrides from the task option (None, a number, or a dict)."""
  if nominal_stride is None:
    return {}
  if isinstance(nominal_stride, dict):
    items = dict(nominal_stride)
  else:
    items = {None: nominal_stride}
  for gait, value in items.items():
    if isinstance(value, bool) or not (isinstance(value, (int, float))
                                       and math.isfinite(value) and 0 < value < 1):
      raise ValueError(f"nominal_stride must be a stride in metres in (0, 1), or a "
                       f"dict of them by gait name; got {value!r} for {gait!r}.")
  return {k: float(v) for k, v in items.items()}


def check_options(base_distance=2.0, d_trig=names.DEFAULT_D_TRIG, settle_time=DEFAULT_SETTLE,
                  start_jitter=DEFAULT_START_JITTER, nominal_stride=None, oracle=False):
  """ValueError, naming what is allowed, for a `StepOver` option out of its range."""
  for key, value in (("base_distance", base_distance), ("d_trig", d_trig),
                     ("settle_time", settle_time)):
    if isinstance(value, bool) or not (isinstance(value, (int, float))
                                       and math.isfinite(value) and value > 0):
      raise ValueError(f"{key} must be a positive number, got {value!r}.")
  if isinstance(start_jitter, bool) or not (
      isinstance(start_jitter, (int, float)) and 0 <= start_jitter < 0.05):
    raise ValueError(f"start_jitter must be a number of metres in [0, 0.05), got "
                     f"{start_jitter!r}.")
  _nominal_strides(nominal_stride)
  if not isinstance(oracle, bool):
    raise ValueError(f"oracle must be True or False, got {oracle!r}.")


class StepOver(base.StepOverTask):
  """Trials of a schedule: approach, step-over reflex, outcome."""

  def __init__(self, walker, ir_array, arena, schedule, base_distance=2.0,
               d_trig=names.DEFAULT_D_TRIG, settle_time=DEFAULT_SETTLE, nominal_stride=None,
               start_jitter=DEFAULT_START_JITTER, oracle=False, **kwargs):
    """Builds the task.

    Args:
      walker, ir_array, arena: the entities (see `base.StepOverTask`).
      schedule: a tuple of `schedules.Trial`, one per episode (cycled).
      base_distance: distance of the toe from the obstacle at psl = 0, m.
      d_trig: trigger distance of `stepover_cue`, m.
      settle_time: how long after the reflex paw's touchdown the episode goes on, s.
      nominal_stride: psl's unit, m: None (the shipped calibration table, per gait
        and physics step), one number for every gait, or a dict {gait name: m}.
      start_jitter: the start gap is off by U(−start_jitter, start_jitter), m, drawn
        from the environment's random state (a hand-placed robot); 0 for none.
      oracle: also observe the privileged readings (exact, noise-free):
        `oracle_bar_shortening`, how much the bar shortens each beam (the
        oracle-detector ablation), and `oracle_bar_gap`, the right fore toe's
        distance to the bar (the `oracle` planner).
      **kwargs: `noise`, `physics_timestep`, `control_timestep`, `start_x`.
    """
    check_options(base_distance, d_trig, settle_time, start_jitter, nominal_stride,
                  oracle)
    schedule = tuple(schedule)
    if not schedule or not all(isinstance(t, schedules_lib.Trial) for t in schedule):
      raise ValueError("schedule must be a non-empty sequence of schedules.Trial.")
    super().__init__(walker, ir_array, arena, gait=schedule[0].gait, **kwargs)
    self._schedule = schedule
    self._base_distance = float(base_distance)
    self._d_trig = float(d_trig)
    self._settle = float(settle_time)
    self._start_jitter = float(start_jitter)
    self._nominal = _nominal_strides(nominal_stride)
    for gait in {t.gait for t in schedule if t.has_obstacle}:
      self.nominal_stride(gait)   # a missing calibration fails here, not mid-run
    self._index = -1
    self._rf = paws.PawTracker(walker, names.RIGHT_FORE_INDEX, self._arena)
    self._reflex_event = self._rf.update   # RF's `PawEvent` this step
    if oracle:
      for key, read in ((names.OBS_ORACLE_BAR, self._oracle_reading),
                        (names.OBS_ORACLE_GAP, self._oracle_gap)):
        reading = observables_lib.FreshGeneric(read)
        reading.enabled = True
        self._task_observables[key] = reading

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

  def seek(self, trial_index):
    """Makes the next reset run trial `trial_index` of the schedule (0-based; the
    schedule cycles), as if the trials before it had run.

    Raises:
      ValueError: `trial_index` is not a non-negative integer.
    """
    if isinstance(trial_index, bool) or not isinstance(trial_index, (int, np.integer)) \
        or trial_index < 0:
      raise ValueError(f"trial_index must be an integer >= 0, got {trial_index!r}.")
    self._index = int(trial_index) - 1

  @property
  def current_trial(self):
    return self._schedule[self._index % len(self._schedule)]

  @property
  def next_trial(self):
    """The trial the next reset will run (the runner resets the learner on it)."""
    return self._schedule[(self._index + 1) % len(self._schedule)]

  def nominal_stride(self, gait):
    """psl's unit for `gait` (a name), m: the task's override or the calibration."""
    if gait in self._nominal:
      return self._nominal[gait]
    if None in self._nominal:
      return self._nominal[None]
    return calibration.nominal_stride(gait, self.physics_timestep)

  @property
  def phase(self):
    """The current trial's `TrialPhase` (None without obstacle)."""
    return self._phase

  # -- Episode -----------------------------------------------------------------------

  def initialize_episode(self, physics, random_state):
    self._index += 1
    trial = self.current_trial
    self.set_gait(trial.gait)
    # The phase first: the base may open the first stride, which records its gap.
    self._phase = TrialPhase.APPROACH if trial.has_obstacle else None
    self._obstacle, self._obstacle_x = {"x": np.inf}, np.inf
    super().initialize_episode(physics, random_state)
    self._paw_geom = int(self._walker.indices(physics).paw_geoms[names.RIGHT_FORE_INDEX])
    self._obstacle_geom = int(physics.bind(self._arena.obstacle_geom).element_id)
    toe = self._toe_x(physics)
    if trial.has_obstacle:
      self._sl = self.nominal_stride(trial.gait)
      start_gap = self._base_distance + trial.psl * self._sl
      if self._start_jitter:
        start_gap += random_state.uniform(-self._start_jitter, self._start_jitter)
      self._arena.place_obstacle(physics, random_state, x=toe + start_gap,
                                 **trial.bar())
    else:
      self._sl = float("nan")
      self._arena.place_obstacle(physics, random_state, height=0.0)
    self._obstacle = self._arena.obstacle
    self._obstacle_x = float(self._obstacle["x"])
    if self._strides:   # a stride opened at t = 0, before the obstacle was placed
      self._strides[0]["gap_start_m"] = self.gap(physics)
    self._walk_end_x = float(physics.data.xpos[self._trunk_body, 0]) + WALK_DISTANCE
    self._gap_at_reflex = float("nan")
    self._reflex_toe = float("nan")
    self._standing_gap = float("nan")
    self._standing_toe = float("nan")
    self._reflex_step = float("nan")
    self._touchdown_time = None
    self._contact = records.Contact.NONE
    self._contact_in_air = False
    self._outcome = None
    self._reward = 0.0
    self._approach_lengths = []
    self._sim_time = 0.0

  def _toe_x(self, physics):
    return self._walker.toe_x(physics, names.RIGHT_FORE_INDEX)

  # RF's toe x in this control step's `after_step`, m (a task that has already read it
  # this step returns that).
  _toe_now = _toe_x

  def _oracle_reading(self, physics):
    box = self._arena.obstacle_box()
    if box is None:
      return np.zeros(len(self._ir_array.sensors))
    return ir_array_lib.bar_shortening(*self._ir_array.beams(physics), *box)

  def _oracle_gap(self, physics):
    gap = self.gap(physics) if self._arena.obstacle_box() is not None else np.inf
    return np.array([min(gap, names.ORACLE_FAR_GAP)])

  def gap(self, physics):
    """Distance from the right fore toe to the obstacle's near face, m."""
    return self._obstacle_x - self._toe_x(physics)

  def _rf_sole(self, physics):
    return self._walker.sole_load(physics, names.RIGHT_FORE_INDEX)

  def _close_stride(self, physics, where):
    super()._close_stride(physics, where)
    row = self._strides[-1]
    row["in_approach"] = bool(
        self._phase in (TrialPhase.APPROACH, TrialPhase.CUED)
        and row.get("gap_start_m", np.inf) <= APPROACH_DISTANCE)
    if row["in_approach"]:
      self._approach_lengths.append(row["stride_length_m"])

  def _open_stride(self, physics, where):
    super()._open_stride(physics, where)
    if self._phase is not None:   # the RF toe's gap now (it stands while LF lifts)
      self._strides[-1]["gap_start_m"] = self.gap(physics)

  def after_step(self, physics, random_state):
    super().after_step(physics, random_state)
    self._sim_time = self._mjdata.time   # rounded in the record
    if self._fallen:
      self._finish(records.Outcome.FALL)
      return
    if self._phase is None:
      if self._xpos[self._trunk_body, 0] >= self._walk_end_x:
        self._finish(records.Outcome.NONE)
      return
    self._obstacle_step(physics)

  def _obstacle_step(self, physics):
    """A control step of an obstacle trial that has not ended: RF's reflex, and the
    outcome once its paw has settled. The hook a protocol over more legs extends
    (`crossing.Crossing`)."""
    self._step_reflex(physics)
    if (self._phase == TrialPhase.SETTLE
        and self._sim_time - self._touchdown_time >= self._settle - 1e-9):
      self._finish(self._placement_outcome(physics))

  def _step_reflex(self, physics):
    """RF's contacts with the obstacle, its reflex swing, and the cue."""
    gap = self._obstacle_x - self._toe_now(physics)   # self.gap(physics)
    # Contacts first: a paw that lands on the obstacle touched it from the air.
    if gap < 0.05 or self._phase in (TrialPhase.REFLEX, TrialPhase.SETTLE):
      self._check_contact(physics)
    self._track_reflex_paw(physics)
    if (self._phase == TrialPhase.APPROACH and gap <= self._d_trig
        and self._rf_sole(physics) > paws.TOUCH_THRESHOLD):
      self._phase = TrialPhase.CUED
      self._cue[0] = 1.0
      self._standing_gap = gap
      self._standing_toe = self._toe_now(physics)
      self._rf.reset(physics, standing=True)

  def _track_reflex_paw(self, physics):
    """The reflex swing from the RF paw itself: its lift-off after the cue (the gap
    is where it stood), then its touchdown."""
    if self._phase == TrialPhase.CUED:
      event = self._reflex_event()
      if event == paws.PawEvent.LIFTOFF:
        self._phase = TrialPhase.REFLEX
        self._gap_at_reflex = self._standing_gap
        self._reflex_toe = self._standing_toe
      elif self._rf_sole(physics) > paws.TOUCH_THRESHOLD:
        self._standing_toe = self._toe_now(physics)
        self._standing_gap = self._obstacle_x - self._standing_toe
    elif self._phase == TrialPhase.REFLEX:
      if self._reflex_event() == paws.PawEvent.TOUCHDOWN:
        self._phase = TrialPhase.SETTLE
        self._touchdown_time = self._sim_time

  def _check_contact(self, physics):
    if self._contact != records.Contact.NONE:
      return
    h = self._paw_contact_row(physics)
    if h < 0:
      return
    self._contact = paws.contact_region(physics, self._paw_geom,
                                        physics.data.contact.pos[h])
    self._contact_in_air = self._phase in (TrialPhase.APPROACH, TrialPhase.CUED,
                                           TrialPhase.REFLEX)

  def _paw_contact_row(self, physics):
    """The first row of MuJoCo's contact list of RF's paw with the obstacle (−1:
    none)."""
    g = physics.data.contact.geom
    if not g.shape[0]:
      return -1
    hits = np.flatnonzero(((g[:, 0] == self._paw_geom) & (g[:, 1] == self._obstacle_geom))
                          | ((g[:, 1] == self._paw_geom) & (g[:, 0] == self._obstacle_geom)))
    return int(hits[0]) if hits.size else -1

  @property
  def reflex_step(self):
    """How far the reflex swing carried the toe, m (NaN before the trial's end)."""
    return self._reflex_step

  def _placement_outcome(self, physics):
    self._reflex_step = self._toe_x(physics) - self._reflex_toe
    heel = self._toe_x(physics) - self._walker.paw_length(physics,
                                                          names.RIGHT_FORE_INDEX)
    return paws.leg_outcome(self._contact != records.Contact.NONE,
                            heel > self._obstacle["x"] + self._obstacle["depth"])

  def _finish(self, outcome):
    if self._outcome is None:
      self._outcome = outcome
      self._reward = _REWARD.get(outcome, 0.0)

  def should_terminate_episode(self, physics):
    return self._outcome is not None

  def get_reward(self, physics):
    return self._reward if self._outcome is not None else 0.0

  def get_discount(self, physics):
    """0 once the trial has its outcome (a terminal state), 1 before: an episode cut
    by the time limit ends with discount 1 (truncated, in gymnasium's terms)."""
    return 0.0 if self._outcome is not None else 1.0

  # -- Records -----------------------------------------------------------------------

  def trial_result(self):
    """The simulator's record of the trial, a `records.TrialRecord`."""
    trial = self.current_trial
    lengths = (self._approach_lengths if trial.has_obstacle else
               list(self.completed_stride_lengths()[base.TRANSIENT_STRIDES:]))
    return records.TrialRecord(
        psl=trial.psl, obstacle_height_m=trial.obstacle_height, gait=trial.gait,
        outcome=self._outcome or records.Outcome.TIMEOUT, contact=self._contact,
        gap_at_reflex_m=self._gap_at_reflex,
        approach_stride_m=float(np.mean(lengths)) if lengths else float("nan"),
        sim_time_s=records.round_time(self._sim_time, self.physics_timestep),
        **self._bar_fields(trial))

  def _bar_fields(self, trial):
    if not trial.has_obstacle:
      return {}
    bar = self._obstacle
    return {"obstacle_depth_m": float(bar["depth"]),
            "obstacle_shape": bar["shape"].value}

  def trial_record(self):
    """`trial_result()` as a dict of plain values (a row of the trials table)."""
    return self.trial_result().as_row()

  @property
  def contact_in_air(self):
    """Whether the first obstacle contact happened before the reflex paw touched down."""
    return self._contact_in_air
