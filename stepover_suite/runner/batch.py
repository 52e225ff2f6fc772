"""Batch runs as a library: repeats of one task's schedule, in parallel, as tables.

`run_batch(spec, output_dir, ...)` with a `BatchSpec` is what
`python -m stepover_suite.run` calls (see there for the command line);
`stepover_suite.studies.reproduce` calls `run_batches` for every task.
A repeat is written atomically, as its own parquet files under `parts/` (and a
learner's final state under `states/`), when it finishes; a restarted run with
`resume=True` runs only the missing repeats. A batch whose `initial_state` is another
batch of the same call starts each repeat once that batch's repeat is written.
"""


import concurrent.futures
import dataclasses
import os

import pandas as pd

from stepover_suite.runner import executors
from stepover_suite.runner import progress as progress_lib
from stepover_suite.runner import spec as spec_lib
from stepover_suite.runner import store
from stepover_suite.runner import worker


def _jobs(spec, output_dir):
  seeds = spec_lib.repeat_seeds(spec.seed, spec.repeats)
  finished = store.done_repeats(output_dir)
  os.makedirs(os.path.join(output_dir, "parts"), exist_ok=True)
  return [spec_lib.RepeatJob(spec.task, spec.controller, r, seeds[r], spec.trials,
                             spec.base_distance, spec.trace_cell, spec.video_trials,
                             os.path.join(output_dir, "videos"),
                             store.progress_path(output_dir, r), spec.params,
                             spec.task_options, spec.policy, spec.crossing_params,
                             spec.initial_state)
          for r in range(spec.repeats) if r not in finished]


def check_sources(batches):
  """ValueError unless every batch's `initial_state` has a state for each of its
  repeats, now or from a batch of `batches` that runs before it."""
  earlier = {}
  for spec, output_dir in batches:
    source = spec.initial_state
    if source is not None:
      key = os.path.abspath(source)
      coming = (set(range(earlier[key])) - store.done_repeats(source)
                if key in earlier else set())
      missing = [r for r in range(spec.repeats)
                 if r not in coming and not store.has_state(source, r)]
      if missing:
        raise ValueError(f"initial_state {source!r} has no learner state for repeat"
                         f"{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(map(str, missing))} of {output_dir!r}: run that "
                         f"learner batch first (its states/repeat_NNNNN.npz), with at "
                         f"least {spec.repeats} repeats.")
    earlier[os.path.abspath(output_dir)] = spec.repeats


def _run_jobs(batches, pool):
  """Submits every missing repeat of `batches` to `pool`, each once its initial state
  is written, and writes each as it ends."""
  jobs = [(output_dir, job) for spec, output_dir in batches
          for job in _jobs(spec, output_dir)]
  # Schedule lengths (for the time left): building an environment is cheap, and every
  # repeat of a batch has the same number of trials.
  lengths = {}
  for output_dir, job in jobs:
    if output_dir not in lengths:
      lengths[output_dir] = worker.environment(job).task.num_trials
    beyond = sorted(t for t in job.video_trials if t >= lengths[output_dir])
    if beyond:
      raise ValueError(f"--video_trials {','.join(map(str, beyond))} beyond the run: "
                       f"its trials are 0..{lengths[output_dir] - 1} (0: the opening "
                       "walk)")
  progress = progress_lib.Progress(
      {(output_dir, job.repeat): (lengths[output_dir], job.video_trials)
       for output_dir, job in jobs}, progress_path=lambda key: store.progress_path(*key))
  pending = {}
  waiting = list(jobs)

  def submit_ready():
    for item in [i for i in waiting if i[1].initial_state is None
                 or store.has_state(i[1].initial_state, i[1].repeat)]:
      waiting.remove(item)
      pending[pool.submit(worker.run_repeat, item[1])] = item

  try:
    submit_ready()
    while pending:
      done, _ = concurrent.futures.wait(
          pending, timeout=2.0, return_when=concurrent.futures.FIRST_COMPLETED)
      for future in done:
        output_dir, job = pending.pop(future)
        tables, state = future.result()
        store.write_repeat(output_dir, job.repeat, tables, state)
        progress.finish((output_dir, job.repeat), tables[0])
        if os.path.exists(job.progress_path):
          os.remove(job.progress_path)
      submit_ready()
      progress.poll()
    if waiting:   # `check_sources` rules this out
      raise RuntimeError(f"{len(waiting)} repeats wait for a state no batch writes.")
  except KeyboardInterrupt:
    raise Interrupted(f"interrupted: finished repeats are kept, "
                      f"{len(pending) + len(waiting)} not written; rerun with --resume"
                      ) from None
  finally:
    # On any early exit, the repeats not yet started are dropped: shutdown(wait=True)
    # would otherwise run them all, for results nobody writes.
    for future in pending:
      future.cancel()


class Interrupted(KeyboardInterrupt):
  """Ctrl-C during a batch: the finished repeats are written, the rest are not."""


def run_study(experiments, output_dir, workers=1):
  """Runs a study's experiments (each with `name`, `spec` and optionally
  `start_from`, the name of the experiment whose learners it starts from) into
  `output_dir`/`name`, resuming them all if any was begun before (interrupted even
  before its tables were merged)."""
  def spec(e):
    source = getattr(e, "start_from", None)
    return e.spec if source is None else dataclasses.replace(
        e.spec, initial_state=os.path.join(output_dir, source))
  batches = [(spec(e), os.path.join(output_dir, e.name)) for e in experiments]
  resume = any(store.started(d) for _, d in batches)
  return run_batches(batches, resume=resume, workers=workers)


def run_batches(batches, resume=False, workers=1, executor="process", scheduler=None):
  """Runs (or resumes) several batches on one pool of workers.

  Args:
    batches: a sequence of (spec, output_dir), each spec a `BatchSpec` (or its flags
      dict); their repeats are submitted in this order (put the longest first, so
      that the short ones fill the last free workers), a repeat with an
      `initial_state` once that state is written (its batch after the source's).
    resume, workers, executor, scheduler: as `run_batch`.

  Returns:
    The merged trials table of each batch, in order.
  """
  batches = [(spec_lib.as_spec(spec), output_dir) for spec, output_dir in batches]
  if scheduler and executor != "dask":
    raise ValueError("--scheduler needs --executor=dask.")
  for spec, output_dir in batches:   # refusals first: nothing started, nothing written
    store.prepare_output(output_dir, spec.as_flags(), resume, create=False)
  check_sources(batches)
  pool, client = executors.make(executor, workers, scheduler)
  created = []
  stopped = False
  try:
    for spec, output_dir in batches:
      if store.prepare_output(output_dir, spec.as_flags(), resume):
        created.append(output_dir)
    _run_jobs(batches, pool)
  except BaseException as e:
    if isinstance(e, KeyboardInterrupt):   # stop now: nothing more starts
      executors.stop(pool)
      stopped = True
    for output_dir in created:   # a run that failed before writing anything
      store.discard_if_empty(output_dir)
    raise
  finally:
    if not stopped:
      pool.shutdown(wait=True)
    if client is not None:
      client.close()
  tables = []
  for spec, output_dir in batches:
    store.merge(output_dir, spec.repeats)
    tables.append(pd.read_parquet(os.path.join(output_dir, "trials.parquet")))
  return tables


def run_batch(spec, output_dir, resume=False, workers=1, executor="process",
              scheduler=None):
  """Runs (or resumes) a batch of a `BatchSpec` (or its flags dict); returns the merged
  trials table."""
  return run_batches([(spec, output_dir)], resume, workers, executor, scheduler)[0]
