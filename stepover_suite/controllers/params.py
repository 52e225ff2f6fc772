"""Every parameter of the learning controller, in one frozen object (SPEC "Parameters").

Where ours differ from the paper's Table 1, the field's comment says why; the values
chosen by calibration are those the detection benchmark (`benchmarks/detection.py`)
decided.
"""

import dataclasses
import enum
import math


class ColumnRule(str, enum.Enum):
  """How a column of W is kept in bounds after Eq. 7 (`LearningParams.column_rule`)."""
  CAP = "cap"              # Σ_i |w_ij| ≤ 1: a column over 1 is scaled back to 1
  NORMALIZE = "normalize"  # the paper's Σ_i |w_ij| = 1 for every non-zero column


@dataclasses.dataclass(frozen=True)
class LearningParams:
  """Parameters of the attention and adaptation layers.

  Attributes:
    n_sensors: n_s, IR range sensors.
    n_phases: n_p, equal-time stride phases.
    th: novelty threshold on |g d|, m. Paper 0.05; our beams see the 0.85 cm bar as a
      1-3 cm shortening, so 0.05 detects nothing (SPEC "Novelty layer").
    sigma_f_ratio: σ_F = sigma_f_ratio · th, m (paper 0.04 with th 0.05; F changes sign
      at |d| = 1.18 σ_F ≈ th).
    alpha_g: α_g, reliability gain.
    g_min, g_max: clip range of the reliability g.
    lms_step: normalised-LMS step of the forward internal model (probe: 0.05). The
      error along a phase's mean input decays by ≈ (1 − step) per stride: 0.1 left
      11 strides with false detections per 100 after the one opening 2 m walk (27
      strides), 0.3 none, with no more flat-ground noise afterwards.
    lms_eps: regulariser of the NLMS normalisation.
    hip_scale: locomotion input scale for hip angles (rad → FIM input).
    touch_scale: locomotion input scale for sole touches (N → FIM input, 1/N). The
      soles of this rigid-trunk robot load and unload erratically (it rocks onto two or
      three paws); at 0.1/N they dominated the NLMS inputs and tripled the residual,
      at 0.01/N (a loaded paw ≈ 0.08) they stay in the model without adding noise.
    alpha_stm: α_STM, learning rate of W (Eq. 7), 1/m. Δw = δ x (|w| + c) α_STM is
      dimensionless only with α_STM in 1/m, so the paper's 10 (its traces in its own
      units) does not carry over, as A does not. Our traces at δ are 5e-5 to 3e-4 m:
      at 10, a cell joining a column another approach already normalised gets
      |w| ≈ 1e-4 and cannot grow (paired_disjoint's b needed 2-10 signals and kept
      failing in the replay, 1 of 5 seeds quiet); only fresh columns learned, through
      normalisation alone (with the column cap, nothing would). At 1e4 (the SPEC's
      own probe value), α_STM x ≈ 0.5-3, so a signal moves an occupied column (4 of 5
      quiet with the paper's normalisation; benchmarks/learning.py).
    c: c, the offset that starts learning from W = 0 (Eq. 7).
    trace_eps: ε, a trace x > ε is active and learns on δ, m.
    column_rule: "cap" (Σ_i |w_ij| ≤ 1: a column over 1 is scaled back to 1) or
      "normalize" (the paper's Σ_i |w_ij| = 1 for every non-zero column). The default
      departs from the paper. Exact normalisation makes a column's one cell |w| = 1
      however small its first step, and k cells share 1/k: a start position's
      correction is strong while it is alone in its phases and weakens as other
      positions' cells join them. After 120 trials of random_psl_n6 (seed 0) the
      columns held 4-6 cells each although the six positions' activation patterns
      were disjoint (Jaccard ≤ 0.04), and the clean rate stayed at 40-56% per 50
      trials over 250 trials. With "cap", α_STM = 1e4 and A = 1500 it rose to 92-100%
      (seeds 0-1), single_ap learned after 3 signals in every seed (the paper: 2-3)
      and paired_disjoint's replay was quiet in 5 of 5 (benchmarks/learning.py).
    hold_detections: hold o_ij in the STM until the cell's next update (an option; the
      default lets o enter only in the phase it is computed).
    tau_bl: τ_bl, burst length neuron time constant, s.
    a_k: a_k, nominal hip amplitude, deg (μ = a_k² = 100).
    a_plus, a_minus: clip of A · bl, deg (μ ∈ [(a_k + a₋)², (a_k + a₊)²]).
    gain_a: A, deg per unit bl. Paper 200; bl scales with the detections (≈ 5×
      smaller with our geometry, SPEC item 8) and with |w|, which the column cap
      shares between the start positions whose cells meet in a phase: at 600 (the
      probe's value, tuned with one start position at a time) random_psl_n6 did not
      learn with either column rule; at 1500 a shared cell's |w| ≈ 0.2-0.4 still
      reaches the clip of A · bl.
    touch_threshold: a touch reading above this is a contact, N.
    settle_window: after the reflex swing's paw is placed, how long a fore or back
      touch still gives δ = +1, s.
    gate_reflex: from the reflex swing's start to the trial's end the robot is not
      walking but stepping over: the FIM and g do not learn from those phases, and
      their detections do not enter the traces, bl or the activation pattern (an
      efference copy; the paper does not say). Without it the reflex's own readings
      (the trunk pitches and all far beams read short) are the freshest traces when δ
      comes and take most of their columns' weight, and the FIM, taught the reflex,
      mispredicts the same phases at the next trial's start. False: the paper's
      literal always-learning layers.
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
  c: float = 0.1
  trace_eps: float = 1e-5
  column_rule: ColumnRule = ColumnRule.CAP
  hold_detections: bool = False
  tau_bl: float = 0.5
  a_k: float = 10.0
  a_plus: float = 2.0
  a_minus: float = -2.0
  gain_a: float = 1500.0
  touch_threshold: float = 0.05
  settle_window: float = 0.3
  gate_reflex: bool = True

  def __post_init__(self):
    positive = ("th", "sigma_f_ratio", "alpha_g", "lms_step", "lms_eps", "alpha_stm",
                "tau_bl", "a_k", "gain_a", "settle_window", "g_min")
    for name in positive:
      value = getattr(self, name)
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"LearningParams.{name} must be a positive number, got {value!r}.")
    for name in ("c", "trace_eps", "touch_threshold", "hip_scale", "touch_scale"):
      value = getattr(self, name)
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ValueError(f"LearningParams.{name} must be a number >= 0, got {value!r}.")
    if not self.g_max >= self.g_min:
      raise ValueError(f"g_max ({self.g_max}) must be >= g_min ({self.g_min}).")
    if not self.a_minus <= 0 <= self.a_plus or self.a_k + self.a_minus <= 0:
      raise ValueError(f"Need a_minus <= 0 <= a_plus and a_k + a_minus > 0, got "
                       f"a_k={self.a_k}, a_minus={self.a_minus}, a_plus={self.a_plus}.")
    for name in ("hold_detections", "gate_reflex"):
      if not isinstance(getattr(self, name), bool):
        raise ValueError(f"LearningParams.{name} must be True or False, got "
                         f"{getattr(self, name)!r}.")
    try:
      object.__setattr__(self, "column_rule", ColumnRule(self.column_rule))
    except ValueError:
      raise ValueError(f"LearningParams.column_rule must be one of "
                       f"{[r.value for r in ColumnRule]}, got {self.column_rule!r}."
                       ) from None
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
    """n_f locomotion inputs (4 hip angles, 4 sole touches)."""
    return 8

  @property
  def mu_range(self):
    """(lowest, highest) adapted μ, deg²."""
    return (self.a_k + self.a_minus) ** 2, (self.a_k + self.a_plus) ** 2
