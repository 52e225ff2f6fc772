"""The declarative table of targets: every target reads a metric that exists, and a
target's verdict follows its threshold."""

import dataclasses
import json
import os

import numpy as np
import pandas as pd

import synthetic
from stepover_suite.analysis import targets


def test_every_target_names_a_metric_a_source_and_what_would_fail_it():
  for target in targets.TARGETS:
    assert target.metric in targets.METRICS, target
    assert target.source.startswith(("Fig", "§")), target
    assert target.fails_if and target.claim, target
  # The digest changes with any threshold.
  changed = (dataclasses.replace(targets.TARGETS[0], threshold=(1, 3)),) + targets.TARGETS[1:]
  assert targets.digest(changed) != targets.digest()


def _single_ap_dir(root, outcomes, repeats):
  t = synthetic.trials(len(outcomes) + 1, repeats=repeats)
  t["outcome"] = (["none"] + outcomes) * repeats
  os.makedirs(root / "single_ap")
  t.to_parquet(root / "single_ap" / "trials.parquet")
  (root / "single_ap" / "run.json").write_text(json.dumps({"flags": {}}))


def test_a_targets_verdict_follows_its_threshold(tmp_path):
  # Five repeats, each clean from its third obstacle trial: median 2 failed.
  _single_ap_dir(tmp_path, ["collision", "collision"] + ["clean"] * 8, repeats=5)
  target = next(t for t in targets.TARGETS if t.metric == "single_ap_median_failed")
  claim, measured, met = target.evaluate(str(tmp_path))
  assert met and measured == "2 over 5 repeats"
  stricter = dataclasses.replace(target, threshold=(0, 1))
  assert stricter.evaluate(str(tmp_path))[2] is False
  # Without the experiment's tables a target is left out, not failed.
  assert targets.evaluate(str(tmp_path / "missing")) == []


def test_block_labels():
  assert targets.block_label(0.0085) == "0.85 cm"
  assert targets.block_label(np.float32(0.01)).endswith("cm")
  assert targets.block_label("fast") == "fast"


def test_collisions_without_a_signal_are_counted_over_the_one_leg_runs(tmp_path):
  # Four collisions a repeat, the first of them (trial 1) without a signal.
  _single_ap_dir(tmp_path, ["collision"] * 4 + ["clean"] * 6, repeats=5)
  path = tmp_path / "single_ap" / "trials.parquet"
  table = pd.read_parquet(path)
  table["delta"] = np.where(table["trial"] == 1, 0, -1)
  table.to_parquet(path)
  target = next(t for t in targets.TARGETS if t.metric == "delta_zero_share")
  _, measured, met = target.evaluate(str(tmp_path))
  assert measured == "5 of 20 collisions" and not met
