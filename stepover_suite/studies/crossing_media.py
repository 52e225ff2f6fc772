"""One clean four-leg crossing and one memory trial: paw traces, a figure, two mp4s.

`make(output_dir, seed, initial_state, videos)` loads a trained `crossing`
controller's state (or, without one, trains it on `cross_random_psl_n6`:
`TRAIN_TRIALS` trials after the opening walk), then runs further
`cross_random_psl_n6` trials until one is clean for all four legs (at most
`MAX_TRIES`). Of that trial it writes, from the
simulator (this is analysis: the controller never sees it), each paw's lowest height
against its toe's place relative to the bar (`four_legs_paw_trace.csv`,
`figures/four_legs_paw_heights.png`); with `videos`, it films that trial
(`videos/clean_crossing.mp4`), then, with the same learner, one `memory_removed`
trial (bar lowered after the fore legs, a 2 s pause; `videos/memory_trial.mp4`).
Filming leaves the trials unchanged (rendering reads the simulator's state only).
Videos need the `video` extra and an offscreen OpenGL; without them the figure is
still made and the reason printed.
"""

import os

import numpy as np
import pandas as pd

from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite.analysis import figures
from stepover_suite import suite
from stepover_suite.runner import video
from stepover_suite.studies import reproduce

TRAIN_TRIALS = 100
MAX_TRIES = 30
_BASE = reproduce.default_base_distance()   # m: the reproduce's start


def _trial(env, ctrl, writer=None, trace=None):
  ts = env.reset()
  ctrl.begin_trial()
  walker, physics = env.task.walker, env.physics
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    if writer is not None:
      writer.frame(env.physics)
    if trace is not None:
      bar = env.task.arena.obstacle["x"]
      for leg, name in enumerate(names.LEGS):
        trace.append({"t_s": float(physics.data.time), "leg": name,
                      "toe_past_bar_m": walker.toe_x(physics, leg) - bar,
                      "height_m": walker.paw_height(physics, leg)})
  return env.task.trial_record()


def _writer(env, path):
  """(writer, None) filming one trial of `env` to `path`, or (None, the reason)."""
  recorder = video.TrialRecorder({0}, os.path.dirname(path))
  try:
    writer = recorder.open(0, env)
  except Exception as e:  # pylint: disable=broad-except
    return None, f"no video ({type(e).__name__}: {e})"
  writer.path = recorder.paths[-1]
  return writer, None


def make(output_dir, seed=70, initial_state=None, videos=True):
  """Writes the trace, the figure and (with `videos`) the videos; returns what it
  wrote.

  Args:
    output_dir: where they go.
    seed: the environments' seed.
    initial_state: a trained `crossing` controller's state (.npz, e.g. a batch's
      `states/repeat_00000.npz`); None: trained here.
    videos: also film the clean crossing and a memory trial (mp4s).
  """
  train = 0 if initial_state is not None else TRAIN_TRIALS
  env = suite.load("stepover", "cross_random_psl_n6", task_kwargs={
      "random": seed, "num_trials": train + MAX_TRIES, "base_distance": _BASE})
  ctrl = controllers.make("crossing", env)
  ctrl.reset_learning()
  if initial_state is not None:
    ctrl.load(initial_state)
    env.reset()   # the schedule's opening walk: skipped, the learner is trained
  else:
    for _ in range(TRAIN_TRIALS + 1):
      _trial(env, ctrl)
  wrote, why, writer = [], None, None
  video_dir = os.path.join(output_dir, "videos")
  for _ in range(MAX_TRIES):
    if videos:
      writer, why = _writer(env, os.path.join(video_dir, "candidate.mp4"))
    trace = []
    record = _trial(env, ctrl, writer, trace)
    if writer is not None:
      writer.close()
    if record["outcome"] == "clean":
      break
    if writer is not None:
      os.remove(writer.path)
  else:
    print(f"No clean crossing in {MAX_TRIES} trials of a learner "
          + (f"from {initial_state}." if train == 0 else f"trained {train} trials."))
    return wrote
  table = pd.DataFrame(trace)
  table = table[np.abs(table["toe_past_bar_m"]) < 0.25]
  os.makedirs(output_dir, exist_ok=True)
  csv = os.path.join(output_dir, "four_legs_paw_trace.csv")
  table.to_csv(csv, index=False)
  wrote += [csv, figures.paw_heights(
      table, os.path.join(output_dir, "figures", "four_legs_paw_heights.png"))]
  if not videos:
    return wrote
  if why:
    print(why)
    return wrote
  clean = os.path.join(video_dir, "clean_crossing.mp4")
  os.replace(writer.path, clean)
  wrote.append(clean)
  memory = suite.load("stepover", "memory_removed", task_kwargs={
      "random": seed + 1, "num_trials": 1, "base_distance": _BASE, "pause": 2.0})
  memory.reset()   # the schedule's opening walk: skipped, the learner is trained
  writer, why = _writer(memory, os.path.join(video_dir, "memory.mp4"))
  if why:
    print(why)
    return wrote
  record = _trial(memory, ctrl, writer)
  writer.close()
  path = os.path.join(video_dir, "memory_trial.mp4")
  os.replace(writer.path, path)
  wrote.append(f"{path} (outcome {record['outcome']})")
  return wrote
