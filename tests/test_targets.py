"""The declarative table of targets: every target reads a metric that exists, and a
target's verdict follows its threshold."""

import dataclasses
import json
import os

import numpy as np

import synthetic
from stepover_suite.analysis import targets


def test_every_target_names_a_metric_and_a_source():
  for target in targets.TARGETS:
    assert target.metric in targets.METRICS, target
    assert target.source.startswith("Fig"), target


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
