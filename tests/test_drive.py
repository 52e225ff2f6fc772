"""The drive: one action, μ over the learner's whole range, decided once per phase."""

import numpy as np
import pytest

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import drive


def test_the_drive_spans_the_learners_mu_range_with_zero_the_nominal_stride():
  assert drive.drive_to_mu(-1.0) == pytest.approx(16.0)
  assert drive.drive_to_mu(0.0) == pytest.approx(100.0)
  assert drive.drive_to_mu(1.0) == pytest.approx(144.0)
  assert drive.drive_to_mu(5.0) == pytest.approx(144.0)   # clipped
  for mu in (16.0, 30.0, 64.0, 100.0, 121.0, 144.0):
    assert drive.drive_to_mu(drive.mu_to_drive(mu)) == pytest.approx(mu)


def _env(**kwargs):
  return suite.load("stepover", "single_ap",
                    task_kwargs=dict(random=2, num_trials=1, base_distance=0.3, **kwargs))


class _Counting(drive.DrivePolicy):

  def begin_trial(self):
    super().begin_trial()
    self.decisions = []

  def decide(self, observation):
    self.decisions.append(self.cpg.phase_and_stride())
    return -1.0   # the shortest stride


def test_a_decision_at_every_phase_boundary_and_the_cpg_follows_the_drive():
  env = _env()
  policy = _Counting(env.observation_spec(), env.action_spec(), env.control_timestep())
  ts = env.reset()
  boundaries = 0
  last = policy.cpg.phase_and_stride()
  for _ in range(200):
    ts = env.step(policy.step(ts))
    now = policy.cpg.phase_and_stride()
    boundaries += now != last
    last = now
  # The first decision at the trial's start, then one per phase boundary.
  assert len(policy.decisions) in (boundaries, boundaries + 1)
  assert len(set(policy.decisions)) == len(policy.decisions)
  assert policy.cpg.mu == pytest.approx(16.0)
  obs = policy.observation(ts.observation)
  assert obs.shape == (policy.observation_size,) and obs.dtype == np.float32
  assert [name for name, _ in policy.layout][-2:] == [drive.PHASE_KEY, drive.DRIVE_KEY]
  assert obs[-1] == -1.0
  phase = obs[-1 - policy.cpg.params.n_phases:-1]
  assert phase.sum() == 1.0 and phase[policy.cpg.phase] == 1.0


def test_the_oracle_needs_the_privileged_distance():
  env = _env()
  with pytest.raises(ValueError, match="oracle=True"):
    controllers.make("oracle", env)
