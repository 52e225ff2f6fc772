"""The Bioloid-like quadruped walker (composer Entity; MJCF in `xml/quadruped.xml`).

Observables (all at least 1-D, legs in LF, RF, LH, RH order):
  hip_angles       (4)  hip pitch ("hip swing") joint angles, rad.
  knee_angles      (4)  knee joint angles, rad (exported by the four-leg tasks).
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

The module is longer than most: the entity owns its MJCF handles, observables, action
path and the compiled paw kinematics that read them (`paw_geometry`, `paw_low_over`).
"""

import functools
import math

import numba
import numpy as np
from dm_control import composer
from dm_control import mjcf

from stepover_suite.entities import assets
from stepover_suite.common import constants as names
from stepover_suite.common import noise as noise_lib
from stepover_suite.entities import observables as observables_lib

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
    self._knee_joints = tuple(find("joint", n) for n in names.KNEE_JOINTS)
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
  def knee_joints(self):
    return self._knee_joints

  def leg_geoms(self, leg):
    """Every geom of leg `leg` (index in LF, RF, LH, RH): hip, thigh, shank, paw."""
    return self._mjcf_root.find("body", names.hip_body(names.LEGS[leg])).find_all("geom")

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
    if type(action) is not np.ndarray or action.dtype != np.float64:  # pylint: disable=unidiomatic-typecheck
      action = np.asarray(action, dtype=float)
    if action.shape != (len(self._actuators),):
      raise ValueError(
          f"The action must be {len(self._actuators)} joint position targets in radians "
          f"(LF, RF, LH, RH x roll, pitch, knee), got shape {action.shape}.")
    # A finite sum has only finite terms; only an overflowing one needs the full check
    # (summed as a list of floats: cheaper than a numpy reduction over 12 values).
    if not math.isfinite(sum(action.tolist())) and not np.isfinite(action).all():
      raise ValueError(f"The action must be finite, got {action!r}.")
    return action

  def apply_action(self, physics, action, random_state):
    """Writes the 12 joint targets (rad), plus actuator noise, to the servos.

    A target outside the action spec's bounds (the actuators' `ctrlrange`) is clipped
    to it by MuJoCo, as in every dm_control task: finite values are never refused.
    """
    action = self.validate_action(action)
    if self._actuator_noise is not None:
      action = action + self._actuator_noise.draw(random_state)
    v = self.indices(physics)
    v.ctrl_view[v.ctrl_slice] = action

  # -- Fast indices -----------------------------------------------------------------

  def after_compile(self, physics, random_state):
    del random_state
    self._indices = _Indices(self, physics)

  def indices(self, physics):
    """Indices into, and views of, `physics`' arrays for this walker (resolved once
    per compiled model; `after_compile` does it in an environment)."""
    idx = self._indices
    if idx is not None:
      for seen in idx.physics:
        if physics is seen:
          return idx
      if physics.data.ptr is idx.data_ptr:   # the same physics through another handle
        idx.physics.append(physics)
        return idx
    self._indices = _Indices(self, physics)
    return self._indices

  # -- Readings (the observables' callables; also used by tasks) ----------------
  # They read the arrays of `physics.data` through views and indices resolved once per
  # compiled model (`_Indices`): they run at every control step.

  def hip_angles(self, physics):
    """Hip pitch angles, rad (LF, RF, LH, RH)."""
    return self.indices(physics).read["hip_angles"]()

  def knee_angles(self, physics):
    """Knee angles, rad (LF, RF, LH, RH)."""
    return self.indices(physics).read["knee_angles"]()

  def touch(self, physics, side):
    """Normal force on the four paws' `side` touch sensors, N (LF, RF, LH, RH).

    `side` is a `constants.PawSide` or its name (`sole`, `fore` or `back`); the
    back-side sensor sums the back face and the underside sites (xml/quadruped.xml).
    """
    name = getattr(side, "value", side)
    if name not in names.PAW_TOUCH_SIDES:
      raise ValueError(f"Unknown paw side {side!r}; allowed: {names.PAW_TOUCH_SIDES}.")
    return self.indices(physics).read[name]()

  def reader(self, name, physics):
    """The zero-argument callable that reads `name` (`hip_angles`, `knee_angles`,
    `sole`, `fore`, `back` or `gyro`) on `physics` as its method does, without
    resolving the indices at each call (valid until the next compile)."""
    return self.indices(physics).read[name]

  def view(self, name, physics):
    """The view of `physics`' arrays that reading `name` copies, or None if it is
    not one view (valid until the next compile)."""
    return self.indices(physics).views[name]

  def sole_load(self, physics, leg):
    """Normal force on paw `leg`'s sole touch site, N (leg: index in LF, RF, LH, RH)."""
    v = self.indices(physics)
    return float(v.sensordata[v.sole_adr[leg]])

  def joints_pos(self, physics):
    v = self.indices(physics)
    return v.qpos_view[v.qpos]

  def joints_vel(self, physics):
    v = self.indices(physics)
    return v.qvel_view[v.qvel]

  def imu(self, physics, sensor):
    """Trunk IMU reading: `sensor` in `gyro`, `accelerometer`, `velocimeter`."""
    v = self.indices(physics)
    return v.sensordata[getattr(v, sensor)].copy()

  def gyro(self, physics):
    """The trunk's angular velocity in its own frame, rad/s (`imu(physics, "gyro")`)."""
    return self.indices(physics).read["gyro"]()

  def world_zaxis(self, physics):
    """The world's z axis in the trunk frame."""
    v = self.indices(physics)
    return v.xmat[v.trunk_body][6:9].copy()

  def toe_x(self, physics, leg):
    """x of the front face (toe) of paw `leg` (index in LF, RF, LH, RH), m."""
    v = self.indices(physics)
    geom = v.paw_geom_list[leg]
    return float(v.geom_xpos[geom, 0] + v.geom_size[geom, 0] * v.geom_xmat[geom, 0])

  def paw_length(self, physics, leg):
    """Length of paw `leg` along its x axis, m."""
    v = self.indices(physics)
    return 2.0 * float(v.geom_size[v.paw_geom_list[leg], 0])

  def paw_height(self, physics, leg):
    """Height of the lowest corner of paw `leg`'s box above z = 0, m."""
    v = self.indices(physics)
    geom = v.paw_geom_list[leg]
    m = v.geom_xmat[geom]
    h = v.geom_size[geom]
    return float(v.geom_xpos[geom, 2]
                 - abs(m[6]) * h[0] - abs(m[7]) * h[1] - abs(m[8]) * h[2])

  def paw_xy(self, physics, leg):
    """(x, y) of paw `leg`'s centre, m."""
    v = self.indices(physics)
    g = v.paw_geom_list[leg]
    return float(v.geom_xpos[g, 0]), float(v.geom_xpos[g, 1])

  def paw_toes_and_heights(self, physics, out=None):
    """(toe x, lowest corner height) of the four paws, m, in one call (`toe_x` and
    `paw_height` of each leg); `out`: an optional (2, 4) array to fill."""
    v = self.indices(physics)
    out = np.empty((2, len(names.LEGS))) if out is None else out
    paw_geometry(v.geom_xpos, v.geom_xmat, v.geom_size, v.paw_geoms, out)
    return out[0], out[1]

  def paw_height_over(self, physics, leg, x0, x1):
    """Lowest height above z = 0 of paw `leg`'s box (its x-z outline) over the span
    x0 <= x <= x1, m; +inf if the paw is not over the span."""
    v = self.indices(physics)
    return float(paw_low_over(v.geom_xpos, v.geom_xmat, v.geom_size,
                              v.paw_geom_list[leg], float(x0), float(x1)))

  def trunk_position(self, physics):
    """World position of the trunk, m."""
    v = self.indices(physics)
    return v.xpos[v.trunk_body].copy()

  def trunk_yaw(self, physics):
    """The trunk's heading: its x axis' angle about the world's z from the world's x,
    rad (left, counter-clockwise seen from above, positive)."""
    v = self.indices(physics)
    m = v.xmat[v.trunk_body]
    return math.atan2(m[3], m[0])

  def trunk_zaxis(self, physics):
    """The trunk's z axis in world coordinates (a unit vector; z > 0 when upright)."""
    v = self.indices(physics)
    return v.xmat[v.trunk_body].reshape(3, 3)[:, 2].copy()


_OUTLINE = np.array([[0, 1], [1, 3], [3, 2], [2, 0]])   # the outline's edges


@numba.njit(cache=True)
def paw_geometry(xpos, xmat, size, geoms, out):
  """Toe x (front face centre) and lowest corner z of each paw box (geom ids `geoms`)
  into `out` (2 × n), m, from MuJoCo's geom_xpos, geom_xmat and geom_size."""
  for k in range(geoms.shape[0]):
    g = geoms[k]
    out[0, k] = xpos[g, 0] + size[g, 0] * xmat[g, 0]
    out[1, k] = (xpos[g, 2] - abs(xmat[g, 6]) * size[g, 0] - abs(xmat[g, 7]) * size[g, 1]
                 - abs(xmat[g, 8]) * size[g, 2])


@numba.njit(cache=True)
def paw_low_over(xpos, xmat, size, g, x0, x1):
  """Lowest z of geom `g`'s box outline in the x-z plane over x0 <= x <= x1, m; +inf
  if the outline is not over the span (`Quadruped.paw_height_over`)."""
  # The outline's corners (x, z): ±h0 along the box's x axis, ±h2 along its z axis,
  # in the order (−,−), (−,+), (+,−), (+,+).
  ax, az = xmat[g, 0] * size[g, 0], xmat[g, 6] * size[g, 0]
  bx, bz = xmat[g, 2] * size[g, 2], xmat[g, 8] * size[g, 2]
  cx, cz = np.empty(4), np.empty(4)
  for i in range(4):
    sx = -1.0 if i < 2 else 1.0
    sz = -1.0 if i % 2 == 0 else 1.0
    cx[i] = xpos[g, 0] + sx * ax + sz * bx
    cz[i] = xpos[g, 2] + sx * az + sz * bz
  lo, hi = max(x0, cx.min()), min(x1, cx.max())
  if lo > hi:
    return np.inf
  # The lower boundary of a convex outline is lowest at a vertex or a span end.
  xs = np.empty(6)
  xs[0], xs[1] = lo, hi
  n = 2
  for i in range(4):
    if lo <= cx[i] <= hi:
      xs[n] = cx[i]
      n += 1
  best = np.inf
  for j in range(n):
    x = xs[j]
    for e in range(4):
      a, b = _OUTLINE[e, 0], _OUTLINE[e, 1]
      xa, za, xb, zb = cx[a], cz[a], cx[b], cz[b]
      if min(xa, xb) - 1e-12 <= x <= max(xa, xb) + 1e-12:
        z = za if abs(xb - xa) < 1e-12 else za + (zb - za) * (x - xa) / (xb - xa)
        best = min(best, z)
  return best


class _Indices:
  """Resolved physics indices of one compiled model."""

  def __init__(self, walker, physics):
    bind = physics.bind
    self.qpos = np.asarray(bind(walker.joints).qposadr, dtype=int)
    self.qvel = np.asarray(bind(walker.joints).dofadr, dtype=int)
    self.hip_qpos = np.asarray(bind(walker.hip_pitch_joints).qposadr, dtype=int)
    self.knee_qpos = np.asarray(bind(walker.knee_joints).qposadr, dtype=int)
    self.ctrl = np.asarray(bind(walker.actuators).element_id, dtype=int)
    # The walker's actuators are usually the model's only ones, in order: a slice.
    contiguous = np.array_equal(self.ctrl, self.ctrl[0] + np.arange(self.ctrl.size))
    self.ctrl_slice = (slice(int(self.ctrl[0]), int(self.ctrl[0]) + self.ctrl.size)
                       if contiguous else self.ctrl)
    self.trunk_body = int(bind(walker.root_body).element_id)
    self.paw_bodies = np.asarray(bind(walker.paw_bodies).element_id, dtype=int)
    self.paw_geoms = np.asarray(bind(walker.paw_geoms).element_id, dtype=int)
    self.paw_geom_list = [int(g) for g in self.paw_geoms]
    # Views of this physics' arrays (valid for the life of its MjData and MjModel,
    # i.e. until the next compile, when `after_compile` resolves them again).
    data, model = physics.data, physics.model
    self.physics, self.data_ptr = [physics], data.ptr
    self.sensordata, self.ctrl_view = data.sensordata, data.ctrl
    self.qpos_view, self.qvel_view = data.qpos, data.qvel
    self.xpos, self.xmat = data.xpos, data.xmat
    self.geom_xpos, self.geom_xmat = data.geom_xpos, data.geom_xmat
    self.geom_size = model.geom_size
    self.touch = {side: _contiguous(bind(walker.touch_sensors(side)).adr)
                  for side in names.PAW_TOUCH_SITES}
    self.touch_sole, self.touch_fore = self.touch["sole"], self.touch["fore"]
    self.touch_back, self.touch_under = self.touch["back"], self.touch["under"]
    # sensordata address of each paw's sole touch (LF, RF, LH, RH).
    self.sole_adr = np.arange(self.touch["sole"].start, self.touch["sole"].stop)
    self.gyro = _contiguous(bind([walker._gyro]).adr, width=3)  # pylint: disable=protected-access
    self.accelerometer = _contiguous(bind([walker._accelerometer]).adr, width=3)  # pylint: disable=protected-access
    self.velocimeter = _contiguous(bind([walker._velocimeter]).adr, width=3)  # pylint: disable=protected-access
    # The per-step readings: the views they copy (None: not one view), and each as a
    # zero-argument callable returning a new array (`observables.FreshGeneric`'s
    # `view` and `bind`).
    sensordata, qpos = self.sensordata, self.qpos_view
    self.views = {"hip_angles": _view(qpos, self.hip_qpos),
                  "knee_angles": _view(qpos, self.knee_qpos),
                  "sole": sensordata[self.touch_sole],
                  "fore": sensordata[self.touch_fore],
                  "back": None,
                  "gyro": sensordata[self.gyro]}
    self.read = {name: view.copy for name, view in self.views.items()
                 if view is not None}
    for name, index in (("hip_angles", self.hip_qpos), ("knee_angles", self.knee_qpos)):
      self.read.setdefault(name, functools.partial(qpos.take, index))
    self.read["back"] = functools.partial(np.add, sensordata[self.touch_back],
                                          sensordata[self.touch_under])
    # The freejoint (added by the arena) sits on the trunk or on its attachment frame.
    body = self.trunk_body
    jnt = physics.model.body_jntadr[body]
    if jnt < 0:
      jnt = physics.model.body_jntadr[physics.model.body_parentid[body]]
    self.root_qpos = int(physics.model.jnt_qposadr[jnt]) if jnt >= 0 else None
    self.root_qvel = int(physics.model.jnt_dofadr[jnt]) if jnt >= 0 else None


def _view(array, index):
  """The strided view of `array` at `index` if the indices are evenly spaced (its copy
  is `array[index]`), else None."""
  index = np.asarray(index, dtype=int)
  step = int(index[1] - index[0]) if index.size > 1 else 1
  if step > 0 and np.array_equal(index, index[0] + step * np.arange(index.size)):
    return array[int(index[0]):int(index[-1]) + 1:step]
  return None


def _contiguous(adr, width=1):
  """A slice over sensor addresses that are consecutive (each `width` wide)."""
  adr = np.asarray(adr, dtype=int).reshape(-1)
  if not np.array_equal(adr, adr[0] + width * np.arange(adr.size)):
    raise ValueError(f"sensors expected to be consecutive in the MJCF, got adr={adr}")
  return slice(int(adr[0]), int(adr[0]) + width * adr.size)


class QuadrupedObservables(composer.Observables):
  """Observables of the quadruped (see the module docstring for units)."""

  def _reading(self, key):
    """A `FreshGeneric` of the walker's reader `key` (`Quadruped.reader`)."""
    reader = functools.partial(self._entity.reader, key)
    return observables_lib.FreshGeneric(lambda physics: reader(physics)(), bind=reader,
                                        view=functools.partial(self._entity.view, key))

  @composer.observable
  def hip_angles(self):
    return self._reading("hip_angles")

  @composer.observable
  def knee_angles(self):
    return self._reading("knee_angles")

  @composer.observable
  def sole_touch(self):
    return self._reading("sole")

  @composer.observable
  def paw_fore_touch(self):
    return self._reading("fore")

  @composer.observable
  def paw_back_touch(self):
    return self._reading("back")

  @composer.observable
  def joints_pos(self):
    return observables_lib.FreshGeneric(self._entity.joints_pos)

  @composer.observable
  def joints_vel(self):
    return observables_lib.FreshGeneric(self._entity.joints_vel)

  @composer.observable
  def sensors_gyro(self):
    return self._reading("gyro")

  @composer.observable
  def sensors_accelerometer(self):
    return observables_lib.FreshGeneric(
        functools.partial(self._entity.imu, sensor="accelerometer"))

  @composer.observable
  def sensors_velocimeter(self):
    return observables_lib.FreshGeneric(
        functools.partial(self._entity.imu, sensor="velocimeter"))

  @composer.observable
  def world_zaxis(self):
    return observables_lib.FreshGeneric(self._entity.world_zaxis)

  @property
  def proprioception(self):
    return [self.hip_angles, self.joints_pos, self.joints_vel]

  @property
  def touch(self):
    return [self.sole_touch, self.paw_fore_touch, self.paw_back_touch]
