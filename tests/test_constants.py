"""Every MJCF name in constants.py exists in the XML, and the XML's key names are there."""

import mujoco
import pytest

from stepover_suite.entities import assets
from stepover_suite.common import constants as names


def _names(model, objtype, count):
  return {mujoco.mj_id2name(model, objtype, i) for i in range(count)}


@pytest.fixture(scope="module")
def quadruped():
  return mujoco.MjModel.from_xml_path(assets.xml_path("quadruped.xml"))


def test_quadruped_names_exist(quadruped):
  m = quadruped
  joints = _names(m, mujoco.mjtObj.mjOBJ_JOINT, m.njnt)
  actuators = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)]
  sensors = _names(m, mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor)
  sites = _names(m, mujoco.mjtObj.mjOBJ_SITE, m.nsite)
  bodies = _names(m, mujoco.mjtObj.mjOBJ_BODY, m.nbody)
  geoms = _names(m, mujoco.mjtObj.mjOBJ_GEOM, m.ngeom)
  assert set(names.JOINT_NAMES) == joints
  # The action order is the actuator order: LF, RF, LH, RH x roll, pitch, knee.
  assert tuple(actuators) == names.ACTUATOR_NAMES
  for leg in names.LEGS:
    assert names.paw_body(leg) in bodies
    assert names.paw_geom(leg) in geoms
    for side in names.PAW_TOUCH_SITES:
      assert names.paw_touch_site(leg, side) in sites
      assert names.paw_touch_sensor(leg, side) in sensors
  assert {names.IMU_SITE, names.IR_MOUNT_SITE} <= sites
  assert {names.GYRO_SENSOR, names.ACCELEROMETER_SENSOR, names.VELOCIMETER_SENSOR} <= sensors
  assert names.TRUNK_BODY in bodies and names.TRUNK_GEOM in geoms


def test_ir_and_arena_names_exist():
  ir = mujoco.MjModel.from_xml_path(assets.xml_path("ir_array.xml"))
  assert _names(ir, mujoco.mjtObj.mjOBJ_SITE, ir.nsite) == set(names.IR_SITES)
  assert _names(ir, mujoco.mjtObj.mjOBJ_SENSOR, ir.nsensor) == set(names.IR_SENSORS)
  arena = mujoco.MjModel.from_xml_path(assets.xml_path("arena.xml"))
  geoms = _names(arena, mujoco.mjtObj.mjOBJ_GEOM, arena.ngeom)
  assert {names.FLOOR_GEOM, names.OBSTACLE_GEOM} <= geoms
  assert names.OBSTACLE_BODY in _names(arena, mujoco.mjtObj.mjOBJ_BODY, arena.nbody)


def test_joint_class_keeps_range_and_ctrlrange_together(quadruped):
  m = quadruped
  for i in range(m.nu):
    joint = m.actuator_trnid[i, 0]
    assert m.actuator_ctrlrange[i].tolist() == pytest.approx(m.jnt_range[joint].tolist())
