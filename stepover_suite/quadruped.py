"""The Bioloid-like quadruped walker (composer Entity; MJCF in `xml/quadruped.xml`).

Observables (all at least 1-D, legs in LF, RF, LH, RH order):
  hip_angles       (4)  hip pitch ("hip swing") joint angles, rad.
  sole_touch       (4)  normal force on each paw's sole touch site, N.
  paw_fore_touch   (4)  normal force on each paw's fore-side touch site, N.
  paw_back_touch   (4)  normal force on each paw's back-side touch sites (back face and
                        underside), N.
  joints_pos      (12)  all joint angles, rad, in actuator order.
  joints_vel      (12)  all joint velocities, rad/s.
  sensors_gyro     (3)  trunk angular velocity, rad/s.
  sensors_accelerometer (3)  trunk linear acceleration, m/s².
  sensors_velocimeter (3)   trunk linear velocity in its own frame, m/s.
  world_zaxis      (3)  the world's z axis in the trunk frame (uprightness).

Observables read `physics.data` through index arrays resolved once per compiled
model (`after_compile`), not through `physics.bind` on every step: they are evaluated
at every control step of experiments that run for millions of steps.

The action path is the walker's (`apply_action`): 12 joint position targets in radians,
checked for shape and finiteness, with the actuator noise of `set_actuator_noise`
added, written to the position servos.
"""

import functools

import numpy as np
from dm_control import composer
from dm_control import mjcf
from dm_control.composer.observation import observable

from stepover_suite import assets
from stepover_suite import constants as names
from stepover_suite import noise as noise_lib

_NUM_LEGS = len(names.LEGS)


class Quadruped(composer.Entity):
  """A 12-DOF quadruped with position servos and touch-sensing paws."""

  def _build(self, name=names.QUADRUPED_MODEL):
    """Builds the walker.

    Args:
      name: model name, the prefix of the walker's MJCF names in the environment.
    """
    self._mjcf_root = mjcf.from_path(assets.xml_path("quadruped.xml"))
    self._mjcf_root.model = name
    find = self._mjcf_root.find
    self._trunk = find("body", names.TRUNK_BODY)
    self._joints = tuple(find("joint", n) for n in names.JOINT_NAMES)
    self._actuators = tuple(find("actuator", n) for n in names.ACTUATOR_NAMES)
    self._hip_pitch_joints = tuple(find("joint", n) for n in names.HIP_PITCH_JOINTS)
    self._paw_geoms = tuple(find("geom", names.paw_geom(leg)) for leg in names.LEGS)
    self._paw_bodies = tuple(find("body", names.paw_body(leg)) for leg in names.LEGS)
    self._touch_sensors = {
        side: tuple(find("sensor", names.paw_touch_sensor(leg, side))
                    for leg in names.LEGS)
        for side in names.PAW_TOUCH_SITES}
    self._ir_mount = find("site", names.IR_MOUNT_SITE)
    self._gyro = find("sensor", names.GYRO_SENSOR)
    self._accelerometer = find("sensor", names.ACCELEROMETER_SENSOR)
    self._velocimeter = find("sensor", names.VELOCIMETER_SENSOR)
    self._indices = None
    self._actuator_noise = None

  def _build_observables(self):
    return QuadrupedObservables(self)

  @property
  def mjcf_model(self):
    return self._mjcf_root

  # -- Element handles ------------------------------------------------------------

  @property
  def root_body(self):
    return self._trunk

  @property
  def joints(self):
    """All 12 joints in actuator order."""
    return self._joints

  @property
  def actuators(self):
    """All 12 position actuators (LF, RF, LH, RH × roll, pitch, knee)."""
    return self._actuators

  @property
  def hip_pitch_joints(self):
    return self._hip_pitch_joints

  @property
  def paw_geoms(self):
    """The colliding paw boxes, LF, RF, LH, RH."""
    return self._paw_geoms

  @property
  def paw_bodies(self):
    return self._paw_bodies

  @property
  def trunk_geom(self):
    return self._mjcf_root.find("geom", names.TRUNK_GEOM)

  @property
  def ir_mount_site(self):
    """Site at the chest's front-right corner where the IR array attaches."""
    return self._ir_mount

  @property
  def tracking_camera(self):
    return self._mjcf_root.find("camera", names.TRACKING_CAMERA)

  def touch_sensors(self, side):
    """The four touch sensors of one paw side (`sole`, `fore` or `back`)."""
    return self._touch_sensors[side]

  # -- Action path ------------------------------------------------------------------

  def set_actuator_noise(self, sd_rad):
    """Gaussian noise (sd, rad) added to each joint target at every `apply_action`;
    0 for none. Drawn from the `random_state` passed to `apply_action`."""
    sd_rad = float(sd_rad)
    if not (sd_rad >= 0 and np.isfinite(sd_rad)):
      raise ValueError(f"actuator noise must be a finite sd >= 0 rad, got {sd_rad!r}.")
    self._actuator_noise = (noise_lib.GaussianStream(sd_rad, len(self._actuators))
                            if sd_rad > 0 else None)

  def validate_action(self, action):
    """The action as a float array; `ValueError` if wrongly shaped or non-finite."""
    action = np.asarray(action, dtype=float)
    if action.shape != (len(self._actuators),):
      raise ValueError(
          f"The action must be {len(self._actuators)} joint position targets in radians "
          f"(LF, RF, LH, RH x roll, pitch, knee), got shape {action.shape}.")
    if not np.isfinite(action).all():
      raise ValueError(f"The action must be finite, got {action!r}.")
    return action

  def apply_action(self, physics, action, random_state):
    """Writes the 12 joint targets (rad), plus actuator noise, to the servos."""
    action = self.validate_action(action)
    if self._actuator_noise is not None:
      action = action + self._actuator_noise.draw(random_state)
    physics.data.ctrl[self.indices(physics).ctrl_slice] = action

  # -- Fast indices -----------------------------------------------------------------

  def after_compile(self, physics, random_state):
    del random_state
    self._indices = _Indices(self, physics)

  def indices(self, physics):
    """Index arrays into `physics.data` for this walker (resolved once per model)."""
    if self._indices is None:   # `after_compile` sets them in an environment
      self._indices = _Indices(self, physics)
    return self._indices

  # -- Readings (the observables' callables; also used by tasks) ----------------

  def hip_angles(self, physics):
    """Hip pitch angles, rad (LF, RF, LH, RH)."""
    return physics.data.qpos[self.indices(physics).hip_qpos]

  def touch(self, physics, side):
    """Normal force on the four paws' `side` touch sensors, N (LF, RF, LH, RH).

    `side` is `sole`, `fore` or `back`; the back-side sensor sums the back face and
    the underside sites (see xml/quadruped.xml).
    """
    idx = self.indices(physics).touch
    data = physics.data.sensordata
    side = names.PawSide(side).value
    if side == "back":
      return data[idx["back"]] + data[idx["under"]]
    return data[idx[side]].copy()

  def sole_load(self, physics, leg):
    """Normal force on paw `leg`'s sole touch site, N (leg: index in LF, RF, LH, RH)."""
    return float(physics.data.sensordata[self.indices(physics).sole_adr[leg]])

  def joints_pos(self, physics):
    return physics.data.qpos[self.indices(physics).qpos]

  def joints_vel(self, physics):
    return physics.data.qvel[self.indices(physics).qvel]

  def imu(self, physics, sensor):
    """Trunk IMU reading: `sensor` in `gyro`, `accelerometer`, `velocimeter`."""
    return physics.data.sensordata[getattr(self.indices(physics), sensor)].copy()

  def world_zaxis(self, physics):
    """The world's z axis in the trunk frame."""
    return physics.data.xmat[self.indices(physics).trunk_body][6:9].copy()

  def toe_x(self, physics, leg):
    """x of the front face (toe) of paw `leg` (index in LF, RF, LH, RH), m."""
    geom = self.indices(physics).paw_geoms[leg]
    half_length = physics.model.geom_size[geom, 0]
    return float(physics.data.geom_xpos[geom, 0]
                 + half_length * physics.data.geom_xmat[geom, 0])

  def paw_length(self, physics, leg):
    """Length of paw `leg` along its x axis, m."""
    return 2.0 * float(physics.model.geom_size[self.indices(physics).paw_geoms[leg], 0])

  def paw_height(self, physics, leg):
    """Height of the lowest corner of paw `leg`'s box above z = 0, m."""
    geom = self.indices(physics).paw_geoms[leg]
    xmat = physics.data.geom_xmat[geom]
    half = physics.model.geom_size[geom]
    return float(physics.data.geom_xpos[geom, 2]
                 - abs(xmat[6]) * half[0] - abs(xmat[7]) * half[1] - abs(xmat[8]) * half[2])

  def trunk_position(self, physics):
    """World position of the trunk, m."""
    return physics.data.xpos[self.indices(physics).trunk_body].copy()

  def trunk_zaxis(self, physics):
    """The trunk's z axis in world coordinates (a unit vector; z > 0 when upright)."""
    return physics.data.xmat[self.indices(physics).trunk_body].reshape(3, 3)[:, 2].copy()


class _Indices:
  """Resolved physics indices of one compiled model."""

  def __init__(self, walker, physics):
    bind = physics.bind
    self.qpos = np.asarray(bind(walker.joints).qposadr, dtype=int)
    self.qvel = np.asarray(bind(walker.joints).dofadr, dtype=int)
    self.hip_qpos = np.asarray(bind(walker.hip_pitch_joints).qposadr, dtype=int)
    self.ctrl = np.asarray(bind(walker.actuators).element_id, dtype=int)
    # The walker's actuators are usually the model's only ones, in order: a slice.
    contiguous = np.array_equal(self.ctrl, self.ctrl[0] + np.arange(self.ctrl.size))
    self.ctrl_slice = (slice(int(self.ctrl[0]), int(self.ctrl[0]) + self.ctrl.size)
                       if contiguous else self.ctrl)
    self.trunk_body = int(bind(walker.root_body).element_id)
    self.paw_bodies = np.asarray(bind(walker.paw_bodies).element_id, dtype=int)
    self.paw_geoms = np.asarray(bind(walker.paw_geoms).element_id, dtype=int)
    self.touch = {side: _contiguous(bind(walker.touch_sensors(side)).adr)
                  for side in names.PAW_TOUCH_SITES}
    # sensordata address of each paw's sole touch (LF, RF, LH, RH).
    self.sole_adr = np.arange(self.touch["sole"].start, self.touch["sole"].stop)
    self.gyro = _contiguous(bind([walker._gyro]).adr, width=3)  # pylint: disable=protected-access
    self.accelerometer = _contiguous(bind([walker._accelerometer]).adr, width=3)  # pylint: disable=protected-access
    self.velocimeter = _contiguous(bind([walker._velocimeter]).adr, width=3)  # pylint: disable=protected-access
    # The freejoint (added by the arena) sits on the trunk or on its attachment frame.
    body = self.trunk_body
    jnt = physics.model.body_jntadr[body]
    if jnt < 0:
      jnt = physics.model.body_jntadr[physics.model.body_parentid[body]]
    self.root_qpos = int(physics.model.jnt_qposadr[jnt]) if jnt >= 0 else None
    self.root_qvel = int(physics.model.jnt_dofadr[jnt]) if jnt >= 0 else None


def _contiguous(adr, width=1):
  """A slice over sensor addresses that are consecutive (each `width` wide)."""
  adr = np.asarray(adr, dtype=int).reshape(-1)
  if not np.array_equal(adr, adr[0] + width * np.arange(adr.size)):
    raise ValueError(f"sensors expected to be consecutive in the MJCF, got adr={adr}")
  return slice(int(adr[0]), int(adr[0]) + width * adr.size)


class QuadrupedObservables(composer.Observables):
  """Observables of the quadruped (see the module docstring for units)."""

  @composer.observable
  def hip_angles(self):
    return observable.Generic(self._entity.hip_angles)

  @composer.observable
  def sole_touch(self):
    return observable.Generic(functools.partial(self._entity.touch, side="sole"))

  @composer.observable
  def paw_fore_touch(self):
    return observable.Generic(functools.partial(self._entity.touch, side="fore"))

  @composer.observable
  def paw_back_touch(self):
    return observable.Generic(functools.partial(self._entity.touch, side="back"))

  @composer.observable
  def joints_pos(self):
    return observable.Generic(self._entity.joints_pos)

  @composer.observable
  def joints_vel(self):
    return observable.Generic(self._entity.joints_vel)

  @composer.observable
  def sensors_gyro(self):
    return observable.Generic(functools.partial(self._entity.imu, sensor="gyro"))

  @composer.observable
  def sensors_accelerometer(self):
    return observable.Generic(functools.partial(self._entity.imu, sensor="accelerometer"))

  @composer.observable
  def sensors_velocimeter(self):
    return observable.Generic(functools.partial(self._entity.imu, sensor="velocimeter"))

  @composer.observable
  def world_zaxis(self):
    return observable.Generic(self._entity.world_zaxis)

  @property
  def proprioception(self):
    return [self.hip_angles, self.joints_pos, self.joints_vel]

  @property
  def touch(self):
    return [self.sole_touch, self.paw_fore_touch, self.paw_back_touch]
