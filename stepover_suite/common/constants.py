"""Every MJCF name of the suite, written once.

The MJCF files in `xml/` use exactly these names; the entities look their elements up
through this module, so renaming an element means changing it here and in the XML
(`tests/test_constants.py` checks that the two agree).

Legs are ordered LF, RF, LH, RH (left fore, right fore, left hind, right hind) and each
leg's joints roll, pitch, knee: this is the order of the actuators, of the action
vector and of every 4-vector observable.
"""

import enum

LEGS = ("LF", "RF", "LH", "RH")
JOINTS_PER_LEG = ("hip_roll", "hip_pitch", "knee")
FORE_LEGS = ("LF", "RF")
RIGHT_FORE = "RF"
RIGHT_FORE_INDEX = LEGS.index(RIGHT_FORE)

# Quadruped (xml/quadruped.xml).
QUADRUPED_MODEL = "quadruped"
TRUNK_BODY = "trunk"
TRUNK_GEOM = "trunk"
IMU_SITE = "imu"
IR_MOUNT_SITE = "ir_mount"
TRACKING_CAMERA = "side"
GYRO_SENSOR = "gyro"
ACCELEROMETER_SENSOR = "accelerometer"
VELOCIMETER_SENSOR = "velocimeter"


def joint_name(leg, joint):
  """MJCF name of one joint, e.g. `joint_name("RF", "knee") == "RF_knee"`."""
  return f"{leg}_{joint}"


def actuator_name(leg, joint):
  """MJCF name of the position actuator driving `joint_name(leg, joint)`."""
  return f"{leg}_{joint}"


def hip_body(leg):
  """The body of a leg's hip: the leg's root (its geoms are all below it)."""
  return f"{leg}_hip"


def paw_body(leg):
  return f"{leg}_paw"


def paw_geom(leg):
  return f"{leg}_paw"


class PawSide(str, enum.Enum):
  """A side of a paw that senses touch: its underside, front or back face."""
  SOLE = "sole"
  FORE = "fore"
  BACK = "back"


PAW_TOUCH_SIDES = tuple(side.value for side in PawSide)
LEFT_FORE_INDEX = LEGS.index("LF")
# MJCF touch sites per paw; the back-side sensor reads "back" + "under".
PAW_TOUCH_SITES = ("sole", "fore", "back", "under")


def paw_touch_site(leg, side):
  """Touch site of a paw: `side` in `PAW_TOUCH_SITES`."""
  return f"{leg}_{side}"


def paw_touch_sensor(leg, side):
  return f"{leg}_{side}_touch"


JOINT_NAMES = tuple(joint_name(l, j) for l in LEGS for j in JOINTS_PER_LEG)
ACTUATOR_NAMES = tuple(actuator_name(l, j) for l in LEGS for j in JOINTS_PER_LEG)
HIP_PITCH_JOINTS = tuple(joint_name(l, "hip_pitch") for l in LEGS)
KNEE_JOINTS = tuple(joint_name(l, "knee") for l in LEGS)

# IR array (xml/ir_array.xml).
IR_MODEL = "ir_array"
IR_BRACKET_BODY = "bracket"
NUM_IR_SENSORS = 10


def ir_site(k):
  """Site of rangefinder `k`, 1-based as in the paper (1 nearest, 10 farthest)."""
  return f"ir{k:02d}"


def ir_sensor(k):
  return f"ir{k:02d}_range"


IR_SITES = tuple(ir_site(k) for k in range(1, NUM_IR_SENSORS + 1))
IR_SENSORS = tuple(ir_sensor(k) for k in range(1, NUM_IR_SENSORS + 1))

# Arena (xml/arena.xml).
ARENA_MODEL = "stepover_arena"
FLOOR_GEOM = "floor"
OBSTACLE_BODY = "obstacle"
OBSTACLE_GEOM = "obstacle"
# Built by the arena on rough ground (not in the XML).
TERRAIN_HFIELD = "terrain"
TERRAIN_GEOM = "terrain"


def paw_pad(k):
  """Body and geom of the pad paw `k` stands on, on rough ground."""
  return f"paw_pad_{k}"



def obstacle_body(k):
  """Body of bar `k` (0: the MJCF's `obstacle`; the others are built by the arena)."""
  return OBSTACLE_BODY if k == 0 else f"{OBSTACLE_BODY}_{k}"


def obstacle_geom(k):
  return OBSTACLE_GEOM if k == 0 else f"{OBSTACLE_GEOM}_{k}"


# m: the step-over cue's trigger distance `d_trig` by default: at least the longest
# adapted stride (9.27 cm at μ = 144), so that no ordinary swing reaches the bar, and
# within the held reflex swing's reach, so that no gap ends short (docs/decisions.md,
# "Trigger distance 9.3 cm").
DEFAULT_D_TRIG = 0.093

# Observation keys of a stepover environment (names fixed: part of the public interface).
OBS_IR_RANGES = "ir_ranges"
OBS_HIP_ANGLES = "hip_angles"
OBS_SOLE_TOUCH = "sole_touch"
OBS_PAW_FORE_TOUCH = "paw_fore_touch"
OBS_PAW_BACK_TOUCH = "paw_back_touch"
OBS_STEPOVER_CUE = "stepover_cue"
OBS_GAIT = "gait"
# The four-leg tasks: the knee angle readings (proprioception), rad.
OBS_KNEE_ANGLES = "knee_angles"
# The four-leg tasks: 1 while the robot is to stand still (a pause), else 0.
OBS_PAUSE = "pause"
# The four-leg tasks: the trunk's angular velocity in its own frame (the gyro), rad/s.
OBS_GYRO = "gyro"
# Only with the task option `oracle`: how much the bar shortens each beam, m.
OBS_ORACLE_BAR = "oracle_bar_shortening"
# Only with the task option `oracle`: the right fore toe's distance to the bar's near
# face, m (`ORACLE_FAR_GAP` when there is no bar ahead).
OBS_ORACLE_GAP = "oracle_bar_gap"
ORACLE_FAR_GAP = 10.0
