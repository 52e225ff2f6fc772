"""The quadruped entity: MJCF compiles and steps cleanly, observables are well formed."""

import functools

import mujoco
import numpy as np
import pytest
from dm_control import mjcf

from stepover_suite.entities import assets
from stepover_suite.entities import quadruped
from stepover_suite import suite
from stepover_suite.common import gaits


@pytest.mark.parametrize("filename", ["quadruped.xml", "ir_array.xml", "arena.xml"])
def test_each_mjcf_compiles(filename):
  model = mujoco.MjModel.from_xml_path(assets.xml_path(filename))
  assert model.nbody >= 1


def test_walker_mass_and_shape():
  walker = quadruped.Quadruped()
  physics = mjcf.Physics.from_mjcf_model(walker.mjcf_model)
  total = float(np.sum(physics.model.body_mass))
  assert 1.5 <= total <= 2.0   # a small quadruped: 1.5-2 kg
  assert len(walker.actuators) == 12 and len(walker.joints) == 12
  # Force limit near a Dynamixel AX-12's.
  assert np.allclose(physics.bind(walker.actuators).forcerange, [[-1.5, 1.5]] * 12)


def test_full_model_steps_one_second_under_random_controls_without_warnings():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  env.reset()
  physics = env.physics
  rng = np.random.default_rng(0)
  lo, hi = physics.model.actuator_ctrlrange.T
  for _ in range(int(1.0 / physics.model.opt.timestep)):
    physics.data.ctrl[:] = rng.uniform(lo, hi)
    mujoco.mj_step(physics.model.ptr, physics.data.ptr)
  assert np.all(np.isfinite(physics.data.qpos))
  assert physics.data.warning.number.sum() == 0, physics.data.warning.number


def test_every_observable_is_finite_with_its_declared_shape():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0})
  spec = env.observation_spec()
  expected = {"ir_ranges": (10,), "hip_angles": (4,), "sole_touch": (4,),
              "paw_fore_touch": (4,), "paw_back_touch": (4,), "stepover_cue": (1,),
              "gait": (3,)}
  for key, shape in expected.items():
    assert spec[key].shape == shape, key
  ts = env.reset()
  for _ in range(50):
    for key, value in ts.observation.items():
      value = np.asarray(value)
      assert value.ndim >= 1, key
      assert value.shape == spec[key].shape, key
      assert np.all(np.isfinite(value)), key
    ts = env.step(np.zeros(12) + env.physics.data.ctrl)


def test_standing_paws_load_the_soles_not_the_sides():
  env = suite.load("stepover", "walk", task_kwargs={"random": 0, "noise": False})
  env.reset()
  stand = env.physics.data.ctrl.copy()
  for _ in range(60):
    ts = env.step(stand)
  weight = 9.81 * float(np.sum(env.physics.model.body_mass))
  sole = ts.observation["sole_touch"]
  assert np.sum(sole) == pytest.approx(weight, rel=0.1)
  assert np.all(ts.observation["paw_fore_touch"] == 0)
  assert np.all(ts.observation["paw_back_touch"] == 0)
  # It stands in its start pose: the CPG's posture at the start of a stride.
  hips = ts.observation["hip_angles"]
  assert np.allclose(hips, gaits.start_posture()[1::3], atol=np.deg2rad(2))


def test_a_target_beyond_the_action_spec_acts_as_its_bound():
  from stepover_suite import suite  # pylint: disable=g-import-not-at-top

  def qpos_after(target):
    env = suite.load("stepover", "walk", task_kwargs={"random": 0, "distance": 0.05,
                                                      "noise": False})
    env.reset()
    for _ in range(20):
      env.step(target(env.action_spec()))
    return env.physics.data.qpos.copy()

  beyond = qpos_after(lambda spec: np.full(spec.shape, 100.0))
  at_bound = qpos_after(lambda spec: spec.maximum.copy())
  np.testing.assert_allclose(beyond, at_bound)   # MuJoCo clamps ctrl to ctrlrange


def test_the_bound_readers_read_what_the_walkers_methods_read_as_new_arrays():
  env = suite.load("stepover", "course", task_kwargs={"random": 0})
  env.reset()
  physics, walker = env.physics, env.task._walker   # pylint: disable=protected-access
  methods = {"hip_angles": walker.hip_angles, "knee_angles": walker.knee_angles,
             "gyro": walker.gyro,
             **{side: functools.partial(walker.touch, side=side)
                for side in ("sole", "fore", "back")}}
  for _ in range(30):
    env.step(np.zeros(12) + physics.data.ctrl)
  v = walker.indices(physics)
  expected = {"hip_angles": physics.data.qpos[v.hip_qpos],
              "knee_angles": physics.data.qpos[v.knee_qpos],
              "gyro": physics.data.sensordata[v.gyro],
              "sole": physics.data.sensordata[v.touch_sole],
              "fore": physics.data.sensordata[v.touch_fore],
              "back": (physics.data.sensordata[v.touch_back]
                       + physics.data.sensordata[v.touch_under])}
  assert np.abs(physics.data.sensordata[v.touch_sole]).sum() > 0   # standing: loaded
  for name, method in methods.items():
    read = walker.reader(name, physics)
    first = read()
    np.testing.assert_array_equal(first, method(physics))
    np.testing.assert_array_equal(first, expected[name])
    first += 1.0   # a new array: the physics' own is untouched
    np.testing.assert_array_equal(read(), method(physics))


def test_the_trunk_yaw_is_the_heading_the_pose_was_given():
  env = suite.walk(random=0)
  env.reset()
  physics, walker = env.physics, env.task.walker
  for yaw in (-0.5, 0.0, 0.3, 2.0):   # rad, left positive
    walker.set_pose(physics, position=[0.0, 0.0, 0.5],
                    quaternion=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    physics.forward()
    assert walker.trunk_yaw(physics) == pytest.approx(yaw)
