"""Every step-over task's options, checked without building an environment."""

import inspect

import pytest

from stepover_suite import suite
from stepover_suite.suite import options


@pytest.mark.parametrize("kwargs, message", [
    ({"num_trials": 0}, "num_trials must be a positive integer"),
    ({"obstacle_height": 0.2}, "obstacle_height must be"),
    ({"start_jitter": 1.0}, "start_jitter must be"),
    ({"d_trig": -1.0}, "d_trig must be a positive number"),
    ({"physics_timestep": 0.003}, "whole multiple"),
    ({"noise": "loud"}, "noise must be"),
    ({"oracle": 1}, "oracle must be True or False"),
    ({"pause": -1.0}, "pause must be"),
    ({"lower": "sideways"}, "lower must be one of"),
    ({"random": -3}, "random must be a seed"),
    ({"psl_a": 1.5}, "psl_a must be a start position in \\[0, 1\\]"),
])
def test_bad_values_are_refused_naming_what_is_allowed(kwargs, message):
  with pytest.raises(ValueError, match=message):
    options.TaskOptions(**kwargs)


def test_each_task_takes_its_options_and_refuses_others():
  single = set(inspect.signature(suite.TASKS["single_ap"]).parameters)
  memory = set(inspect.signature(suite.TASKS["memory_removed"]).parameters)
  assert memory - single == {"lower", "pause", "pause_from"}
  assert "environment_kwargs" in single
  with pytest.raises(ValueError, match="options of memory_removed, not of single_ap"):
    options.TaskOptions.of("single_ap", {"pause": 1.0})
  with pytest.raises(ValueError, match="Unknown task_kwargs \\['speed'\\]"):
    suite.check_task_kwargs("single_ap", {"speed": 2})
  suite.check_task_kwargs("walk", {"distance": 1.0})
  suite.check_task_kwargs("memory_removed", {"lower": "before_fore", "pause": 2.0})
  paired = set(inspect.signature(suite.TASKS["paired_disjoint"]).parameters)
  assert paired - single == {"psl_a", "psl_b"}
  with pytest.raises(ValueError, match="options of the paired tasks, not of single_ap"):
    suite.check_task_kwargs("single_ap", {"psl_a": 0.2})
