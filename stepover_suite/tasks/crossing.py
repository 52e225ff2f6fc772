"""The four-leg crossing protocol: the whole robot walks over the bar (or bars).

A trial starts as a step-over trial (`stepover.StepOver`: the same start, the same
`stepover_cue` for the right fore paw, the same reflex swing), over a bar across both
tracks (`arena.FULL_WIDTH`). It goes on until all four paws stand past the last bar
and one more stride is done (two LF lift-offs later), or a fall, or the time limit;
or until the robot is stuck: its trunk has not moved `STALL_ADVANCE` beyond its
farthest point for `STALL_TIME` (pauses aside). A stuck trial ends as a time-out, as
it would at the time limit (docs/decisions.md, "A stuck crossing ends").

The cue is the right fore paw's, per bar: it rises when RF stands within `d_trig` of
the bar ahead, and falls `settle_time` after RF's reflex swing touches down; with
several bars (`course`) the next bar's approach begins then. Nothing else tells the
controller where a bar is: the trailing legs must step over it from what the robot
remembers (docs/decisions.md, "Memory of the bar"). The four-leg tasks also observe
`knee_angles` (proprioception, with the hip readings' noise), `gyro` (the trunk's
angular velocity, rad/s, with `Noise.gyro_rad_s`) and `pause`.

McVea & Pearson's experiment (`lower`): the bar is sunk into the floor once both fore
paws stand past it (`Lower.AFTER_FORE`), or once the right fore toe is within
`BEFORE_FORE_GAP` of it, before any fore leg reached it (`Lower.BEFORE_FORE`: seen,
never stepped over; no cue rises). With `pause` > 0 the `pause` observation is 1 for
that long from the lowering, in the trials from `pause_from` on: the robot is to
stand (the controller's part).

Per leg and bar the task records (`records.LegRecord`, `leg_records()`): the outcome
(clean: past the bar, never touching it; collision, with where the leg first touched
it; short: not past it when the trial ended), the clearance (the least height of the
paw's lowest corner above the bar's top while the paw was over the bar, m), the peak
height of the paw over the bar's place (lowered or not) and the median peak of the
leg's other swings within 40 cm of a bar (paws are tracked only there: the per-step
cost, docs/decisions.md "The per-step path"), and the trunk's travel over the pause.
The trial's outcome is clean only if every leg is clean at every bar.
"""

import enum
import math

import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.common import constants as names
from stepover_suite.common import noise as noise_lib
from stepover_suite.entities import observables as observables_lib
from stepover_suite.common import records
from stepover_suite.tasks import legs as legs_lib
from stepover_suite.tasks import paws
from stepover_suite.tasks import stepover as stepover_lib

TrialPhase = stepover_lib.TrialPhase
# m: the right fore toe this close to a bar lowers it under `Lower.BEFORE_FORE`: the
# beams (8-30 cm ahead) have seen it for several strides; no cue has risen (d_trig 9.3).
BEFORE_FORE_GAP = 0.15
MAX_PAUSE = 900.0         # s: McVea & Pearson's longest, 10 min, and more
STALL_TIME = 20.0         # s without the trunk passing its farthest x by
STALL_ADVANCE = 0.02      # m: a trial is stuck (a stride carries it ≈ 7 cm)
_STRIDES_AFTER = 2        # LF lift-offs after all paws are past: one whole stride
_NEAR_BIT, _ALL_PAST_BIT = legs_lib.NEAR_BIT, legs_lib.ALL_PAST_BIT
_STRIDE_SHIFT, _STRIDE_EVENT = legs_lib.STRIDE_SHIFT, legs_lib.STRIDE_EVENT
_REFLEX_SHIFT = legs_lib.REFLEX_SHIFT
_RF = names.RIGHT_FORE_INDEX
PRUNE_PAD = 0.05          # m: beyond the robot's reach, before a bar stops colliding


class Lower(str, enum.Enum):
  """When a `memory_removed` trial sinks the bar into the floor."""
  NEVER = "never"
  AFTER_FORE = "after_fore"     # both fore paws stand past it
  BEFORE_FORE = "before_fore"   # RF's toe within BEFORE_FORE_GAP, no fore leg over it


def check_lowering(lower, pause, pause_from=0):
  """`lower` as a `Lower`; ValueError, naming what is allowed, for a bad `lower`,
  `pause` (s) or `pause_from` (a trial index)."""
  try:
    lower = Lower(lower)
  except ValueError:
    raise ValueError(f"lower must be one of {[m.value for m in Lower]}, got "
                     f"{lower!r}.") from None
  if isinstance(pause, bool) or not (isinstance(pause, (int, float))
                                     and 0 <= pause <= MAX_PAUSE):
    raise ValueError(f"pause must be a number of seconds in [0, {MAX_PAUSE:g}], got "
                     f"{pause!r}.")
  if isinstance(pause_from, bool) or not (isinstance(pause_from, (int, np.integer))
                                          and pause_from >= 0):
    raise ValueError(f"pause_from must be a trial index >= 0, got {pause_from!r}.")
  return lower


class Crossing(stepover_lib.StepOver):
  """Trials of a schedule in which all four legs cross every bar."""

  def __init__(self, walker, ir_array, arena, schedule, num_bars=1,
               spacing=(0.6, 1.0), lower=Lower.NEVER, pause=0.0, pause_from=0,
               **kwargs):
    """Builds the task.

    Args:
      walker, ir_array, arena, schedule: as `stepover.StepOver`; the arena holds at
        least `num_bars` bars (`StepOverArena(num_obstacles=...)`).
      num_bars: bars per trial; the first at the step-over start, the others each
        U(spacing) beyond the one before, drawn from the environment's random state.
      spacing: (low, high) distance between successive bars' near faces, m.
      lower: a `Lower` (or its value): whether and when the first bar is sunk.
      pause: after the lowering, the `pause` observation is 1 for this long, s.
      pause_from: the first trial (schedule index) that pauses.
      **kwargs: `stepover.StepOver`'s options.
    """
    if isinstance(num_bars, bool) or not (isinstance(num_bars, int) and num_bars >= 1
                                          and num_bars <= arena.num_obstacles):
      raise ValueError(f"num_bars must be an integer in 1..{arena.num_obstacles} (the "
                       f"arena's bars), got {num_bars!r}.")
    low, high = (float(v) for v in spacing)
    if not (0.4 <= low <= high <= 2.0):
      raise ValueError(f"spacing must be (low, high) m with 0.4 <= low <= high <= 2 (the "
                       f"robot must clear one bar before the next), got {spacing!r}.")
    lower = check_lowering(lower, pause, pause_from)
    super().__init__(walker, ir_array, arena, schedule, **kwargs)
    self._num_bars, self._spacing = num_bars, (low, high)
    self._lower, self._pause, self._pause_from = lower, float(pause), int(pause_from)
    self._lowers = lower != Lower.NEVER   # a plain bool for the per-step check
    self._pause_obs = np.zeros(1)
    self._legs = legs_lib.LegJudge(walker)
    self._stride_event = self._judge_paws   # the judge tracks LF's strides too
    self._reflex_event = self._judged_reflex_event   # and RF's reflex swing
    reading = observables_lib.FreshGeneric.copy_of(self._pause_obs)
    reading.enabled = True
    self._task_observables[names.OBS_PAUSE] = reading
    # The knees' proprioception, with the hip readings' noise (the trailing legs'
    # odometry needs the loaded knees' real angles; docs/decisions.md, "Memory of
    # the bar").
    knees = walker.observables.knee_angles
    if self._noise.hip_rad > 0:
      knees.corruptor = noise_lib.GaussianStream(self._noise.hip_rad,
                                                 len(walker.knee_joints)).corruptor()
    knees.enabled = True
    self._exported[names.OBS_KNEE_ANGLES] = knees
    # The vestibular sense: the trunk's angular velocity (the heading keeper's yaw).
    gyro = walker.observables.sensors_gyro
    if self._noise.gyro_rad_s > 0:
      gyro.corruptor = noise_lib.GaussianStream(self._noise.gyro_rad_s, 3).corruptor()
    gyro.enabled = True
    self._exported[names.OBS_GYRO] = gyro

  @property
  def num_bars(self):
    return self._num_bars

  @property
  def lower(self):
    return self._lower

  # -- Episode -----------------------------------------------------------------------

  def after_compile(self, physics, random_state):
    super().after_compile(physics, random_state)
    model = physics.model
    # geom id → leg index (any geom of the leg: thigh, shank, paw), −1 otherwise.
    self._geom_leg = np.full(model.ngeom, -1, dtype=int)
    for leg in range(len(names.LEGS)):
      for geom in self._walker.leg_geoms(leg):
        self._geom_leg[physics.bind(geom).element_id] = leg
    self._geom_bar = np.full(model.ngeom, -1, dtype=int)
    for k, geom in enumerate(self._arena.obstacle_geoms):
      self._geom_bar[physics.bind(geom).element_id] = k
    # m: no geom of the robot comes nearer a bar than this while its trunk's origin is
    # farther from it along x (the toes' reach, the largest geom's bounding sphere and
    # both margins, and PRUNE_PAD).
    robot = physics.bind(self._walker.mjcf_model.find_all("geom"))
    self._reach = (body_schema.REACH + float(np.max(robot.rbound))
                   + 2 * float(np.max(model.geom_margin)) + PRUNE_PAD)

  def initialize_episode(self, physics, random_state):
    super().initialize_episode(physics, random_state)
    trial = self.current_trial
    bars = [self._arena.obstacle_at(0)]
    for k in range(1, self._arena.num_obstacles):
      if trial.has_obstacle and k < self._num_bars:
        x = bars[-1]["x"] + random_state.uniform(*self._spacing)
        bars.append(self._arena.place_obstacle(physics, random_state, index=k, x=x,
                                               **trial.bar()))
      else:
        self._arena.place_obstacle(physics, random_state, index=k, height=0.0)
    self._bars = bars if trial.has_obstacle else []
    self._rf_bar = 0 if self._bars else None   # the bar RF's cue is about
    self._leg_contact = np.full((len(self._bars), len(names.LEGS)), None, dtype=object)
    self._legs.begin(physics, self._bars, self._arena.ground_grid(), self._lf,
                     self._rf)
    self._judged = 0   # `LegJudge.step`'s mask this control step
    self._rf_hit = -1   # this step's contact row of RF's paw with its bar (−1: none)
    self._all_past_liftoffs = None
    self._lowered_at = None
    self._pause_obs[:] = 0.0
    self._pausing = False                        # the pause observation is 1
    self._pause_x = self._pause_travel = float("nan")   # the trunk's, m
    self._lowering_due = self._lowers            # the bar may yet be lowered
    self._trial_pause = self._pause if self.trial_index >= self._pause_from else 0.0
    self._farthest, self._farthest_at = -math.inf, 0.0   # the trunk's x, m; s
    self._stuck = False
    # With several bars, those out of the robot's reach do not collide: per bar the
    # trunk's x range within reach, and the range of x over which the set stays.
    self._prune = len(self._bars) > 1
    self._reach_lo = [b["x"] - self._reach for b in self._bars]
    self._reach_hi = [b["x"] + b["depth"] + self._reach for b in self._bars]
    self._collides = [None] * len(self._bars)   # unknown: the first step writes each
    self._keep_lo, self._keep_hi = math.inf, -math.inf   # empty: the first step sets it

  # -- Per step ----------------------------------------------------------------------

  def _judge_paws(self):
    """The paw judge's step (`LegJudge.step`, which also tracks the stride paw, LF):
    the bars judged unless the trial has no bar phase or has fallen (then
    `_obstacle_step` does not run); returns the stride paw's event (the task's
    `_stride_event`)."""
    self._judged = mask = self._legs.step(
        judging=self._phase is not None and not self._fallen)
    return mask >> _STRIDE_SHIFT & _STRIDE_EVENT

  def _judged_reflex_event(self):
    """RF's `paws.PawEvent` this step, from the paw judge's step (`StepOver`'s
    `_reflex_event`: the same rule on the same tracker's state row)."""
    return self._judged >> _REFLEX_SHIFT & _STRIDE_EVENT

  def _toe_now(self, physics):
    return self._legs.toe(_RF)

  def _obstacle_step(self, physics):
    """A control step of a crossing (`StepOver`'s hook, after its fall and walk
    checks): the pause, every paw's judging, RF's reflex at each bar in turn, the
    lowering, and the outcome once every paw stands past every bar."""
    if self._pausing:
      self._update_pause(physics)
      self._farthest_at = self._sim_time
    x = self._xpos[self._trunk_body, 0]
    if self._prune and not self._keep_lo <= x < self._keep_hi:
      self._prune_bars(physics, x)
    if x > self._farthest + STALL_ADVANCE:
      self._farthest, self._farthest_at = x, self._sim_time
    elif self._sim_time - self._farthest_at > STALL_TIME:
      self._stuck = True
    judged = self._judged   # `_stride_event` judged the paws this step
    self._rf_hit = -1
    if judged:
      if judged & _NEAR_BIT and self._mjdata.ncon:
        self._rf_hit = self._check_bar_contacts(physics)
      if judged & _ALL_PAST_BIT and self._all_past_liftoffs is None:
        self._all_past_liftoffs = len(self._strides)
    if self._rf_bar is not None:
      self._update_rf(physics)
    if self._lowering_due:
      self._update_lowering(physics)
    if (self._all_past_liftoffs is not None
        and len(self._strides) - self._all_past_liftoffs >= _STRIDES_AFTER):
      self._finish(self._crossing_outcome())

  def _prune_bars(self, physics, x):
    """Each bar collides only while the trunk's x (m) is within its reach; then the
    range of x over which that stays so. MuJoCo finds no contact with a bar out of
    reach, so the trajectory is unchanged; the collision pass costs less."""
    lo, hi = -math.inf, math.inf
    for k, (a, b) in enumerate(zip(self._reach_lo, self._reach_hi)):
      on = a <= x < b
      if on != self._collides[k]:
        self._arena.set_collides(physics, k, on)
        self._collides[k] = on
      for edge in (a, b):
        if edge <= x:
          lo = max(lo, edge)
        else:
          hi = min(hi, edge)
    self._keep_lo, self._keep_hi = lo, hi

  def should_terminate_episode(self, physics):
    return self._outcome is not None or self._stuck

  @property
  def stuck(self):
    """Whether the trial ended stuck (a time-out before the time limit)."""
    return self._stuck

  def _update_rf(self, physics):
    """RF's cue, reflex swing and settle for the current bar (as `StepOver`)."""
    if self._lowers and self._bars[self._rf_bar]["lowered"]:
      self._next_rf_bar(physics)
      return
    self._step_reflex(physics)
    if (self._phase == TrialPhase.SETTLE
        and self._sim_time - self._touchdown_time >= self._settle - 1e-9):
      if self._rf_bar == 0:
        self._reflex_step = self._toe_now(physics) - self._reflex_toe
      self._next_rf_bar(physics)

  def _next_rf_bar(self, physics):
    self._cue[0] = 0.0
    self._rf_bar += 1
    if self._rf_bar >= len(self._bars):
      self._rf_bar = None
      return
    self._phase = TrialPhase.APPROACH
    self._obstacle = self._bars[self._rf_bar]
    self._obstacle_x = float(self._obstacle["x"])
    self._obstacle_geom = int(
        physics.bind(self._arena.obstacle_geoms[self._rf_bar]).element_id)

  def _check_bar_contacts(self, physics):
    """Every leg's first contact with each bar, from MuJoCo's contact list; returns
    the first row of RF's paw's contact with the bar its cue is about (−1: none)."""
    contact = self._mjdata.contact   # mujoco's own struct: cheaper than the wrapper's
    rows, hit = self._legs.new_bar_contacts(contact, self._geom_bar, self._geom_leg,
                                            self._paw_geom, self._obstacle_geom)
    for h, bar, leg, geom in rows:
      self._leg_contact[bar, leg] = self._region(physics, leg, geom, contact.pos[h])
    return hit

  def _paw_contact_row(self, physics):
    """`StepOver`'s, from this step's scan of the contact list by the paw judge (no
    contact with a bar comes on a step it does not flag)."""
    return self._rf_hit

  def _region(self, physics, leg, geom, pos):
    """Where leg `leg`'s geom `geom` touched a bar: the paw's sides or the limb."""
    paw = int(self._walker.indices(physics).paw_geoms[leg])
    if geom != paw:
      return records.Contact.LIMB
    return paws.contact_region(physics, paw, pos)

  def _update_lowering(self, physics):
    bar = self._bars[0]
    if self._lower == Lower.AFTER_FORE:
      legs = self._legs
      due = (legs.is_past(0, names.LEFT_FORE_INDEX)
             and legs.is_past(0, names.RIGHT_FORE_INDEX))
    else:
      due = (self._phase == TrialPhase.APPROACH and self._rf_bar == 0
             and bar["x"] - self._toe_now(physics) <= BEFORE_FORE_GAP)
    if due:
      self._bars[0] = self._arena.lower_obstacle(physics, 0)
      self._lowered_at = self._sim_time
      self._lowering_due = False
      if self._trial_pause > 0:
        self._pause_obs[0] = 1.0
        self._pausing = True
        self._pause_x = float(self._walker.trunk_position(physics)[0])

  def _update_pause(self, physics):
    if self._sim_time - self._lowered_at >= self._trial_pause - 1e-9:
      self._pause_obs[0] = 0.0
      self._pausing = False
      self._pause_travel = (float(self._walker.trunk_position(physics)[0])
                            - self._pause_x)

  def _crossing_outcome(self):
    outcomes = [o for o, _ in self._leg_outcomes()]
    if all(o == records.Outcome.CLEAN for o in outcomes):
      return records.Outcome.CLEAN
    if records.Outcome.COLLISION in outcomes:
      return records.Outcome.COLLISION
    return records.Outcome.SHORT

  def _leg_outcomes(self):
    """(outcome, contact) per bar and leg, in row order."""
    out = []
    past = self._legs.past
    for k in range(len(self._bars)):
      for leg in range(len(names.LEGS)):
        contact = self._leg_contact[k, leg]
        touched = contact is not None
        out.append((paws.leg_outcome(touched, bool(past[k, leg])),
                    contact if touched else records.Contact.NONE))
    return out

  # -- Records -----------------------------------------------------------------------

  def leg_results(self):
    """Per bar and leg of this trial, a `records.LegRecord`."""
    rows = []
    outcomes = iter(self._leg_outcomes())
    judge = self._legs
    for k, bar in enumerate(self._bars):
      for leg, name in enumerate(names.LEGS):
        outcome, contact = next(outcomes)
        low, high = judge.low[k, leg], judge.high[k, leg]
        peaks = judge.swing_peaks[leg]
        rows.append(records.LegRecord(
            bar=k, leg=name, outcome=outcome, contact=contact,
            clearance_m=low - bar["height"] if math.isfinite(low) else float("nan"),
            height_over_bar_m=high if math.isfinite(high) else float("nan"),
            swing_height_m=float(np.median(peaks)) if peaks else float("nan"),
            gap_at_swing_m=float(judge.gap_at_swing[k, leg]),
            lowered=bool(bar["lowered"]),
            pause_travel_m=self._pause_travel))
    return rows

  def leg_records(self):
    """`leg_results()` as dicts of plain values (rows of the legs table)."""
    return [r.as_row() for r in self.leg_results()]

