"""Every parameter of the learning controller (`LearningParams`) and of the four-leg
controller's trailing legs (`CrossingParams`), each in one frozen object."""

import dataclasses
import enum
import json
import math

from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite.common import timing

_RF = names.RIGHT_FORE_INDEX


class ColumnRule(str, enum.Enum):
  """How a column of W is kept in bounds after Eq. 7 (`LearningParams.column_rule`)."""
  CAP = "cap"              # Σ_i |w_ij| ≤ 1: a column over 1 is scaled back to 1
  NORMALIZE = "normalize"  # the paper's Σ_i |w_ij| = 1 for every non-zero column


class TraceClock(str, enum.Enum):
  """What Eq. 5's trace is integrated over (`LearningParams.trace_clock`)."""
  SECONDS = "seconds"   # every trace at every phase update, dt the phase's duration, s
  STRIDES = "strides"   # the paper's index n: each cell once per stride, at its own
                        # phase, dt = 1 stride (τ in strides)


class Detector(str, enum.Enum):
  """What produces the detections o (`LearningParams.detector`)."""
  NOVELTY = "novelty"   # the paper's attention layers (FIM and novelty)
  ORACLE = "oracle"     # the bar's exact shortening of each beam (an ablation; needs
                        # the task option oracle=True)


@dataclasses.dataclass(frozen=True)
class LearningParams:
  """Parameters of the attention and adaptation layers (docs/model.md).

  Where a value departs from the paper's Table 1, the line names its entry in
  docs/decisions.md, which gives the paper's value, the reason and the cost.

  Attributes:
    n_sensors: n_s, IR range sensors.
    n_phases: n_p, equal-time stride phases.
    th: novelty threshold on |g d|, m (paper 0.05; "Novelty threshold th 5 mm").
    sigma_f_ratio: σ_F = sigma_f_ratio · th, m (the paper's 0.04 / 0.05 ≈ 0.8).
    alpha_g: α_g, reliability gain.
    g_min, g_max: clip range of the reliability g.
    lms_step: normalised-LMS step of the forward internal model ("FIM step 0.3").
    lms_eps: regulariser of the NLMS normalisation.
    hip_scale: FIM input scale of the hip angles (rad → input).
    touch_scale: FIM input scale of the sole loads, 1/N ("Locomotion inputs of the
      FIM").
    alpha_stm: α_STM, learning rate of W (Eq. 7), 1/m (paper 10; "α_STM and A,
      fitted").
    alpha_half: 0: α_STM constant (the paper's); > 0: the learner's n-th learning
      signal (n = 0, 1, …, counted from a fresh learner) steps with
      α_STM / (1 + n / alpha_half), in signals ("The course: the detector and the
      learning step, tried").
    alpha_drop_after, alpha_drop: 0: off; > 0: the learner's n-th learning signal
      steps with α_STM × alpha_drop once n >= alpha_drop_after (a two-stage step;
      "The course: a smaller step after the re-arm, tried").
    c: c, the offset that starts learning from W = 0 (Eq. 7).
    trace_eps: ε, a trace x > ε is active and learns on δ, m.
    column_rule: `ColumnRule` after Eq. 7 ("Columns capped, not normalised").
    hold_detections: hold o_ij in the STM until the cell's next update ("The trace
      follows |o|").
    trace_clock: `TraceClock` of Eq. 5 ("Eq. 5 per stride").
    tau_bl: τ_bl, burst length neuron time constant, s.
    a_k: a_k, nominal hip amplitude, deg (μ = a_k² = 100).
    a_plus, a_minus: clip of A · bl, deg ("μ range").
    gain_a: A, deg per m of bl (paper 200; "α_STM and A, fitted").
    touch_threshold: a touch reading above this is a contact, N.
    settle_window: after the reflex paw is placed, how long a fore or back touch
      still gives δ = +1, s ("The learning signal from touches").
    raised_landing: the reflex paw placed with its sole this much higher than the
      standing left fore paw's (proprioception) stands on the bar: δ = +1, m; 0: never
      ("A sole landing on the bar").
    gate_reflex: the layers do not learn from, and detections do not act in, the
      phases from the reflex swing's onset to the trial's end ("The reflex teaches
      nothing"); False: the paper's always-learning layers.
    start_strides: in the trial's first strides, the start from rest, the layers
      learn but detect nothing ("The start from rest detects nothing"); 0: they
      detect as any other.
    detector: `Detector`; ORACLE replaces o by the phase mean of the bar's exact
      shortening of each beam (the oracle ablation), the other layers unchanged.
    adaptive_k: 0: the paper's fixed threshold th; > 0: a cell detects only where
      also |d| > adaptive_k · σ_ij, its forward model's running RMS error ("Off flat
      ground": novelty relative to the model's own recent error).
    adaptive_tau: the running error's memory, in updates of its cell (strides).
    fim_posture: the forward model also takes the trunk's height over the standing
      paws and its pitch, both from proprioception (the loaded legs' hip readings and
      knee commands), as two more inputs ("Off flat ground"); False: the paper's 8.
    posture_scale: their input scale (per m and per rad).
  """
  n_sensors: int = 10
  n_phases: int = 16
  th: float = 0.005
  sigma_f_ratio: float = 0.8
  alpha_g: float = 1.0
  g_min: float = 1.0
  g_max: float = 1.2
  lms_step: float = 0.3
  lms_eps: float = 1e-6
  hip_scale: float = 1.0
  touch_scale: float = 0.01
  alpha_stm: float = 1e4
  alpha_half: float = 0.0
  alpha_drop_after: int = 0
  alpha_drop: float = 1.0
  c: float = 0.1
  trace_eps: float = 1e-5
  column_rule: ColumnRule = ColumnRule.CAP
  hold_detections: bool = False
  trace_clock: TraceClock = TraceClock.SECONDS
  tau_bl: float = 0.5
  a_k: float = 10.0
  a_plus: float = 2.0
  a_minus: float = -2.0
  gain_a: float = 1500.0
  touch_threshold: float = 0.05
  settle_window: float = 0.3
  raised_landing: float = 0.0055
  gate_reflex: bool = True
  start_strides: int = 1
  detector: Detector = Detector.NOVELTY
  adaptive_k: float = 0.0
  adaptive_tau: float = 20.0
  fim_posture: bool = False
  posture_scale: float = 10.0

  def __post_init__(self):
    positive = ("th", "sigma_f_ratio", "alpha_g", "lms_step", "lms_eps", "alpha_stm",
                "tau_bl", "a_k", "gain_a", "settle_window", "g_min", "adaptive_tau",
                "posture_scale", "alpha_drop")
    for name in positive:
      value = getattr(self, name)
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"LearningParams.{name} must be a positive number, got {value!r}.")
    for name in ("c", "trace_eps", "touch_threshold", "hip_scale", "touch_scale",
                 "raised_landing", "adaptive_k", "alpha_half", "alpha_drop_after"):
      value = getattr(self, name)
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ValueError(f"LearningParams.{name} must be a number >= 0, got {value!r}.")
    if int(self.alpha_drop_after) != self.alpha_drop_after:
      raise ValueError(f"LearningParams.alpha_drop_after must be an integer >= 0 (signals), "
                       f"got {self.alpha_drop_after!r}.")
    if not self.g_max >= self.g_min:
      raise ValueError(f"g_max ({self.g_max}) must be >= g_min ({self.g_min}).")
    if not self.a_minus <= 0 <= self.a_plus or self.a_k + self.a_minus <= 0:
      raise ValueError(f"Need a_minus <= 0 <= a_plus and a_k + a_minus > 0, got "
                       f"a_k={self.a_k}, a_minus={self.a_minus}, a_plus={self.a_plus}.")
    for name in ("hold_detections", "gate_reflex", "fim_posture"):
      if not isinstance(getattr(self, name), bool):
        raise ValueError(f"LearningParams.{name} must be True or False, got "
                         f"{getattr(self, name)!r}.")
    for name, kind in (("column_rule", ColumnRule), ("detector", Detector),
                       ("trace_clock", TraceClock)):
      try:
        object.__setattr__(self, name, kind(getattr(self, name)))
      except ValueError:
        raise ValueError(f"LearningParams.{name} must be one of "
                         f"{[r.value for r in kind]}, got {getattr(self, name)!r}."
                         ) from None
    if isinstance(self.start_strides, bool) or not (
        isinstance(self.start_strides, int) and self.start_strides >= 0):
      raise ValueError(f"LearningParams.start_strides must be an integer >= 0, got "
                       f"{self.start_strides!r}.")
    for name in ("n_sensors", "n_phases"):
      value = getattr(self, name)
      if int(value) != value or value < 1:
        raise ValueError(f"LearningParams.{name} must be a positive integer, got {value!r}.")

  @property
  def sigma_f(self):
    """σ_F of the novelty function F, m."""
    return self.sigma_f_ratio * self.th

  @property
  def n_inputs(self):
    """n_f locomotion inputs (4 hip angles, 4 sole touches; with `fim_posture` the
    trunk's height and pitch)."""
    return 10 if self.fim_posture else 8

  @property
  def mu_range(self):
    """(lowest, highest) adapted μ, deg²."""
    return (self.a_k + self.a_minus) ** 2, (self.a_k + self.a_plus) ** 2


def _default_reflex_gap():
  low, high = calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP)
  return round(0.5 * (low + high), 5)


@dataclasses.dataclass(frozen=True)
class CrossingParams:
  """Parameters of the trailing legs (docs/decisions.md, "Memory of the bar").

  Attributes:
    fore_mu, fore_knee: LF's high swing: hip μ, deg², knee flexion in units of θ_sw.
    hind_mu, hind_knee: the hind legs' high swing.
    fore_hold, hind_hold: after the high swing the hip is held until the paw is
      placed (else it runs on at once).
    windows: per leg (LF, RF, LH, RH; RF's is unused, its step-over is the reflex),
      the (low, high) gaps from which its high swing is clean in a crossing, m
      (docs/decisions.md, "The trailing legs' windows and steps").
    short_mu, long_mu: hip μ of a short and of a long swing (ordinary knee), deg².
    ordinary_travel, short_travel, long_travel: how far an ordinary, a short and a
      long swing with a bar ahead carry the toe before the leg has measured its own
      (odometry), m.
    step_rate: in a short or long swing the hip's oscillator relaxes towards its μ
      at this multiple of the CPG's α.
    plan_depth: steps looked ahead by the planner.
    plan_hysteresis: a step is preferred to the high swing now only if it leaves
      this much more margin, m.
    travel_rate: weight of a new swing in the running mean of the leg's travels.
    sight_behind, sight_ahead: when RF's reflex begins, the bar is looked for among
      the sightings from this far behind to this far ahead of RF's toe, m.
    reflex_gap: with no sighting there, the bar's near face is taken to be this far
      ahead of RF's toe, m (the centre of the reflex's clean window).
    behind: a bar estimated this far behind the toe is taken as crossed without a
      high swing, m (paw 2 cm, plus the estimate's error).
    seen_tau: a bar only seen fades with this time constant, s (McVea & Pearson
      2007: "a few seconds"; docs/decisions.md, "Memory of the bar").
    stepped_tau: a bar RF stepped over fades with this one, s (inf: never; the cats'
      lasted the 10 min tested).
    forget_below: a remembered bar weaker than this is forgotten.
    height_ref: the remembered height of the bar the high swings' knees were chosen
      at (1 cm, which the sightings read as 8.8 mm on tuning seed 50), m; a high
      swing's knee flexion above the ordinary one scales with the remembered height
      over it and with the bar's strength, within `max_knee` (0: no scaling).
    max_knee: the most knee flexion of a high swing, in units of θ_sw.
    height_band: a remembered height within this fraction of `height_ref` counts as
      `height_ref` (the sightings' scatter leaves the chosen step unchanged).
    rearm_when_across: with several bars, RF's reflex is re-armed for the next one
      only once every trailing leg has crossed the last (the learner stays gated
      until then); else when the cue falls.
    rearm_weights: the approaches after a re-arm (a course's bars after the first)
      learn and use their own W, the first bar's approach (from the trial's start)
      the other (False, the default: one W; docs/decisions.md, "The course: one W
      per approach context, tried").
    rearm_alpha: the approaches after a re-arm learn with α_STM times this (1, the
      default: the same step; docs/decisions.md, "The course: a smaller step after
      the re-arm, tried").
    rearm_quiet_strides: after each re-arm the learner's layers learn but detect
      nothing for this many strides (the gait settling after the trailing legs'
      modified swings), as in the start from rest (`LearningParams.start_strides`;
      docs/decisions.md, "The course: a floor under every beam, and the heading
      kept").
    steer_gain: the heading keeper's gain: the left hips' swing × (1 + c), the right
      ones' × (1 − c), c = steer_gain · ψ (ψ the yaw from the gyro, rad; 0: no
      steering; `heading.Heading`; chosen on tuning seeds 50-52).
    steer_max: the most |c|, a fraction of the swing (< 1).
    steer_in_sight: the keeper also steers while a bar the IR sightings put in the
      memory lies ahead of RF (False, the default: the hips keep their nominal
      swing from the bar's first sighting to RF's reflex, the strides the learner
      plans; docs/decisions.md, "The course: the approach unsteered once the bar
      is seen"; chosen on tuning seeds 50-52).
    heading_frame: the odometry carries the trunk's travel and places the toes and
      the IR sightings in the heading's frame, rotated by the heading keeper's ψ
      (False, the default: in the trunk's; docs/decisions.md, "The 1.5 cm bar: the
      hind legs fail behind the fore legs").
    fore_plans_seen: LF plans its swings from a bar the sightings put in the memory,
      from its sighting, not only once RF's reflex has committed it or RF has passed
      it (False, the default; docs/decisions.md, "The course: LF planned from the
      sighting, tried").

  The touch threshold and the settle window after a high swing are the learner's
  (`LearningParams.touch_threshold`, `settle_window`).
  """
  fore_mu: float = 625.0
  fore_knee: float = 3.0
  hind_mu: float = 625.0
  hind_knee: float = 3.0
  fore_hold: bool = True
  hind_hold: bool = False
  windows: tuple = ((0.012, 0.04), (0.0, 0.0), (0.02, 0.06), (0.025, 0.10))
  short_mu: float = 1.0
  long_mu: float = 400.0
  ordinary_travel: float = 0.085
  short_travel: float = 0.07
  long_travel: float = 0.105
  step_rate: float = 1.0
  plan_depth: int = 3
  plan_hysteresis: float = 0.003
  travel_rate: float = 0.3
  sight_behind: float = 0.02
  sight_ahead: float = 0.12
  reflex_gap: float = dataclasses.field(default_factory=_default_reflex_gap)
  behind: float = 0.05
  seen_tau: float = 2.0
  stepped_tau: float = math.inf
  forget_below: float = 0.1
  height_ref: float = 0.0088
  max_knee: float = 5.0
  height_band: float = 0.3
  rearm_when_across: bool = True
  rearm_weights: bool = False
  rearm_alpha: float = 1.0
  rearm_quiet_strides: int = 2
  steer_gain: float = 1.0
  steer_max: float = 0.2
  steer_in_sight: bool = False
  heading_frame: bool = False
  fore_plans_seen: bool = False

  def __post_init__(self):
    for f in dataclasses.fields(self):
      value = getattr(self, f.name)
      if isinstance(f.default, bool):
        if not isinstance(value, bool):
          raise ValueError(f"CrossingParams.{f.name} must be True or False, got "
                           f"{value!r}.")
        continue
      if f.name == "windows":
        try:
          windows = tuple((float(lo), float(hi)) for lo, hi in value)
        except (TypeError, ValueError):
          windows = ()
        if len(windows) != 4 or not all(0 <= lo < hi < 0.2 for k, (lo, hi) in
                                        enumerate(windows) if k != _RF):
          raise ValueError(f"CrossingParams.windows must be 4 (low, high) pairs in m, "
                           f"LF RF LH RH, with 0 <= low < high < 0.2 (RF's unused), "
                           f"got {value!r}.")
        object.__setattr__(self, f.name, windows)
        continue
      if f.name in ("seen_tau", "stepped_tau") and value == math.inf:
        continue
      if isinstance(value, bool) or not (isinstance(value, (int, float))
                                         and math.isfinite(value) and value >= 0):
        raise ValueError(f"CrossingParams.{f.name} must be a number >= 0, got "
                         f"{value!r}.")
    for name in ("seen_tau", "stepped_tau"):
      if getattr(self, name) <= 0:
        raise ValueError(f"CrossingParams.{name} must be > 0 s (inf: no decay), got "
                         f"{getattr(self, name)!r}.")
    if not self.steer_max < 1.0:
      raise ValueError(f"CrossingParams.steer_max must be in [0, 1), got "
                       f"{self.steer_max!r}.")
    if not self.forget_below < 1.0:
      raise ValueError(f"CrossingParams.forget_below must be in [0, 1), got "
                       f"{self.forget_below!r}.")
    if self.max_knee < max(self.fore_knee, self.hind_knee):
      raise ValueError(f"CrossingParams.max_knee must be >= fore_knee and hind_knee, "
                       f"got {self.max_knee!r}.")
    if self.rearm_alpha <= 0:
      raise ValueError(f"CrossingParams.rearm_alpha must be > 0, got "
                       f"{self.rearm_alpha!r}.")
    if self.step_rate <= 0:
      raise ValueError(f"CrossingParams.step_rate must be > 0, got {self.step_rate!r}.")
    for name in ("fore_mu", "hind_mu", "short_mu", "long_mu"):
      if getattr(self, name) <= 0:
        raise ValueError(f"CrossingParams.{name} must be > 0 deg², got "
                         f"{getattr(self, name)!r}.")
    if not self.short_travel < self.ordinary_travel < self.long_travel:
      raise ValueError("CrossingParams' travels must be short_travel < ordinary_travel "
                       f"< long_travel, got {self.short_travel!r}, "
                       f"{self.ordinary_travel!r}, {self.long_travel!r}.")
    if int(self.rearm_quiet_strides) != self.rearm_quiet_strides:
      raise ValueError(f"CrossingParams.rearm_quiet_strides must be an integer >= 0, "
                       f"got {self.rearm_quiet_strides!r}.")
    if int(self.plan_depth) != self.plan_depth or self.plan_depth < 1:
      raise ValueError(f"CrossingParams.plan_depth must be an integer >= 1, got "
                       f"{self.plan_depth!r}.")


def differing_fields(saved, params):
  """The names of `params`' fields (a params dataclass) whose values differ from
  `saved` (its fields as saved: `json.loads` of `json.dumps(dataclasses.asdict(.))`),
  sorted. A field `saved` lacks was added after it was saved, and counts as its
  default (every field is added with the behaviour before it as its default)."""
  ours = json.loads(json.dumps(dataclasses.asdict(params)))
  defaults = json.loads(json.dumps(dataclasses.asdict(type(params)())))
  return sorted(k for k in set(saved) | set(ours)
                if saved.get(k, defaults.get(k)) != ours.get(k))
