"""Adaptation mechanism (paper §4.2; docs/model.md): changing the stride.

Updated once per stride phase, with dt the phase's duration in seconds:

4. Short-term memory: τ_ij dx_ij/dt = −x_ij + |o_ij|, τ_ij = 1 + 2/(1 + e^{x_ij − |o_ij|})
   (Eqs. 5-6). By default (`TraceClock.SECONDS`) all traces are integrated at every
   phase update with dt the phase's duration in s; o enters in the phase it is computed
   (or is held until its cell's next update, an option). `TraceClock.STRIDES` is the
   paper's index n: each cell's trace takes one step of one stride at its own phase.
5. Learning signal δ (`LearningSignal`): from the right fore paw's touch readings around
   the reflex swing: any touch while the paw is in the air → −1; a fore or back touch
   after touchdown, within the settle window → +1; the paw placed on the bar (its sole
   raised above the other fore paw's) → +1; at most one per trial.
6. Weights: on δ ≠ 0, for every cell with x_ij > ε, Δw_ij = δ x_ij (|w_ij| + c) α_STM
   (with `LearningParams.alpha_half` > 0, the n-th δ's α_STM / (1 + n / alpha_half));
   clip to [−1, 1]; then each phase column is kept in bounds by `LearningParams.
   column_rule`: capped at Σ_i |w_ij| ≤ 1 (the default), or normalised to
   Σ_i |w_ij| = 1 (the paper's) (Eq. 7).
7. Burst length neuron: s_j = Σ_i w_ij |o_ij|, τ_bl dbl/dt = −bl + s_j (Eqs. 8-9), s_j
   held during phase j.
8. Stride modulation: μ = (a_k + clip(A bl, a₋, a₊))² (Eq. 11).
"""

import numba
import numpy as np

from stepover_suite.controllers import params as params_lib

DELTA_NONE, DELTA_SHORTEN, DELTA_LENGTHEN = 0, -1, 1


class ShortTermMemory:
  """The traces x_ij ≥ 0 (Eqs. 5-6)."""

  def __init__(self, n_sensors, n_phases, hold=False,
               clock=params_lib.TraceClock.SECONDS):
    self.x = np.zeros((n_sensors, n_phases))
    self._o = np.zeros((n_sensors, n_phases))   # |o| driving each trace
    self._hold = hold
    self._per_stride = params_lib.TraceClock(clock) == params_lib.TraceClock.STRIDES

  def reset(self):
    self.x[:] = 0.0
    self._o[:] = 0.0

  def update(self, j, o, dt):
    """Enters |o| of column j and integrates every trace over dt seconds (Euler); per
    stride, column j only, over one stride."""
    _stm_update(self.x, self._o, j, o, dt, self._hold, self._per_stride)

  def state_dict(self):
    return {"stm_x": self.x.copy(), "stm_drive": self._o.copy()}

  def load_state_dict(self, state):
    self.x[:] = state["stm_x"]
    self._o[:] = state["stm_drive"]


@numba.njit(cache=True, error_model="numpy")
def _stm_update(x, drive, j, o, dt, hold, per_stride):
  """`ShortTermMemory.update` on its arrays (x, and the |o| driving each trace), in
  place: τ = 1 + 2 / (1 + e^(x − |o|)); per stride column j takes x += (|o| − x) / τ,
  else every cell x += dt / τ (|o| − x), the drive 0 outside column j unless `hold`;
  then x ≥ 0."""
  n_s, n_p = x.shape
  if per_stride:
    for i in range(n_s):
      a = abs(o[i])
      tau = 1.0 + 2.0 / (1.0 + np.exp(x[i, j] - a))
      xi = x[i, j] + (a - x[i, j]) / tau
      x[i, j] = 0.0 if xi < 0.0 else xi
      drive[i, j] = a
    return
  for i in range(n_s):
    for k in range(n_p):
      if k == j:
        drive[i, k] = abs(o[i])
      elif not hold:
        drive[i, k] = 0.0
      a = drive[i, k]
      tau = 1.0 + 2.0 / (1.0 + np.exp(x[i, k] - a))
      xi = x[i, k] + (dt / tau) * (a - x[i, k])
      x[i, k] = 0.0 if xi < 0.0 else xi


def update_weights(w, x, delta, params, signals=0, scale=1.0):
  """Eq. 7 in place on W for the cells with an active trace; returns the cells changed.

  Args:
    w: (n_s, n_p) weights, modified in place.
    x: (n_s, n_p) traces.
    delta: the learning signal, −1 or +1.
    params: `LearningParams` (alpha_stm, alpha_half, alpha_drop_after, alpha_drop, c,
      trace_eps, column_rule).
    signals: the learning signals learned from before this one (the step is
      α_STM / (1 + signals / alpha_half) if `params.alpha_half` > 0, and times
      alpha_drop once signals >= alpha_drop_after > 0).
    scale: α_STM's factor for this signal (`CrossingParams.rearm_alpha` after a
      course's re-arm; 1: α_STM).
  """
  alpha = params.alpha_stm * scale
  if params.alpha_half > 0:
    alpha = alpha / (1.0 + signals / params.alpha_half)
  if 0 < params.alpha_drop_after <= signals:
    alpha = alpha * params.alpha_drop
  active = x > params.trace_eps
  w[active] += delta * x[active] * (np.abs(w[active]) + params.c) * alpha
  np.clip(w, -1.0, 1.0, out=w)
  column_sum = np.abs(w).sum(axis=0)
  if params.column_rule == params_lib.ColumnRule.NORMALIZE:
    rescale = column_sum > 0
  else:   # ColumnRule.CAP
    rescale = column_sum > 1.0
  w[:, rescale] /= column_sum[rescale]
  return active


class BurstLength:
  """The burst length neuron bl and the stride modulation μ (Eqs. 8, 9, 11)."""

  def __init__(self, params):
    self.params = params
    self.bl = 0.0
    self.s = 0.0

  def reset(self):
    self.bl = 0.0
    self.s = 0.0

  def update(self, w_column, o, dt):
    """s_j = Σ_i w_ij |o_ij|; integrates bl over dt seconds; returns bl."""
    self.s = float(w_column @ np.abs(o))
    self.bl += dt / self.params.tau_bl * (self.s - self.bl)
    return self.bl

  @property
  def mu(self):
    """μ = (a_k + clip(A bl, a₋, a₊))², deg²."""
    prm = self.params
    shift = min(max(prm.gain_a * self.bl, prm.a_minus), prm.a_plus)
    return (prm.a_k + shift) ** 2


class LearningSignal:
  """δ from the right fore paw's touches around the reflex swing (docs/decisions.md,
  "The learning signal from touches").

  Call `observe` at every control step with RF's three touch readings and whether the
  reflex swing is under way (`in_air`) or done (`placed`, with the time since the paw
  was placed). While the paw is in the air any touch can only be the obstacle: δ = −1
  (the step-over started too close). After placement, a fore or back touch within
  `settle_window` gives δ = +1 (started too far); a sole touch there is the landing.
  """

  def __init__(self, params):
    self.params = params
    self.delta = DELTA_NONE

  def reset(self):
    self.delta = DELTA_NONE

  def observe(self, sole, fore, back, in_air, placed, time_since_placed, raised=False):
    """Returns the new δ (−1 or +1) the first time one is raised, else 0."""
    if self.delta != DELTA_NONE:
      return DELTA_NONE
    th = self.params.touch_threshold
    if in_air and (sole > th or fore > th or back > th):
      self.delta = DELTA_SHORTEN
    elif placed and time_since_placed <= self.params.settle_window and (
        fore > th or back > th or raised):
      self.delta = DELTA_LENGTHEN
    return self.delta
