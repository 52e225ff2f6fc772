"""What every stepover task shares: composition, the start pose, observables and noise,
falls, paw lift-offs and touchdowns, and the per-stride bookkeeping.

A task composes the entities it is given (arena ← quadruped ← IR array) and builds no
geometry. It judges from physics alone: strides, the reflex swing and outcomes come
from contacts, touch sensors and positions, never from the action or a controller.

Observation keys are fixed names (`ir_ranges`, `hip_angles`, `sole_touch`,
`paw_fore_touch`, `paw_back_touch`, `stepover_cue`, `gait`). The first five are the
entities' own observables, declared once there and exported under these names; noise
is added by their corruptors. The walker's other observables (e.g.
`quadruped/joints_pos`) stay available to enable under their prefixed names.

Noise (`noise.Noise`): Gaussian, drawn from the environment's `random_state`, so a
seed fixes it. `Noise()` is the default: 1 mm on each IR reading, 0.1° on each hip
angle reading and on each joint target per control step (docs/decisions.md, "Noise").
"""

import collections
import math

import numpy as np
from dm_control import composer


from stepover_suite.common import constants as names
from stepover_suite.common import gaits as gaits_lib
from stepover_suite.common import noise as noise_lib
from stepover_suite.common import records
from stepover_suite.common import terrain as terrain_lib
from stepover_suite.common import timing
from stepover_suite.entities import observables as observables_lib
from stepover_suite.tasks import paws

# A fall: trunk centre below this height (m) or its z axis tilted past 60°.
FALL_HEIGHT = 0.07
FALL_MIN_UPRIGHT = 0.5
# Start pose: the walking posture at the start of a stride of the commanded gait
# (`gaits.start_posture`), the trunk high enough that the paws just touch the floor.
STAND_HEIGHT = 0.1555
# Strides at the start of a walk left out of its mean stride (the CPG starts from rest).
TRANSIENT_STRIDES = gaits_lib.START_STRIDES
def check_timesteps(physics_timestep, control_timestep):
  """ValueError unless both are positive finite numbers of seconds and the control
  step is a whole multiple of the physics step."""
  for key, value in (("physics_timestep", physics_timestep),
                     ("control_timestep", control_timestep)):
    if isinstance(value, bool) or not (isinstance(value, (int, float))
                                       and math.isfinite(value)):
      raise ValueError(f"{key} must be a finite number, got {value!r}.")
  if physics_timestep <= 0 or control_timestep <= 0:
    raise ValueError("physics_timestep and control_timestep must be positive, got "
                     f"{physics_timestep} and {control_timestep}.")
  ratio = control_timestep / physics_timestep
  if abs(ratio - round(ratio)) > 1e-6:
    raise ValueError(f"control_timestep ({control_timestep}) must be a whole multiple "
                     f"of physics_timestep ({physics_timestep}).")


class StepOverTask(composer.Task):
  """Base task: a quadruped with an IR array in a `StepOverArena`."""

  def __init__(self, walker, ir_array, arena, gait="default", noise=True,
               physics_timestep=timing.DEFAULT_PHYSICS_TIMESTEP,
               control_timestep=timing.DEFAULT_CONTROL_TIMESTEP, start_x=0.0,
               sensor_faults=None):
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
      sensor_faults: the IR array's miscalibration, a `terrain.SensorFaults` or a
        dict of its fields (None: none).
    """
    check_timesteps(physics_timestep, control_timestep)
    if isinstance(start_x, bool) or not (isinstance(start_x, (int, float))
                                         and math.isfinite(start_x)):
      raise ValueError(f"start_x must be a finite number, got {start_x!r}.")
    self._postures = {}
    self._arena = arena
    self._walker = walker
    self._ir_array = ir_array
    self._walker.attach(ir_array, attach_site=walker.ir_mount_site)
    self._arena.add_free_entity(walker)
    self._pads = arena.pads
    if arena.pads:   # each paw stands on its own pad of the rough ground
      for k, geom in enumerate(walker.paw_geoms):
        contype = geom.contype if geom.contype is not None else geom.dclass.geom.contype
        geom.contype = int(contype) | arena.paw_pad_bit(k)
    self.set_gait(gait)
    self._noise = noise_lib.make_noise(noise)
    faults = terrain_lib.make_faults(sensor_faults)
    self._gauge = (noise_lib.FaultyGauge(faults, len(ir_array.sensors), ir_array.max_range)
                   if faults.any else None)
    self._start_x = float(start_x)
    self._physics_timestep = float(physics_timestep)
    self._cue = np.zeros(1)
    self._walker.set_actuator_noise(self._noise.actuator_rad)
    self.set_timesteps(control_timestep=control_timestep,
                       physics_timestep=physics_timestep)
    self._exported = self._export_entity_observables()
    self._task_observables = self._build_task_observables()
    self._fallen = False
    self._lf = paws.PawTracker(walker, names.LEFT_FORE_INDEX, arena)
    # The LF paw's `paws.PawEvent` each control step (a task whose paw judge tracks
    # LF binds its own).
    self._stride_event = self._lf.update
    self._strides = []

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
      posture = self._postures[self._gait] = gaits_lib.start_posture(self._gait)
    return posture

  @property
  def noise(self):
    return self._noise

  @property
  def physics_timestep(self):
    return self._physics_timestep

  def _export_entity_observables(self):
    """The entities' observables exposed under the fixed names, noise as corruptors."""
    walker, ir, noise = self._walker, self._ir_array, self._noise
    exported = collections.OrderedDict([
        (names.OBS_IR_RANGES, ir.observables.ir_ranges),
        (names.OBS_HIP_ANGLES, walker.observables.hip_angles),
        (names.OBS_SOLE_TOUCH, walker.observables.sole_touch),
        (names.OBS_PAW_FORE_TOUCH, walker.observables.paw_fore_touch),
        (names.OBS_PAW_BACK_TOUCH, walker.observables.paw_back_touch),
    ])
    stream = (noise_lib.GaussianStream(noise.ir_m, len(ir.sensors)) if noise.ir_m > 0
              else None)
    if self._gauge is not None:
      ir.observables.ir_ranges.corruptor = self._gauge.corruptor(stream)
    elif stream is not None:
      ir.observables.ir_ranges.corruptor = stream.corruptor()
    if noise.hip_rad > 0:
      walker.observables.hip_angles.corruptor = noise_lib.GaussianStream(
          noise.hip_rad, len(walker.hip_pitch_joints)).corruptor()
    for o in exported.values():
      o.enabled = True
    return exported

  def _build_task_observables(self):
    obs = collections.OrderedDict([
        (names.OBS_STEPOVER_CUE,
         observables_lib.FreshGeneric.copy_of(self._cue)),
        (names.OBS_GAIT,
         observables_lib.FreshGeneric(lambda physics: self._gait_obs.copy())),
    ])
    for o in obs.values():
      o.enabled = True
    return obs

  @property
  def task_observables(self):
    return self._task_observables

  @property
  def observables(self):
    """Every observable once: the exported entity observables under their fixed
    names, the task's own, then the entities' others under their prefixed names."""
    obs = collections.OrderedDict(self._exported)
    obs.update(self._task_observables)
    exported = {id(o) for o in self._exported.values()}
    for entity in self.root_entity.iter_entities():
      for name, o in entity.observables.as_dict().items():
        if id(o) not in exported:
          obs[name] = o
    return obs

  # -- Episode -----------------------------------------------------------------------

  def after_compile(self, physics, random_state):
    views = self._walker.indices(physics)
    self._trunk_body = views.trunk_body
    self._xpos, self._xmat = views.xpos, views.xmat
    self._mjdata = physics.data.ptr
    self._arena.follow_paws(physics, views.paw_geoms)

  @property
  def sensor_gauge(self):
    """The IR array's faults (`noise.FaultyGauge`), or None without faults."""
    return self._gauge

  def initialize_episode(self, physics, random_state):
    # The ground first (a rough floor's draws come before any other of the episode).
    self._arena.initialize_ground(physics, random_state)
    if self._gauge is not None:
      self._gauge.next_episode(random_state)
    self._place_walker(physics)
    self._fallen = False
    self._strides = []
    self._cue[:] = 0.0
    physics.forward()
    self._arena.place_pads(physics)   # rough ground: the pads under the paws
    # The first stride begins at LF's first lift-off; a start pose with LF in the air
    # (its swing onset) is one, at t = 0.
    self._lf.reset(physics, standing=None)
    if not self._lf.standing:
      self._open_stride(physics, self._lf.air_start)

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
    return self._walker.validate_action(action)

  def before_step(self, physics, action, random_state):
    self._walker.apply_action(physics, action, random_state)
    if self._pads:
      self._arena.place_pads(physics)

  def after_step(self, physics, random_state):
    trunk = self._trunk_body
    # Trunk height, and the z component of the trunk's z axis (xmat is row-major).
    if (self._xpos[trunk, 2] < FALL_HEIGHT
        or self._xmat[trunk, 8] < FALL_MIN_UPRIGHT):
      self._fallen = True
    if self._stride_event() == paws.PawEvent.LIFTOFF:
      if self._strides:
        self._close_stride(physics, self._lf.air_start)
      self._open_stride(physics, self._lf.air_start)

  # -- Strides: from one LF paw lift-off to the next --------------------------------

  def _open_stride(self, physics, where):
    """A stride begins at `where` = (time s, LF toe x m, trunk x m), a lift-off."""
    del physics
    self._strides.append({
        "stride": len(self._strides),
        "t_start_s": records.round_time(where[0], self._physics_timestep),
        "x_start_m": where[2],
    })

  def _close_stride(self, physics, where):
    del physics
    row = self._strides[-1]
    row["t_end_s"] = records.round_time(where[0], self._physics_timestep)
    row["stride_length_m"] = where[2] - row["x_start_m"]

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
    """One row per completed stride (`records.StrideRecord` fields), as dicts."""
    return [records.StrideRecord(**r).as_row() for r in self._strides
            if "stride_length_m" in r]

  def completed_stride_lengths(self):
    return np.array([r["stride_length_m"] for r in self._strides
                     if "stride_length_m" in r])

