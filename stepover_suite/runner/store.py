"""A batch run's directory: run.json, each finished repeat's parts (written
atomically), and the merged tables.

  OUTPUT_DIR/run.json                     flags, versions, git revision, repeat seeds
  OUTPUT_DIR/parts/repeat_NNNNN.KIND.parquet   one repeat's table (KIND: trials,
                                          strides, traces, patterns, legs); the trials
                                          part is written last and marks it done
  OUTPUT_DIR/states/repeat_NNNNN.npz      a learner's state at the repeat's end (the
                                          controller's `save`; before the trials part)
  OUTPUT_DIR/KIND.parquet                 every finished repeat's rows, in order
"""

import json
import os

import numpy as np
import pandas as pd

from stepover_suite.common import files
from stepover_suite.runner import provenance
from stepover_suite.runner import spec as spec_lib

KINDS = ("trials", "strides", "traces", "patterns", "legs")

def part_path(output_dir, repeat, kind):
  return os.path.join(output_dir, "parts", f"repeat_{repeat:05d}.{kind}.parquet")


def progress_path(output_dir, repeat):
  """Per-trial progress of a running repeat: one JSON line per trial."""
  return os.path.join(output_dir, "parts", f"repeat_{repeat:05d}.progress")


def state_path(output_dir, repeat):
  """The controller's state at the end of repeat `repeat` (.npz)."""
  return os.path.join(output_dir, "states", f"repeat_{repeat:05d}.npz")


def has_state(output_dir, repeat):
  """Whether repeat `repeat` of `output_dir` is done and left its learner's state."""
  return (os.path.exists(state_path(output_dir, repeat))
          and os.path.exists(part_path(output_dir, repeat, "trials")))


def write_repeat(output_dir, repeat, tables, state=None):
  """Writes one repeat's tables, and its controller's final `state` (named arrays)
  if given, atomically (temporary file, then rename)."""
  trials, strides, traces, patterns, legs = tables
  os.makedirs(os.path.join(output_dir, "parts"), exist_ok=True)
  if state is not None:
    os.makedirs(os.path.join(output_dir, "states"), exist_ok=True)
    with files.atomic_path(state_path(output_dir, repeat)) as tmp:
      with open(tmp, "wb") as f:
        np.savez(f, **state)
  # The trials part is renamed last: its presence marks the repeat as done.
  for kind, table in (("strides", strides), ("traces", traces), ("patterns", patterns),
                      ("legs", legs), ("trials", trials)):
    if table is None:
      continue
    with files.atomic_path(part_path(output_dir, repeat, kind)) as tmp:
      table.to_parquet(tmp, index=False)


def started(output_dir):
  """Whether a run was begun in `output_dir` (its run.json written), finished or
  interrupted before its tables were merged."""
  return os.path.exists(os.path.join(output_dir, "run.json"))


def done_repeats(output_dir):
  parts = os.path.join(output_dir, "parts")
  if not os.path.isdir(parts):
    return set()
  return {int(name.split("_")[1].split(".")[0]) for name in os.listdir(parts)
          if name.endswith(".trials.parquet")}


def merge(output_dir, repeats):
  """Concatenates the parts of repeats 0..repeats-1 into the run's tables."""
  for kind in ("trials", "strides", "traces", "patterns", "legs"):
    paths = [part_path(output_dir, r, kind) for r in range(repeats)]
    paths = [p for p in paths if os.path.exists(p)]
    if not paths:
      continue
    table = pd.concat([pd.read_parquet(p) for p in paths], ignore_index=True)
    with files.atomic_path(os.path.join(output_dir, f"{kind}.parquet")) as tmp:
      table.to_parquet(tmp, index=False)


def prepare_output(output_dir, run_flags, resume, create=True):
  """Creates the run's directory and run.json, or checks them on --resume.

  Args:
    output_dir, run_flags, resume: the run's directory, flags and --resume.
    create: False: only check (a new run's directory is not created).

  Returns:
    Whether the directory holds a new run (False: a resumed one).
  """
  meta_path = os.path.join(output_dir, "run.json")
  check_writable(output_dir)
  if not check_resume(output_dir, "run.json", run_flags, resume):
    return False
  if not create:
    return True
  try:
    os.makedirs(output_dir, exist_ok=True)
  except OSError as e:
    raise RunDirError(f"--output_dir {output_dir!r} cannot be made: "
                      f"{e.strerror or e}.") from None
  files.write_json(meta_path, {
      "flags": run_flags, "versions": provenance.versions(),
      "git_revision": provenance.git_revision(),
      "repeat_seeds": spec_lib.repeat_seeds(run_flags["seed"], run_flags["repeats"])})
  return True


def discard_if_empty(output_dir):
  """Removes a run directory this call created if no repeat was written to it, so
  that a plain rerun is not refused."""
  if done_repeats(output_dir):
    return
  parts = os.path.join(output_dir, "parts")
  if os.path.isdir(parts):
    for name in os.listdir(parts):
      if name.endswith((".progress", ".tmp")):
        os.remove(os.path.join(parts, name))
    if not os.listdir(parts):
      os.rmdir(parts)
  meta = os.path.join(output_dir, "run.json")
  if set(os.listdir(output_dir)) <= {"run.json"}:
    if os.path.exists(meta):
      os.remove(meta)
    os.rmdir(output_dir)


class RunDirError(ValueError):
  """An output directory that a run may not use (`check_resume`, `check_writable`)."""


def check_writable(output_dir):
  """RunDirError unless `output_dir` is a directory, or can be made as one, that this
  process may write in."""
  path = os.path.abspath(output_dir)
  if os.path.exists(path) and not os.path.isdir(path):
    raise RunDirError(f"--output_dir {output_dir!r} is a file, not a directory.")
  parent = path
  while not os.path.exists(parent):
    parent = os.path.dirname(parent)
  if not os.path.isdir(parent):
    raise RunDirError(f"--output_dir {output_dir!r} cannot be made: {parent!r} is a "
                      "file.")
  if not os.access(parent, os.W_OK | os.X_OK):
    raise RunDirError(f"--output_dir {output_dir!r} cannot be written: {parent!r} is "
                      "not writable.")


def check_resume(output_dir, meta_name, run_flags, resume, what="run"):
  """Whether `output_dir` is new (True) or holds a run to resume with the same flags
  (False).

  Raises:
    RunDirError: a non-empty directory without `resume`, one that is not a `what`
      directory, or one made with other flags.
  """
  if not (os.path.exists(output_dir) and os.listdir(output_dir)):
    return True
  if not resume:
    raise RunDirError(f"--output_dir {output_dir!r} exists and is not empty; pass "
                      f"--resume to continue that {what}, or choose a new directory.")
  meta_path = os.path.join(output_dir, meta_name)
  if not os.path.exists(meta_path):
    raise RunDirError(f"--resume: {output_dir!r} has no {meta_name}; it is not a "
                      f"{what} directory.")
  with open(meta_path) as f:
    saved = json.load(f)["flags"]
  differ = {k: (saved.get(k), v) for k, v in run_flags.items() if saved.get(k) != v}
  if differ:
    raise RunDirError(f"--resume with other flags than the {what} in {output_dir!r}: "
                      + ", ".join(f"{k}: was {a!r}, now {b!r}"
                                  for k, (a, b) in differ.items()))
  return False
