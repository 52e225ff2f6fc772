"""One-at-a-time sweeps: the grid holds the default, rows resume, the figure is drawn."""

import math
import os

import pandas as pd
import pytest

from stepover_suite.studies import sensitivity
from stepover_suite.studies import tuning


def test_every_range_is_a_known_parameter_around_its_default_with_seven_values():
  for name, spec in sensitivity.RANGES.items():
    p = tuning.parameter(name)
    values = sensitivity.sweep_values(name, 7)
    if isinstance(spec[0], str):
      assert getattr(p.default, "value", p.default) in values
      continue
    assert len(values) == 7 and spec[0] <= float(p.default) <= spec[1], name
    assert any(math.isclose(v, float(p.default)) for v in values), name
    tuning.check_values({name: spec[0]})   # both ends are allowed values
    tuning.check_values({name: spec[1]})


def test_sweeps_resume_and_refuse_unknown_names(tmp_path):
  out = str(tmp_path / "s")
  first = sensitivity.run_sweeps(out, ["th"], 2, [1], ["single_ap_failed"], quick=True)
  assert len(first) == 2 and set(first["param"]) == {"th"}
  stamp = os.path.getmtime(os.path.join(out, "sweeps.parquet"))
  again = sensitivity.run_sweeps(out, ["th"], 2, [1], ["single_ap_failed"], quick=True)
  pd.testing.assert_frame_equal(first, again)   # nothing rerun
  assert os.path.getmtime(os.path.join(out, "sweeps.parquet")) == stamp
  with pytest.raises(ValueError, match="No sweep range for 'speed'"):
    sensitivity.run_sweeps(out, ["speed"], 2, [1], ["single_ap_failed"])
  with pytest.raises(ValueError, match="Unknown metric 'fun'"):
    sensitivity.run_sweeps(out, ["th"], 2, [1], ["fun"])


def test_the_figure_has_a_panel_per_parameter_and_metric(tmp_path):
  pytest.importorskip("matplotlib")
  rows = [{"param": p, "value": str(v), "x": float(v) if p != "column_rule" else
           float("nan"), "seed": s, "m": float(s), "wall_time_s": 1.0}
          for p in ("th", "column_rule") for v in sensitivity.sweep_values(p, 3)
          for s in (1, 2)]
  path = sensitivity.figure(pd.DataFrame(rows), str(tmp_path / "f.png"), ["m"])
  assert os.path.getsize(path) > 1000


def test_the_summary_calls_a_parameter_steep_only_beyond_the_seed_spread():
  rows = []
  for v, level in ((0.005, 0.0), (0.01, 0.0), (0.02, 10.0)):   # th: steep
    rows += [{"param": "th", "value": str(v), "seed": s, "m": level + 0.1 * s}
             for s in (1, 2)]
  for v in (0.4, 0.8, 1.6):                                      # sigma_f_ratio: flat
    rows += [{"param": "sigma_f_ratio", "value": str(v), "seed": s, "m": 0.1 * s}
             for s in (1, 2)]
  out = sensitivity.summary(pd.DataFrame(rows), ["m"]).set_index("param")
  assert out.loc["th", "verdict"] == "steep"
  assert out.loc["th", "at_default"] == pytest.approx(0.15)
  assert out.loc["sigma_f_ratio", "verdict"] == "flat"
