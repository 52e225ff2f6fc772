"""The four-leg controller: the CPG, the paper's learner for the leading right fore
leg, and the trailing legs' memory and planner (docs/model.md, "Four legs").

`CrossingPolicy` composes three parts that share one CPG:
- `lead`, a `learning.LearningPolicy`: the right fore leg approaches and steps over as
  in the paper (the cue arms its reflex; the learned approach sets the gap);
- `trailing`, a `trailing.TrailingLegs`: when RF's reflex swing begins the bar enters
  its memory, and from then on each trailing leg plans its steps and its high swing
  over the remembered bar;
- `heading`, a `heading.Heading`: the yaw from the gyro, and the hips' swing gains
  that keep the robot facing the corridor (`CrossingParams.steer_gain`; 0: off).

While the `pause` observation is 1 the controller stands: the CPG and the learner are
not stepped and the last joint targets are held; the odometry goes on. With several
bars (`course`) the reflex is re-armed for the next bar once the cue falls (with
`CrossingParams.rearm_when_across`, once the trailing legs have crossed too: the
learner stays gated until then), and the learner's δ is reset: one δ per bar.

Each control step the parts' sensing (the trailing legs' odometry and sightings, the
heading) and the hips' gains are one compiled call (`_sense_and_steer`) over the
parts' own state arrays.

State: `state_dict()` is the three parts' (each under its own keys), the re-arming
flags and the set-aside W of `CrossingParams.rearm_weights`; `save`/`load` write and
read it as `.npz`.
"""

import functools
import math

import numba
import numpy as np

from stepover_suite.common import constants as names
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import heading as heading_lib
from stepover_suite.controllers import learning
from stepover_suite.controllers import params as params_lib
from stepover_suite.controllers import trailing as trailing_lib

REQUIRED_OBSERVATIONS = learning.REQUIRED_OBSERVATIONS + (
    names.OBS_PAUSE, names.OBS_KNEE_ANGLES, names.OBS_GYRO)
_PAUSE, _CUE, _GYRO = names.OBS_PAUSE, names.OBS_STEPOVER_CUE, names.OBS_GYRO
_HIPS, _KNEES, _SOLE, _IR = (names.OBS_HIP_ANGLES, names.OBS_KNEE_ANGLES,
                             names.OBS_SOLE_TOUCH, names.OBS_IR_RANGES)
_IDLE, _RF = cpg_lib.SWING_IDLE, cpg_lib.RF


@numba.njit(cache=True)
def _sense_and_steer(odometry, sightings, clock, heading, swing_states, hip_gains,
                     hips, knees, sole, ranges, gyro, pause, crossing):
  """The step's sensing and steering on the parts' arrays: the heading
  (`heading.steer`, no steering while RF's reflex is armed or under way or
  `crossing`), the trailing legs' sensing (`trailing.sense_step` with that ψ, moving
  unless `pause[0]` > 0.5) and, if they changed, the hips' gains
  (`cpg.write_side_gains`). Returns whether the robot walks."""
  moving = not pause[0] > 0.5
  c = heading_lib.steer(heading, gyro, crossing or swing_states[_RF] != _IDLE)
  trailing_lib.sense_step(odometry, sightings, clock, hips, knees, sole, ranges, moving,
                          heading_lib.psi_of(heading))
  if not math.isnan(c):
    cpg_lib.write_side_gains(hip_gains, 1.0 + c, 1.0 - c)
  return moving


class CrossingPolicy:
  """The leading leg's learner and the trailing legs' planner on one CPG."""

  def __init__(self, observation_spec, action_spec, control_timestep, params=None,
               cpg_params=None, trace=False, crossing_params=None):
    """Builds a fresh learner with an empty memory.

    Args:
      observation_spec, action_spec, control_timestep, params, cpg_params, trace: as
        `learning.LearningPolicy`.
      crossing_params: `CrossingParams` of the trailing legs.

    Raises:
      ValueError: the environment is not a four-leg task, or a bad parameter.
    """
    missing = [k for k in REQUIRED_OBSERVATIONS if k not in observation_spec]
    if missing:
      raise ValueError(f"The environment lacks the observations {missing}; the crossing "
                       "controller needs a four-leg task (cross_*, course, "
                       "memory_removed).")
    params = params or params_lib.LearningParams()
    self.trailing = trailing_lib.TrailingLegs(
        crossing_params, touch_threshold=params.touch_threshold,
        settle_window=params.settle_window, control_timestep=control_timestep)
    self.lead = learning.LearningPolicy(observation_spec, action_spec, control_timestep,
                                        params=params, cpg_params=cpg_params,
                                        trace=trace)
    cp = self.trailing.params
    self.heading = heading_lib.Heading(cp.steer_gain, cp.steer_max, control_timestep)
    self._hold_in_sight = not cp.steer_in_sight
    cpg = self.lead.cpg
    self._sense = functools.partial(_sense_and_steer, *self.trailing.arrays,
                                    self.heading.array, cpg.swing_state_view,
                                    cpg.hip_gain_view)
    self._cue_was = False
    self._rearm_due = False   # the cue fell: re-arm once the reflex is done
    # With `rearm_weights`: the W of the other approach context (the first bar's
    # while a re-armed approach runs, and the other way round) and which runs.
    self._w_other = np.zeros_like(self.lead.w)
    self._rearmed = False

  # The parts, and the learner's read-outs, as the runner and users read them.

  @property
  def cpg(self):
    return self.lead.cpg

  @property
  def params(self):
    return self.lead.params

  @property
  def crossing_params(self):
    return self.trailing.params

  @property
  def memory(self):
    return self.trailing.memory

  @property
  def odometry(self):
    return self.trailing.odometry

  @property
  def sightings(self):
    return self.trailing.sightings

  @property
  def last_events(self):
    return self.lead.last_events

  def trial_record(self):
    return self.lead.trial_record()

  def stride_records(self):
    return self.lead.stride_records()

  def trace_records(self):
    return self.lead.trace_records()

  def activation_pattern(self):
    return self.lead.activation_pattern()

  def leg_records(self):
    return self.trailing.leg_records()

  # -- Episodes --------------------------------------------------------------------

  def reset_learning(self):
    """A fresh learner and planner (priors again); then a fresh trial."""
    self.trailing.reset_learning()
    self.lead.reset_learning()
    self.heading.begin_trial()
    self._cue_was = self._rearm_due = False
    self._w_other[:] = 0.0
    self._rearmed = False

  def begin_trial(self):
    self.trailing.begin_trial()
    self.lead.begin_trial()
    self.heading.begin_trial()
    self._cue_was = self._rearm_due = False
    self._use_context(rearmed=False)

  def _use_context(self, rearmed):
    """With `rearm_weights`, the learner's W becomes the one of the approach
    context (`rearmed`: after a re-arm; else the first bar's), the other kept."""
    if self.trailing.params.rearm_weights and rearmed != self._rearmed:
      w = self.lead.w
      held = self._w_other.copy()
      self._w_other[:] = w
      w[:] = held
      self._rearmed = rearmed

  # -- Per step ----------------------------------------------------------------------

  def step(self, timestep):
    """The 12 joint targets (rad) for the next control step."""
    obs = timestep.observation
    trailing, lead = self.trailing, self.lead
    if not self._sense(obs[_HIPS], obs[_KNEES], obs[_SOLE], obs[_IR], obs[_GYRO],
                       obs[_PAUSE], trailing.due
                       or (self._hold_in_sight and trailing.bar_ahead)):
      # Stand: hold the last targets (the odometry follows any settling of the trunk).
      return lead.held_action()
    cpg = lead.cpg
    action = lead.step(timestep)
    trailing.step(obs, cpg, lead.last_events)
    cue = obs[_CUE][0] > 0.5
    if self._cue_was and not cue:
      self._rearm_due = True
    if (self._rearm_due and cpg.reflex_state == cpg_lib.SWING_DONE
        and not (trailing.params.rearm_when_across and trailing.crossing)):
      lead.rearm_reflex(trailing.params.rearm_quiet_strides,   # the next bar
                        trailing.params.rearm_alpha)
      self._use_context(rearmed=True)
      self._rearm_due = False
    self._cue_was = cue
    return action

  # -- Saving ------------------------------------------------------------------------

  def state_dict(self):
    state = self.lead.state_dict()
    state.update(self.trailing.state_dict())
    state.update(self.heading.state_dict())
    state["crossing_cue_was"] = np.array(float(self._cue_was))
    state["crossing_rearm_due"] = np.array(float(self._rearm_due))
    state["crossing_w_other"] = self._w_other.copy()
    state["crossing_rearmed"] = np.array(float(self._rearmed))
    return state

  def save(self, path):
    """Writes the whole controller state to `path` (.npz, no pickle)."""
    np.savez(path, **self.state_dict())

  def load(self, path):
    """Restores a state written by `save` (errors as `LearningPolicy.load`)."""
    self.load_state_dict(learning.read_state(path), path)

  def load_state_dict(self, state, path="state", check_crossing_params=True):
    """Restores `state_dict()` (`path` names its source in errors); without
    `check_crossing_params`, also one saved with other CrossingParams (the arrays are
    taken as they are, the controller keeps its own)."""
    self.lead.load_state_dict(state, path)
    self.trailing.load_state_dict(state, path, check_params=check_crossing_params)
    self.heading.load_state_dict(state)
    missing = [k for k in ("crossing_cue_was", "crossing_rearm_due") if k not in state]
    if missing:
      raise ValueError(f"{path!r} is not a four-leg controller state: missing "
                       f"{missing}.")
    self._cue_was = bool(state["crossing_cue_was"])
    self._rearm_due = bool(state["crossing_rearm_due"])
    if "crossing_w_other" in state:   # states saved before `rearm_weights`: none
      self._w_other[:] = state["crossing_w_other"]
      self._rearmed = bool(state["crossing_rearmed"])
    else:
      self._w_other[:] = 0.0
      self._rearmed = False
