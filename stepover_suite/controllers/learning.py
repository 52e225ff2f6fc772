"""The paper's learning controller: CPG + attention + adaptation, as a stateful policy.

Per control step (8 ms): the readings are added to the current stride phase; the CPG is
integrated; the step-over reflex is armed on `stepover_cue`; RF's touches feed the
learning signal δ, which updates W once per trial. When a phase ends, its column goes
through the attention layers (raw means, FIM, novelty), then the adaptation layers
(STM, bl, μ), and the new μ is handed to the CPG.

State: the learned state (FIM weights, g, W) persists across trials until
`reset_learning()`; the per-trial state (CPG phase and pose, traces, bl, reflex, δ)
resets in `begin_trial()`. `save(path)` / `load(path)` write and read all of it as
`.npz` (no pickle).
"""

import dataclasses
import json
import math
import os
import zipfile

import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.common import constants as names
from stepover_suite.common import records
from stepover_suite.controllers import adaptation
from stepover_suite.controllers import attention
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import params as params_lib
from stepover_suite.controllers import policy

REQUIRED_OBSERVATIONS = policy.REQUIRED_OBSERVATIONS + (
    names.OBS_IR_RANGES, names.OBS_HIP_ANGLES,
    names.OBS_PAW_FORE_TOUCH, names.OBS_PAW_BACK_TOUCH)
_FORMAT_VERSION = 3   # 2: the CPG state gained the reflex hold timer; 3: reflex gating
_RF = names.RIGHT_FORE_INDEX
_LF = names.LEFT_FORE_INDEX
_HIP_SPAN = float(body_schema.HIP_X[0] - body_schema.HIP_X[2])   # m: fore to hind hips
# State keys newer than the format version: a state without them loads with zeros.
_OPTIONAL_KEYS = ("oracle_sum", "oracle_count", "cpg_legs", "cpg_leg_p", "quiet_until",
                  "signals_learned")
_STEPPING_OVER = (cpg_lib.SWING_ACTIVE, cpg_lib.SWING_LANDING, cpg_lib.SWING_DONE)


class LearningPolicy(policy.CPGPolicy):
  """The CPG policy plus the attention and adaptation mechanisms."""

  def __init__(self, observation_spec, action_spec, control_timestep, params=None,
               cpg_params=None, trace=False):
    """Builds a fresh learner (W = 0, g = 1, FIM weights 0, traces 0, bl = 0).

    Args:
      observation_spec, action_spec, control_timestep: the environment's specs.
      params: `LearningParams` (default: the suite's calibrated values).
      cpg_params: `CPGParams` of the locomotion.
      trace: record per-stride traces of every cell for the paper's Figs. 6-7.
    """
    self.params = params or params_lib.LearningParams()
    self._oracle = self.params.detector == params_lib.Detector.ORACLE
    self._fim_posture = self.params.fim_posture
    self._posture_now = (0.0, 0.0)   # the trunk's (height m, pitch rad), last known
    if self._oracle and names.OBS_ORACLE_BAR not in observation_spec:
      raise ValueError(f"detector='oracle' needs the {names.OBS_ORACLE_BAR!r} "
                       "observation: make the task with oracle=True.")
    policy.check_specs(observation_spec, action_spec, REQUIRED_OBSERVATIONS)
    n_s = observation_spec[names.OBS_IR_RANGES].shape[0]
    if n_s != self.params.n_sensors:
      raise ValueError(f"The environment has {n_s} IR sensors, the params "
                       f"{self.params.n_sensors}.")
    self._dt = float(control_timestep)
    self.attention = attention.Attention(self.params)
    self.stm = adaptation.ShortTermMemory(self.params.n_sensors, self.params.n_phases,
                                          hold=self.params.hold_detections,
                                          clock=self.params.trace_clock)
    self.w = np.zeros((self.params.n_sensors, self.params.n_phases))
    self.burst = adaptation.BurstLength(self.params)
    self.signal = adaptation.LearningSignal(self.params)
    self._trace = bool(trace)
    self._oracle_sum = np.zeros(self.params.n_sensors)
    self._oracle_count = 0
    self._signals_learned = 0
    super().__init__(observation_spec, action_spec, control_timestep, cpg_params)
    if self.cpg.params.n_phases != self.params.n_phases:
      raise ValueError("CPGParams.n_phases and LearningParams.n_phases differ.")

  # -- Episodes --------------------------------------------------------------------

  def reset_learning(self):
    """A fresh learner: W = 0, g = 1, FIM weights 0; then a fresh trial."""
    self.attention.reset_learning()
    self.w[:] = 0.0
    self._signals_learned = 0   # δ ≠ 0 learned from since the fresh learner
    self.begin_trial()

  def begin_trial(self):
    """Resets the per-trial state (CPG, traces, bl, reflex, δ); keeps FIM, g, W."""
    super().begin_trial()
    self.attention.begin_trial()
    self._oracle_sum[:] = 0.0
    self._oracle_count = 0
    self._alpha_scale = 1.0   # α_STM's factor in this approach (`rearm_reflex`)
    self.stm.reset()
    self.burst.reset()
    self.signal.reset()
    self.cpg.set_mu(self.burst.mu)
    self._phase = self.cpg.phase
    self._stride = self.cpg.stride
    self._since_placed = 0.0
    self._lifted = False
    self._landing_checked = False
    self._phase_stepping_over = False
    self._quiet_until = 0   # no detections before this stride (`rearm_reflex`)
    self._n_detections = 0
    self._activation = np.zeros((self.params.n_sensors, self.params.n_phases), int)
    self._approach = False
    self._approach_sum = [0.0, 0.0, 0.0]   # phases, Σμ, Σbl (floats: per phase)
    self._stride_rows = []
    self._stride_acc = [0.0, 0.0, 0.0, 0.0]   # phases, Σμ, Σbl, detections
    self._trace_rows = []
    self._trace_stride = self._new_trace_stride() if self._trace else None

  def rearm_reflex(self, quiet_strides=0, alpha_scale=1.0):
    """The next bar's approach (a course): RF's reflex idle, no δ, and the reflex's
    touch state (lifted, landing checked, time since placed) fresh, as at a trial's
    start; the traces, bl and μ go on. For `quiet_strides` strides from now on the
    layers learn but detect nothing, as in the start from rest; until the trial ends
    W learns with α_STM × `alpha_scale`."""
    self._alpha_scale = float(alpha_scale)
    self.cpg.clear_reflex()
    self.signal.reset()
    self._since_placed = 0.0
    self._lifted = False
    self._landing_checked = False
    self._quiet_until = self._stride + int(quiet_strides)

  # -- Per step ----------------------------------------------------------------------

  def step(self, timestep):
    """The 12 joint targets (rad) for the next control step."""
    obs = timestep.observation
    self._follow_gait(obs)
    self._reflex_inputs(obs)
    state = self.cpg.reflex_state
    if state in _STEPPING_OVER:   # this sample's phase state
      self._phase_stepping_over = True
    self.attention.add_sample(obs[names.OBS_IR_RANGES], obs[names.OBS_HIP_ANGLES],
                              obs[names.OBS_SOLE_TOUCH],
                              self._posture(obs) if self._fim_posture else None)
    if self._oracle:
      self._oracle_sum += obs[names.OBS_ORACLE_BAR]
      self._oracle_count += 1
    if state != cpg_lib.SWING_IDLE and state != cpg_lib.SWING_ARMED:
      self._observe_touch(obs, state)   # before the reflex swing no touch means δ
    events = self.cpg.step(self._substeps)
    self.last_events = events
    if events & cpg_lib.EVENT_REFLEX_START:
      self._approach = False
    if events & cpg_lib.EVENT_REFLEX_END:
      self._since_placed = 0.0
    phase, stride = self.cpg.phase_and_stride()
    if phase != self._phase or stride != self._stride:
      self._end_phase(self._phase)
      if stride != self._stride:
        self._end_stride()
      self._phase, self._stride = phase, stride
    return self._action.copy()

  def _observe_touch(self, obs, state):
    # After the split (the end of the reflex swing): held for landing, or placed.
    placed = state in (cpg_lib.SWING_LANDING, cpg_lib.SWING_DONE)
    if placed:
      self._since_placed += self._dt
    sole = obs[names.OBS_SOLE_TOUCH][_RF]
    fore, back = obs[names.OBS_PAW_FORE_TOUCH][_RF], obs[names.OBS_PAW_BACK_TOUCH][_RF]
    # In the air: from the paw's lift-off (its touches all read 0 after the reflex
    # swing began) to the end of the swing.
    if state == cpg_lib.SWING_ACTIVE and not self._lifted:
      th = self.params.touch_threshold
      self._lifted = sole <= th and fore <= th and back <= th
    raised = False
    if placed and not self._landing_checked and sole > self.params.touch_threshold:
      self._landing_checked = True
      raised = self._landed_raised(obs)
    delta = self.signal.observe(
        sole, fore, back, in_air=state == cpg_lib.SWING_ACTIVE and self._lifted,
        placed=placed, time_since_placed=self._since_placed, raised=raised)
    if delta:
      adaptation.update_weights(self.w, self.stm.x, delta, self.params,
                                self._signals_learned, self._alpha_scale)
      self._signals_learned += 1

  def _posture(self, obs):
    """(height m, pitch rad) of the trunk over its loaded paws, from the hip readings
    and the knee commands in force; the last value while no fore or no hind paw
    is loaded."""
    loaded = obs[names.OBS_SOLE_TOUCH] > self.params.touch_threshold
    hips, knees = obs[names.OBS_HIP_ANGLES], self._action
    z = [body_schema.sole_z(hips[k], knees[3 * k + 2], k) if loaded[k] else None
         for k in range(4)]
    fore = [v for v in z[:2] if v is not None]
    hind = [v for v in z[2:] if v is not None]
    if fore and hind:
      zf, zh = sum(fore) / len(fore), sum(hind) / len(hind)
      # Sole below the hip: z < 0; the trunk pitched nose-down raises the hind soles.
      self._posture_now = (-(zf + zh) / 2, math.atan2(zf - zh, _HIP_SPAN))
    return self._posture_now

  def _landed_raised(self, obs):
    """Whether the RF paw, placed now, stands `raised_landing` higher than the standing
    LF paw (from the hip readings and the knee commands in force; False if LF is in the
    air or the rule is off)."""
    limit = self.params.raised_landing
    if limit <= 0.0 or obs[names.OBS_SOLE_TOUCH][_LF] <= self.params.touch_threshold:
      return False
    hips, knees = obs[names.OBS_HIP_ANGLES], self._action
    rise = (body_schema.sole_z(hips[_RF], knees[3 * _RF + 2], _RF)
            - body_schema.sole_z(hips[_LF], knees[3 * _LF + 2], _LF))
    return rise > limit

  def _end_phase(self, j):
    dt = self.attention.averager.count * self._dt
    # Stepping over, not walking (`gate_reflex`): nothing learns, nothing detects.
    # The start from rest (`start_strides`): the layers learn, nothing detects.
    # (docs/decisions.md: "The reflex teaches nothing", "The start from rest ...")
    gated = self._phase_stepping_over and self.params.gate_reflex
    silent = (gated or self._stride < self.params.start_strides
              or self._stride < self._quiet_until)
    self._phase_stepping_over = False
    result = self.attention.end_phase(j, learn=not gated)
    if result is None:
      return
    r, h, d, o = result
    if self._oracle:   # the bar's exact shortening, signed like d
      o = -self._oracle_sum / max(self._oracle_count, 1)
      self._oracle_sum[:] = 0.0
      self._oracle_count = 0
    if silent:
      o = np.zeros_like(o)
    n_fired = int(np.count_nonzero(o))
    if n_fired:
      self._n_detections += n_fired
      self._activation[:, j] += o != 0.0
      if self.cpg.reflex_state in (cpg_lib.SWING_IDLE, cpg_lib.SWING_ARMED):
        self._approach = True
    self.stm.update(j, o, dt)
    bl = self.burst.update(self.w[:, j], o, dt)
    mu = self.burst.mu
    self.cpg.set_mu(mu)
    if self._approach:
      a = self._approach_sum
      a[0] += 1.0
      a[1] += mu
      a[2] += bl
    acc = self._stride_acc
    acc[0] += 1.0
    acc[1] += mu
    acc[2] += bl
    acc[3] += n_fired
    if self._trace:
      t = self._trace_stride
      for key, value in (("r", r), ("h", h), ("d", d), ("o", o)):
        t[key][:, j] = value
      t["g"][:, j] = self.attention.novelty.g[:, j]

  def _end_stride(self):
    n, mu, bl, det = self._stride_acc
    row = {"stride": self._stride,
           "mu": mu / n if n else float(self.cpg.mu),
           "bl": bl / n if n else 0.0,
           "n_detections": int(det),
           "delta": int(self.signal.delta)}
    self._stride_rows.append(row)
    self._stride_acc = [0.0, 0.0, 0.0, 0.0]
    if self._trace:
      t = self._trace_stride
      t.update(stride=self._stride, x=self.stm.x.copy(), w=self.w.copy(),
               bl=self.burst.bl, mu=float(self.cpg.mu), delta=int(self.signal.delta),
               reflex_state=self.cpg.reflex_state)
      self._trace_rows.append(t)
      self._trace_stride = self._new_trace_stride()

  def _new_trace_stride(self):
    shape = (self.params.n_sensors, self.params.n_phases)
    return {k: np.full(shape, np.nan) for k in ("r", "h", "d", "o", "g")}

  # -- Records -----------------------------------------------------------------------

  def trial_record(self):
    """The controller's record of the trial (`records.ControllerRecord` as a row)."""
    n, mu, bl = self._approach_sum
    return records.ControllerRecord(
        delta=self.signal.delta, n_detections=self._n_detections,
        approach_mu=mu / n if n else self.burst.params.a_k ** 2,
        approach_bl=bl / n if n else 0.0).as_row()

  def stride_records(self):
    """One row per completed stride: stride, mu (deg²), bl, n_detections, delta."""
    return [dict(r) for r in self._stride_rows]

  def activation_pattern(self):
    """(n_s, n_p) count of detections per cell in this trial (Figs. 7, 9)."""
    return self._activation.copy()

  def trace_records(self):
    """Per completed stride of this trial: r, h, d, o, g (n_s × n_p, at each cell's
    update; NaN where not updated), x and w at the stride's end, bl, mu, delta."""
    if not self._trace:
      raise ValueError("Tracing is off: make the controller with trace=True.")
    return [dict(t) for t in self._trace_rows]

  # -- Saving ------------------------------------------------------------------------

  def state_dict(self):
    state = {"format_version": np.array(_FORMAT_VERSION),
             "params_json": np.array(json.dumps(dataclasses.asdict(self.params),
                                                sort_keys=True)),
             "w": self.w.copy(),
             "bl": np.array(self.burst.bl), "s": np.array(self.burst.s),
             "delta": np.array(self.signal.delta),
             "since_placed": np.array(self._since_placed),
             "phase_stepping_over": np.array(self._phase_stepping_over),
             "phase_stride": np.array([self._phase, self._stride]),
             "quiet_until": np.array(self._quiet_until),
             "signals_learned": np.array(self._signals_learned),
             "alpha_scale": np.array(self._alpha_scale),
             "oracle_sum": self._oracle_sum.copy(),
             "oracle_count": np.array(self._oracle_count)}
    state.update(self.attention.state_dict())
    state.update(self.stm.state_dict())
    state.update(self.cpg.state_dict())
    return state

  def save(self, path):
    """Writes the whole controller state to `path` (.npz, no pickle)."""
    np.savez(path, **self.state_dict())

  def load(self, path):
    """Restores a state written by `save`.

    Raises:
      FileNotFoundError: no file at `path`.
      ValueError: the file is not a learner state, is corrupt, or was saved with other
        parameters or shapes.
    """
    self.load_state_dict(read_state(path), path)

  def load_state_dict(self, state, path="state"):
    """Restores `state_dict()` (its keys of a larger state too); `path` names the
    source in errors (as `load`'s)."""
    state = dict(state)
    expected = self.state_dict()
    for key in _OPTIONAL_KEYS:   # absent from states saved before they existed
      state.setdefault(key, np.zeros_like(expected[key]))
    state.setdefault("alpha_scale", np.array(1.0))   # likewise, the constant step
    missing = sorted(set(expected) - set(state))
    if missing:
      raise ValueError(f"{path!r} is not a learner state: missing {missing}.")
    if int(state["format_version"]) != _FORMAT_VERSION:
      raise ValueError(f"{path!r} has format version {int(state['format_version'])}, "
                       f"expected {_FORMAT_VERSION}.")
    differ = params_lib.differing_fields(json.loads(str(state["params_json"])),
                                         self.params)
    if differ:
      raise ValueError(f"{path!r} was saved with other LearningParams: {differ}.")
    for key, value in expected.items():
      if key in ("params_json",):
        continue
      got = np.asarray(state[key])
      if got.shape != value.shape:
        raise ValueError(f"{path!r}: {key!r} has shape {got.shape}, expected "
                         f"{value.shape}.")
      if got.dtype.kind == "f" and not np.all(np.isfinite(got)):
        raise ValueError(f"{path!r}: {key!r} holds non-finite values.")
    self.w[:] = state["w"]
    self.burst.bl, self.burst.s = float(state["bl"]), float(state["s"])
    self.signal.delta = int(state["delta"])
    self._since_placed = float(state["since_placed"])
    self._phase_stepping_over = bool(state["phase_stepping_over"])
    self._phase, self._stride = (int(v) for v in state["phase_stride"])
    self._quiet_until = int(state["quiet_until"])
    self._signals_learned = int(state["signals_learned"])
    self._alpha_scale = float(state["alpha_scale"])
    self._oracle_sum[:] = state["oracle_sum"]
    self._oracle_count = int(state["oracle_count"])
    self.attention.load_state_dict(state)
    self.stm.load_state_dict(state)
    self.cpg.load_state_dict(state)


def read_state(path):
  """The arrays of a controller state saved as `.npz` at `path`, by name.

  Raises:
    FileNotFoundError: no file at `path`.
    ValueError: not a readable `.npz` archive.
  """
  if not os.path.exists(path):
    raise FileNotFoundError(f"No saved learner state at {path!r}.")
  if not zipfile.is_zipfile(path):
    raise ValueError(f"{path!r} is not a learner state: not an .npz archive (a state "
                     "is written by a controller's save).")
  try:
    with np.load(path, allow_pickle=False) as data:
      return {k: data[k] for k in data.files}
  except (OSError, ValueError, zipfile.BadZipFile, EOFError) as e:
    raise ValueError(f"{path!r} is not a readable .npz learner state: {e}") from e

