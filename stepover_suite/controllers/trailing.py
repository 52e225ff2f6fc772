"""The trailing legs' part of the four-leg controller: a memory of the bar and a step
planner (docs/model.md, "Four legs"; docs/decisions.md, "Memory of the bar").

- A bar the IR beams' sightings agree on (`memory.Sightings`) enters the memory
  (`memory.BarMemory`) as *seen*, at each stride's start, in the odometric frame of
  `memory.Odometry` (hip and knee readings); its strength fades with `seen_tau`.
- When RF's reflex swing begins (`commit_bar`), the bar ahead is *stepped*: where the
  sightings place it, or with none `reflex_gap` ahead of the standing right fore toe;
  it fades with `stepped_tau` (never, by default). A seen bar that RF passes without
  a reflex (it was removed) guides the trailing legs too, as it fades.
- From then on each trailing leg (LF, LH, RH) estimates its gap to the bar at each
  stance's first loaded step, from its toe's place in that frame, and chooses its next
  swing: a high one if the gap lies in its window (`CrossingParams.windows`;
  `CPG.arm_swing` with the μ and knee flexion of its kind, a fore leg's hip then
  held until the paw is placed, a hind leg's running on), else the ordinary, short or
  long step (μ `short_mu` or `long_mu`, ordinary knee) whose landing leaves the
  largest margin in the window within `plan_depth` steps, from its own measured step
  travels (docs/decisions.md, "The trailing legs' windows and steps"). After its high
  swing, or with the bar estimated `behind` its toe, the leg has crossed. The high
  swing's knee flexion above the ordinary scales with the bar's remembered height
  and strength, its hip μ above the nominal with the strength; a bar weaker than
  `forget_below` is forgotten.
- With `CrossingParams.fore_plans_seen` (off by default) a seen bar guides LF from its
  sighting, at strength 1 until RF passes it; RF's reflex is re-armed once no
  trailing leg has a stepped bar ahead (`crossing`).
- δ_i from each trailing leg's own touches (at most one per bar) is recorded: a
  fore-side touch in an ordinary, short or long swing, or in the rising half of its
  high swing (the hip behind its centre), −1 (the bar was nearer than it thought); a
  fore-side touch in the falling half, a back touch, a sole touch before the swing's
  end, or a fore or back touch within the learner's `settle_window` after it, +1
  (farther). Nothing is learned from it (docs/decisions.md, "The trailing legs'
  learning signal").

State: `state_dict()` / `load_state_dict()`: the odometry, the memory, the sightings,
the step travels and each leg's planning state, as named arrays (saved as `.npz` by
the controller).
"""

import dataclasses
import enum
import functools
import json
import math

import numba
import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.common import constants as names
from stepover_suite.common import records
from stepover_suite.common import timing
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import memory as memory_lib
from stepover_suite.controllers import params as params_lib

_RF = names.RIGHT_FORE_INDEX
# The observations read at every step (module constants: one lookup each).
_HIPS, _KNEES = names.OBS_HIP_ANGLES, names.OBS_KNEE_ANGLES
_SOLE, _FORE_TOUCH, _BACK_TOUCH, _IR = (names.OBS_SOLE_TOUCH, names.OBS_PAW_FORE_TOUCH,
                                        names.OBS_PAW_BACK_TOUCH, names.OBS_IR_RANGES)
TRAILING = tuple(names.LEGS.index(n) for n in ("LF", "LH", "RH"))
# The legs a seen bar guides from its sighting with `CrossingParams.fore_plans_seen`.
_EARLY = (names.LEGS.index("LF"),)
_STRIDE, _REFLEX_START = cpg_lib.EVENT_STRIDE, cpg_lib.EVENT_REFLEX_START
_FORE = {names.LEGS.index(n) for n in names.FORE_LEGS}
_NUM_LEGS = cpg_lib.NUM_LEGS
_HIP_Y = body_schema.HIP_Y.tolist()   # m: the toes across the trunk (Python floats)
# Per-leg planning state saved by `state_dict` (key: dtype kind).
_LEG_STATE = {"swing": int, "decided": bool, "measured": bool, "leg_delta": int,
              "leg_lifted": bool, "placed_at": float, "est_gap": float,
              "lift_x": float, "pending": bool, "knee": float, "strength": float}
_NAN_KEYS = ("trailing_placed_at", "trailing_est_gap", "trailing_lift_x", "memory_bars",
             "sightings", "sightings_last", "trailing_knee", "trailing_strength",
             "trailing_pause",
             "trailing_pause_travel")
# m: sightings and remembered bars this close are the same bar.
_SAME_BAR = 0.03
# Beams that must agree on a bar for it to enter the memory as seen (two agree by
# chance every few strides: docs/decisions.md, "Memory of the bar").
_SEEN_BEAMS = 3
# m: and a seen bar is at least this high (a few noisy jumps agree on 3.3-3.7 mm; the
# 0.5 cm bar reads 5.1 mm: docs/decisions.md, "Memory of the bar").
_SEEN_MIN_HEIGHT = 0.004


class Swing(enum.IntEnum):
  """What a trailing leg's next swing is, as decided in its stance."""
  ORDINARY = 0
  HIGH = 1
  SHORT = 2
  LONG = 3


# Plain ints for the per-step path (an enum member lookup costs a function call).
_ORDINARY, _HIGH, _SHORT, _LONG = (int(Swing.ORDINARY), int(Swing.HIGH),
                                    int(Swing.SHORT), int(Swing.LONG))
# The steps the planner chooses from: (CrossingParams field of its prior travel, of its
# hip μ; None: the CPG's own).
_STEPS = {_ORDINARY: ("ordinary_travel", None), _SHORT: ("short_travel", "short_mu"),
          _LONG: ("long_travel", "long_mu")}



# Rows of the per-leg table that `_quiet_step` reads and writes (one array: few
# arguments on the per-step path): each leg's decided swing, its stance flags, δ_i,
# whether it has lifted, its high swing's placing time and whether it holds its paw.
_T_SWING, _T_DECIDED, _T_MEASURED, _T_DELTA, _T_LIFTED, _T_PLACED, _T_HOLD = range(7)
_LANDING, _DONE, _ACTIVE, _IDLE = (cpg_lib.SWING_LANDING, cpg_lib.SWING_DONE,
                                   cpg_lib.SWING_ACTIVE, cpg_lib.SWING_IDLE)


# `TrailingLegs`' clock: the part's time (s), the control step (s), the odometric x
# where the current pause began (m; NaN: walking) and the odometry's travel in the
# last pause (m).
_TIME, _DT, _PAUSE_X, _PAUSE_TRAVEL = range(4)


@numba.njit(cache=True)
def sense_step(odometry, sightings, clock, hip, knee, sole, ranges, moving, psi):
  """`TrailingLegs.sense` on its arrays (`TrailingLegs.arrays`): the odometry, and
  while `moving` the sightings (`memory.sense_step`, ψ `psi` rad); the clock runs on,
  and a pause's odometric travel is kept when the robot walks again."""
  x = memory_lib.sense_step(odometry, sightings, hip, knee, sole, ranges, clock[_TIME],
                            moving, psi)
  clock[_TIME] += clock[_DT]
  if not moving and math.isnan(clock[_PAUSE_X]):
    clock[_PAUSE_X] = x
  elif moving and not math.isnan(clock[_PAUSE_X]):
    clock[_PAUSE_TRAVEL] = x - clock[_PAUSE_X]
    clock[_PAUSE_X] = math.nan


@numba.njit(cache=True)
def _observe(table, leg, state, z, sole, fore, back, u, th):
  """δ_i (`_T_DELTA`) from leg `leg`'s touches while a bar is ahead of it (one per
  bar): `state` its swing state, `z` and `u` its oscillator's (z > 0: swinging; u < 0:
  the hip behind its centre), `sole`, `fore` and `back` its touches (N) and `th` the
  touch threshold. In the air once all its touches read 0; then a fore touch in an
  ordinary, short or long swing, or rising in a high swing, is −1 (the bar was nearer
  than it thought); a fore touch coming down, a back touch, or a sole touch before
  the swing's end is +1, as is a fore or back touch after the high swing's placing
  (docs/decisions.md, "The trailing legs' learning signal")."""
  if table[_T_DELTA, leg] != 0.0:
    return
  high = table[_T_SWING, leg] == _HIGH
  swinging = z > 0.0 or state == _LANDING
  if not swinging:
    table[_T_LIFTED, leg] = 0.0
  elif table[_T_LIFTED, leg] == 0.0:
    table[_T_LIFTED, leg] = 1.0 if sole <= th and fore <= th and back <= th else 0.0
  elif not high:
    if fore > th:
      table[_T_DELTA, leg] = -1.0
  elif fore > th:
    table[_T_DELTA, leg] = -1.0 if u < 0.0 else 1.0
  elif back > th or (sole > th and state == _ACTIVE):
    table[_T_DELTA, leg] = 1.0
  if (high and np.isfinite(table[_T_PLACED, leg]) and not swinging
      and (fore > th or back > th)):
    table[_T_DELTA, leg] = 1.0


@numba.njit(cache=True)
def _quiet_step(table, states, z, u, next_bar, limit, th, settle, sole, fore, back,
                n_bars, time):
  """The trailing legs' step when none of them needs the planner: no swing to clear,
  no crossing to end, no stance's first loaded step to measure, no swing to decide.
  Then it does `_trailing`'s bookkeeping (each leg's touches while a bar is ahead of
  it; the stance flags cleared in a swing) and returns True; else it changes nothing
  and returns False (`_trailing` runs in Python)."""
  for leg in TRAILING:
    state = states[leg]
    if (state == _LANDING and (sole[leg] > th or table[_T_HOLD, leg] == 0.0)) or (
        state == _DONE):
      return False
    high = table[_T_SWING, leg] == _HIGH
    if high and np.isfinite(table[_T_PLACED, leg]) and (
        time - table[_T_PLACED, leg] > settle):
      return False
    if z[leg] < 0.0 and sole[leg] > th:
      if table[_T_MEASURED, leg] == 0.0:
        return False
      if (table[_T_DECIDED, leg] == 0.0 and state == _IDLE and not high
          and next_bar[leg] < limit[leg]):
        return False
  for leg in TRAILING:
    if next_bar[leg] < n_bars:
      _observe(table, leg, states[leg], z[leg], sole[leg], fore[leg], back[leg], u[leg],
               th)
    if not z[leg] < 0.0:
      table[_T_DECIDED, leg] = table[_T_MEASURED, leg] = 0.0
  return True


def _plan_value(gap, low, high, travels, depth):
  """The best margin (m) inside [low, high] reachable from a stance at `gap` within
  `depth` more steps (negative: the nearest miss)."""
  value = min(gap - low, high - gap)
  if depth <= 0 or gap <= high:
    return value
  for travel in travels.values():
    value = max(value, _plan_value(gap - travel, low, high, travels, depth - 1))
  return value


class TrailingLegs:
  """The memory-guided steps of the trailing legs, for a CPG it is given.

  Args:
    params: `params.CrossingParams`.
    touch_threshold: a touch reading above this is a touch, N (the learner's).
    settle_window: after a high swing's placing, touches count for this long, s.
    control_timestep: s.
  """

  def __init__(self, params=None, touch_threshold=0.05, settle_window=0.2,
               control_timestep=timing.DEFAULT_CONTROL_TIMESTEP):
    self.params = params or params_lib.CrossingParams()
    self._th = float(touch_threshold)
    self._settle = float(settle_window)
    self.odometry = memory_lib.Odometry(touch_threshold=touch_threshold,
                                        heading_frame=self.params.heading_frame)
    self.memory = memory_lib.BarMemory(
        seen_tau=self.params.seen_tau, stepped_tau=self.params.stepped_tau,
        early=_EARLY if self.params.fore_plans_seen else ())
    self.sightings = memory_lib.Sightings()
    self._plans_seen = self.params.fore_plans_seen
    self._clock = np.array([0.0, control_timestep, math.nan, math.nan], dtype=float)
    self._sense = functools.partial(sense_step, *self.arrays)
    self._quiet = self._quiet_cpg = None   # `_quiet_step` bound to the CPG last given
    self.window = np.array(self.params.windows, dtype=float)   # (LF RF LH RH) × (lo, hi)
    # The per-leg table of `_quiet_step`; the planner reads and writes its rows.
    self._table = np.zeros((_T_HOLD + 1, _NUM_LEGS))
    self._table[_T_HOLD] = [self.params.fore_hold if leg in _FORE
                            else self.params.hind_hold for leg in range(_NUM_LEGS)]
    self._swing = self._table[_T_SWING]          # Swing decided for the next swing
    self._decided = self._table[_T_DECIDED]      # decided in this stance
    self._measured = self._table[_T_MEASURED]    # its toe measured in this stance
    self._leg_delta = self._table[_T_DELTA]      # δ_i at the bar being crossed
    self._leg_lifted = self._table[_T_LIFTED]
    self._placed_at = self._table[_T_PLACED]     # odometric time of the high swing's
    self.reset_learning()                        # placing

  def reset_learning(self):
    """Forgets the measured step travels (priors again); a new trial."""
    prm = self.params
    self._travel = {kind: np.full(_NUM_LEGS, getattr(prm, travel))
                    for kind, (travel, _) in _STEPS.items()}
    self.begin_trial()

  def begin_trial(self):
    n = _NUM_LEGS
    self.odometry.reset()
    self.memory.forget()
    self.sightings.reset()
    self._table[:_T_PLACED] = 0.0
    self._placed_at[:] = np.nan
    self._clock[_TIME] = 0.0
    self._leg_rows = []                      # per bar crossed by a trailing leg
    self._est_gap = np.full(n, np.nan)
    self._sighted = False
    self._lift_x = np.full(n, np.nan)        # odometric toe x at the last decision
    self._pending = np.zeros(n, bool)        # a bar was ahead of the leg there
    self._due = False                        # memory.any_pending(TRAILING), kept
    self._knee = np.full(n, np.nan)          # the high swing's knee factor
    self._strength = np.full(n, np.nan)      # the bar's strength at its choice
    self._clock[_PAUSE_X] = self._clock[_PAUSE_TRAVEL] = math.nan

  @property
  def arrays(self):
    """(odometry, sightings, clock): the state arrays `sense_step` works on (the
    part's own: for composed kernels)."""
    return self.odometry.array, self.sightings.array, self._clock

  @property
  def _time(self):
    """The part's clock, s."""
    return float(self._clock[_TIME])

  def measured(self, leg):
    """Whether leg `leg`'s stance has had its first loaded step (where the planner
    measures its toe's place and its gap)."""
    return bool(self._measured[leg])

  @property
  def due(self):
    """Whether a remembered bar that guides the legs lies ahead of a trailing leg."""
    return self._due

  @property
  def sighted(self):
    """Whether the bar RF's reflex last committed came from a sighting (else it was
    placed `reflex_gap` ahead of RF's toe)."""
    return self._sighted

  @property
  def crossing(self):
    """Whether a bar RF stepped over (or passed) lies ahead of a trailing leg: the
    crossing not yet over (`due` without the bars that guide only the early legs)."""
    if not self._plans_seen:
      return self._due
    return self.memory.any_pending(TRAILING, ready_only=True)

  @property
  def bar_ahead(self):
    """Whether the memory holds a seen bar that RF has not yet passed."""
    return self.memory.seen_ahead

  # -- Per step ----------------------------------------------------------------------

  def sense(self, obs, moving, psi=0.0):
    """The odometry and the sightings from this step's readings (`moving`: the robot
    walks; standing still, the sightings are not updated; `psi` the heading, rad, read
    with `CrossingParams.heading_frame`); the part's clock runs on in both
    (`sense_step`)."""
    self._sense(obs[_HIPS], obs[_KNEES], obs[_SOLE], obs[_IR], moving, float(psi))

  def step(self, obs, cpg, events):
    """One walking control step after the CPG's, from its `events` (`cpg.EVENT_*`
    bits): at a stride's start the sightings' bars enter the memory; when RF's reflex
    swing begins the bar ahead is stepped, and a seen bar RF's toe has passed without
    one guides the trailing legs; then the trailing legs' swings."""
    memory = self.memory
    if events & _STRIDE and self.sightings.count:
      self._note_seen()
      if self._plans_seen:
        self._due = memory.any_pending(TRAILING)
    if events & _REFLEX_START:
      self.commit_bar()
    elif memory.seen_ahead and memory.pass_rf(
        self.odometry.toe_world(_RF)):   # RF passed a seen bar without a reflex
      self._due = memory.any_pending(TRAILING)
    if self._due:   # a remembered bar ahead of a trailing leg
      self._trailing(obs, cpg)

  def _note_seen(self):
    """The sightings' bars ahead of RF enter the memory as seen (or refresh a seen
    one)."""
    memory = self.memory
    toe = self.odometry.toe_world(_RF)
    low = toe
    while True:
      bar = self.sightings.bar_seen(low, math.inf, min_beams=_SEEN_BEAMS)
      if bar is None:
        break
      low = bar.near_face + _SAME_BAR
      if bar.height < _SEEN_MIN_HEIGHT:
        continue
      k = memory.find(bar.near_face, _SAME_BAR)
      if k is None:
        if not memory.bars or bar.near_face > memory.bars[-1] + _SAME_BAR:
          memory.remember(bar.near_face, bar.height, bar.time, stepped=False)
      elif not memory.stepped[k]:
        memory.seen_again(k, bar.near_face, bar.height, bar.time)

  def commit_bar(self):
    """RF's reflex swing begins: the bar ahead is stepped (a seen one there, or a new
    one)."""
    toe = self.odometry.toe_world(_RF)
    prm, memory = self.params, self.memory
    low, high = toe - prm.sight_behind, toe + prm.sight_ahead
    seen = self.sightings.bar_seen(low, high)
    self._sighted = seen is not None
    x = seen.near_face if seen is not None else toe + prm.reflex_gap
    height = seen.height if seen is not None else float("nan")
    k = memory.ready   # the first bar not yet guiding: seen ahead, if near
    if k < len(memory.bars) and low - _SAME_BAR <= memory.bars[k] <= high + _SAME_BAR:
      memory.step_over(k, x, height, self._time)
      memory.truncate(k + 1)
    else:   # the seen bars not yet guiding were none of this one: dropped
      memory.truncate(k)
      memory.remember(x, height, self._time, stepped=True)
    memory.next_bar[_RF] = memory.ready
    self._due = memory.any_pending(TRAILING)

  def _trailing(self, obs, cpg):
    """The trailing legs' step while `_due` (a remembered bar ahead of one of them):
    compiled when no leg needs the planner (`_quiet_step`), else in Python."""
    memory = self.memory
    if cpg is not self._quiet_cpg:
      self._quiet_cpg = cpg
      self._quiet = functools.partial(_quiet_step, self._table, cpg.swing_state_view,
                                      cpg.z, cpg.u, memory.next_bar, memory.limit,
                                      self._th, self._settle)
    if self._quiet(obs[_SOLE], obs[_FORE_TOUCH], obs[_BACK_TOUCH], len(memory.bars),
                   self._clock[_TIME]):
      return
    # Plain floats and lists: a few reads per leg (the per-step path).
    sole, fore, back = (obs[_SOLE].tolist(), obs[_FORE_TOUCH].tolist(),
                        obs[_BACK_TOUCH].tolist())
    th = self._th
    states, z = cpg.swing_states(), cpg.z.tolist()
    x, toes = self.odometry.x, self.odometry.toe.tolist()
    cos, sin = self.odometry.frame
    swing, placed_at, holds = self._swing, self._placed_at, self._table[_T_HOLD]
    n_bars, next_bar = len(memory.bars), memory.next_bar
    for leg in TRAILING:
      state = states[leg]
      if next_bar[leg] < n_bars:   # a bar ahead of it: δ_i from its touches
        _observe(self._table, leg, state, z[leg], sole[leg], fore[leg], back[leg],
                 float(cpg.u[leg]), th)
      if (state == cpg_lib.SWING_LANDING and (sole[leg] > th or not holds[leg])) or (
          state == cpg_lib.SWING_DONE):   # placed, or the hold ran out
        cpg.clear_swing(leg)
        if swing[leg] == _HIGH:
          placed_at[leg] = self._time
        state = cpg_lib.SWING_IDLE
      if swing[leg] == _HIGH and math.isfinite(placed_at[leg]) and (
          self._time - placed_at[leg] > self._settle):
        self._end_crossing(leg)
      # Standing: the CPG in stance and the paw loaded (its toe fixed on the floor).
      if not z[leg] < 0.0:
        self._decided[leg] = self._measured[leg] = False
        continue
      if sole[leg] <= th:
        continue
      toe = x + toes[leg] * cos - _HIP_Y[leg] * sin   # odometry.toe_world(leg)
      if not self._measured[leg]:
        # The stance's first loaded step: the same posture every stance, so that the
        # toe's odometric place is comparable between stances.
        self._measured[leg] = True
        self._measure_travel(leg, toe)
      if self._decided[leg] or state != cpg_lib.SWING_IDLE or swing[leg] == _HIGH:
        continue
      gap = self.memory.gap(leg, toe)
      if gap is None:
        continue
      self._decided[leg] = True
      self._swing[leg] = self._decide(leg, gap, cpg)

  def _decide(self, leg, gap, cpg):
    """The next swing from an estimated gap (m): high now, or the step (ordinary,
    short or long) whose landing leaves the most margin inside the high swing's
    window."""
    prm = self.params
    k = self.memory.next_bar[leg]
    if (gap < -prm.behind   # the bar well behind the paw's heel: it is past
        or self._strength_of(k) < prm.forget_below):   # or forgotten
      self.memory.crossed(leg)
      self._due = self.memory.any_pending(TRAILING)
      return _ORDINARY
    low, high = self.window[leg]
    travels = {kind: t[leg] for kind, t in self._travel.items()}
    now = min(gap - low, high - gap)
    best, value = _HIGH, now
    for kind, travel in travels.items():
      v = _plan_value(gap - travel, low, high, travels, prm.plan_depth - 1)
      if v > value + prm.plan_hysteresis:
        best, value = kind, v
    if best == _HIGH:
      return self._arm_high(leg, gap, cpg)
    mu = _STEPS[best][1]
    if mu is not None:
      cpg.arm_swing(leg, getattr(prm, mu), 1.0, rate=prm.step_rate)
    return best

  def _arm_high(self, leg, gap, cpg):
    prm, memory = self.params, self.memory
    fore = leg in _FORE
    self._est_gap[leg] = gap
    k = memory.next_bar[leg]
    strength = self._strength_of(k)
    height = memory.heights[k]
    scale = strength
    if prm.height_ref > 0 and math.isfinite(height):
      ratio = max(0.0, height) / prm.height_ref
      if abs(ratio - 1.0) > prm.height_band:
        scale *= ratio
    knee = prm.fore_knee if fore else prm.hind_knee
    knee = min(prm.max_knee, 1.0 + (knee - 1.0) * scale)
    nominal = cpg.params.mu_nominal
    mu = nominal + strength * ((prm.fore_mu if fore else prm.hind_mu) - nominal)
    self._knee[leg] = knee
    self._strength[leg] = strength
    cpg.arm_swing(leg, mu, knee)
    self._leg_lifted[leg] = False
    self._placed_at[leg] = np.nan
    return _HIGH

  def _strength_of(self, k):
    """Bar `k`'s strength now; 1 for a seen bar RF has not passed (it guides only an
    early leg, in RF's own approach)."""
    memory = self.memory
    return 1.0 if k >= memory.ready else memory.strength(k, self._time)

  def _measure_travel(self, leg, toe):
    """The step from the last decision point to this one (odometry), averaged per
    leg and kind of the swing between (not HIGH), over the swings made with a bar
    ahead (after the fore legs stepped over, the trunk moves on faster)."""
    last = self._lift_x[leg]
    kind = int(self._swing[leg])   # decided at the last stance: the swing just made
    prm = self.params
    pending = self._pending[leg]
    self._pending[leg] = self.memory.pending(leg)
    if pending and math.isfinite(last) and kind in _STEPS:
      prior = getattr(prm, _STEPS[kind][0])
      # One swing's step, not two (a stance missed) nor a slip: within half the prior.
      if abs(toe - last - prior) < 0.5 * prior:
        self._travel[kind][leg] += prm.travel_rate * (toe - last
                                                      - self._travel[kind][leg])
    self._lift_x[leg] = toe
    if self._swing[leg] != _HIGH:
      self._swing[leg] = _ORDINARY   # until this stance decides otherwise

  def _leg_row(self, leg):
    memory = self.memory
    k = int(memory.next_bar[leg])
    return {"bar": k, "leg": names.LEGS[leg],
            **records.ControllerLegRecord(
                delta=int(self._leg_delta[leg]),
                memory_gap_m=float(self._est_gap[leg]),
                bias_m=0.0,
                window_low_m=float(self.window[leg, 0]),
                window_high_m=float(self.window[leg, 1]),
                memory_height_m=memory.heights[k],
                memory_stepped=memory.stepped[k],
                memory_strength=float(self._strength[leg]),
                knee_factor=float(self._knee[leg]),
                pause_odometry_m=float(self._clock[_PAUSE_TRAVEL])).as_row()}

  def _end_crossing(self, leg):
    self._leg_rows.append(self._leg_row(leg))
    self.memory.crossed(leg)
    self._due = self.memory.any_pending(TRAILING)
    self._swing[leg] = _ORDINARY
    self._placed_at[leg] = np.nan
    self._leg_delta[leg] = 0

  # -- Records -----------------------------------------------------------------------

  def leg_records(self):
    """Per trailing leg and bar it stepped over high in this trial: bar, leg and the
    `records.ControllerLegRecord` fields."""
    rows = [dict(r) for r in self._leg_rows]
    for leg in TRAILING:   # a high swing still in its settle window at the trial's end
      if self._swing[leg] == _HIGH and math.isfinite(self._placed_at[leg]):
        rows.append(self._leg_row(leg))
    return rows

  # -- State -------------------------------------------------------------------------

  def state_dict(self):
    """The part's whole state as named arrays."""
    state = {"trailing_params_json": np.array(json.dumps(
        dataclasses.asdict(self.params), sort_keys=True))}
    state.update(self.odometry.state_dict())
    state.update(self.memory.state_dict())
    state.update(self.sightings.state_dict())
    for name in _LEG_STATE:
      state[f"trailing_{name}"] = getattr(self, f"_{name}").astype(float)
    state["trailing_time"] = np.array(self._clock[_TIME])
    state["trailing_pause"] = np.array(self._clock[_PAUSE_X])
    state["trailing_pause_travel"] = np.array(self._clock[_PAUSE_TRAVEL])
    state["trailing_travel"] = np.stack([self._travel[_ORDINARY], self._travel[_SHORT],
                                         self._travel[_LONG]])
    return state

  def load_state_dict(self, state, source="state", check_params=True):
    """Restores `state_dict()` (`check_params`: only one saved with these
    `CrossingParams`).

    Raises:
      ValueError: a key missing, saved with other `CrossingParams` (if checked), or a
        value of another shape or non-finite (`source` names it).
    """
    expected = self.state_dict()
    missing = sorted(set(expected) - set(state))
    if missing:
      raise ValueError(f"{source!r} is not a four-leg controller state: missing "
                       f"{missing}.")
    differ = params_lib.differing_fields(
        json.loads(str(state["trailing_params_json"])), self.params)
    if differ and check_params:
      raise ValueError(f"{source!r} was saved with other CrossingParams: {differ}.")
    for key, value in expected.items():
      got = np.asarray(state[key])
      if key != "trailing_params_json" and got.shape != value.shape:
        raise ValueError(f"{source!r}: {key!r} has shape {got.shape}, expected "
                         f"{value.shape}.")
      if got.dtype.kind == "f" and key not in _NAN_KEYS and not np.all(np.isfinite(got)):
        raise ValueError(f"{source!r}: {key!r} holds non-finite values.")
    self.odometry.load_state_dict(state)
    self.memory.load_state_dict(state)
    self.sightings.load_state_dict(state)
    for name, kind in _LEG_STATE.items():
      value = np.asarray(state[f"trailing_{name}"], dtype=float)
      getattr(self, f"_{name}")[:] = value > 0.5 if kind is bool else (
          value.astype(int) if kind is int else value)
    pause = float(state["trailing_pause"])
    self._clock[[_TIME, _PAUSE_X, _PAUSE_TRAVEL]] = (
        float(state["trailing_time"]), pause if math.isfinite(pause) else math.nan,
        float(state["trailing_pause_travel"]))
    travel = np.asarray(state["trailing_travel"], dtype=float)
    for row, kind in enumerate((_ORDINARY, _SHORT, _LONG)):
      self._travel[kind][:] = travel[row]
    self._due = self.memory.any_pending(TRAILING)
