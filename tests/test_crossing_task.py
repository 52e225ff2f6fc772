"""The four-leg tasks: bars across both tracks, trials that end with the robot across,
per-leg records, the course and the memory experiment's lowering and pause."""

import numpy as np
import pytest

from stepover_suite.entities import arena as arena_lib
from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.runner import experiment
from stepover_suite.entities import ir_array
from stepover_suite.entities import quadruped
from stepover_suite.common import records
from stepover_suite import suite
from stepover_suite.suite import options
from stepover_suite.tasks import crossing
from stepover_suite.tasks import schedules
from stepover_suite.tasks import stepover

FOUR_LEG = ("cross_single_ap", "cross_random_psl_n6", "cross_random_psl_n10000", "course",
            "memory_removed")
QUICK = {"num_trials": 2, "base_distance": 0.4, "time_limit": 40.0}


def _run_trial(env, ctrl, on_step=None):
  """Runs the opening walk and one obstacle trial; returns the second's timesteps."""
  ctrl.reset_learning()
  for k in range(2):
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      if k == 1 and on_step is not None:
        on_step(ts)
  return env.task.trial_record(), env.task.leg_records()


def _run_all(env, ctrl):
  """Runs every trial of the schedule; returns each trial's lead-paw contact."""
  ctrl.reset_learning()
  contacts = []
  for _ in range(env.task.num_trials):
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    contacts.append(env.task.trial_record()["contact"])
  return contacts


@pytest.mark.parametrize("name", FOUR_LEG)
def test_four_leg_tasks_have_a_full_width_bar_and_the_pause_observation(name):
  env = suite.load("stepover", name, task_kwargs={"random": 0, "num_trials": 2})
  assert names.OBS_PAUSE in env.observation_spec()
  assert names.OBS_STEPOVER_CUE in env.observation_spec()
  assert isinstance(env.task, crossing.Crossing)
  env.reset()
  env.reset()   # the first obstacle trial
  bar = env.task.arena.obstacle
  assert bar["width"] == arena_lib.FULL_WIDTH and bar["y"] == 0.0


def test_the_one_leg_learner_takes_the_trailing_legs_into_the_bar():
  env = suite.load("stepover", "cross_single_ap", task_kwargs=dict(QUICK, random=3))
  ctrl = controllers.make("learning", env)
  trial, legs = _run_trial(env, ctrl)
  assert [r["leg"] for r in legs] == list(names.LEGS)
  assert set(legs[0]) == set(records.LegRecord.columns())
  trailing = [r for r in legs if r["leg"] != "RF"]
  assert any(r["outcome"] == "collision" for r in trailing)
  assert trial["outcome"] in ("collision", "timeout")
  assert trial["outcome"] != "clean"


def test_a_finished_crossing_has_every_leg_past_the_bar():
  env = suite.load("stepover", "cross_single_ap", task_kwargs=dict(QUICK, random=4))
  ctrl = controllers.make("crossing", env)
  trial, legs = _run_trial(env, ctrl)
  assert trial["outcome"] in ("clean", "collision")   # neither a fall nor the limit
  assert all(r["outcome"] in ("clean", "collision") for r in legs)
  assert (trial["outcome"] == "clean") == all(r["outcome"] == "clean" for r in legs)
  for r in legs:
    if r["outcome"] == "clean":
      assert r["clearance_m"] > 0 and r["height_over_bar_m"] > 0.0085
  # The runner joins the controller's rows (its trailing legs' δ_i, estimated gap)
  # to the task's: the schedule's next two trials, its opening walk and a bar.
  rows = []
  experiment.run_trials(env, ctrl, num_trials=2, leg_rows=rows)
  assert len(rows) == len(names.LEGS)
  assert all(set(r) == set(records.LEG_COLUMNS) for r in rows)


def test_memory_removed_lowers_the_bar_once_both_fore_paws_are_past_and_pauses():
  env = suite.load("stepover", "memory_removed",
                   task_kwargs=dict(QUICK, random=5, pause=0.5))
  ctrl = controllers.make("crossing", env)
  paused, trunk = [], []
  walker = env.task.walker

  def on_step(ts):
    if ts.observation[names.OBS_PAUSE][0] > 0.5:
      paused.append(env.physics.data.time)
      trunk.append(float(walker.trunk_position(env.physics)[0]))

  _, legs = _run_trial(env, ctrl, on_step)
  assert env.task.arena.obstacle["lowered"]
  assert all(r["lowered"] for r in legs)
  assert len(paused) * env.control_timestep() == pytest.approx(0.5, abs=0.02)
  # The robot stands: its trunk settles back by about a centimetre, then stays.
  assert max(trunk) - min(trunk) < 0.015
  assert abs(trunk[-1] - trunk[len(trunk) // 2]) < 0.002
  by_leg = {r["leg"]: r for r in legs}
  # The fore legs stepped over the bar; the hind legs' crossing is over its old place.
  assert by_leg["RF"]["height_over_bar_m"] > 0.0085
  # The trunk's travel over the pause is recorded, as the controller's odometry's.
  assert by_leg["LH"]["pause_travel_m"] == pytest.approx(trunk[-1] - trunk[0], abs=2e-3)
  assert np.isfinite(by_leg["LH"]["pause_travel_m"])


def test_a_robot_stuck_at_the_bar_ends_as_a_time_out_before_the_limit():
  # The one-leg learner's hind legs run into the bar and stay there (seed 50).
  env = suite.load("stepover", "cross_random_psl_n6",
                   task_kwargs={"random": 50, "num_trials": 2, "base_distance": 1.0355})
  ctrl = controllers.make("learning", env)
  trial, legs = _run_trial(env, ctrl)
  assert env.task.stuck
  assert trial["outcome"] == "timeout"
  assert trial["sim_time_s"] < options.TRIAL_TIME_LIMIT - 30.0
  assert any(r["outcome"] == "collision" for r in legs)


def test_a_pause_longer_than_the_stall_time_is_not_stuck():
  env = suite.load("stepover", "memory_removed", task_kwargs=dict(
      QUICK, random=5, pause=crossing.STALL_TIME + 5.0, time_limit=90.0))
  ctrl = controllers.make("crossing", env)
  trial, _ = _run_trial(env, ctrl)
  assert not env.task.stuck
  assert trial["outcome"] in ("clean", "collision")


def test_a_memory_trials_pause_adds_to_its_time_limit():
  env = suite.load("stepover", "memory_removed", task_kwargs={"random": 0, "pause": 600})
  assert env._time_limit == pytest.approx(options.TRIAL_TIME_LIMIT + 600)   # pylint: disable=protected-access


def test_removed_before_the_fore_legs_reach_it_no_cue_rises():
  env = suite.load("stepover", "memory_removed",
                   task_kwargs=dict(QUICK, random=6, lower="before_fore"))
  ctrl = controllers.make("crossing", env)
  cues = []
  trial, legs = _run_trial(env, ctrl,
                           lambda ts: cues.append(ts.observation["stepover_cue"][0]))
  assert max(cues) == 0.0
  assert env.task.arena.obstacle["lowered"]
  assert trial["outcome"] == "clean" and all(r["outcome"] == "clean" for r in legs)
  # Seen, never stepped over: remembered as seen only.
  assert ctrl.memory.bars and not any(ctrl.memory.stepped)


def test_trials_before_pause_from_lower_the_bar_without_a_pause():
  env = suite.load("stepover", "memory_removed", task_kwargs=dict(
      QUICK, num_trials=2, random=1, pause=1.0, pause_from=2))
  ctrl = controllers.make("crossing", env)
  ctrl.reset_learning()
  paused = []
  for _ in range(3):   # the opening walk, then trials 1 and 2
    ts = env.reset()
    ctrl.begin_trial()
    n = 0
    while not ts.last():
      ts = env.step(ctrl.step(ts))
      n += ts.observation[names.OBS_PAUSE][0] > 0.5
    paused.append(n * env.control_timestep())
  assert paused[:2] == [0.0, 0.0]
  assert paused[2] == pytest.approx(1.0, abs=0.02)


def test_a_course_places_its_bars_at_the_spacing_on_the_floor():
  env = suite.load("stepover", "course", task_kwargs={"random": 7, "num_trials": 3})
  env.reset()
  env.reset()
  bars = env.task.arena.obstacles
  assert len(bars) == suite.COURSE_BARS
  gaps = np.diff([b["x"] for b in bars])
  assert np.all((gaps >= suite.COURSE_SPACING[0]) & (gaps <= suite.COURSE_SPACING[1]))
  low, high = env.task.arena.floor_x_range
  assert bars[-1]["x"] + 0.5 < high
  env.reset()
  again = [b["x"] for b in env.task.arena.obstacles]
  assert again != [b["x"] for b in bars]   # each course is drawn afresh


@pytest.mark.parametrize("kwargs, match", [
    ({"lower": "sideways"}, "lower must be one of"),
    ({"pause": -1.0}, "pause must be"),
    ({"pause": 1000.0}, "pause must be"),
    ({"pause_from": -1}, "pause_from must be a trial index"),
    ({"pause_from": 1.5}, "pause_from must be a trial index"),
])
def test_bad_memory_options_are_refused(kwargs, match):
  with pytest.raises(ValueError, match=match):
    suite.load("stepover", "memory_removed", task_kwargs=dict(kwargs, random=0))


def test_memory_options_belong_to_memory_removed_only():
  with pytest.raises(ValueError, match="options of memory_removed"):
    suite.load("stepover", "cross_single_ap", task_kwargs={"pause": 2.0})


def test_bad_spacing_and_bar_counts_are_refused():
  def make(**kwargs):
    return crossing.Crossing(quadruped.Quadruped(), ir_array.IRArray(),
                             arena_lib.StepOverArena(num_obstacles=2),
                             schedules.single_ap(1), **kwargs)
  with pytest.raises(ValueError, match="num_bars must be an integer in 1..2"):
    make(num_bars=3)
  with pytest.raises(ValueError, match="spacing"):
    make(num_bars=2, spacing=(0.1, 0.2))


def test_a_course_prunes_the_bars_out_of_reach_without_changing_the_trajectory():
  def run(prune):
    env = suite.load("stepover", "course", task_kwargs={"random": 11, "num_trials": 2})
    ctrl = controllers.make("crossing", env)
    ts = env.reset()   # the opening walk, then the first course
    ctrl.begin_trial()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    ts = env.reset()
    ctrl.begin_trial()
    task, model = env.task, env.physics.model
    if not prune:
      task._prune = False   # pylint: disable=protected-access
    geoms = [env.physics.bind(g).element_id for g in task.arena.obstacle_geoms]
    colliding = []
    for _ in range(2500):   # 20 s: over the first bar and on to the second
      ts = env.step(ctrl.step(ts))
      x = env.physics.bind(task.walker.root_body).xpos[0]
      colliding.append([model.geom_contype[g] > 0 for g in geoms])
      for k, bar in enumerate(task.arena.obstacles):   # every bar within reach collides
        if bar["x"] - task._reach <= x < bar["x"] + bar["depth"] + task._reach:  # pylint: disable=protected-access
          assert colliding[-1][k]
    return env.physics.data.qpos.copy(), np.array(colliding)

  qpos, colliding = run(prune=True)
  qpos_all, colliding_all = run(prune=False)
  np.testing.assert_array_equal(qpos, qpos_all)
  assert colliding_all.all()
  assert colliding.sum(axis=1).max() <= 2 and not colliding[:, -1].any()


@pytest.mark.parametrize("name, controller", [("cross_single_ap", "learning"),
                                              ("course", "crossing")])
def test_the_lead_paws_contact_is_found_as_by_a_scan_of_the_whole_contact_list(
    name, controller):
  # The four-leg tasks take RF's contact with its bar from the paw judge's scan; at
  # every check it is the row the one-leg task's scan of the whole list finds.
  env = suite.load("stepover", name, task_kwargs=dict(QUICK, random=3, num_trials=4))
  ctrl = controllers.make(controller, env)
  task = env.task
  rows = []
  judged = task._paw_contact_row

  def compare(physics):
    row = judged(physics)
    rows.append((row, stepover.StepOver._paw_contact_row(task, physics)))
    return row
  task._paw_contact_row = compare
  contacts = _run_all(env, ctrl)
  assert len(rows) > 100 and all(a == b for a, b in rows)
  assert sum(a >= 0 for a, _ in rows) >= 2
  assert sum(c != records.Contact.NONE.value for c in contacts) >= 2
