"""What every stepover task shares: composition, the start pose, the action path,
observables, noise, falls and the per-stride bookkeeping.

A task composes the entities it is given (arena ← quadruped ← IR array) and builds no
geometry. Observation keys are the SPEC's fixed names (`ir_ranges`, `hip_angles`,
`sole_touch`, `paw_fore_touch`, `paw_back_touch`, `stepover_cue`, `gait`), exposed as
task observables that read through the entities' own reading methods; the entities'
prefixed observables (e.g. `quadruped/joints_pos`) stay available to enable.

Noise (SPEC "Observables"): Gaussian, drawn from the environment's `random_state`, so a
seed fixes it. `Noise()` is the documented default: 1 mm on each IR reading (the
feasibility probe's level), and 0.1° on each hip angle reading and on each joint target
per control step: the error of rounding an angle to a Dynamixel AX-12's position step
(300°/1024 = 0.29°) has a standard deviation of 0.29°/√12 = 0.085°, here rounded up.
(Sessions 1–3 used 0.3°, a whole step: that moves the gap at the reflex swing by
≈ 4 mm (sd) against a clean window of 12–14 mm, which alone caps a perfectly learned
approach near 85% clean, below what the paper reports; at 0.1° the sd is ≈ 0.8 mm.
`Noise(hip_rad=math.radians(0.3), actuator_rad=math.radians(0.3))` restores it.)
"""

import dataclasses
import math

import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable

from stepover_suite import constants as names
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.controllers import gaits as gaits_lib

DEFAULT_PHYSICS_TIMESTEP = 0.004   # s; 1 and 2 ms give the same gait table (benchmarks/gait.py)
DEFAULT_CONTROL_TIMESTEP = 0.008   # s; the paper's sensing period
# A fall: trunk centre below this height (m) or its z axis tilted past 60°.
FALL_HEIGHT = 0.07
FALL_MIN_UPRIGHT = 0.5
# Start pose: the nominal CPG's posture at the start of a stride of the commanded gait
# (`cpg.start_posture`: LF at swing onset, the other legs at their lags, μ = 100), the
# trunk high enough that the paws just touch the floor. Starting in the walking posture
# rather than a symmetric stand avoids a jolt at the first step, whose odd first
# stride the forward model would otherwise flag in every trial.
STAND_HEIGHT = 0.1555
# Strides at the start of a walk left out of its mean stride (the CPG starts from rest).
TRANSIENT_STRIDES = 2


@dataclasses.dataclass(frozen=True)
class Noise:
  """Sensor and actuator noise (standard deviations of zero-mean Gaussians).

  Attributes:
    ir_m: on each IR reading, m.
    hip_rad: on each hip angle reading, rad.
    actuator_rad: on each joint position target, per control step, rad.
  """
  ir_m: float = 0.001
  hip_rad: float = math.radians(0.1)
  actuator_rad: float = math.radians(0.1)

  def __post_init__(self):
    for field in dataclasses.fields(self):
      value = getattr(self, field.name)
      if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        raise ValueError(f"Noise.{field.name} must be a finite number >= 0, got {value!r}.")


NO_NOISE = Noise(0.0, 0.0, 0.0)


def make_noise(noise):
  """A `Noise` from `True` (default levels), `False`/`None` (none), a dict or a Noise."""
  if noise is True:
    return Noise()
  if noise is False or noise is None:
    return NO_NOISE
  if isinstance(noise, Noise):
    return noise
  if isinstance(noise, dict):
    unknown = set(noise) - {f.name for f in dataclasses.fields(Noise)}
    if unknown:
      raise ValueError(f"Unknown noise fields {sorted(unknown)}; allowed: "
                       f"{[f.name for f in dataclasses.fields(Noise)]}.")
    return Noise(**noise)
  raise ValueError(f"noise must be True, False, a dict or a Noise, got {noise!r}.")


class _GaussianStream:
  """Zero-mean Gaussian noise of one size, drawn from a random state in blocks.

  One `random_state.normal` call per `block` readings instead of one per reading (the
  per-step path runs millions of times per experiment). Deterministic: the same random
  state, called in the same order, gives the same noise.
  """

  def __init__(self, sd, size, block=256):
    self._sd, self._size, self._block = float(sd), int(size), int(block)
    self._random_state = None
    self._rows = None
    self._next = self._block

  def draw(self, random_state):
    """The next `size` draws (a read-only row of the current block)."""
    if self._next == self._block or random_state is not self._random_state:
      self._random_state = random_state
      self._rows = random_state.normal(0.0, self._sd, (self._block, self._size))
      self._rows.flags.writeable = False
      self._next = 0
    row = self._rows[self._next]
    self._next += 1
    return row


class _NoisyGeneric(observable.Generic):
  """A Generic observable whose raw callable adds its own noise.

  `raw_observation_callable(physics, random_state)` returns a fresh array with the
  noise already added: one Python call per reading instead of composer's callable +
  corruptor pair (the per-step path runs millions of times per experiment).
  """

  def observation_callable(self, physics, random_state=None):
    raw = self._raw_callable
    return lambda: raw(physics, random_state)


class StepOverTask(composer.Task):
  """Base task: a quadruped with an IR array in a `StepOverArena`."""

  def __init__(self, walker, ir_array, arena, gait="default", noise=True,
               physics_timestep=DEFAULT_PHYSICS_TIMESTEP,
               control_timestep=DEFAULT_CONTROL_TIMESTEP, start_x=0.0):
    """Composes the task.

    Args:
      walker: a `Quadruped`.
      ir_array: an `IRArray`, attached to the walker's `ir_mount_site`.
      arena: a `StepOverArena`.
      gait: name of the commanded gait (see `gaits.GAITS`) or a `Gait`.
      noise: `True` (the default levels of `Noise()`), `False`, a dict or a `Noise`.
      physics_timestep: MuJoCo step, s.
      control_timestep: control (and sensing) period, s; a multiple of the above.
      start_x: x of the trunk centre at the start of each episode, m.
    """
    for key, value in (("physics_timestep", physics_timestep),
                       ("control_timestep", control_timestep), ("start_x", start_x)):
      if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ValueError(f"{key} must be a finite number, got {value!r}.")
    if physics_timestep <= 0 or control_timestep <= 0:
      raise ValueError("physics_timestep and control_timestep must be positive, got "
                       f"{physics_timestep} and {control_timestep}.")
    ratio = control_timestep / physics_timestep
    if abs(ratio - round(ratio)) > 1e-6:
      raise ValueError(f"control_timestep ({control_timestep}) must be a whole multiple "
                       f"of physics_timestep ({physics_timestep}).")
    self._postures = {}
    self._arena = arena
    self._walker = walker
    self._ir_array = ir_array
    self._walker.attach(ir_array, attach_site=walker.ir_mount_site)
    self._arena.add_free_entity(walker)
    self.set_gait(gait)
    self._noise = make_noise(noise)
    self._start_x = float(start_x)
    self._cue = np.zeros(1)
    self._num_actuators = len(walker.actuators)
    self._actuator_noise = _GaussianStream(self._noise.actuator_rad, self._num_actuators)
    self._action_shape = (self._num_actuators,)
    self.set_timesteps(control_timestep=control_timestep,
                       physics_timestep=physics_timestep)
    self._task_observables = self._build_task_observables()
    self._fallen = False
    self._strides = []
    self._lf_prev = None
    self._lf_falling = False

  # -- Composition -------------------------------------------------------------------

  @property
  def root_entity(self):
    return self._arena

  @property
  def walker(self):
    return self._walker

  @property
  def ir_array(self):
    return self._ir_array

  @property
  def arena(self):
    return self._arena

  @property
  def gait(self):
    """The commanded gait of the current episode (a `Gait`)."""
    return self._gait

  def set_gait(self, gait):
    """Sets the commanded gait (a name in `gaits.GAITS` or a `Gait`)."""
    self._gait = gaits_lib.get_gait(gait)
    self._gait_obs = self._gait.as_observation()

  def _start_posture(self):
    posture = self._postures.get(self._gait)
    if posture is None:
      posture = self._postures[self._gait] = cpg_lib.start_posture(self._gait)
    return posture

  @property
  def noise(self):
    return self._noise

  def _build_task_observables(self):
    walker, ir, noise = self._walker, self._ir_array, self._noise
    ir_noise = _GaussianStream(noise.ir_m, len(ir.sensors))
    hip_noise = _GaussianStream(noise.hip_rad, len(walker.hip_pitch_joints))

    def ir_ranges(physics, random_state):
      ranges = ir.ranges(physics)
      if noise.ir_m > 0:
        ranges += ir_noise.draw(random_state)
      return ranges

    def hip_angles(physics, random_state):
      angles = walker.hip_angles(physics)
      if noise.hip_rad > 0:
        angles += hip_noise.draw(random_state)
      return angles

    obs = {
        names.OBS_IR_RANGES: _NoisyGeneric(ir_ranges),
        names.OBS_HIP_ANGLES: _NoisyGeneric(hip_angles),
        names.OBS_SOLE_TOUCH: observable.Generic(
            lambda physics: walker.touch(physics, "sole")),
        names.OBS_PAW_FORE_TOUCH: observable.Generic(
            lambda physics: walker.touch(physics, "fore")),
        names.OBS_PAW_BACK_TOUCH: observable.Generic(
            lambda physics: walker.touch(physics, "back")),
        names.OBS_STEPOVER_CUE: observable.Generic(lambda physics: self._cue.copy()),
        names.OBS_GAIT: observable.Generic(lambda physics: self._gait_obs.copy()),
    }
    for o in obs.values():
      o.enabled = True
    return obs

  @property
  def task_observables(self):
    return self._task_observables

  # -- Episode -----------------------------------------------------------------------

  def after_compile(self, physics, random_state):
    idx = self._walker.indices(physics)
    ctrl = idx.ctrl
    # The walker's actuators are the model's only ones, in order: a slice is faster.
    contiguous = np.array_equal(ctrl, ctrl[0] + np.arange(ctrl.size))
    self._ctrl_index = slice(int(ctrl[0]), int(ctrl[0]) + ctrl.size) if contiguous else ctrl
    self._trunk_body = idx.trunk_body

  def initialize_episode(self, physics, random_state):
    self._place_walker(physics)
    self._fallen = False
    self._strides = []
    self._lf_prev = None
    self._lf_falling = False
    self._cue[:] = 0.0

  def _place_walker(self, physics):
    """Puts the walker in the start pose at `start_x`, at rest."""
    idx = self._walker.indices(physics)
    qpos = self._start_posture()
    physics.data.qpos[idx.qpos] = qpos
    physics.data.qvel[idx.qvel] = 0.0
    physics.data.ctrl[idx.ctrl] = qpos
    self._walker.set_pose(physics, position=[self._start_x, 0.0, STAND_HEIGHT],
                          quaternion=[1.0, 0.0, 0.0, 0.0])
    self._walker.set_velocity(physics, velocity=np.zeros(3),
                              angular_velocity=np.zeros(3))

  def validate_action(self, action):
    """The action as a float array; `ValueError` if wrongly shaped or non-finite."""
    action = np.asarray(action, dtype=float)
    if action.shape != self._action_shape:
      raise ValueError(
          f"The action must be {self._num_actuators} joint position targets in radians "
          f"(LF, RF, LH, RH x roll, pitch, knee), got shape {action.shape}.")
    if not np.isfinite(action).all():
      raise ValueError(f"The action must be finite, got {action!r}.")
    return action

  def before_step(self, physics, action, random_state):
    action = self.validate_action(action)
    self._track_stride(physics, action[1])
    if self._noise.actuator_rad > 0:
      action = action + self._actuator_noise.draw(random_state)
    physics.data.ctrl[self._ctrl_index] = action

  def _track_stride(self, physics, lf_pitch_target):
    """A stride ends at LF's swing onset: the commanded LF hip pitch stops falling."""
    prev = self._lf_prev
    self._lf_prev = lf_pitch_target
    if prev is None:
      self._open_stride(physics)
      return
    if lf_pitch_target < prev:
      self._lf_falling = True
    elif lf_pitch_target > prev and self._lf_falling:
      self._lf_falling = False
      self._close_stride(physics)
      self._open_stride(physics)

  def _open_stride(self, physics):
    self._strides.append({
        "stride": len(self._strides),
        "t_start_s": float(physics.time()),
        "x_start_m": float(self._walker.trunk_position(physics)[0]),
    })

  def _close_stride(self, physics):
    row = self._strides[-1]
    x = float(self._walker.trunk_position(physics)[0])
    row["t_end_s"] = float(physics.time())
    row["stride_length_m"] = x - row["x_start_m"]

  def after_step(self, physics, random_state):
    data = physics.data
    # Trunk height, and the z component of the trunk's z axis (xmat is row-major).
    if (data.xpos[self._trunk_body, 2] < FALL_HEIGHT
        or data.xmat[self._trunk_body, 8] < FALL_MIN_UPRIGHT):
      self._fallen = True

  def should_terminate_episode(self, physics):
    return self._fallen

  def get_reward(self, physics):
    return 0.0

  def get_discount(self, physics):
    return 0.0 if self._fallen else 1.0

  @property
  def fallen(self):
    return self._fallen

  def stride_records(self):
    """One row per completed stride: stride, t_start_s, t_end_s, stride_length_m."""
    return [dict(r) for r in self._strides if "stride_length_m" in r]

  def completed_stride_lengths(self):
    return np.array([r["stride_length_m"] for r in self.stride_records()])
