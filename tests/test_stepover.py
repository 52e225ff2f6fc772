"""The step-over tasks: registry, trial protocol, records, reproducibility."""

import numpy as np
import pandas as pd
import pytest

from stepover_suite.common import calibration
from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.common import gaits
from stepover_suite.runner import experiment
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.tasks import schedules
from stepover_suite.tasks import stepover

TASKS = [t for t in suite.TASKS_BY_DOMAIN["stepover"] if t != "walk"]
SHORT = {"num_trials": 2, "base_distance": 0.3}


@pytest.mark.parametrize("name", TASKS)
def test_every_task_loads_resets_and_steps(name):
  env = suite.load("stepover", name, task_kwargs=dict(SHORT, random=0))
  assert env.task.num_trials >= 2
  assert env.task.schedule[0].reset_learner and not env.task.schedule[0].has_obstacle
  ts = env.reset()
  for _ in range(5):
    ts = env.step(env.physics.data.ctrl.copy())
  assert not ts.last()


def test_schedules_follow_the_paper():
  sched = suite.load("stepover", "paired_disjoint", task_kwargs={"random": 0}).task.schedule
  psl = [t.psl for t in sched[1:] if t.has_obstacle]
  assert len(sched) == 1 + 10 + 10 + 5 + 10 + 10
  assert psl == [0.0] * 10 + [0.7] * 10 + [0.0] * 10 + [0.7] * 10
  sweep = suite.load("stepover", "psl_sweep", task_kwargs={"random": 0}).task.schedule
  assert sum(t.reset_learner for t in sweep) == 11
  assert sorted({t.psl for t in sweep if t.has_obstacle}) == sorted(schedules.PSL_SWEEP)
  rnd = suite.load("stepover", "random_psl_n6", task_kwargs={"random": 0}).task.schedule
  assert len(rnd) == 501 and {t.psl * 6 for t in rnd[1:]} <= set(range(6))
  again = suite.load("stepover", "random_psl_n6", task_kwargs={"random": 0}).task.schedule
  other = suite.load("stepover", "random_psl_n6", task_kwargs={"random": 1}).task.schedule
  assert again == rnd and other != rnd
  gaits = suite.load("stepover", "gait_change", task_kwargs={"random": 0}).task.schedule
  assert [t.gait for t in gaits[1:]].count("fast") == 200
  sizes = suite.load("stepover", "size_change", task_kwargs={"random": 0}).task.schedule
  assert {t.obstacle_height for t in sizes[1:]} == {0.0085, 0.005, 0.01}


def test_the_extended_schedules():
  duty = suite.load("stepover", "gait_change_duty08", task_kwargs={"random": 0}).task.schedule
  assert [t.gait for t in duty[1:]] == ["default"] * 100 + ["fast"] * 200 + ["slow_d08"] * 200
  mixed = suite.load("stepover", "size_interleaved", task_kwargs={"random": 0}).task.schedule
  heights = [t.obstacle_height for t in mixed[1:]]
  assert len(heights) == 500 and {heights.count(h) for h in set(heights)} <= {166, 167}
  assert heights[:3] != heights[3:6]   # shuffled, not in blocks
  pair = suite.load("stepover", "paired_interfering",
                    task_kwargs={"random": 0, "psl_a": 0.15, "psl_b": 0.6}).task.schedule
  assert [t.psl for t in pair[1:] if t.has_obstacle] == ([0.15] * 10 + [0.6] * 10) * 2


def test_bad_task_kwargs_are_value_errors():
  with pytest.raises(ValueError, match="num_trials"):
    suite.load("stepover", "single_ap", task_kwargs={"num_trials": 0})
  with pytest.raises(ValueError, match="obstacle_height"):
    suite.load("stepover", "single_ap", task_kwargs={"obstacle_height": -1})
  with pytest.raises(ValueError, match="base_distance"):
    suite.load("stepover", "single_ap", task_kwargs={"base_distance": 0})
  with pytest.raises(ValueError, match="Unknown task_kwargs"):
    suite.load("stepover", "single_ap", task_kwargs={"psl": 0.3})
  with pytest.raises(ValueError, match="psl"):
    schedules.Trial(psl=1.5)


@pytest.fixture(scope="module")
def short_table():
  return experiment.run("single_ap", controller="learning", seed=0, num_trials=2,
                        task_kwargs={"base_distance": 0.3}, strides=True)


def test_short_schedule_runs_end_to_end_with_the_spec_columns(short_table):
  trials, strides = short_table
  assert list(trials.columns) == list(experiment.TRIAL_COLUMNS)
  assert list(strides.columns) == list(experiment.STRIDE_COLUMNS)
  assert len(trials) == 3
  walk, obstacle = trials.iloc[0], trials.iloc[1:]
  assert walk["outcome"] == "none" and walk["obstacle_height_m"] == 0
  assert set(obstacle["outcome"]) <= {"clean", "collision", "short", "fall", "timeout"}
  assert set(obstacle["contact"]) <= {"none", "fore", "back", "sole"}
  assert all(type(v) is str for v in trials["outcome"])   # plain strings, not enums
  assert all(type(v) is float for v in trials["sim_time_s"])
  env = suite.load("stepover", "single_ap", task_kwargs={"random": 0, "num_trials": 1,
                                                          "base_distance": 0.3})
  ctrl = controllers.make("learning", env)
  rows, _ = experiment.run_trials(env, ctrl)
  for row in rows:   # plain Python values, times on the physics step
    assert all(type(v) in (str, int, float, bool, type(None)) for v in row.values()), row
    assert row["sim_time_s"] == round(row["sim_time_s"], 3)
  assert np.all(np.isfinite(obstacle["gap_at_reflex_m"]))
  assert np.all((obstacle["approach_stride_m"] > 0.05) & (obstacle["approach_stride_m"] < 0.1))
  assert set(trials["delta"]) <= {-1, 0, 1}
  assert strides["in_approach"].dtype == bool and strides["in_approach"].any()


def test_same_seed_same_table(short_table):
  again = experiment.run("single_ap", controller="learning", seed=0, num_trials=2,
                         task_kwargs={"base_distance": 0.3}, strides=True)
  cols = [c for c in experiment.TRIAL_COLUMNS if c != "wall_time_s"]
  pd.testing.assert_frame_equal(short_table[0][cols], again[0][cols])
  pd.testing.assert_frame_equal(short_table[1], again[1])


def test_cue_comes_within_d_trig_and_reward_matches_outcome():
  env = suite.load("stepover", "single_ap", task_kwargs={"random": 0, "num_trials": 1,
                                                          "base_distance": 0.3})
  ctrl = controllers.make("cpg", env)
  env.reset()   # the opening walk: skipped here
  ts = env.reset()
  ctrl.begin_trial()
  cue_gaps, reward = [], 0.0
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    if ts.observation["stepover_cue"][0] and not cue_gaps:
      cue_gaps.append(env.task.gap(env.physics))
    reward += ts.reward or 0.0
  record = env.task.trial_record()
  assert cue_gaps and cue_gaps[0] <= env.task.d_trig
  assert record["gap_at_reflex_m"] <= env.task.d_trig
  assert reward == {"clean": 1.0, "collision": -1.0}.get(record["outcome"], 0.0)


def test_a_fall_ends_the_trial_with_outcome_fall():
  env = suite.load("stepover", "single_ap", task_kwargs={"random": 0, "num_trials": 1})
  env.reset()
  ts = env.reset()
  folded = np.tile([0.0, 1.2, 1.4], 4)
  folded[7:12:3], folded[8:12:3] = -1.2, -1.4
  steps = 0
  while not ts.last() and steps < 500:
    ts = env.step(folded)
    steps += 1
  assert ts.last() and env.task.trial_record()["outcome"] == "fall"


def _reflex_trial(psl, cpg_params=None):
  env = suite.stepover_environment(schedules.repeat_psl(psl, 1), random=0,
                                   base_distance=0.3, noise=False)
  ctrl = controllers.make("cpg", env, cpg_params=cpg_params)
  ts = env.reset()
  ctrl.begin_trial()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
  return env.task.trial_record(), env.task.reflex_step


def test_reflex_paw_is_placed_where_the_swing_carried_it():
  """From a gap in the middle of the clean window (≈ 6 cm) the held reflex swing
  steps over, a fifth longer than an ordinary stride; without the hold the paw comes
  down further back, on the bar."""
  sl = calibration.nominal_stride("default", 0.004)
  record, held_step = _reflex_trial(0.8)
  assert 0.055 < record["gap_at_reflex_m"] < 0.067
  assert record["outcome"] == "clean" and held_step > 1.2 * sl
  record, step = _reflex_trial(0.8, cpg_lib.CPGParams(reflex_hold_max=0.0))
  assert record["outcome"] == "collision" and step < held_step - 0.005


class _LiftAndHold:
  """Not a CPG: stands in the start pose, and once the cue is up lifts the RF paw
  (hip forward, knee flexed) for `hold` s, then puts it back down."""

  def __init__(self, env, hold=0.5):
    self._pose = gaits.start_posture()
    self._lifted = self._pose.copy()
    rf = 3 * names.RIGHT_FORE_INDEX
    self._lifted[rf + 1] += np.radians(10.0)
    self._lifted[rf + 2] = np.radians(40.0)
    self._steps = int(round(hold / env.control_timestep()))
    self._since_cue = None

  def step(self, ts):
    if self._since_cue is None and ts.observation["stepover_cue"][0] > 0.5:
      self._since_cue = 0
    if self._since_cue is not None:
      self._since_cue += 1
      if self._since_cue <= self._steps:
        return self._lifted
    return self._pose


@pytest.mark.parametrize("policy", ["cpg", "lift_and_hold"])
def test_the_reflex_swing_ends_at_rf_touchdown_whoever_commands_it(policy):
  """The trial ends `settle_time` after the first sole load of the RF paw after its
  lift-off following the cue, seen here from the sole sensor and paw height."""
  env = suite.stepover_environment(schedules.repeat_psl(0.0, 1), random=0,
                                   base_distance=0.05 if policy != "cpg" else 0.3,
                                   noise=False)
  ctrl = (controllers.make("cpg", env) if policy == "cpg" else _LiftAndHold(env))
  ts = env.reset()
  if policy == "cpg":
    ctrl.begin_trial()
  walker, physics = env.task.walker, env.physics
  rf = names.RIGHT_FORE_INDEX
  lifted_at = touchdown_at = None
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    cued = ts.observation["stepover_cue"][0] > 0.5
    if cued and lifted_at is None and walker.paw_height(physics, rf) > 0.003 and (
        walker.sole_load(physics, rf) <= 0.05):
      lifted_at = float(physics.data.time)
    elif lifted_at is not None and touchdown_at is None and (
        walker.sole_load(physics, rf) > 0.05):
      touchdown_at = float(physics.data.time)
  record = env.task.trial_record()
  assert lifted_at is not None and touchdown_at is not None
  assert record["outcome"] != "timeout" and ts.discount == 0.0   # terminal, not cut
  assert record["sim_time_s"] == pytest.approx(touchdown_at + stepover.DEFAULT_SETTLE,
                                               abs=0.0081)


def _start_gaps(seed, **options):
  env = suite.load("stepover", "single_ap", task_kwargs={"random": seed, "num_trials": 3,
                                                          **options})
  gaps = []
  for _ in range(4):
    env.reset()
    if env.task.current_trial.has_obstacle:
      gaps.append(env.task.gap(env.physics))
  return np.array(gaps)


def test_the_start_placement_error_is_seeded_and_within_its_bound():
  nominal = 2.0 + 0.57 * calibration.nominal_stride("default", 0.004)
  a, b = _start_gaps(1), _start_gaps(2)
  np.testing.assert_array_equal(a, _start_gaps(1))          # same seed, same gaps
  assert not np.allclose(a, b)                               # seeds differ
  assert np.all(np.abs(np.concatenate([a, b]) - nominal) <= stepover.DEFAULT_START_JITTER)
  assert len(set(np.round(a, 6))) == len(a)                  # trials differ
  np.testing.assert_allclose(_start_gaps(1, start_jitter=0.0), nominal, atol=1e-9)
  with pytest.raises(ValueError, match="start_jitter"):
    suite.load("stepover", "single_ap", task_kwargs={"start_jitter": 0.1})


def test_the_oracle_observation_sees_the_bar_only_in_the_beams_that_hit_it():
  env = suite.load("stepover", "single_ap", task_kwargs={"random": 0, "num_trials": 1,
                                                          "oracle": True,
                                                          "base_distance": 0.3})
  assert names.OBS_ORACLE_BAR not in suite.load(
      "stepover", "single_ap", task_kwargs={"num_trials": 1}).observation_spec()
  env.reset()
  ts = env.reset()   # trial 1: the bar 0.3 m + psl · sl ahead of the toe
  seen = np.zeros(10)
  policy = controllers.make("cpg", env)
  policy.begin_trial()
  while not ts.observation[names.OBS_STEPOVER_CUE][0]:   # walk up to the bar
    ts = env.step(policy.step(ts))
    seen = np.maximum(seen, ts.observation[names.OBS_ORACLE_BAR])
  # Every beam passes over the 0.85 cm bar; no beam is shortened by more than h/sin θ.
  assert np.all(seen > 0.005) and np.all(seen < 0.0085 / np.sin(np.radians(25)))
