"""Adaptation layers against hand-worked values: STM, Eq. 7, bl, μ, δ."""

import dataclasses
import math

import numpy as np
import pytest

from stepover_suite.controllers import adaptation
from stepover_suite.controllers import params as params_lib

P = params_lib.LearningParams()
# The paper's Eq. 7: α_STM = 10 (small steps, no clip) and exact column normalisation.
P10 = dataclasses.replace(P, alpha_stm=10.0, column_rule="normalize")


def test_stm_rises_on_a_detection_and_decays_with_eq6_tau():
  stm = adaptation.ShortTermMemory(1, 2)
  dt = 0.075
  o = np.array([0.02])
  stm.update(0, o, dt)
  # From x = 0: τ = 1 + 2/(1 + e^{0 − 0.02}), x = dt/τ · 0.02.
  tau = 1 + 2 / (1 + math.exp(-0.02))
  assert stm.x[0, 0] == pytest.approx(dt / tau * 0.02)
  assert stm.x[0, 1] == 0.0
  # Then no detection: x decays as x ← x − dt/τ x with τ = 1 + 2/(1 + e^{x}).
  x = stm.x[0, 0]
  for _ in range(20):
    stm.update(1, np.array([0.0]), dt)
    tau = 1 + 2 / (1 + math.exp(x))
    x -= dt / tau * x
    assert stm.x[0, 0] == pytest.approx(x)
  # τ ≈ 2 s at these magnitudes: after 2 s the trace is down to ≈ e^{-1}.
  stm2 = adaptation.ShortTermMemory(1, 1)
  stm2.x[:] = 0.01
  for _ in range(int(round(2.0 / 0.008))):
    stm2.update(0, np.array([0.0]), 0.008)
  assert stm2.x[0, 0] / 0.01 == pytest.approx(math.exp(-1), rel=0.02)


def test_hold_option_keeps_o_until_the_cell_updates_again():
  held = adaptation.ShortTermMemory(1, 2, hold=True)
  plain = adaptation.ShortTermMemory(1, 2)
  for stm in (held, plain):
    stm.update(0, np.array([0.02]), 0.075)
    stm.update(1, np.array([0.0]), 0.075)
  assert held.x[0, 0] > plain.x[0, 0]


def test_eq7_sign_magnitude_clip_and_normalisation():
  w = np.zeros((3, 2))
  x = np.array([[0.002, 0.0], [0.001, 0.0], [0.0, 0.0]])
  adaptation.update_weights(w, x, -1, P10)
  # Δw = δ x (|w| + c) α_STM = −x · 0.1 · 10 = −x, then the column sums to 1.
  raw = -x[:, 0] * (0 + P.c) * P10.alpha_stm
  np.testing.assert_allclose(w[:, 0], raw / np.abs(raw).sum())
  assert np.abs(w[:, 0]).sum() == pytest.approx(1.0)
  np.testing.assert_array_equal(w[:, 1], 0.0)   # no active trace: untouched
  # Positive δ on the same cells moves them back towards positive.
  w2 = w.copy()
  adaptation.update_weights(w2, x * 1e4, +1, P10)
  assert np.all(w2[:2, 0] > w[:2, 0])
  # Clipping: a huge step saturates at ±1 before normalisation.
  w3 = np.zeros((1, 1))
  big = dataclasses.replace(P, column_rule="cap")
  adaptation.update_weights(w3, np.array([[1e3]]), +1, big)
  assert w3[0, 0] == 1.0


def test_default_rate_lets_a_typical_trace_join_an_occupied_column():
  # Another approach normalised the column to one cell; a new cell with a trace of a
  # typical size at δ (1e-4 m) must gain weight in one signal, and keep gaining.
  w = np.array([[1.0], [0.0]])
  x = np.array([[0.0], [1e-4]])
  adaptation.update_weights(w, x, -1, P)
  first = -w[1, 0]
  assert first > 0.05
  adaptation.update_weights(w, x, -1, P)
  assert -w[1, 0] > 2 * first
  assert np.abs(w).sum() == pytest.approx(1.0)
  # At the paper's 10 (its traces in other units) the new cell stays negligible.
  w10 = np.array([[1.0], [0.0]])
  adaptation.update_weights(w10, x, -1, P10)
  assert -w10[1, 0] < 1e-3


def test_cap_option_only_shrinks_columns_over_one():
  cap = dataclasses.replace(P10, column_rule="cap")
  w = np.zeros((2, 1))
  x = np.array([[0.001], [0.001]])
  adaptation.update_weights(w, x, -1, cap)
  np.testing.assert_allclose(w[:, 0], -0.001 * P.c * P10.alpha_stm)   # no normalisation
  w[:] = 0.9
  adaptation.update_weights(w, np.zeros((2, 1)), -1, cap)
  assert np.abs(w).sum() == pytest.approx(1.0)


def test_inactive_traces_do_not_learn():
  w = np.full((2, 1), 0.5)
  adaptation.update_weights(w, np.array([[P.trace_eps / 2], [P.trace_eps / 2]]), -1, P)
  np.testing.assert_allclose(w, 0.5)


def test_bl_follows_eq9_and_mu_is_clipped():
  burst = adaptation.BurstLength(P)
  w_col = np.array([0.5, -1.0])
  o = np.array([0.02, -0.01])
  bl = burst.update(w_col, o, 0.1)
  s = 0.5 * 0.02 - 1.0 * 0.01
  assert burst.s == pytest.approx(s)
  assert bl == pytest.approx(0.1 / P.tau_bl * s)
  lo, hi = P.mu_range
  assert (lo, hi) == (64.0, 144.0)
  for value in (-1.0, -1e-3, 0.0, 1e-3, 1.0):
    burst.bl = value
    assert lo <= burst.mu <= hi
    shift = min(max(P.gain_a * value, P.a_minus), P.a_plus)
    assert burst.mu == pytest.approx((P.a_k + shift) ** 2)
  burst.bl = 0.0
  assert burst.mu == 100.0


def test_learning_signal_in_air_is_minus_after_touchdown_plus_once():
  sig = adaptation.LearningSignal(P)
  assert sig.observe(1.0, 0, 0, in_air=False, placed=False, time_since_placed=0) == 0
  assert sig.observe(0, 0.3, 0, in_air=True, placed=False, time_since_placed=0) == -1
  assert sig.observe(0, 0, 1.0, in_air=False, placed=True, time_since_placed=0.1) == 0
  assert sig.delta == -1
  sig.reset()
  # After placement: sole = landing (nothing), back side = too far (+1).
  assert sig.observe(5.0, 0, 0, in_air=False, placed=True, time_since_placed=0.05) == 0
  assert sig.observe(0, 0, 0.5, in_air=False, placed=True, time_since_placed=0.1) == 1
  sig.reset()
  late = P.settle_window + 0.01
  assert sig.observe(0, 1.0, 0, in_air=False, placed=True, time_since_placed=late) == 0
  sig.reset()
  # A paw placed raised (its sole on the bar's top) started too far: +1, once placed.
  assert sig.observe(5.0, 0, 0, in_air=True, placed=False, time_since_placed=0,
                     raised=True) == -1
  sig.reset()
  assert sig.observe(5.0, 0, 0, in_air=False, placed=True, time_since_placed=0.0,
                     raised=True) == 1


def test_per_stride_trace_steps_its_own_column_once_per_stride():
  stm = adaptation.ShortTermMemory(1, 2, clock=params_lib.TraceClock.STRIDES)
  o = np.array([0.02])
  stm.update(0, o, 0.075)
  # Eq. 5 with dt = 1 stride: x ← x + (|o| − x)/τ, τ = 1 + 2/(1 + e^{x − |o|}).
  tau = 1 + 2 / (1 + math.exp(-0.02))
  assert stm.x[0, 0] == pytest.approx(0.02 / tau)
  x = stm.x[0, 0]
  stm.update(1, np.array([0.0]), 0.075)   # another column: this trace is untouched
  assert stm.x[0, 0] == x
  stm.update(0, np.array([0.0]), 0.075)   # its next stride: it decays by 1/τ
  assert stm.x[0, 0] == pytest.approx(x - x / (1 + 2 / (1 + math.exp(x))))
  # A per-stride trace is ≈ 13× the per-second one after one detection.
  per_second = adaptation.ShortTermMemory(1, 1)
  per_second.update(0, o, 0.075)
  assert 10 < (0.02 / tau) / per_second.x[0, 0] < 16


@pytest.mark.parametrize("hold,clock", [(False, "seconds"), (True, "seconds"),
                                        (False, "strides")])
def test_the_compiled_trace_update_gives_eq5_6_numbers_bit_for_bit(hold, clock):
  # Eqs. 5-6 written with numpy's array operations and the C library's exp (the
  # compiled kernel's scalar exp; numpy's own exp on arrays differs in the last bit on
  # a CPU with AVX-512): the compiled update must give the same bits (the tables of a
  # seed stay the same).
  exp = np.vectorize(math.exp, otypes=[float])
  rng = np.random.default_rng(3)
  stm = adaptation.ShortTermMemory(10, 16, hold=hold, clock=clock)
  x, drive = np.zeros((10, 16)), np.zeros((10, 16))
  for n in range(300):
    j, dt = n % 16, rng.uniform(0.05, 0.09)
    o = rng.normal(0, 0.03, 10) * (rng.uniform(size=10) < 0.3)
    stm.update(j, o, dt)
    if clock == "strides":
      a = np.abs(o)
      tau = 1.0 + 2.0 / (1.0 + exp(x[:, j] - a))
      x[:, j] += (a - x[:, j]) / tau
      drive[:, j] = a
    else:
      if not hold:
        drive[:] = 0.0
      drive[:, j] = np.abs(o)
      tau = 1.0 + 2.0 / (1.0 + exp(x - drive))
      x += (dt / tau) * (drive - x)
    np.maximum(x, 0.0, out=x)
    np.testing.assert_array_equal(stm.x, x)
  assert x.max() > 1e-3   # the traces rose on the way
