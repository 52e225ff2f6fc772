"""Attention mechanism (paper §4.1; docs/model.md): seeing the obstacle.

Three layers over the (n_s sensors × n_p phases) cells, each an update of one phase
column at a time, compiled (numba) except the forward model's dot products, which
numpy's BLAS sums (docs/decisions.md, "The per-step path"):

1. Raw data: r_ij(n), the mean of range sensor i's samples during phase j of stride n;
   p_j(n), the same for the n_f = 8 locomotion inputs (4 hip angles, 4 sole touches).
2. Prevision (forward internal model, FIM): h_ij = v_ij · [p_j, 1], one normalised-LMS
   predictor per cell, updated every time its cell is observed (always learning, except
   in phases the caller marks `learn=False`: the learning controller's reflex phases,
   `LearningParams.gate_reflex`); d_ij = r_ij − h_ij (Eq. 1). The prediction is made
   before the update.
3. Novelty: g_ij ← clip(g_ij + F(d_ij) g_ij α_g, g_min, g_max), with
   F(d) = −1/2 + exp(−d² / (2σ_F²)); then o_ij = g_ij d_ij where |g_ij d_ij| > th, else 0
   (Eqs. 2-4, the paper's order: g first). With `adaptive_k` > 0 a cell also needs
   |d_ij| > adaptive_k · σ_ij, where σ_ij² is a running mean of d_ij² (each update's
   d² clipped at (adaptive_k · σ_ij)², so that a bar does not raise its own bar),
   from th² at a fresh learner.

Units: ranges and d, h, o in metres; g dimensionless.
"""

import numba
import numpy as np


class PhaseAverager:
  """Means of the samples of each stride phase (the raw data layer)."""

  def __init__(self, n_sensors, n_inputs):
    self._sum_r = np.zeros(n_sensors)
    self._sum_p = np.zeros(n_inputs)
    self._count = 0

  def reset(self):
    self._sum_r[:] = 0.0
    self._sum_p[:] = 0.0
    self._count = 0

  def add(self, ranges, inputs):
    """Adds one sample (one control step) of the current phase."""
    self._sum_r += ranges
    self._sum_p += inputs
    self._count += 1

  def add_scaled(self, ranges, hip_angles, hip_scale, sole_touch, touch_scale,
                 inputs):
    """`add(ranges, inputs)` after writing the first inputs, the hip angles times
    `hip_scale` then the sole loads times `touch_scale` (floats; the rest as they
    are), in one compiled call (the per-step path)."""
    _add_scaled(ranges, hip_angles, hip_scale, sole_touch, touch_scale, inputs,
                self._sum_r, self._sum_p)
    self._count += 1

  @property
  def count(self):
    return self._count

  def take(self):
    """(r, p) means of the phase just ended, and starts the next phase; None if empty."""
    if self._count == 0:
      return None
    means = _take(self._sum_r, self._sum_p, self._count)
    self._count = 0
    return means

  def state_dict(self):
    return {"avg_sum_r": self._sum_r.copy(), "avg_sum_p": self._sum_p.copy(),
            "avg_count": np.array(self._count)}

  def load_state_dict(self, state):
    self._sum_r[:] = state["avg_sum_r"]
    self._sum_p[:] = state["avg_sum_p"]
    self._count = int(state["avg_count"])


@numba.njit(cache=True)
def _add_scaled(ranges, hip_angles, hip_scale, sole_touch, touch_scale, inputs, sum_r,
                sum_p):
  n = hip_angles.shape[0]
  for i in range(n):
    inputs[i] = hip_angles[i] * hip_scale
  for i in range(sole_touch.shape[0]):
    inputs[n + i] = sole_touch[i] * touch_scale
  for i in range(ranges.shape[0]):
    sum_r[i] += ranges[i]
  for i in range(inputs.shape[0]):
    sum_p[i] += inputs[i]


@numba.njit(cache=True)
def _take(sum_r, sum_p, count):
  """(sum_r / count, sum_p / count), new arrays; the sums then 0."""
  r, p = sum_r / count, sum_p / count
  sum_r[:] = 0.0
  sum_p[:] = 0.0
  return r, p


class ForwardModel:
  """One normalised-LMS linear predictor with bias per (sensor, phase) cell."""

  def __init__(self, n_sensors, n_phases, n_inputs, step, eps):
    self.weights = np.zeros((n_sensors, n_phases, n_inputs + 1))
    self._step = step
    self._eps = eps
    self._x = np.ones(n_inputs + 1)

  def reset(self):
    self.weights[:] = 0.0

  def predict_and_learn(self, j, r, p, learn=True):
    """Predicts column j from inputs p, learns from the readings r; returns (h, d)."""
    x = self._x
    x[:-1] = p
    w = self.weights[:, j, :]
    h = w @ x   # numpy's BLAS sums (docs/decisions.md, "The per-step path")
    d = r - h
    if learn:
      _lms_step(w, x, d, self._step / (self._eps + x @ x))
    return h, d


@numba.njit(cache=True)
def _lms_step(w, x, d, rate):
  """w += rate · d xᵀ, in place."""
  for i in range(w.shape[0]):
    for k in range(w.shape[1]):
      w[i, k] += rate * (d[i] * x[k])


class Novelty:
  """Reliability g and detections o (Eqs. 2-4)."""

  def __init__(self, n_sensors, n_phases, params):
    self.g = np.full((n_sensors, n_phases), params.g_min)
    self.var = np.full((n_sensors, n_phases), params.th ** 2)   # σ², m²
    self._params = params
    self._inv_two_sigma2 = 1.0 / (2.0 * params.sigma_f ** 2)
    self._k2 = params.adaptive_k ** 2
    self._rate = 1.0 / params.adaptive_tau

  def reset(self):
    self.g[:] = self._params.g_min
    self.var[:] = self._params.th ** 2

  def F(self, d):  # pylint: disable=invalid-name
    """F(d) = −1/2 + exp(−d² / (2σ_F²)): > 0 for reliable (small) differences."""
    return _reliability(d, self._inv_two_sigma2)

  def update(self, j, d, learn=True):
    """Updates g of column j from d (unless not `learn`), then returns the detections o
    of that column."""
    prm = self._params
    return _novelty(self.g[:, j], self.var[:, j], d, learn, self._inv_two_sigma2,
                    prm.alpha_g, prm.g_min, prm.g_max, prm.th, self._k2, self._rate)


@numba.vectorize(["float64(float64, float64)"], cache=True)
def _reliability(d, inv_two_sigma2):
  """F(d) = −1/2 + exp(−d² · inv_two_sigma2), elementwise."""
  return -0.5 + np.exp(-(d * d) * inv_two_sigma2)


@numba.njit(cache=True, error_model="numpy")
def _novelty(g, var, d, learn, inv_two_sigma2, alpha_g, g_min, g_max, th, k2, rate):
  """One column's g (updated in place if `learn`: g += F(d) g α_g, clipped) and its
  new detections o; with k2 = adaptive_k² > 0 the σ² threshold too (`var`, updated
  in place if `learn`)."""
  n = d.shape[0]
  o = np.empty(n)
  for i in range(n):
    if learn:
      gi = g[i] + _reliability(d[i], inv_two_sigma2) * g[i] * alpha_g
      g[i] = min(max(gi, g_min), g_max)
    oi = g[i] * d[i]
    if abs(oi) <= th:
      oi = 0.0
    if k2 != 0.0:
      d2 = d[i] * d[i]
      if d2 <= k2 * var[i]:
        oi = 0.0
      if learn:
        var[i] += rate * (min(d2, k2 * var[i]) - var[i])
    o[i] = oi
  return o


class Attention:
  """The three layers together, updated once per completed stride phase."""

  def __init__(self, params):
    self.params = params
    n_s, n_p, n_f = params.n_sensors, params.n_phases, params.n_inputs
    self.averager = PhaseAverager(n_s, n_f)
    self.fim = ForwardModel(n_s, n_p, n_f, params.lms_step, params.lms_eps)
    self.novelty = Novelty(n_s, n_p, params)
    self._inputs = np.zeros(n_f)
    self._hip_scale = float(params.hip_scale)
    self._touch_scale = float(params.touch_scale)
    self._posture_scale = params.posture_scale

  def reset_learning(self):
    """A fresh learner: FIM weights 0, g = g_min."""
    self.fim.reset()
    self.novelty.reset()
    self.averager.reset()

  def begin_trial(self):
    self.averager.reset()

  def add_sample(self, ranges, hip_angles, sole_touch, posture=None):
    """One control step's readings (m, rad, N) in the current phase; `posture`: the
    trunk's (height m, pitch rad) with `fim_posture`."""
    if posture is not None:
      self._inputs[8] = posture[0] * self._posture_scale
      self._inputs[9] = posture[1] * self._posture_scale
    self.averager.add_scaled(ranges, hip_angles, self._hip_scale, sole_touch,
                             self._touch_scale, self._inputs)

  def end_phase(self, j, learn=True):
    """Closes phase j: returns (r, h, d, o) of column j, or None if it had no sample.

    With `learn=False` the FIM and g stay as they are (prediction and detection only).
    """
    means = self.averager.take()
    if means is None:
      return None
    r, p = means
    h, d = self.fim.predict_and_learn(j, r, p, learn)
    o = self.novelty.update(j, d, learn)
    return r, h, d, o

  def state_dict(self):
    state = {"fim_weights": self.fim.weights.copy(), "g": self.novelty.g.copy(),
             "error_var": self.novelty.var.copy()}
    state.update(self.averager.state_dict())
    return state

  def load_state_dict(self, state):
    self.fim.weights[:] = state["fim_weights"]
    self.novelty.g[:] = state["g"]
    if "error_var" in state:   # states saved before the adaptive threshold lack it
      self.novelty.var[:] = state["error_var"]
    self.averager.load_state_dict(state)
