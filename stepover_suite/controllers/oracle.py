"""The `oracle` planner: the drive set from the bar's exact distance (privileged).

The upper bound for this CPG and reflex. It reads `oracle_bar_gap` (the task option
`oracle=True`): the right fore toe's distance to the bar, m. At each stride's start
(LF's lift-off, while RF stands) it plans the strides left so that the first stance
of RF within the trigger distance `d_trig`, the gap the reflex swing starts from,
lies at the centre of the reflex's clean window (`calibration.reflex_clean_window`):
the n strides left are equal, n the fewest that reach the target within the longest
stride, or more if the nominal stride fits better, and never so short that the stance
before the last falls inside `d_trig`. It holds that drive for the stride. The μ of a
stride s is (s / k)², k the stride per degree of hip amplitude: the planner measures
k on its own strides (the toe's advance per stride over √μ, averaged with weight
`calibration_rate`), starting from the default gait's calibrated nominal stride.
"""

import math

from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite.common import timing
from stepover_suite.controllers import drive as drive_lib

# m: the stance before the last must lie this far beyond d_trig.
_TRIGGER_MARGIN = 0.003


def _window_centre():
  window = calibration.reflex_clean_window(timing.DEFAULT_PHYSICS_TIMESTEP)
  return 0.5 * (window[0] + window[1])


class OraclePolicy(drive_lib.DrivePolicy):
  """Plans the approach's strides from the bar's exact distance."""

  def __init__(self, observation_spec, action_spec, control_timestep, cpg_params=None,
               target_gap=None, d_trig=names.DEFAULT_D_TRIG, calibration_rate=0.5):
    """Builds the planner.

    Args:
      observation_spec, action_spec, control_timestep: the environment's specs (it
        needs `oracle_bar_gap`: make the task with `oracle=True`).
      cpg_params: `CPGParams` of the locomotion.
      target_gap: the gap to start the reflex swing from, m (default: the centre of
        the shipped clean window, 5.96 cm).
      d_trig: the task's trigger distance, m.
      calibration_rate: weight of each new stride in the measured stride per degree.
    """
    if names.OBS_ORACLE_GAP not in observation_spec:
      raise ValueError(f"The oracle controller needs the {names.OBS_ORACLE_GAP!r} "
                       "observation: make the task with oracle=True (run: "
                       "--task_options=oracle=true).")
    self.target_gap = _window_centre() if target_gap is None else float(target_gap)
    self.d_trig = float(d_trig)
    self.calibration_rate = float(calibration_rate)
    self._mu_low, self._mu_high = drive_lib.MU_RANGE
    self._k0 = calibration.nominal_stride("default", timing.DEFAULT_PHYSICS_TIMESTEP) / \
        drive_lib.drive_to_mu(0.0) ** 0.5
    super().__init__(observation_spec, action_spec, control_timestep, cpg_params)

  def begin_trial(self):
    super().begin_trial()
    self._k = self._k0
    self._stride_start = None   # (stride, gap, μ) at the last stride's start
    self.planned = []           # (stride, gap m, planned stride m, μ) per plan

  def decide(self, observation):
    stride = self.cpg.stride
    if self._stride_start is not None and self._stride_start[0] == stride:
      return self.drive
    gap = float(observation[names.OBS_ORACLE_GAP][0])
    if self._stride_start is not None:
      last_stride, last_gap, last_mu = self._stride_start
      advance = last_gap - gap
      if stride == last_stride + 1 and advance > 0 and gap < names.ORACLE_FAR_GAP:
        rate = self.calibration_rate
        self._k += rate * (advance / math.sqrt(last_mu) - self._k)
    mu = self._plan(gap)
    self._stride_start = (stride, gap, mu)
    return drive_lib.mu_to_drive(mu)

  def _plan(self, gap):
    """μ of the next stride (deg²) from RF's gap now, m."""
    nominal_mu = drive_lib.drive_to_mu(0.0)
    distance = gap - self.target_gap
    if gap <= self.d_trig or distance <= 0 or gap >= names.ORACLE_FAR_GAP:
      return nominal_mu
    longest = self._k * math.sqrt(self._mu_high)
    shortest = max(self._k * math.sqrt(self._mu_low),
                   self.d_trig + _TRIGGER_MARGIN - self.target_gap)
    nominal = self._k * math.sqrt(nominal_mu)
    n = max(math.ceil(distance / longest - 1e-9), round(distance / nominal), 1)
    while n > 1 and distance / n < shortest:
      n -= 1
    step = distance / n
    mu = min(max((step / self._k) ** 2, self._mu_low), self._mu_high)
    self.planned.append((self.cpg.stride, gap, step, mu))
    return mu
