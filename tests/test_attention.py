"""Attention layers on synthetic signals: phase means, NLMS forward model, novelty."""

import dataclasses

import numpy as np
import pytest

from stepover_suite.controllers import attention
from stepover_suite.controllers import params as params_lib

P = params_lib.LearningParams()


def test_phase_averager_means_each_phase():
  avg = attention.PhaseAverager(2, 3)
  assert avg.take() is None
  for k in range(4):
    avg.add(np.array([k, 2.0 * k]), np.full(3, 1.0 + k))
  r, p = avg.take()
  np.testing.assert_allclose(r, [1.5, 3.0])
  np.testing.assert_allclose(p, 2.5)
  assert avg.count == 0


def test_a_scaled_sample_is_the_inputs_scaled_then_added_exactly():
  rng = np.random.default_rng(3)
  fused, plain = attention.PhaseAverager(10, 10), attention.PhaseAverager(10, 10)
  inputs_f, inputs_p = np.full(10, 0.5), np.full(10, 0.5)   # 8, 9: left as they are
  for _ in range(7):
    ranges, hips, sole = rng.uniform(0, 0.3, 10), rng.normal(0, 0.4, 4), rng.uniform(
        0, 20, 4)
    fused.add_scaled(ranges, hips, 1.3, sole, 0.01, inputs_f)
    inputs_p[:4], inputs_p[4:8] = hips * 1.3, sole * 0.01
    plain.add(ranges, inputs_p)
  np.testing.assert_array_equal(inputs_f, inputs_p)
  (r_f, p_f), (r_p, p_p) = fused.take(), plain.take()
  np.testing.assert_array_equal(r_f, r_p)
  np.testing.assert_array_equal(p_f, p_p)


def test_lms_learns_a_periodic_stride_pattern_within_a_walk():
  rng = np.random.default_rng(0)
  fim = attention.ForwardModel(10, 16, 8, step=P.lms_step, eps=P.lms_eps)
  # Flat-ground walking: each phase's inputs repeat every stride with a little jitter,
  # each cell's reading is a smooth function of them plus 0.3 mm of noise.
  true_w = rng.normal(0, 0.05, (10, 16, 8))
  bias = rng.uniform(0.15, 0.35, (10, 16))
  base_inputs = rng.uniform(-0.5, 0.5, (16, 8))
  errors = []
  for _ in range(60):
    d_stride = np.zeros((10, 16))
    for j in range(16):
      p = base_inputs[j] + rng.normal(0, 0.005, 8)
      r = true_w[:, j] @ p + bias[:, j] + rng.normal(0, 0.0003, 10)
      h, d = fim.predict_and_learn(j, r, p)
      np.testing.assert_allclose(d, r - h)
      d_stride[:, j] = d
    errors.append(np.abs(d_stride))
  assert np.max(errors[0]) > 0.1                     # weights 0: it knows nothing
  # After ~50 strides it predicts under 3 mm, below th (what is left is the stride-to-
  # stride jitter of the inputs times the not-yet-learned weights, and the noise).
  assert np.percentile(errors[-10:], 99) < min(0.003, P.th)
  assert np.median(errors[-10:]) < 0.001


def test_nlms_converges_to_the_true_linear_map_under_rich_excitation():
  rng = np.random.default_rng(1)
  fim = attention.ForwardModel(1, 1, 8, step=0.5, eps=P.lms_eps)
  true_w = rng.normal(0, 0.1, 9)
  for _ in range(3000):
    p = rng.normal(0, 1.0, 8)
    fim.predict_and_learn(0, np.array([true_w[:8] @ p + true_w[8]]), p)
  np.testing.assert_allclose(fim.weights[0, 0], true_w, atol=1e-6)


def test_novelty_function_changes_sign_near_th():
  nov = attention.Novelty(1, 1, P)
  assert nov.F(0.0) == pytest.approx(0.5)
  crossing = P.sigma_f * np.sqrt(2 * np.log(2))   # F = 0 at 1.18 sigma_F
  assert nov.F(crossing) == pytest.approx(0.0, abs=1e-12)
  assert abs(crossing - P.th) < 0.1 * P.th


def test_g_stays_in_range_and_rises_for_reliable_cells():
  nov = attention.Novelty(2, 1, P)
  rng = np.random.default_rng(1)
  for _ in range(50):
    d = np.array([rng.normal(0, 0.0005), rng.normal(0, 0.05)])   # reliable, unreliable
    nov.update(0, d)
    assert np.all(nov.g >= P.g_min) and np.all(nov.g <= P.g_max)
  assert nov.g[0, 0] == pytest.approx(P.g_max)
  assert nov.g[1, 0] < 1.1


def test_dip_above_th_is_flagged_and_noise_below_is_not():
  rng = np.random.default_rng(2)
  att = attention.Attention(P)
  readings = rng.uniform(0.2, 0.4, (10, 16))
  inputs = rng.uniform(-0.5, 0.5, (16, 8))

  def stride(dip=None):
    fired = np.zeros((10, 16), bool)
    for j in range(16):
      for _ in range(9):   # 9 samples of 8 ms per phase
        r = readings[:, j] + rng.normal(0, 0.001, 10)
        if dip is not None and j == dip[1]:
          r[dip[0]] -= 0.02
        att.add_sample(r, inputs[j, :4], inputs[j, 4:] / P.touch_scale)
      _, _, _, o = att.end_phase(j)
      fired[:, j] = o != 0
    return fired

  for _ in range(60):   # learn the flat-ground pattern
    stride()
  noise_only = sum(stride().sum() for _ in range(20))
  assert noise_only == 0
  fired = stride(dip=(8, 10))   # a 2 cm dip on sensor 9, phase 11 (1-based)
  assert fired[8, 10] and fired.sum() == 1
  # The detection carries the dip's sign and size (g ≥ 1 scales it up a little).
  att2 = attention.Attention(P)
  att2.novelty.g[:] = 1.2
  att2.add_sample(np.full(10, 0.3), np.zeros(4), np.zeros(4))
  _, _, d, o = att2.end_phase(0)   # FIM weights 0: d = r = 0.3
  np.testing.assert_allclose(o[d != 0], (att2.novelty.g[:, 0] * d)[d != 0])


def test_adaptive_threshold_ignores_a_cell_s_usual_error_but_not_a_bar():
  prm = params_lib.LearningParams(adaptive_k=3.0)
  plain, adaptive = attention.Novelty(1, 1, P), attention.Novelty(1, 1, prm)
  rng = np.random.default_rng(3)
  fired_plain = fired_adaptive = 0
  for _ in range(300):   # a rough floor: the model errs by 8 mm RMS in this cell
    d = np.array([rng.normal(0, 0.008)])
    fired_plain += plain.update(0, d)[0] != 0
    fired_adaptive += adaptive.update(0, d)[0] != 0
  assert fired_plain > 150 and fired_adaptive < 15
  assert np.sqrt(adaptive.var[0, 0]) == pytest.approx(0.008, rel=0.3)
  assert adaptive.update(0, np.array([0.06]))[0] != 0   # a bar's 6 cm still fires
  assert np.sqrt(adaptive.var[0, 0]) < 0.012            # and barely raises the bar


def test_the_running_error_is_saved_and_restored():
  prm = params_lib.LearningParams(adaptive_k=3.0)
  att = attention.Attention(prm)
  att.novelty.var[:] = 4e-5
  state = att.state_dict()
  fresh = attention.Attention(prm)
  fresh.load_state_dict(state)
  np.testing.assert_array_equal(fresh.novelty.var, att.novelty.var)
  fresh.reset_learning()
  assert np.all(fresh.novelty.var == prm.th ** 2)


@pytest.mark.parametrize("adaptive_k", [0.0, 2.0])
def test_the_compiled_updates_give_the_equations_numbers_bit_for_bit(adaptive_k):
  # Eqs. 1-4 written with numpy's array operations: the compiled column updates
  # must give the same bits (the tables of a seed stay the same).
  prm = dataclasses.replace(P, adaptive_k=adaptive_k)
  rng = np.random.default_rng(7)
  att = attention.Attention(prm)
  w_ref = rng.normal(0, 0.2, att.fim.weights.shape)
  att.fim.weights[:] = w_ref
  g_ref, var_ref = att.novelty.g.copy(), att.novelty.var.copy()
  fired = 0
  for n in range(200):
    j, learn = n % prm.n_phases, n % 7 != 0
    samples = [(rng.uniform(0.1, 0.5, prm.n_sensors), rng.normal(0, 1, 4),
                rng.uniform(0, 3, 4)) for _ in range(1 + n % 9)]
    for s in samples:
      att.add_sample(*s)
    r, h, d, o = att.end_phase(j, learn)
    r_ref = sum(s[0] for s in samples) / len(samples)
    p_ref = sum(np.concatenate([s[1] * prm.hip_scale, s[2] * prm.touch_scale])
                for s in samples) / len(samples)
    x = np.append(p_ref, 1.0)
    w = w_ref[:, j, :]
    h_ref = w @ x
    d_ref = r_ref - h_ref
    if learn:
      w += (prm.lms_step / (prm.lms_eps + x @ x)) * np.outer(d_ref, x)
    g = g_ref[:, j]
    if learn:
      f = -0.5 + np.exp(-np.square(d_ref) * (1.0 / (2.0 * prm.sigma_f ** 2)))
      g += f * g * prm.alpha_g
      np.clip(g, prm.g_min, prm.g_max, out=g)
    o_ref = g * d_ref
    o_ref[np.abs(o_ref) <= prm.th] = 0.0
    if adaptive_k:
      var, d2, k2 = var_ref[:, j], np.square(d_ref), adaptive_k ** 2
      o_ref[d2 <= k2 * var] = 0.0
      if learn:
        var += (1.0 / prm.adaptive_tau) * (np.minimum(d2, k2 * var) - var)
    for got, want in ((r, r_ref), (h, h_ref), (d, d_ref), (o, o_ref),
                      (att.fim.weights, w_ref), (att.novelty.g, g_ref),
                      (att.novelty.var, var_ref)):
      np.testing.assert_array_equal(got, want)
    fired += np.count_nonzero(o_ref)
  assert fired > 0   # the detections' rule was met on the way
