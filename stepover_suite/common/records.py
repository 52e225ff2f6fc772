"""Records of a trial and of a stride, and the tables' columns derived from them.

Shared vocabulary below tasks, controllers and runners: a task returns a `TrialRecord`
(what the simulator saw), a controller a `ControllerRecord` (what it did and learned),
and the runner joins them with its own fields into one row of the trials table. The
columns of the tables are the fields of these dataclasses, in order.

`as_row()` gives plain Python values (enums as their strings, floats as `float`), so
the tables hold plain strings and numbers.
"""

import dataclasses
import enum
import math

import numpy as np


class Outcome(str, enum.Enum):
  """How a trial ended (from the simulator only)."""
  CLEAN = "clean"          # the reflex paw placed beyond the obstacle, never touching it
  COLLISION = "collision"  # the right fore paw touched the obstacle
  SHORT = "short"          # the reflex paw placed before the obstacle, untouched
  FALL = "fall"            # the trunk fell (low or tilted)
  TIMEOUT = "timeout"      # the time limit came first
  NONE = "none"            # a trial without obstacle, walked to its end


class Contact(str, enum.Enum):
  """Where a paw first touched the obstacle (in the paw's frame), or the limb."""
  NONE = "none"
  FORE = "fore"
  BACK = "back"
  SOLE = "sole"
  LIMB = "limb"   # the shank or thigh (the four-leg tasks: any geom of the leg)


def _plain(value):
  if isinstance(value, enum.Enum):
    return value.value
  if isinstance(value, bool):
    return value
  if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
    return int(value)
  if isinstance(value, float) or hasattr(value, "dtype"):
    return float(value)
  return value


class _Record:
  """Mixin: `as_row()` and `columns()` of a record dataclass."""

  def as_row(self):
    """The record as a dict of plain Python values, in column order."""
    return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

  @classmethod
  def columns(cls):
    return tuple(f.name for f in dataclasses.fields(cls))


def round_time(t, step):
  """`t` (s) rounded to a whole number of `step` (s), without float residue."""
  if not math.isfinite(t):
    return float(t)
  digits = max(0, -math.floor(math.log10(step)) + 3)
  return round(round(t / step) * step, digits)


@dataclasses.dataclass(frozen=True)
class TrialRecord(_Record):
  """The simulator's record of one trial.

  Attributes:
    psl: start position, fraction of the nominal stride.
    obstacle_height_m: m; 0 for a trial without obstacle.
    gait: name of the commanded gait.
    outcome: an `Outcome`.
    contact: the first right-fore/obstacle contact, a `Contact`.
    gap_at_reflex_m: toe to the obstacle's near face where the RF paw stood when the
      reflex swing lifted it, m (NaN without one).
    approach_stride_m: mean trunk advance per stride of the approach (the strides
      that began within 40 cm of the obstacle), or of a walk after its first strides, m.
    sim_time_s: simulated duration of the trial, s (a whole number of physics steps).
    obstacle_depth_m: the (first) bar's depth along x, m (NaN without obstacle).
    obstacle_shape: its shape, `box` or `pole` (empty without obstacle).
  """
  psl: float
  obstacle_height_m: float
  gait: str
  outcome: Outcome
  contact: Contact
  gap_at_reflex_m: float
  approach_stride_m: float
  sim_time_s: float
  obstacle_depth_m: float = float("nan")
  obstacle_shape: str = ""


@dataclasses.dataclass(frozen=True)
class ControllerRecord(_Record):
  """A controller's record of one trial.

  Attributes:
    delta: the learning signal δ it raised (−1 shorten, +1 lengthen, 0 none).
    n_detections: cells its attention layer fired in the trial.
    approach_mu: mean adapted μ over the approach's phases, deg².
    approach_bl: mean burst length bl over the approach's phases.
  """
  delta: int = 0
  n_detections: int = 0
  approach_mu: float = float("nan")
  approach_bl: float = 0.0


@dataclasses.dataclass(frozen=True)
class StrideRecord(_Record):
  """The simulator's record of one stride: from one LF paw lift-off to the next.

  Attributes:
    stride: index in the trial, from 0 (the stride that begins at the first lift-off).
    t_start_s, t_end_s: simulated times of the two lift-offs, s.
    x_start_m: trunk x at the first, m.
    stride_length_m: trunk advance between them, m.
    in_approach: the stride began within 40 cm of the obstacle, before the cue's swing.
    gap_start_m: toe-to-obstacle gap at the stride's start, m (NaN without obstacle).
  """
  stride: int
  t_start_s: float
  t_end_s: float
  x_start_m: float
  stride_length_m: float
  in_approach: bool = False
  gap_start_m: float = float("nan")


@dataclasses.dataclass(frozen=True)
class LegRecord(_Record):
  """The simulator's record of one leg at one bar of a four-leg trial.

  Attributes:
    bar: the bar's index in the trial, from 0.
    leg: LF, RF, LH or RH.
    outcome: CLEAN (past it, never touching it), COLLISION or SHORT (not past it at
      the trial's end), an `Outcome`.
    contact: where the leg first touched the bar, a `Contact`.
    clearance_m: least height of the paw's lowest corner above the bar's top while
      the paw was over the bar, m (NaN if it never was; negative: it touched).
    height_over_bar_m: highest the paw's lowest corner was while over the bar's place,
      m (the memory experiment's step height; the bar may be lowered).
    swing_height_m: median peak height of the leg's other swings within 40 cm of a
      bar (those that passed over none), m.
    gap_at_swing_m: toe to the bar's near face where the paw lifted off for the swing
      that first carried it over the bar, m (NaN if it was not in the air then).
    lowered: the bar was sunk into the floor during the trial.
    pause_travel_m: the trunk's travel over the trial's pause, m (NaN: none).
  """
  bar: int
  leg: str
  outcome: Outcome
  contact: Contact
  clearance_m: float
  height_over_bar_m: float
  swing_height_m: float
  gap_at_swing_m: float = float("nan")
  lowered: bool = False
  pause_travel_m: float = float("nan")


@dataclasses.dataclass(frozen=True)
class ControllerLegRecord(_Record):
  """A four-leg controller's record of one trailing leg at one bar.

  Attributes:
    delta: the leg's learning signal δ_i there (−1, +1, 0 none).
    memory_gap_m: the gap the leg estimated from its memory when it chose its high
      swing, m (NaN: no high swing there).
    bias_m: the leg's learned bias b_i afterwards, m.
    window_low_m, window_high_m: the leg's learned window afterwards, m.
    memory_height_m: the bar's remembered height, m (NaN: no sighting gave it).
    memory_stepped: whether RF stepped over the remembered bar (else it was seen).
    memory_strength: the remembered bar's strength when the leg chose its high
      swing, in (0, 1].
    knee_factor: the high swing's knee flexion, units of θ_sw.
    pause_odometry_m: the odometry's travel over the trial's last pause, m (NaN:
      none).
  """
  delta: int = 0
  memory_gap_m: float = float("nan")
  bias_m: float = float("nan")
  window_low_m: float = float("nan")
  window_high_m: float = float("nan")
  memory_height_m: float = float("nan")
  memory_stepped: bool = False
  memory_strength: float = float("nan")
  knee_factor: float = float("nan")
  pause_odometry_m: float = float("nan")


RUN_COLUMNS = ("task", "repeat", "seed", "trial")
TRIAL_COLUMNS = (RUN_COLUMNS + TrialRecord.columns() + ControllerRecord.columns()
                 + ("wall_time_s",))
# A stride row joins the task's stride (length, approach) with the controller's (μ, bl,
# the attention cells it fired: NaN for a controller without attention).
STRIDE_COLUMNS = ("task", "repeat", "trial", "stride", "stride_length_m", "in_approach",
                  "mu", "bl", "n_detections")
# The four-leg tasks' legs table: a row per trial, bar and leg.
LEG_COLUMNS = (("task", "repeat", "trial") + LegRecord.columns()
               + ControllerLegRecord.columns())


def cell_trace(trace_records, cell=None):
  """Per-stride values of one cell, for the paper's Fig. 6.

  Args:
    trace_records: a learner's `trace_records()` (of one or more trials, in order).
    cell: (i, j), 1-based sensor and phase as in the paper ("i = 9, j = 11"); default:
      the cell that fired most often in these records.

  Returns:
    (cell, rows): the 1-based cell and one dict per stride with stride, r, h, d, o, g,
    x, w (that cell's values; NaN where it was not updated), bl, mu, delta, reflex_state.
  """
  if not trace_records:
    raise ValueError("No trace records: run with trace=True and complete a stride.")
  n_s, n_p = trace_records[0]["r"].shape
  if cell is None:
    fired = sum(np.nan_to_num(t["o"]) != 0 for t in trace_records)
    i, j = np.unravel_index(int(np.argmax(fired)), fired.shape)
  else:
    i, j = int(cell[0]) - 1, int(cell[1]) - 1
    if not (0 <= i < n_s and 0 <= j < n_p):
      raise ValueError(f"cell {cell!r} is outside 1..{n_s} x 1..{n_p} (1-based i, j).")
  rows = [{"stride": t["stride"], **{k: float(t[k][i, j]) for k in
                                      ("r", "h", "d", "o", "g", "x", "w")},
           "bl": t["bl"], "mu": t["mu"], "delta": t["delta"],
           "reflex_state": t["reflex_state"]} for t in trace_records]
  return (i + 1, j + 1), rows
