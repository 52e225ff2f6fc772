"""The controller's body schema agrees with the robot it describes."""

import numpy as np
import pytest

from stepover_suite.common import body_schema
from stepover_suite.common import constants as names
from stepover_suite import suite


def _random_postures(seed, n=5):
  """(physics, walker, views, hip, knee) of `n` random leg postures, trunk level."""
  env = suite.walk(random=0)
  env.reset()
  physics, walker = env.physics, env.task.walker
  views = walker.indices(physics)
  rng = np.random.default_rng(seed)
  for _ in range(n):
    hip, knee = rng.uniform(-0.5, 0.5, 4), rng.uniform(-0.3, 0.3, 4)
    qpos = physics.data.qpos[views.qpos].copy()
    qpos[1::3], qpos[2::3] = hip, knee
    physics.data.qpos[views.qpos] = qpos
    walker.set_pose(physics, position=[0.0, 0.0, 0.5], quaternion=[1.0, 0.0, 0.0, 0.0])
    physics.forward()
    yield physics, walker, views, hip, knee


def test_toe_places_match_the_model_for_any_joint_angles():
  for physics, walker, views, hip, knee in _random_postures(0):
    toe, _ = body_schema.paw_x(hip, knee)
    trunk_x = float(physics.data.xpos[views.trunk_body, 0])
    model = [walker.toe_x(physics, leg) - trunk_x for leg in range(len(names.LEGS))]
    np.testing.assert_allclose(toe, model, atol=1e-9)


def test_the_beams_hit_where_the_schema_says():
  env = suite.walk(random=0)
  env.reset()
  origins, directions = env.task.ir_array.beams(env.physics)
  # A beam's pitch below the horizontal, as the schema has it.
  pitch = np.arcsin(-directions[:, 2])
  np.testing.assert_allclose(pitch, body_schema.IR_PITCH, atol=2e-4)
  mount = env.task.walker.mjcf_model.find("site", names.IR_MOUNT_SITE)
  assert mount.pos[0] == pytest.approx(body_schema.IR_MOUNT_X)
  assert mount.pos[1] == pytest.approx(body_schema.IR_MOUNT_Y)


def test_the_hips_lie_across_the_trunk_where_the_schema_says():
  walker = suite.walk(random=0).task.walker
  for leg, name in enumerate(names.LEGS):
    hip = walker.mjcf_model.find("body", f"{name}_hip")
    assert tuple(hip.pos[:2]) == pytest.approx(
        (body_schema.HIP_X[leg], body_schema.HIP_Y[leg]))


def test_no_toe_is_farther_than_reach_from_the_trunk_in_any_posture():
  env = suite.walk(random=0)
  env.reset()
  physics, walker = env.physics, env.task.walker
  views = walker.indices(physics)
  limits = physics.model.jnt_range[physics.bind(walker.joints).element_id]
  rng = np.random.default_rng(1)
  farthest = 0.0
  for _ in range(200):
    physics.data.qpos[views.qpos] = rng.uniform(limits[:, 0], limits[:, 1])
    pitch = rng.uniform(-1.2, 1.2)   # rad: the trunk pitched up to ±69°
    walker.set_pose(physics, position=[0.0, 0.0, 0.5],
                    quaternion=[np.cos(pitch / 2), 0.0, np.sin(pitch / 2), 0.0])
    physics.forward()
    trunk_x = float(physics.data.xpos[views.trunk_body, 0])
    for leg in range(len(names.LEGS)):
      farthest = max(farthest, abs(walker.toe_x(physics, leg) - trunk_x))
  assert 0.15 < farthest <= body_schema.REACH


def test_sole_heights_match_the_model_for_any_joint_angles():
  for physics, walker, views, hip, knee in _random_postures(2):
    pitch_ids = physics.bind(walker.hip_pitch_joints).element_id
    for leg in range(len(names.LEGS)):
      body = views.paw_bodies[leg]
      bottom = physics.data.xpos[body] + physics.data.xmat[body].reshape(3, 3) @ [
          0.0, 0.0, 2 * body_schema.PAW_CENTRE_Z]
      hip_z = physics.data.xanchor[pitch_ids[leg], 2]
      assert body_schema.sole_z(hip[leg], knee[leg], leg) == pytest.approx(
          bottom[2] - hip_z, abs=1e-9)
