"""The robot's knowledge of its own body: leg geometry for forward kinematics.

Shared vocabulary below tasks and controllers (as `gaits`): the numbers are those of
`xml/quadruped.xml` (`tests/test_body_schema.py` checks them against the compiled
model). A controller uses them to place its paws relative to its trunk from its hip
angle readings and its own knee commands (proprioception and efference copy), never
from the simulator.

Frames: x forward along the trunk, z up; a positive hip or knee angle swings the
distal segment forward (both joints turn about −y).
"""

import math

import numba
import numpy as np

from stepover_suite.common import constants
from stepover_suite.common import libm

HIP_X = np.array([0.08, 0.08, -0.08, -0.08])   # m: hips along the trunk, LF RF LH RH
HIP_Y = np.array([0.075, -0.075, 0.075, -0.075])   # m: hips across it (left +); the
                                                   # legs swing in the x-z plane
THIGH = 0.08                                    # m: hip to knee
SHANK = np.array([[0.06128, -0.05142]] * 2 + [[-0.06128, -0.05142]] * 2)   # m (x, z)
PAW_TILT = np.array([0.43633, 0.43633, -0.43633, -0.43633])   # rad: paw about −y
PAW_HALF_LENGTH = 0.01   # m
PAW_CENTRE_Z = -0.005    # m: the paw box's centre below the paw's origin
NUM_LEGS = len(constants.LEGS)
# m: no toe is farther than this from the trunk's origin along x, in any posture (the
# segments' lengths summed: hip offset, thigh, shank, the toe's offset in the paw).
REACH = float(np.max(np.abs(HIP_X)) + THIGH + np.max(np.hypot(SHANK[:, 0], SHANK[:, 1]))
              + PAW_HALF_LENGTH + abs(PAW_CENTRE_Z))
# Odometry scale: the stance paws' summed backward motion in the trunk frame (paw
# bottoms, from the hip and knee readings) over the trunk's travel, 0.979-0.990 across
# the three gaits, mean 0.984, on tuning seeds 50-52 (benchmarks/odometry.py;
# docs/decisions.md, "Memory of the bar").
ODOMETRY_GAIN = 1.0 / 0.984


# The IR array (xml/ir_array.xml on the trunk's `ir_mount` site): the bracket's x in the
# trunk frame, its standing height, and each beam's floor hit ahead of it, m.
IR_MOUNT_X = 0.1
IR_MOUNT_Y = -0.075
IR_MOUNT_HEIGHT = 0.175
IR_HIT_DISTANCES = np.linspace(0.08, 0.30, constants.NUM_IR_SENSORS)
IR_PITCH = libm.arctan2(IR_MOUNT_HEIGHT, IR_HIT_DISTANCES)   # rad below horizontal


@numba.njit(cache=True)
def paw_x_into(hip, knee, toe, sole):
  """Each paw's toe x (the front face, as `Quadruped.toe_x`) and sole-centre x in the
  trunk frame into `toe` and `sole`, m, from (4,) hip pitch and knee angles, rad
  (LF, RF, LH, RH). R(a) (x, z) = (x cos a − z sin a, x sin a + z cos a)."""
  for i in range(4):
    a = hip[i]
    b = a + knee[i]
    c = b + PAW_TILT[i]
    x = HIP_X[i] + THIGH * math.sin(a)
    x = x + SHANK[i, 0] * math.cos(b) - SHANK[i, 1] * math.sin(b)
    sin_c = math.sin(c)
    sole[i] = x - 2.0 * PAW_CENTRE_Z * sin_c
    toe[i] = x - PAW_CENTRE_Z * sin_c + PAW_HALF_LENGTH * math.cos(c)


def sole_z(hip, knee, leg):
  """Leg `leg`'s sole-centre height below its hip in the trunk frame, m (negative), from
  its hip pitch and knee angles, rad: the z of the chain `paw_x_into` follows."""
  a = float(hip)
  b = a + float(knee)
  c = b + PAW_TILT[leg]
  return (-THIGH * math.cos(a) + SHANK[leg, 0] * math.sin(b) + SHANK[leg, 1] * math.cos(b)
          + 2.0 * PAW_CENTRE_Z * math.cos(c))


def paw_x(hip, knee):
  """(toe x, sole-centre x) of each paw in the trunk frame, m (`paw_x_into`)."""
  toe, sole = np.empty(NUM_LEGS), np.empty(NUM_LEGS)
  paw_x_into(np.asarray(hip, dtype=float), np.asarray(knee, dtype=float), toe, sole)
  return toe, sole
