"""The drive: the stride modulation as a controller's one action (the CPG and the
step-over reflex do the rest).

The paper's learner changes one thing, the CPG's amplitude μ during the approach, once
per CPG phase (16 phases a stride). A `DrivePolicy` gives a rival the same actuator at
the same rate: it walks on the CPG with the step-over reflex, as `policy.CPGPolicy`
does, and at every phase boundary it takes a new drive `a` in [-1, 1], which sets μ
until the next boundary. The drive is linear in the hip amplitude √μ, with 0 the
nominal stride:

    √μ = a_k + a · (a_k − √μ_min)   for a < 0,   a_k + a · (√μ_max − a_k)   for a ≥ 0

so [-1, 1] spans every μ the paper's learner can make (`MU_RANGE`: 16 to 144 deg²,
strides of ≈ 3 to 9.3 cm; a_k = 10°), and the suite's learner's 64-144 within it. From the cue (or the reflex swing,
`CPGParams.nominal_mu_from`) the CPG runs the nominal μ whatever the drive says, as
it does for the learner.

What the drive observes (`observation`, one float32 vector, `OBSERVATION_LAYOUT`):
the IR ranges averaged over the phase that just ended (what the learner's attention
layer averages), then the last control step's hip angles, sole, fore and back paw
touches, the cue and the gait, the CPG's phase (one-hot over the 16 phases) and the
drive in force. The rate: one decision per CPG phase, 75 ms at the default gait
(≈ 9.4 control steps of 8 ms).

Subclasses decide the drive (`decide`): the `oracle` planner from the privileged bar
distance, the `ppo` controller from a trained policy. The gymnasium drive ids
(`suite.drive_env`) set it from outside instead.
"""

import math

import numpy as np

from stepover_suite.common import constants as names
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import policy

REQUIRED_OBSERVATIONS = policy.REQUIRED_OBSERVATIONS + (
    names.OBS_IR_RANGES, names.OBS_HIP_ANGLES,
    names.OBS_PAW_FORE_TOUCH, names.OBS_PAW_BACK_TOUCH)
DRIVE_KEY = "drive"
PHASE_KEY = "cpg_phase"
# The raw observations of the drive's vector, after the phase-mean IR ranges.
_RAW_KEYS = (names.OBS_HIP_ANGLES, names.OBS_SOLE_TOUCH, names.OBS_PAW_FORE_TOUCH,
             names.OBS_PAW_BACK_TOUCH, names.OBS_STEPOVER_CUE, names.OBS_GAIT)


# deg²: the drive's μ range, the paper's (a_k − 6)² to (a_k + 2)² (the suite's learner
# adapts within 64-144 by default: docs/decisions.md, "μ range").
MU_RANGE = (16.0, 144.0)
MU_NOMINAL = 100.0   # deg²: a_k² (a_k = 10°), the drive 0


def _amplitudes():
  return math.sqrt(MU_RANGE[0]), math.sqrt(MU_NOMINAL), math.sqrt(MU_RANGE[1])


def drive_to_mu(drive):
  """μ (deg²) of drive `drive` (clipped to [-1, 1])."""
  low, nominal, high = _amplitudes()
  a = min(max(float(drive), -1.0), 1.0)
  amplitude = nominal + a * ((nominal - low) if a < 0 else (high - nominal))
  return amplitude * amplitude


def mu_to_drive(mu):
  """The drive that sets μ (deg²; clipped to `MU_RANGE`): `drive_to_mu`'s inverse."""
  low, nominal, high = _amplitudes()
  amplitude = min(max(math.sqrt(max(mu, 0.0)), low), high)
  if amplitude < nominal:
    return (amplitude - nominal) / (nominal - low)
  return (amplitude - nominal) / (high - nominal)


def observation_layout(observation_spec, n_phases):
  """((name, size), ...) of the drive's observation vector, in order."""
  n_s = observation_spec[names.OBS_IR_RANGES].shape[0]
  sizes = [(names.OBS_IR_RANGES, n_s)]
  sizes += [(key, int(np.prod(observation_spec[key].shape))) for key in _RAW_KEYS]
  return tuple(sizes + [(PHASE_KEY, n_phases), (DRIVE_KEY, 1)])


class DrivePolicy(policy.CPGPolicy):
  """The CPG policy whose μ follows a drive set once per CPG phase."""

  def __init__(self, observation_spec, action_spec, control_timestep, cpg_params=None):
    policy.check_specs(observation_spec, action_spec, REQUIRED_OBSERVATIONS)
    self.layout = observation_layout(observation_spec,
                                     (cpg_params or cpg_lib.CPGParams()).n_phases)
    self.observation_size = sum(size for _, size in self.layout)
    self._n_s = self.layout[0][1]
    self._ir_sum = np.zeros(self._n_s)
    super().__init__(observation_spec, action_spec, control_timestep, cpg_params)

  def begin_trial(self):
    """A fresh trial: the CPG's start, the nominal drive, a decision due."""
    super().begin_trial()
    self._ir_sum[:] = 0.0
    self._ir_count = 0
    self._drive = 0.0
    self.cpg.set_mu(drive_to_mu(0.0))
    self._phase_stride = self.cpg.phase_and_stride()
    self.decision_due = True

  @property
  def drive(self):
    """The drive in force, in [-1, 1]."""
    return self._drive

  def set_drive(self, drive):
    """Sets the drive (clipped to [-1, 1]) until the next phase boundary; the CPG's μ
    follows. Clears `decision_due`."""
    self._drive = min(max(float(drive), -1.0), 1.0)
    self.cpg.set_mu(drive_to_mu(self._drive))
    self.decision_due = False

  def observation(self, observation):
    """The drive's observation vector (float32, `layout`) at a decision, from the
    current control step's `observation` and the phase that just ended; starts the
    next phase's IR mean."""
    out = np.empty(self.observation_size, np.float32)
    if self._ir_count:
      out[:self._n_s] = self._ir_sum / self._ir_count
    else:
      out[:self._n_s] = observation[names.OBS_IR_RANGES]
    start = self._n_s
    for key, size in self.layout[1:-2]:
      out[start:start + size] = np.ravel(observation[key])
      start += size
    phases = self.layout[-2][1]
    out[start:start + phases] = 0.0
    out[start + self.cpg.phase] = 1.0
    out[-1] = self._drive
    self._ir_sum[:] = 0.0
    self._ir_count = 0
    return out

  def decide(self, observation):
    """The drive for the next phase, from this control step's raw `observation` (a
    dict). The base keeps the drive in force; subclasses plan or infer it."""
    del observation
    return self._drive

  def step(self, timestep):
    """The 12 joint targets (rad) for the next control step; at a phase boundary the
    drive is decided first (`decide`)."""
    if self.decision_due:
      self.set_drive(self.decide(timestep.observation))
      self._ir_sum[:] = 0.0   # the next phase's mean starts (if `decide` did not)
      self._ir_count = 0
    return self.advance(timestep)

  def advance(self, timestep):
    """One control step on the drive in force: the joint targets (rad); raises
    `decision_due` when a CPG phase ends."""
    self._ir_sum += timestep.observation[names.OBS_IR_RANGES]
    self._ir_count += 1
    action = super().step(timestep)
    phase_stride = self.cpg.phase_and_stride()
    if phase_stride != self._phase_stride:
      self._phase_stride = phase_stride
      self.decision_due = True
    return action
