"""The paper's gaits and the walking posture: shared by tasks and controllers.

This module is the vocabulary below both layers: a task needs the commanded gait (its
`gait` observation) and the pose an episode starts in, a controller the frequencies
and lags it oscillates at; neither imports the other.

A gait is what the `gait` observable carries: `(omega_swing, omega_stance,
phase_relation)`, frequencies in rad/s (negative: the Hopf oscillators turn clockwise,
so that x rises while z > 0, i.e. swing is z > 0), the phase relation a fraction of a
stride. Each leg's lag behind LF follows from the phase relation (LH's lag):
LF 0, RF 0.5, LH p, RH p + 0.5 (mod 1); with p = 0.75 the foot sequence is LF, RH,
RF, LH (a lateral-sequence walk).
"""

import dataclasses
import math

import numpy as np

from stepover_suite.common import constants

# The walking posture of the CPG (the defaults of `controllers.CPGParams`), deg.
HIP_OFFSETS_DEG = (-25.0, -25.0, 25.0, 25.0)   # centre of each hip's oscillation
KNEE_FLEX_SIGN = (1.0, 1.0, -1.0, -1.0)        # knee flexion direction, fore / hind
THETA_SWING_DEG = 10.0                          # knee flexion during swing
THETA_STANCE_DEG = 0.0                          # knee stance reference
MU_NOMINAL = 100.0                              # deg²: 10° hip amplitude
# The first strides of an episode, the start from rest: not yet the steady gait.
START_STRIDES = 2


@dataclasses.dataclass(frozen=True)
class Gait:
  """One gait of the CPG.

  Attributes:
    name: label used in tables (`default`, `fast`, `slow`).
    omega_swing: oscillator frequency during swing (z > 0), rad/s, negative.
    omega_stance: oscillator frequency during stance (z < 0), rad/s, negative.
    phase_relation: LH's lag behind LF, fraction of a stride.
  """
  name: str
  omega_swing: float
  omega_stance: float
  phase_relation: float = 0.75

  def __post_init__(self):
    if not (self.omega_swing < 0 and self.omega_stance < 0):
      raise ValueError(
          f"Gait {self.name!r}: frequencies must be negative rad/s (swing is z > 0), "
          f"got omega_swing={self.omega_swing}, omega_stance={self.omega_stance}.")
    if not 0.0 <= self.phase_relation < 1.0:
      raise ValueError(f"Gait {self.name!r}: phase_relation must be in [0, 1), got "
                       f"{self.phase_relation}.")

  @property
  def swing_duration(self):
    """Commanded swing duration, s (half a turn at omega_swing)."""
    return math.pi / abs(self.omega_swing)

  @property
  def stance_duration(self):
    """Commanded stance duration, s."""
    return math.pi / abs(self.omega_stance)

  @property
  def period(self):
    """Commanded stride period, s."""
    return self.swing_duration + self.stance_duration

  @property
  def duty_factor(self):
    """Commanded duty factor (stance share of the stride)."""
    return self.stance_duration / self.period

  @property
  def lags(self):
    """Each leg's lag behind LF, fraction of a stride, in LF, RF, LH, RH order."""
    p = self.phase_relation
    return np.array([0.0, 0.5, p % 1.0, (p + 0.5) % 1.0])

  def as_observation(self):
    """The `gait` observable: `[omega_swing, omega_stance, phase_relation]`."""
    return np.array([self.omega_swing, self.omega_stance, self.phase_relation])

  @classmethod
  def from_observation(cls, values, name=""):
    values = np.asarray(values, dtype=float).reshape(-1)
    if values.shape != (3,) or not np.all(np.isfinite(values)):
      raise ValueError(
          f"A gait observation is 3 finite numbers (omega_swing, omega_stance, "
          f"phase_relation), got {values!r}.")
    return cls(name, float(values[0]), float(values[1]), float(values[2]))


GAITS = {
    # Swing 0.3 s, stance 0.9 s, stride period 1.2 s.
    "default": Gait("default", omega_swing=-10.472, omega_stance=-3.491),
    # Swing 0.28 s, stance 0.84 s.
    "fast": Gait("fast", omega_swing=-11.22, omega_stance=-3.74),
    # Swing 0.32 s, stance 0.96 s (the paper calls its duty factor 0.8; these
    # frequencies give 0.75, docs/decisions.md "Slow gait duty factor").
    "slow": Gait("slow", omega_swing=-9.82, omega_stance=-3.27),
    # The slow gait with the paper's stated duty factor 0.8: its swing (0.32 s), a
    # stance four times as long (1.28 s).
    "slow_d08": Gait("slow_d08", omega_swing=-9.82, omega_stance=-9.82 / 4),
}


def get_gait(gait):
  """A `Gait` from a name in `GAITS` or a `Gait` itself."""
  if isinstance(gait, Gait):
    return gait
  try:
    return GAITS[gait]
  except (KeyError, TypeError):
    raise ValueError(f"Unknown gait {gait!r}; allowed: {sorted(GAITS)}.") from None


def oscillator_start(gait, mu=MU_NOMINAL, lags=None):
  """Each hip oscillator's (u, z) on its limit cycle at the start of a stride, deg.

  LF starts at its swing onset (u = −√μ, z = 0), so a stride begins at t = 0. Each
  other leg starts where it would be `lag` of a stride later in time: swing takes a
  share `1 − duty factor` of the stride but half a turn of the oscillator.

  Args:
    gait: a `Gait` or a name in `GAITS`.
    mu: μ = amplitude², deg².
    lags: optional lags behind LF, fractions of a stride (default: the gait's).

  Returns:
    (u, z): two arrays of 4 values, LF, RF, LH, RH.
  """
  gait = get_gait(gait)
  lags = gait.lags if lags is None else np.asarray(lags, dtype=float)
  beta = gait.duty_factor
  tau = (-lags) % 1.0
  turn = np.where(tau < 1 - beta, 0.5 * tau / (1 - beta),
                  0.5 + 0.5 * (tau - (1 - beta)) / beta)
  angle = np.pi - 2 * np.pi * turn   # clockwise from (u, z) = (−r, 0)
  amplitude = math.sqrt(mu)
  return amplitude * np.cos(angle), amplitude * np.sin(angle)


def joint_targets(u, z, hip_offsets_deg=HIP_OFFSETS_DEG, knee_flex_sign=KNEE_FLEX_SIGN,
                  theta_swing_deg=THETA_SWING_DEG, theta_stance_deg=THETA_STANCE_DEG):
  """The 12 joint targets (rad) of hip oscillator states (u, z): roll 0, hip pitch
  O + u, knee flexed by θ_sw while its hip swings (z > 0)."""
  out = np.zeros(3 * len(constants.LEGS))
  swing = np.asarray(z) > 0.0
  out[1::3] = np.radians(np.asarray(hip_offsets_deg) + u)
  out[2::3] = np.radians(np.asarray(knee_flex_sign)
                         * (theta_stance_deg + theta_swing_deg * swing))
  return out


def start_posture(gait="default"):
  """The 12 joint targets (rad) of the walking posture at the start of a stride of
  `gait` (LF at swing onset, the other legs at their lags, μ = `MU_NOMINAL`).

  Tasks start an episode in this pose, and the `cpg` controller outputs it at reset,
  so that the first control step does not jolt the robot.
  """
  return joint_targets(*oscillator_start(gait))
