"""What a batch run runs: a spec is checked when made, in the run's own process, and
refused with what is allowed."""

import pytest

from stepover_suite import suite
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import worker


def test_batch_spec_parses_and_refuses_with_what_is_allowed():
  spec = spec_lib.BatchSpec("single_ap", trace_cell="9,11", video_trials="5,1")
  assert spec.trace_cell == (9, 11) and spec.video_trials == frozenset({1, 5})
  assert spec.as_flags()["trace_cell"] == "9,11" and spec.as_flags()["video_trials"] == "1,5"
  assert spec_lib.BatchSpec.from_flags(spec.as_flags()) == spec
  assert spec_lib.BatchSpec("single_ap", trace_cell="auto").trace_cell == "auto"
  for kwargs, message in (({"task": "hop"}, "Unknown task 'hop'; allowed"),
                          ({"controller": "rl"}, "Unknown controller 'rl'; allowed"),
                          ({"repeats": 0}, "repeats must be an integer >= 1"),
                          ({"trace_cell": "11,3"}, "1 <= i <= 10"),
                          ({"trace_cell": "x"}, "'auto' or 'i,j'"),
                          ({"base_distance": -1.0}, "base_distance must be positive"),
                          ({"video_trials": "a"}, "comma-separated")):
    with pytest.raises(ValueError, match=message):
      spec_lib.BatchSpec(**{"task": "single_ap", **kwargs})
  with pytest.raises(ValueError, match="Unknown batch fields"):
    spec_lib.BatchSpec.from_flags({"task": "single_ap", "speed": 2})
  for kwargs, message in (({"params": "gate=1"}, "allowed: a_k"),
                          ({"controller": "cpg", "params": "th=0.01"}, "has none"),
                          ({"task_options": "random=3"}, "allowed: .*start_jitter"),
                          ({"task_options": "start_jitter=1"}, r"in \[0, 0.05\)")):
    with pytest.raises(ValueError, match=message):
      spec_lib.BatchSpec(**{"task": "single_ap", **kwargs})


def test_a_controller_the_task_cannot_run_is_refused_without_building_it(monkeypatch):
  def no_environment(*args, **kwargs):
    raise AssertionError("a spec built an environment")
  monkeypatch.setattr(suite, "load", no_environment)
  with pytest.raises(ValueError, match="'crossing' controller needs a four-leg task"):
    spec_lib.BatchSpec("single_ap", "crossing")
  assert spec_lib.BatchSpec("cross_single_ap", "crossing").controller == "crossing"
  assert spec_lib.BatchSpec("cross_single_ap", "learning")   # the no-memory baseline


def test_repeat_seeds_are_stable_for_any_number_of_repeats():
  assert spec_lib.repeat_seeds(3, 5)[:2] == spec_lib.repeat_seeds(3, 2)
  assert len(set(spec_lib.repeat_seeds(3, 5))) == 5


def test_a_saved_policy_goes_with_the_ppo_controller_only(tmp_path):
  path = str(tmp_path / "final.zip")
  with pytest.raises(ValueError, match="no such file"):
    spec_lib.BatchSpec("single_ap", "ppo", policy=path)
  open(path, "w").close()
  spec = spec_lib.BatchSpec("single_ap", "ppo", policy=path)
  assert spec.as_flags()["policy"] == path
  with pytest.raises(ValueError, match="need one"):
    spec_lib.BatchSpec("single_ap", "ppo")
  with pytest.raises(ValueError, match="policy"):
    spec_lib.BatchSpec("single_ap", "learning", policy=path)


def test_the_oracle_runs_with_the_privileged_observations():
  env = worker.environment(spec_lib.RepeatJob("single_ap", "oracle", 0, 1, num_trials=1))
  assert "oracle_bar_gap" in env.observation_spec()
  env = worker.environment(spec_lib.RepeatJob("single_ap", "cpg", 0, 1, num_trials=1))
  assert "oracle_bar_gap" not in env.observation_spec()


def test_crossing_params_go_to_the_crossing_controller_only():
  spec = spec_lib.BatchSpec(task="cross_random_psl_n6", controller="crossing",
                            crossing_params="seen_tau=1.5,height_ref=0")
  assert spec_lib.crossing_params(spec.crossing_params).seen_tau == 1.5
  assert spec.as_flags()["crossing_params"] == "height_ref=0,seen_tau=1.5"
  assert "crossing_params" not in spec_lib.BatchSpec(task="single_ap").as_flags()
  with pytest.raises(ValueError, match="crossing_params override"):
    spec_lib.BatchSpec(task="cross_random_psl_n6", controller="learning",
                       crossing_params="seen_tau=1.5")
  with pytest.raises(ValueError, match="seen_tau"):
    spec_lib.BatchSpec(task="cross_random_psl_n6", controller="crossing",
                       crossing_params="seen_tau=0")


def test_initial_state_starts_a_learner_only():
  spec = spec_lib.BatchSpec(task="single_ap", initial_state="runs/n6")
  assert spec.as_flags()["initial_state"] == "runs/n6"
  assert "initial_state" not in spec_lib.BatchSpec(task="single_ap").as_flags()
  with pytest.raises(ValueError, match="initial_state starts a learner"):
    spec_lib.BatchSpec(task="single_ap", controller="cpg", initial_state="runs/n6")
  with pytest.raises(ValueError, match="must be a run directory"):
    spec_lib.BatchSpec(task="single_ap", initial_state=3)
