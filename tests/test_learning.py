"""The composed learning controller: state handling, records, save/load, δ → W → μ."""

import dm_env
import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.common import records


@pytest.fixture(scope="module")
def env():
  return suite.load("stepover", "walk", task_kwargs={"random": 0})


def _obs(ranges=0.3, fore=0.0, back=0.0, sole=4.0, cue=0.0, gait=None):
  from stepover_suite.common import gaits  # pylint: disable=g-import-not-at-top
  return {"ir_ranges": np.full(10, ranges) if np.isscalar(ranges) else ranges,
          "hip_angles": np.zeros(4), "sole_touch": np.full(4, sole),
          "paw_fore_touch": np.where(np.arange(4) == 1, fore, 0.0),
          "paw_back_touch": np.where(np.arange(4) == 1, back, 0.0),
          "stepover_cue": np.array([cue]),
          "gait": (gait or gaits.GAITS["default"]).as_observation()}


def _ts(obs):
  return dm_env.transition(0.0, obs)


def test_fresh_learner_state(env):
  ctrl = controllers.make("learning", env)
  assert np.all(ctrl.w == 0) and np.all(ctrl.attention.fim.weights == 0)
  assert np.all(ctrl.attention.novelty.g == 1.0)
  assert np.all(ctrl.stm.x == 0) and ctrl.burst.bl == 0.0
  assert ctrl.cpg.mu == 100.0
  assert ctrl.trial_record() == {"delta": 0, "n_detections": 0, "approach_mu": 100.0,
                                 "approach_bl": 0.0}


def test_begin_trial_keeps_learned_state_and_reset_learning_clears_it(env):
  ctrl = controllers.make("learning", env)
  for _ in range(400):
    ctrl.step(_ts(_obs()))
  ctrl.w[:] = 0.05
  ctrl.stm.x[:] = 0.001
  fim, g = ctrl.attention.fim.weights.copy(), ctrl.attention.novelty.g.copy()
  assert np.any(fim != 0)
  ctrl.begin_trial()
  np.testing.assert_array_equal(ctrl.attention.fim.weights, fim)
  np.testing.assert_array_equal(ctrl.attention.novelty.g, g)
  assert np.all(ctrl.w == 0.05)
  assert np.all(ctrl.stm.x == 0) and ctrl.burst.bl == 0 and ctrl.signal.delta == 0
  assert ctrl.cpg.time == 0.0 and ctrl.cpg.reflex_state == cpg_lib.SWING_IDLE
  ctrl.reset_learning()
  assert np.all(ctrl.w == 0) and np.all(ctrl.attention.fim.weights == 0)
  assert np.all(ctrl.attention.novelty.g == 1.0)


def test_detections_then_a_stumble_in_the_air_shorten_the_stride(env):
  ctrl = controllers.make("learning", env)
  for _ in range(int(30.0 / 0.008)):   # learn flat "ground": constant readings
    ctrl.step(_ts(_obs()))
  ctrl.begin_trial()
  for _ in range(int(2.0 / 0.008)):
    ctrl.step(_ts(_obs()))
  dip = np.full(10, 0.3)
  dip[7:] -= 0.02   # the far beams see a 2 cm shortening for a stride
  for _ in range(150):
    ctrl.step(_ts(_obs(ranges=dip)))
  assert ctrl.trial_record()["n_detections"] > 0
  active = ctrl.stm.x > ctrl.params.trace_eps
  assert active.any() and not active[:7].any()
  # Cue; wait for the reflex swing. The paw is still standing (sole loaded) when the
  # swing begins: that is not a contact in the air.
  while ctrl.cpg.reflex_state != cpg_lib.SWING_ACTIVE:
    ctrl.step(_ts(_obs(cue=1.0)))
  ctrl.step(_ts(_obs(cue=1.0)))
  assert ctrl.signal.delta == 0
  ctrl.step(_ts(_obs(cue=1.0, sole=0.0)))   # lift-off
  ctrl.step(_ts(_obs(cue=1.0, sole=0.0, fore=0.5)))   # stumble in the air
  assert ctrl.signal.delta == -1
  assert np.all(ctrl.w[active] < 0) and np.all(ctrl.w[~active] == 0)
  cols = np.abs(ctrl.w).sum(axis=0)
  assert np.all(cols <= 1.0 + 1e-12)   # the default column cap
  # Only one signal per trial.
  ctrl.step(_ts(_obs(back=1.0)))
  assert ctrl.trial_record()["delta"] == -1
  # Next trial: the same detections now drive bl < 0 and μ below nominal, within range.
  ctrl.begin_trial()
  for _ in range(int(2.0 / 0.008)):
    ctrl.step(_ts(_obs()))
  mus = []
  for _ in range(150):
    ctrl.step(_ts(_obs(ranges=dip)))
    mus.append(ctrl.cpg.mu)
  lo, hi = ctrl.params.mu_range
  assert min(mus) < 100.0 and all(lo <= m <= hi for m in mus)
  assert ctrl.trial_record()["approach_bl"] < 0


def test_mu_is_400_on_rf_during_the_reflex_and_adapted_elsewhere(env):
  ctrl = controllers.make("learning", env)
  while ctrl.cpg.reflex_state != cpg_lib.SWING_ACTIVE:
    ctrl.step(_ts(_obs(cue=1.0)))
  peak = 0.0
  while ctrl.cpg.reflex_state == cpg_lib.SWING_ACTIVE:
    ctrl.step(_ts(_obs()))
    peak = max(peak, ctrl.cpg.amplitude[cpg_lib.RF])
    lo, hi = ctrl.params.mu_range
    assert lo <= ctrl.cpg.mu <= hi   # the adapted μ (other legs) stays in range
  assert peak > 16.0   # RF heads for sqrt(400) = 20 deg


def test_records_and_traces(env):
  ctrl = controllers.make("learning", env, trace=True)
  for _ in range(int(4.0 / 0.008)):
    ctrl.step(_ts(_obs()))
  rows = ctrl.stride_records()
  assert len(rows) >= 3
  assert set(rows[0]) == {"stride", "mu", "bl", "n_detections", "delta"}
  traces = ctrl.trace_records()
  assert len(traces) == len(rows)
  assert traces[-1]["r"].shape == (10, 16) and not np.any(np.isnan(traces[-1]["d"]))
  assert ctrl.activation_pattern().shape == (10, 16)
  with pytest.raises(ValueError, match="trace=True"):
    controllers.make("learning", env).trace_records()
  cell, trace = records.cell_trace(traces, cell=(9, 11))
  assert cell == (9, 11) and len(trace) == len(traces)
  assert trace[-1]["r"] == traces[-1]["r"][8, 10]
  assert set(trace[0]) >= {"r", "h", "d", "o", "g", "x", "w", "bl", "mu", "delta"}
  with pytest.raises(ValueError, match="outside"):
    records.cell_trace(traces, cell=(11, 1))


def _stumble(ctrl):
  """One δ = −1 from a touch in the air, on the traces the learner holds."""
  ctrl.signal.reset()
  ctrl._lifted = True   # pylint: disable=protected-access
  before = ctrl.w.copy()
  ctrl._observe_touch(_obs(sole=4.0), cpg_lib.SWING_ACTIVE)   # pylint: disable=protected-access
  assert ctrl.signal.delta == -1
  return float((ctrl.w - before).sum())


def test_an_annealed_step_shrinks_with_the_signals_learned_and_restarts_fresh(env):
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  prm = params_lib.LearningParams(alpha_half=2.0)
  ctrl = controllers.make("learning", env, params=prm)
  x = 2 * prm.trace_eps   # one active cell's trace
  for fresh in (False, True):
    if fresh:
      ctrl.reset_learning()
    ctrl.begin_trial()
    w = 0.0
    for n in range(3):   # Eq. 7 with the n-th signal's α_STM / (1 + n / alpha_half)
      ctrl.stm.x[:] = 0.0
      ctrl.stm.x[3, 5] = x
      expected = -x * (abs(w) + prm.c) * prm.alpha_stm / (1 + n / prm.alpha_half)
      assert _stumble(ctrl) == pytest.approx(expected, rel=1e-9)
      w += expected
    assert int(ctrl.state_dict()["signals_learned"]) == 3
  # The paper's constant step: every signal's α_STM is alpha_stm.
  plain = controllers.make("learning", env)
  plain.begin_trial()
  plain.stm.x[3, 5] = x
  _stumble(plain)
  plain.stm.x[:] = 0.0
  plain.stm.x[3, 5] = x
  w1 = -x * prm.c * prm.alpha_stm
  assert _stumble(plain) == pytest.approx(-x * (abs(w1) + prm.c) * prm.alpha_stm,
                                          rel=1e-9)


def test_a_two_stage_step_drops_after_the_set_number_of_signals(env):
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  prm = params_lib.LearningParams(alpha_drop_after=2, alpha_drop=0.25)
  ctrl = controllers.make("learning", env, params=prm)
  x = 2 * prm.trace_eps
  ctrl.begin_trial()
  w = 0.0
  for n in range(4):   # signals 0 and 1 with α_STM, 2 and 3 with α_STM × alpha_drop
    ctrl.stm.x[:] = 0.0
    ctrl.stm.x[3, 5] = x
    step = prm.alpha_stm * (prm.alpha_drop if n >= prm.alpha_drop_after else 1.0)
    expected = -x * (abs(w) + prm.c) * step
    assert _stumble(ctrl) == pytest.approx(expected, rel=1e-9)
    w += expected
  with pytest.raises(ValueError, match="alpha_drop_after must be an integer"):
    params_lib.LearningParams(alpha_drop_after=2.5)


def test_a_rearm_scales_the_step_until_the_trial_ends_and_the_state_keeps_it(env):
  ctrl = controllers.make("learning", env)
  prm = ctrl.params
  x = 2 * prm.trace_eps
  ctrl.begin_trial()
  ctrl.rearm_reflex(alpha_scale=0.25)
  ctrl.stm.x[:] = 0.0
  ctrl.stm.x[3, 5] = x
  assert _stumble(ctrl) == pytest.approx(-x * prm.c * prm.alpha_stm * 0.25, rel=1e-9)
  assert float(ctrl.state_dict()["alpha_scale"]) == 0.25
  other = controllers.make("learning", env)
  other.load_state_dict(ctrl.state_dict())
  assert float(other.state_dict()["alpha_scale"]) == 0.25
  old = {k: v for k, v in ctrl.state_dict().items() if k != "alpha_scale"}
  other.load_state_dict(old)   # a state saved before the option: the constant step
  assert float(other.state_dict()["alpha_scale"]) == 1.0
  ctrl.begin_trial()   # the next trial starts with α_STM
  ctrl.stm.x[:] = 0.0
  ctrl.stm.x[3, 5] = x
  w = float(ctrl.w[3, 5])
  assert _stumble(ctrl) == pytest.approx(-x * (abs(w) + prm.c) * prm.alpha_stm,
                                         rel=1e-9)


def test_save_then_load_gives_identical_actions(env, tmp_path):
  a = controllers.make("learning", env)
  rng = np.random.default_rng(0)
  stream = [_obs(ranges=0.3 + rng.normal(0, 0.003, 10)) for _ in range(900)]
  for obs in stream[:500]:
    a.step(_ts(obs))
  path = str(tmp_path / "learner.npz")
  a.save(path)
  b = controllers.make("learning", env)
  b.load(path)
  for obs in stream[500:]:
    np.testing.assert_array_equal(a.step(_ts(obs)), b.step(_ts(obs)))
  np.testing.assert_array_equal(a.attention.fim.weights, b.attention.fim.weights)


def test_bad_saved_files_give_clear_errors(env, tmp_path):
  ctrl = controllers.make("learning", env)
  with pytest.raises(FileNotFoundError, match="No saved learner"):
    ctrl.load(str(tmp_path / "missing.npz"))
  corrupt = tmp_path / "corrupt.npz"
  corrupt.write_bytes(b"not a zip file at all")
  with pytest.raises(ValueError, match="not an .npz archive") as error:
    ctrl.load(str(corrupt))
  assert "pickle" not in str(error.value)   # numpy's guess for a non-archive
  good = str(tmp_path / "good.npz")
  ctrl.save(good)
  with np.load(good) as data:
    state = {k: data[k] for k in data.files}
  state["w"] = np.zeros((10, 8))
  np.savez(tmp_path / "shape.npz", **state)
  with pytest.raises(ValueError, match="'w' has shape"):
    ctrl.load(str(tmp_path / "shape.npz"))
  del state["w"]
  np.savez(tmp_path / "partial.npz", **state)
  with pytest.raises(ValueError, match="missing \\['w'\\]"):
    ctrl.load(str(tmp_path / "partial.npz"))
  other = controllers.make("learning", env,
                           params=controllers.LearningParams(gain_a=200.0))
  with pytest.raises(ValueError, match="gain_a"):
    other.load(good)


@pytest.mark.parametrize("gate", [True, False])
def test_readings_of_the_reflex_teach_nothing_when_gated(env, gate):
  """From the reflex swing on, the FIM, g, traces and activation pattern stay put."""
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  ctrl = controllers.make("learning", env,
                          params=params_lib.LearningParams(gate_reflex=gate,
                                                           start_strides=0))
  for _ in range(int(30.0 / 0.008)):   # flat "ground"
    ctrl.step(_ts(_obs()))
  ctrl.begin_trial()
  while ctrl.cpg.reflex_state != cpg_lib.SWING_ACTIVE:
    ctrl.step(_ts(_obs(cue=1.0)))
  fim, g = ctrl.attention.fim.weights.copy(), ctrl.attention.novelty.g.copy()
  x_before = ctrl.stm.x.copy()
  dip = np.full(10, 0.3) - 0.03   # the trunk pitches: every beam reads 3 cm short
  while ctrl.cpg.reflex_state == cpg_lib.SWING_ACTIVE:
    ctrl.step(_ts(_obs(ranges=dip, cue=1.0, sole=0.0)))
  n = ctrl.trial_record()["n_detections"]
  if gate:
    np.testing.assert_array_equal(ctrl.attention.fim.weights, fim)
    np.testing.assert_array_equal(ctrl.attention.novelty.g, g)
    assert n == 0 and not np.any(ctrl.activation_pattern())
    assert np.all(ctrl.stm.x <= x_before)   # traces only decay
  else:
    assert not np.array_equal(ctrl.attention.fim.weights, fim)
    assert n > 0 and np.any(ctrl.stm.x > x_before)


def test_the_start_from_rest_detects_nothing_but_the_fim_learns_it(env):
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  ctrl = controllers.make("learning", env, params=params_lib.LearningParams(
      start_strides=1))
  fim = ctrl.attention.fim.weights.copy()
  while ctrl.cpg.stride < 1:   # a fresh FIM: every cell of stride 0 is novel
    ctrl.step(_ts(_obs(ranges=0.3)))
  assert ctrl.trial_record()["n_detections"] == 0
  assert not np.array_equal(ctrl.attention.fim.weights, fim)
  while ctrl.cpg.stride < 2:
    ctrl.step(_ts(_obs(ranges=0.3)))
  assert ctrl.trial_record()["n_detections"] > 0   # stride 1 detects again


def test_after_a_quiet_rearm_the_next_strides_detect_nothing_but_the_fim_learns(env):
  ctrl = controllers.make("learning", env)
  while ctrl.cpg.stride < 2:   # past the start from rest
    ctrl.step(_ts(_obs(ranges=0.2)))
  ctrl.rearm_reflex(quiet_strides=2)
  before = ctrl.trial_record()["n_detections"]
  fim = ctrl.attention.fim.weights.copy()
  while ctrl.cpg.stride < 4:   # two strides of novel readings
    ctrl.step(_ts(_obs(ranges=0.3)))
  assert ctrl.trial_record()["n_detections"] == before
  assert not np.array_equal(ctrl.attention.fim.weights, fim)
  while ctrl.cpg.stride < 5:
    ctrl.step(_ts(_obs(ranges=0.4)))
  assert ctrl.trial_record()["n_detections"] > before   # then it detects again


def test_the_oracle_detector_needs_the_oracle_observation(env):
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  with pytest.raises(ValueError, match="oracle=True"):
    controllers.make("learning", env, params=params_lib.LearningParams(detector="oracle"))


@pytest.mark.parametrize("raised_landing, delta", [(None, 1), (0.0, 0)])
def test_a_paw_set_down_on_the_bar_s_top_teaches_lengthen(raised_landing, delta):
  # A gap of 7.9 cm at the reflex (no noise): the RF paw comes down with its sole edge
  # on the bar's top, touching neither face.
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  from stepover_suite.tasks import schedules  # pylint: disable=g-import-not-at-top
  env = suite.stepover_environment((schedules.Trial(0.0, schedules.PAPER_HEIGHT),),
                                   random=0, base_distance=0.524, noise=False,
                                   start_jitter=0.0)
  params = params_lib.LearningParams() if raised_landing is None else (
      params_lib.LearningParams(raised_landing=raised_landing))
  ctrl = controllers.make("learning", env, params=params)
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  record = env.task.trial_record()
  assert (record["outcome"], record["contact"]) == ("collision", "sole")
  assert ctrl.trial_record()["delta"] == delta


def test_a_rearmed_reflex_starts_from_a_paw_on_the_ground_without_a_signal(env):
  # A course's next bar: the last reflex swing left the paw "lifted"; once re-armed,
  # the next reflex swing's first steps, the paw still loaded, raise no δ.
  ctrl = controllers.make("learning", env)
  ctrl.begin_trial()
  ctrl._lifted = ctrl._landing_checked = True   # pylint: disable=protected-access
  ctrl._since_placed = 3.0                      # pylint: disable=protected-access
  ctrl.rearm_reflex()
  assert ctrl.cpg.reflex_state == cpg_lib.SWING_IDLE and ctrl.signal.delta == 0
  ctrl._observe_touch(_obs(sole=4.0), cpg_lib.SWING_ACTIVE)   # pylint: disable=protected-access
  assert ctrl.signal.delta == 0
  # Without the re-arm's fresh touch state, that loaded paw would read as a stumble.
  ctrl._lifted = True   # pylint: disable=protected-access
  ctrl._observe_touch(_obs(sole=4.0), cpg_lib.SWING_ACTIVE)   # pylint: disable=protected-access
  assert ctrl.signal.delta == -1


def test_the_forward_model_s_posture_inputs_read_the_trunk_over_its_paws():
  from stepover_suite.controllers import params as params_lib  # pylint: disable=g-import-not-at-top
  walk = suite.load("stepover", "walk", task_kwargs={"random": 0})
  ctrl = controllers.make("learning", walk,
                          params=params_lib.LearningParams(fim_posture=True))
  assert ctrl.attention.fim.weights.shape[-1] == 11   # 8 + height, pitch, bias
  ts = walk.reset()
  ctrl.begin_trial()
  postures = []
  for _ in range(300):
    ts = walk.step(ctrl.step(ts))
    postures.append(ctrl._posture_now)  # pylint: disable=protected-access
  height, pitch = np.array(postures[50:]).T
  # On flat ground the hips stand about 15.4 cm over the soles.
  assert np.median(height) == pytest.approx(0.154, abs=0.004)
  assert abs(np.median(pitch)) < 0.02   # level on flat ground
