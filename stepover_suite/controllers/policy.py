"""Stateful policies over a stepover environment's observations.

A policy is built from the environment's specs only (`observation_spec()`,
`action_spec()`, `control_timestep()`): it never reads `physics` or the task. Its state
is explicit and reset by `begin_trial()`.
"""

import numpy as np

from stepover_suite.common import constants as names
from stepover_suite.common import records
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.common import gaits as gaits_lib

# Observations every stepover policy needs.
REQUIRED_OBSERVATIONS = (names.OBS_GAIT, names.OBS_STEPOVER_CUE, names.OBS_SOLE_TOUCH)
# A right fore sole reading above this (N) places the reflex paw (CPG `place_reflex`).
PLACE_THRESHOLD = 0.05


def check_specs(observation_spec, action_spec, required=REQUIRED_OBSERVATIONS):
  """Checks that an environment offers what a stepover policy needs."""
  missing = [k for k in required if k not in observation_spec]
  if missing:
    raise ValueError(f"The environment lacks the observations {missing}; a stepover "
                     f"policy needs {list(required)}.")
  if tuple(action_spec.shape) != (3 * cpg_lib.NUM_LEGS,):
    raise ValueError(f"Expected an action of 12 joint targets, the spec has shape "
                     f"{action_spec.shape}.")


class CPGPolicy:
  """Walks on the CPG with the nominal μ and the step-over reflex; no learning.

  Each `step` integrates `control_timestep / cpg.dt` Euler steps of the CPG, follows
  the commanded gait (`gait` observation) and arms the reflex when `stepover_cue`
  rises. After the reflex swing the CPG holds RF's hip (`CPGParams.reflex_hold_max`)
  until the right fore sole reads a load: the paw is placed where the swing carried it.
  """

  def __init__(self, observation_spec, action_spec, control_timestep,
               cpg_params=None):
    check_specs(observation_spec, action_spec)
    self.cpg = cpg_lib.CPG(cpg_params)
    substeps = control_timestep / self.cpg.params.dt
    if abs(substeps - round(substeps)) > 1e-6 or round(substeps) < 1:
      raise ValueError(f"control_timestep {control_timestep} s is not a whole number of "
                       f"CPG steps of {self.cpg.params.dt} s.")
    self._substeps = int(round(substeps))
    # The CPG writes its clipped action into this buffer at every step.
    self._action = self.cpg.action
    self.cpg.set_action_bounds(action_spec.minimum, action_spec.maximum)
    self._gait_obs = None
    self.last_events = 0
    self.begin_trial()

  @property
  def substeps(self):
    return self._substeps

  def begin_trial(self):
    """Resets the CPG to the start pose and phase, nominal μ, reflex unarmed."""
    self.cpg.reset()
    self._gait_obs = None
    self.last_events = 0
    self._strides = []

  def held_action(self):
    """The last joint targets again (rad): standing still, the CPG not stepped."""
    return self._action.copy()

  def _follow_gait(self, observation):
    gait_obs = observation[names.OBS_GAIT]
    if self._gait_obs is None or gait_obs.tobytes() != self._gait_obs:
      self._gait_obs = gait_obs.tobytes()
      gait = gaits_lib.Gait.from_observation(gait_obs)
      known = [g for g in gaits_lib.GAITS.values()
               if np.allclose(g.as_observation(), gait.as_observation())]
      self.cpg.set_gait(known[0] if known else gait)

  def step(self, timestep):
    """The 12 joint targets (rad) for the next control step."""
    observation = timestep.observation
    self._follow_gait(observation)
    self._reflex_inputs(observation)
    self.last_events = self.cpg.step(self._substeps)
    if self.last_events & cpg_lib.EVENT_STRIDE:
      self._strides.append({"stride": self.cpg.stride - 1, "mu": float(self.cpg.mu),
                            "bl": 0.0, "n_detections": 0, "delta": 0})
    return self._action.copy()

  def _reflex_inputs(self, observation):
    """Arms the reflex on the cue; places the held reflex paw once its sole is loaded."""
    if observation[names.OBS_STEPOVER_CUE][0] > 0.5:
      self.cpg.arm_reflex()
    if (self.cpg.reflex_state == cpg_lib.SWING_LANDING
        and observation[names.OBS_SOLE_TOUCH][cpg_lib.RF] > PLACE_THRESHOLD):
      self.cpg.place_reflex()

  def stride_records(self):
    """One row per completed stride (the CPG has constant μ, no learning)."""
    return [dict(r) for r in self._strides]

  def trial_record(self):
    return records.ControllerRecord(approach_mu=self.cpg.mu).as_row()
