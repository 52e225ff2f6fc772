"""name=value overrides: typed values, and errors that say what is allowed."""

import pytest

from stepover_suite.common import overrides
from stepover_suite import suite
from stepover_suite.controllers import params as params_lib


def test_dataclass_fields_are_read_by_their_type():
  p = overrides.dataclass_from_text(
      params_lib.LearningParams, "th=0.02, gate_reflex=false,column_rule=normalize,"
      "start_strides=0", "--param")
  assert p.th == 0.02 and p.gate_reflex is False and p.start_strides == 0
  assert p.column_rule == params_lib.ColumnRule.NORMALIZE
  assert overrides.dataclass_from_text(params_lib.LearningParams, None, "x") == \
      params_lib.LearningParams()


@pytest.mark.parametrize("text, message", [
    ("gate=1", "allowed: a_k, a_minus"),
    ("th", "name=value"),
    ("th=abc", "cannot read 'abc' as float"),
    ("gate_reflex=yes", "true or false"),
    ("column_rule=sum", "must be one of"),
])
def test_bad_dataclass_overrides_say_what_is_allowed(text, message):
  with pytest.raises(ValueError, match=message):
    overrides.dataclass_from_text(params_lib.LearningParams, text, "--param")


def test_task_options_are_typed_and_the_batch_s_own_are_excluded():
  factory = suite.TASKS["single_ap"]
  got = overrides.options_from_text(factory, "start_jitter=0,oracle=true,d_trig=0.08",
                                    "task_options", exclude=("random",))
  assert got == {"start_jitter": 0, "oracle": True, "d_trig": 0.08}
  with pytest.raises(ValueError, match="allowed: .*start_jitter"):
    overrides.options_from_text(factory, "random=3", "task_options", exclude=("random",))


def test_canonical_text_is_sorted_and_none_when_empty():
  assert overrides.as_text("b=2, a=1") == "a=1,b=2"
  assert overrides.as_text("") is None and overrides.as_text(None) is None


def test_dotted_task_options_set_fields_of_a_dict_option():
  kwargs = overrides.options_from_text(
      suite.TASKS["random_psl_n6"],
      "terrain.roughness_m=0.003,terrain.slope_deg=-2,sensor_faults.gain_sd=0.05",
      "--task_options")
  assert kwargs == {"terrain": {"roughness_m": 0.003, "slope_deg": -2},
                    "sensor_faults": {"gain_sd": 0.05}}
  with pytest.raises(ValueError, match="wants name=value with an option of"):
    overrides.options_from_text(suite.TASKS["random_psl_n6"], "ground.rms=1",
                                "--task_options")
