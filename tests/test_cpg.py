"""The coupled Hopf CPG alone (no physics)."""

import math

import numpy as np
import pytest

from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.common import gaits

TARGET_LAGS = {"LF": 0.0, "RF": 0.5, "LH": 0.75, "RH": 0.25}


def _run(c, seconds):
  """Steps the CPG by 1 ms; returns times of each leg's swing onsets and ends, s."""
  onsets, ends = [[] for _ in range(4)], [[] for _ in range(4)]
  prev = c.z.copy()
  for _ in range(int(round(seconds / c.params.dt))):
    c.step(1)
    for i in range(4):
      if prev[i] <= 0 < c.z[i]:
        onsets[i].append(c.time)
      elif prev[i] > 0 >= c.z[i]:
        ends[i].append(c.time)
    prev = c.z.copy()
  return [np.array(o) for o in onsets], [np.array(e) for e in ends]


def _lags(onsets, n_last=3):
  lf = onsets[0]
  period = np.mean(np.diff(lf[-5:]))
  lags = []
  for times in onsets:
    values = [((t - lf[lf <= t + 1e-9][-1]) / period) % 1.0 for t in times[-n_last:]]
    lags.append(np.mean(values))
  return np.array(lags)


def test_uncoupled_amplitude_settles_at_sqrt_mu():
  for mu in (16.0, 100.0, 144.0):
    c = cpg_lib.CPG(cpg_lib.CPGParams(coupling_gain=0.0))
    c.reset(mu=mu)
    c.u[:] *= 0.5   # start off the limit cycle
    _run(c, 5.0)
    # Euler at 1 ms inflates a rotation by ≈ (ω dt)²/2 per step, which the Hopf term
    # balances at r² ≈ μ + ω² dt / (2α): ≈ 2% above √μ at μ = 16, 0.3% at μ = 100.
    np.testing.assert_allclose(c.amplitude, math.sqrt(mu), rtol=0.025)


def test_coupled_amplitude_settles_near_sqrt_mu():
  # Coupling pushes along the radius: r² = μ + k Σcos/(α r) ≈ μ + 3k/(α r) in lock.
  c = cpg_lib.CPG()
  for mu in (100.0, 144.0):
    c.reset(mu=mu)
    _run(c, 5.0)
    r = math.sqrt(mu)
    predicted = math.sqrt(mu + 3 * c.params.coupling_gain / (c.params.alpha * r))
    np.testing.assert_allclose(c.amplitude, predicted, rtol=0.01)
    np.testing.assert_allclose(c.amplitude, r, rtol=0.03)


def test_set_mu_changes_the_amplitude():
  c = cpg_lib.CPG(cpg_lib.CPGParams(coupling_gain=0.0))
  c.reset(mu=100.0)
  c.set_mu(64.0)
  _run(c, 5.0)
  np.testing.assert_allclose(c.amplitude, 8.0, rtol=0.01)
  with pytest.raises(ValueError, match="mu"):
    c.set_mu(float("nan"))


@pytest.mark.parametrize("gait", ["default", "fast", "slow"])
def test_swing_and_stance_durations(gait):
  c = cpg_lib.CPG(gait=gait)
  onsets, ends = _run(c, 10.0)
  g = gaits.GAITS[gait]
  for i in range(4):
    on, en = onsets[i][2:], ends[i]
    swing = [en[en > t][0] - t for t in on if np.any(en > t)]
    stance = [on[on > t][0] - t for t in en[2:] if np.any(on > t)]
    assert np.mean(swing) == pytest.approx(g.swing_duration, rel=0.03)
    assert np.mean(stance) == pytest.approx(g.stance_duration, rel=0.03)
  assert g.duty_factor == pytest.approx(0.75, abs=0.01)


def test_default_gait_is_0p3_s_swing_0p9_s_stance():
  g = gaits.GAITS["default"]
  assert g.swing_duration == pytest.approx(0.3, abs=1e-3)
  assert g.stance_duration == pytest.approx(0.9, abs=1e-3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_each_leg_lag_converges_to_its_target_from_a_random_start(seed):
  c = cpg_lib.CPG()
  rng = np.random.default_rng(seed)
  angle = rng.uniform(0, 2 * np.pi, 4)
  c.u[:] = 10 * np.cos(angle)
  c.z[:] = 10 * np.sin(angle)
  onsets, _ = _run(c, 40.0)
  lags = _lags(onsets)
  target = np.array([TARGET_LAGS[leg] for leg in ("LF", "RF", "LH", "RH")])
  error = np.abs((lags - target + 0.5) % 1.0 - 0.5)
  # LH and RH are the legs that tell the coupling's sign (RF is 0.5 either way).
  assert np.all(error < 0.02), lags


def test_reset_starts_at_the_target_lags_with_lf_at_swing_onset():
  c = cpg_lib.CPG()
  assert c.u[0] == pytest.approx(-10.0) and c.z[0] == pytest.approx(0.0)
  onsets, _ = _run(c, 6.0)
  target = np.array([0.0, 0.5, 0.75, 0.25])
  assert np.all(np.abs((_lags(onsets) - target + 0.5) % 1.0 - 0.5) < 0.02)


def test_sixteen_phase_bins_are_equal_in_time():
  c = cpg_lib.CPG()
  _run(c, 3.0)
  durations = np.zeros(16)
  start_stride = c.stride
  while c.stride == start_stride:   # to the next stride boundary
    c.step(1)
  while c.stride == start_stride + 1:
    durations[c.phase] += c.params.dt
    c.step(1)
  assert np.all(durations > 0)
  np.testing.assert_allclose(durations, durations.mean(), atol=1.5e-3)
  assert durations.sum() == pytest.approx(c.period, abs=2e-3)
  assert durations.mean() == pytest.approx(0.075, rel=0.02)   # 1.2 s / 16


def test_knee_flexes_by_theta_swing_during_swing():
  c = cpg_lib.CPG()
  for _ in range(400):
    c.step(1)
    knees = np.rad2deg(c.action[2::3])
    expected = np.where(c.z > 0, 10.0, 0.0) * np.array([1, 1, -1, -1])
    np.testing.assert_allclose(knees, expected, atol=1e-9)
    np.testing.assert_allclose(c.action[0::3], 0.0)   # hip roll held at 0
    np.testing.assert_allclose(np.rad2deg(c.action[1::3]), c.hip_angles_deg)


def test_reflex_uses_mu_400_and_extra_knee_flexion_for_one_rf_swing():
  c = cpg_lib.CPG(cpg_lib.CPGParams(reflex_knee_factor=2.0,   # the paper's 2 θ_sw
                                    reflex_hold_max=0.0))
  _run(c, 2.0)
  while c.z[cpg_lib.RF] > 0:   # into RF's stance
    c.step(1)
  c.arm_reflex()
  assert c.reflex_state == cpg_lib.SWING_ARMED
  events = 0
  peak = 0.0
  while not events & cpg_lib.EVENT_REFLEX_START:
    events = c.step(1)
  while c.reflex_state == cpg_lib.SWING_ACTIVE:
    knee = np.rad2deg(c.action[3 * cpg_lib.RF + 2])
    assert knee == pytest.approx(20.0)
    peak = max(peak, c.amplitude[cpg_lib.RF])
    events = c.step(1)
  assert events & cpg_lib.EVENT_REFLEX_END
  assert events & cpg_lib.EVENT_REFLEX_PLACED   # no hold: placed at the swing's end
  assert peak > 17.0   # heading for sqrt(400) = 20 deg
  assert c.amplitude[0] < 11.0   # the other legs keep the nominal amplitude
  # One swing only: the next RF swing is a normal one.
  c.arm_reflex()
  assert c.reflex_state == cpg_lib.SWING_DONE
  _run(c, 1.5)
  assert np.rad2deg(c.action[3 * cpg_lib.RF + 2]) in (0.0, pytest.approx(10.0))


def _to_reflex_end(c):
  _run(c, 2.0)
  while c.z[cpg_lib.RF] > 0:
    c.step(1)
  c.arm_reflex()
  events = 0
  while not events & cpg_lib.EVENT_REFLEX_END:
    events = c.step(1)
  return events


def test_reflex_paw_is_held_until_placed():
  c = cpg_lib.CPG()
  events = _to_reflex_end(c)
  assert not events & cpg_lib.EVENT_REFLEX_PLACED
  assert c.reflex_state == cpg_lib.SWING_LANDING
  rf = 3 * cpg_lib.RF
  held = c.action[rf:rf + 3].copy()
  assert held[2] == 0.0   # knee extended: the paw comes down
  lf = c.action[1]
  c.step(50)   # 50 ms: RF's hip stays where the swing ended, the others walk on
  np.testing.assert_array_equal(c.action[rf:rf + 3], held)
  assert c.action[1] != lf
  assert c.place_reflex()
  assert c.reflex_state == cpg_lib.SWING_DONE
  c.step(20)
  assert c.action[rf + 1] < held[1]   # the stance retraction resumes
  assert not c.place_reflex()


@pytest.mark.parametrize("leg", [0, 2, 3])
def test_a_high_swing_uses_its_mu_and_knee_for_one_swing_of_its_leg(leg):
  c = cpg_lib.CPG()
  _run(c, 2.0)
  while c.z[leg] > 0:   # into the leg's stance
    c.step(1)
  c.arm_swing(leg, 625.0, 3.0, carry=0.02)
  assert c.swing_state(leg) == cpg_lib.SWING_ARMED
  events, peak = 0, 0.0
  while not events & cpg_lib.swing_event(cpg_lib.EVENT_SWING_START, leg):
    events = c.step(1)
  sign = gaits.KNEE_FLEX_SIGN[leg]
  while c.swing_state(leg) == cpg_lib.SWING_ACTIVE:
    assert np.rad2deg(c.action[3 * leg + 2]) == pytest.approx(30.0 * sign)
    peak = max(peak, c.amplitude[leg])
    events = c.step(1)
  assert events & cpg_lib.swing_event(cpg_lib.EVENT_SWING_END, leg)
  assert peak > 17.0   # heading for sqrt(625) = 25 deg
  assert c.reflex_state == cpg_lib.SWING_IDLE   # RF's reflex untouched
  # Held at the swing's end, the knee still flexed for the carry, then extended.
  assert c.swing_state(leg) == cpg_lib.SWING_LANDING
  hip = c.action[3 * leg + 1]
  c.step(10)
  assert np.rad2deg(c.action[3 * leg + 2]) == pytest.approx(30.0 * sign)
  c.step(20)
  assert c.action[3 * leg + 2] == 0.0 and c.action[3 * leg + 1] == hip
  assert c.place_swing(leg) and c.swing_state(leg) == cpg_lib.SWING_DONE
  assert not c.place_swing(leg)
  c.clear_swing(leg)
  assert c.swing_state(leg) == cpg_lib.SWING_IDLE
  c.step(300)   # the next swing is an ordinary one
  assert np.rad2deg(abs(c.action[3 * leg + 2])) in (0.0, pytest.approx(10.0))


def _swing_end_amplitude(mu, rate, leg=3):
  c = cpg_lib.CPG()
  _run(c, 2.0)
  while c.z[leg] > 0:
    c.step(1)
  c.arm_swing(leg, mu, 1.0, rate=rate)
  while c.swing_state(leg) != cpg_lib.SWING_ACTIVE:
    c.step(1)
  while c.swing_state(leg) == cpg_lib.SWING_ACTIVE:
    c.step(1)
  return c.amplitude[leg]


def test_a_faster_rate_makes_a_short_swing_short_within_the_swing():
  ordinary = _swing_end_amplitude(100.0, 1.0)   # the nominal 10 deg
  slow, fast = _swing_end_amplitude(1.0, 1.0), _swing_end_amplitude(1.0, 20.0)
  # At alpha's own rate the amplitude only partly relaxes within one swing; 20x
  # faster it is near sqrt(1) = 1 deg when the paw lands.
  assert fast < 3.0 < slow < ordinary
  # A long swing's growth is fast already: 20 deg at its end at alpha's own rate.
  assert _swing_end_amplitude(400.0, 1.0) == pytest.approx(20.0, abs=0.5)


def test_modified_swings_are_refused_for_bad_legs_and_values():
  c = cpg_lib.CPG()
  with pytest.raises(ValueError, match="leg index in 0..3"):
    c.arm_swing(4, 400.0, 2.0)
  with pytest.raises(ValueError, match="mu > 0"):
    c.arm_swing(0, -1.0, 2.0)
  with pytest.raises(ValueError, match="carry >= 0"):
    c.arm_swing(0, 400.0, 2.0, carry=float("nan"))


def test_a_state_without_high_swings_loads_with_every_leg_idle():
  c = cpg_lib.CPG()
  c.arm_swing(2, 400.0, 2.0)
  old = {k: v for k, v in c.state_dict().items() if k.startswith("cpg_") and k in (
      "cpg_u", "cpg_z", "cpg_s")}
  c.load_state_dict(old)
  assert c.swing_state(2) == cpg_lib.SWING_IDLE


def test_the_reflex_is_rf_s_swing_modifier():
  c = cpg_lib.CPG()
  c.arm_reflex()
  assert c.swing_state(cpg_lib.RF) == c.reflex_state == cpg_lib.SWING_ARMED
  assert c.swing_states()[cpg_lib.RF] == cpg_lib.SWING_ARMED
  assert cpg_lib.EVENT_REFLEX_START == cpg_lib.swing_event(cpg_lib.EVENT_SWING_START,
                                                           cpg_lib.RF)


def test_a_state_with_the_reflex_in_the_scalar_state_loads_into_rf_s_modifier():
  c = cpg_lib.CPG()
  _to_reflex_end(c)   # RF held at the reflex swing's end
  reference = c.state_dict()
  old = dict(reference)   # the layout saved before the reflex was a swing modifier
  s = reference["cpg_s"]
  old["cpg_s"] = np.array([s[0], s[1], cpg_lib.SWING_LANDING, s[2], s[3], s[4], s[5],
                           reference["cpg_legs"][cpg_lib.NUM_LEGS + cpg_lib.RF]])
  legs = reference["cpg_legs"].copy()
  legs[cpg_lib.RF] = legs[cpg_lib.NUM_LEGS + cpg_lib.RF] = 0.0
  old["cpg_legs"] = legs
  other = cpg_lib.CPG()
  other.load_state_dict(old)
  assert other.reflex_state == cpg_lib.SWING_LANDING
  for key in reference:
    np.testing.assert_array_equal(other.state_dict()[key], reference[key])


def test_a_state_saved_before_the_swing_rate_loads_with_rate_one():
  c = cpg_lib.CPG()
  c.arm_swing(2, 400.0, 2.0, carry=0.01, rate=5.0)
  state = c.state_dict()
  state["cpg_leg_p"] = state["cpg_leg_p"][:3 * cpg_lib.NUM_LEGS]   # the older layout
  other = cpg_lib.CPG()
  other.load_state_dict(state)
  assert other.swing_state(2) == cpg_lib.SWING_ARMED
  np.testing.assert_array_equal(other.state_dict()["cpg_leg_p"][3 * cpg_lib.NUM_LEGS:],
                                np.ones(cpg_lib.NUM_LEGS))


def test_reflex_hold_ends_after_its_maximum():
  c = cpg_lib.CPG(cpg_lib.CPGParams(reflex_hold_max=0.1))
  _to_reflex_end(c)
  events = 0
  for _ in range(99):
    events |= c.step(1)
  assert (c.reflex_state == cpg_lib.SWING_LANDING
          and not events & cpg_lib.EVENT_REFLEX_PLACED)
  events = c.step(2)
  assert events & cpg_lib.EVENT_REFLEX_PLACED and c.reflex_state == cpg_lib.SWING_DONE


@pytest.mark.parametrize("nominal_from", ["reflex", "cue"])
def test_adapted_mu_shapes_the_approach_only(nominal_from):
  c = cpg_lib.CPG(cpg_lib.CPGParams(nominal_mu_from=nominal_from))
  c.set_mu(144.0)
  _run(c, 3.0)
  assert c.amplitude[0] == pytest.approx(12.0, abs=0.2)
  while c.z[cpg_lib.RF] > 0.0:   # arm just after RF's swing onset: a stride to wait
    c.step(1)
  while c.z[cpg_lib.RF] <= 0.0:
    c.step(1)
  c.arm_reflex()
  _run(c, 0.4)
  assert c.reflex_state == cpg_lib.SWING_ARMED
  if nominal_from == "reflex":   # armed, not yet swinging: still the approach
    assert c.amplitude[0] == pytest.approx(12.0, abs=0.2)
  else:   # from the cue the other hips run at the nominal μ
    assert c.amplitude[0] < 10.5
  _run(c, 3.0)   # the reflex swing came: nominal μ (≈ 10 deg; coupling adds ≈ 0.2)
  assert c.reflex_state != cpg_lib.SWING_ARMED and c.amplitude[0] < 10.5
  assert c.mu == 144.0   # the adapted value is kept for the next trial's reset


def test_state_dict_round_trip_gives_identical_actions():
  a, b = cpg_lib.CPG(), cpg_lib.CPG()
  _run(a, 1.3)
  b.load_state_dict(a.state_dict())
  for _ in range(100):
    a.step(8)
    b.step(8)
    np.testing.assert_array_equal(a.action, b.action)
  with pytest.raises(ValueError, match="cpg_u"):
    b.load_state_dict({"cpg_u": np.zeros(3), "cpg_z": np.zeros(4), "cpg_s": a._s})  # pylint: disable=protected-access


def test_bad_params_are_refused():
  with pytest.raises(ValueError, match="alpha"):
    cpg_lib.CPGParams(alpha=-1.0)
  with pytest.raises(ValueError, match="one value per leg"):
    cpg_lib.CPGParams(hip_offsets_deg=(0.0, 0.0))
  with pytest.raises(ValueError, match="nominal_mu_from"):
    cpg_lib.CPGParams(nominal_mu_from="never")
  with pytest.raises(ValueError, match="reflex_hold_max"):
    cpg_lib.CPGParams(reflex_hold_max=-0.1)


def test_swing_states_lists_each_legs_state():
  c = cpg_lib.CPG()
  _run(c, 1.0)
  c.arm_swing(2, 625.0, 3.0)
  assert c.swing_states() == [c.swing_state(leg) for leg in range(4)]
  assert c.swing_states()[2] == cpg_lib.SWING_ARMED


def test_hip_gains_scale_the_hip_command_about_its_offset_only():
  a, b = cpg_lib.CPG(), cpg_lib.CPG()
  for _ in range(300):
    a.step(8)
    b.step(8)
  gains = [1.2, 0.8, 1.0, 1.0]
  b.set_hip_gains(gains)
  a.step(8)
  b.step(8)
  off = np.radians(np.asarray(a.params.hip_offsets_deg))
  np.testing.assert_allclose(b.action[1::3] - off, (a.action[1::3] - off) * gains)
  np.testing.assert_array_equal(b.action[2::3], a.action[2::3])   # knees
  np.testing.assert_array_equal(b.u, a.u)                          # oscillators
  np.testing.assert_allclose(b.hip_angles_deg - a.params.hip_offsets_deg,
                             (a.hip_angles_deg - a.params.hip_offsets_deg) * gains)


def test_side_gains_are_the_left_and_right_hips_gains():
  c = cpg_lib.CPG()
  c.set_side_gains(1.1, 0.9)
  np.testing.assert_array_equal(c.hip_gains, [1.1, 0.9, 1.1, 0.9])   # LF RF LH RH
