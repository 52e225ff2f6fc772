r"""Parameter search: `python -m stepover_suite.search` (also `stepover-search`).

  python -m stepover_suite.search --output_dir=runs/search \
      --space=alpha_stm:1e2:1e5:log --space=gain_a:200:3000:log \
      --weights=single_ap_failed=1,single_ap_unclean_after=10 \
      --evaluations=50 --seeds=20,21,22 --workers=2 [--sampler=cmaes|tpe] [--resume]

Each evaluation runs the experiments its metrics need (`tuning.METRICS`) on every seed
of `--seeds`, with the parameters of `--space` set and every other parameter at its
default, and scores the weighted sum of the metrics averaged over the seeds (lower is
better). The optimiser is optuna's ask-and-tell interface with its CMA-ES sampler (the
default; TPE with `--sampler=tpe`), asked `--workers` parameter sets at a time, each
from the history of the finished evaluations and a seed derived from the evaluation's
number: the same flags give the same evaluations, and a search killed at any moment
and restarted with `--resume` ends with exactly the evaluations of an uninterrupted
one (the evaluations it was running are run again; none that finished is).

Storage is optuna's journal file, `OUTPUT_DIR/study.journal`. The (evaluation, seed)
jobs run on the batch executors (`--executor=process|dask`, `--scheduler=ADDR`).
Written after every batch: `evaluations.parquet` (number, the parameters, every
metric, the objective, the seeds, wall_time_s) and `best.json`. A progress line on
stderr: evaluations done, best so far, time left.

`--space=name:low:high[:log]` for numbers (integers for integer fields),
`--space=name:a|b|c` for choices (e.g. `column_rule:cap|normalize`,
`gate_reflex:true|false`). Names: `tuning.PARAMETERS`.

One module for one concept, the search, from its spaces to its journal's repair and
its command line: a little over 400 lines.
"""

import dataclasses
import enum
import json
import os
import sys
import time



from absl import app
from absl import flags
import numpy as np
import pandas as pd

from stepover_suite.common import files
from stepover_suite.runner import executors
from stepover_suite.runner import store
from stepover_suite.studies import tuning



@dataclasses.dataclass(frozen=True)
class Dimension:
  """One searched parameter: a numeric range or a set of choices."""
  name: str
  low: float = None
  high: float = None
  log: bool = False
  choices: tuple = None
  integer: bool = False


def parse_space(text):
  """A `Dimension` from 'name:low:high[:log]' or 'name:a|b|c'.

  Raises:
    ValueError: malformed text, an unknown parameter, or a range or choice outside
      what the parameter allows (named, with what is allowed).
  """
  parts = str(text).split(":")
  if len(parts) < 2:
    raise ValueError(f"--space wants name:low:high[:log] or name:a|b, got {text!r}.")
  p = tuning.parameter(parts[0])
  if len(parts) == 2:
    raw = [c for c in parts[1].split("|") if c]
    if len(raw) < 2:
      raise ValueError(f"--space {text!r}: a choice needs two or more values a|b.")
    choices = tuple(_choice(p, c, text) for c in raw)
    for c in choices:
      tuning.check_values({p.name: c})
    return Dimension(p.name, choices=choices)
  if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
    raise ValueError(f"--space wants name:low:high[:log], got {text!r}.")
  if p.kind is bool or isinstance(p.default, enum.Enum):
    raise ValueError(f"--space {text!r}: {p.name} takes choices (name:a|b), not a range.")
  try:
    low, high = float(parts[1]), float(parts[2])
  except ValueError:
    raise ValueError(f"--space {text!r}: low and high must be numbers.") from None
  if not (np.isfinite(low) and np.isfinite(high) and low < high):
    raise ValueError(f"--space {text!r}: needs finite low < high.")
  log = len(parts) == 4
  if log and low <= 0:
    raise ValueError(f"--space {text!r}: a log range needs low > 0.")
  integer = p.kind is int
  for value in (low, high):
    try:
      tuning.check_values({p.name: int(value) if integer else value})
    except ValueError as e:
      raise ValueError(f"--space {text!r} is outside what {p.name} allows: {e}") from None
  return Dimension(p.name, low, high, log, integer=integer)


def _choice(p, text, whole):
  if p.kind is bool:
    if text.lower() not in ("true", "false"):
      raise ValueError(f"--space {whole!r}: {p.name} takes true|false.")
    return text.lower() == "true"
  if isinstance(p.default, enum.Enum):
    allowed = [m.value for m in type(p.default)]
    if text not in allowed:
      raise ValueError(f"--space {whole!r}: {p.name} takes {'|'.join(allowed)}.")
    return text
  try:
    return int(text) if p.kind is int else float(text)
  except ValueError:
    raise ValueError(f"--space {whole!r}: {text!r} is not a number.") from None


def suggest(trial, dimension):
  d = dimension
  if d.choices is not None:
    return trial.suggest_categorical(d.name, list(d.choices))
  if d.integer:
    return trial.suggest_int(d.name, int(d.low), int(d.high), log=d.log)
  return trial.suggest_float(d.name, d.low, d.high, log=d.log)


def _job(args):
  """One (evaluation, seed): the worker's part."""
  number, values, metrics, seed, scale = args
  losses, wall = tuning.evaluate(values, metrics, seed, scale)
  return number, seed, losses, wall


def _sampler(kind, seed, number, n_dims):
  import optuna  # pylint: disable=g-import-not-at-top
  trial_seed = int(np.random.SeedSequence([seed, number]).generate_state(1)[0])
  if kind == "tpe" or n_dims < 2:   # CMA-ES needs two or more dimensions
    return optuna.samplers.TPESampler(seed=trial_seed, n_startup_trials=8)
  return optuna.samplers.CmaEsSampler(seed=trial_seed, n_startup_trials=4,
                                      warn_independent_sampling=False)


def repair_journal(path):
  """Makes a journal left by a killed search readable again: drops a last record cut
  short by the kill (a line without its newline: optuna refuses the whole file once
  anything follows it) and a lock the dead writer still held. Returns what it did."""
  done = []
  lock = path + ".lock"
  if os.path.lexists(lock):
    os.remove(lock)
    done.append("removed a stale lock")
  if os.path.exists(path):
    with open(path, "rb+") as f:
      data = f.read()
      if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
        f.truncate(keep)
        done.append(f"dropped a cut record of {len(data) - keep} bytes")
  return done


class Search:
  """An ask-and-tell search whose state lives in its journal file."""

  def __init__(self, output_dir, dimensions, weights, evaluations, seeds,
               sampler="cmaes", seed=0, scale=tuning.FULL):
    try:
      import optuna  # pylint: disable=g-import-not-at-top
    except ImportError:
      raise ValueError("The search needs optuna and cmaes: pip install "
                       "'stepover_suite[search]'") from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    self.output_dir, self.dimensions = output_dir, tuple(dimensions)
    self.weights, self.evaluations = dict(weights), int(evaluations)
    self.seeds, self.sampler, self.seed = tuple(seeds), sampler, int(seed)
    self.scale = scale
    self.resumed_at = None   # evaluations done when `run` started
    journal = os.path.join(output_dir, "study.journal")
    repair_journal(journal)   # only this process writes it: a lock or a cut line is stale
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(
        journal))
    self.study = optuna.create_study(study_name="search", storage=storage,
                                     direction="minimize", load_if_exists=True)
    self._optuna = optuna

  def _states(self):
    return self.study.get_trials(deepcopy=False)

  def _ask(self, number):
    self.study.sampler = _sampler(self.sampler, self.seed, number, len(self.dimensions))
    trial = self.study.ask()
    assert trial.number == number, (trial.number, number)
    for d in self.dimensions:
      suggest(trial, d)
    return trial.number

  def _complete(self, frozen):
    """Suggests a trial's missing parameters as the uninterrupted search drew them:
    the same sampler, and the same order of independent draws (each parameter it
    already has is drawn again and discarded)."""
    sampler = _sampler(self.sampler, self.seed, frozen.number, len(self.dimensions))
    self.study.sampler = sampler
    trial = self._optuna.trial.Trial(self.study, frozen._trial_id)  # pylint: disable=protected-access
    for d in self.dimensions:
      if d.name not in frozen.params:
        suggest(trial, d)
      elif d.name not in trial.relative_params:
        sampler.sample_independent(self.study, frozen, d.name, frozen.distributions[d.name])

  def run(self, pool, batch, progress=None):
    """Runs the evaluations still to do, `batch` at a time, on `pool`."""
    running = self._optuna.trial.TrialState.RUNNING
    start = time.time()
    self.resumed_at = len(self.table())
    while True:
      trials = self._states()
      done = [t for t in trials if t.state != running]
      if len(done) >= self.evaluations:
        return
      # The batch the search is in: evaluations [first, first + batch).
      first = (len(done) // batch) * batch
      last = min(first + batch, self.evaluations)
      for number in range(len(trials), last):   # ask what the batch still lacks
        self._ask(number)
      trials = self._states()
      for t in trials[first:last]:   # a kill between an ask and its last suggest
        if t.state == running and any(d.name not in t.params for d in self.dimensions):
          self._complete(t)
      trials = self._states()
      todo = [t for t in trials[first:last] if t.state == running]
      jobs = [(t.number, t.params, tuple(self.weights), s, self.scale) for t in todo
              for s in self.seeds]
      results = {}
      futures = [pool.submit(_job, j) for j in jobs]
      for f in futures:
        number, seed, losses, wall = f.result()
        results.setdefault(number, []).append((seed, losses, wall))
      for t in todo:   # told in order: the history is the same however it ran
        rows = sorted(results[t.number])
        losses = {m: float(np.mean([r[1][m] for r in rows])) for m in self.weights}
        for m, v in losses.items():
          self.study._storage.set_trial_user_attr(t._trial_id, m, v)  # pylint: disable=protected-access
        self.study._storage.set_trial_user_attr(  # pylint: disable=protected-access
            t._trial_id, "wall_time_s", float(sum(r[2] for r in rows)))
        self.study.tell(t.number, tuning.objective(losses, self.weights))
      self.write()
      if progress is not None:
        progress(self, time.time() - start)

  def table(self):
    """evaluations.parquet's rows: number, the parameters, metrics, objective, seeds."""
    rows = []
    for t in self._states():
      if t.state != self._optuna.trial.TrialState.COMPLETE:
        continue
      row = {"number": t.number}
      row.update({d.name: t.params[d.name] for d in self.dimensions})
      row.update({m: t.user_attrs[m] for m in self.weights})
      row.update({"objective": t.value, "seeds": ",".join(map(str, self.seeds)),
                  "wall_time_s": t.user_attrs["wall_time_s"]})
      rows.append(row)
    return pd.DataFrame(rows)

  def write(self):
    table = self.table()
    with files.atomic_path(os.path.join(self.output_dir, "evaluations.parquet")) as tmp:
      table.to_parquet(tmp, index=False)
    if len(table):
      best = table.loc[table["objective"].idxmin()]
      out = {"number": int(best["number"]), "objective": float(best["objective"]),
             "params": {d.name: _plain(best[d.name]) for d in self.dimensions},
             "metrics": {m: float(best[m]) for m in self.weights},
             "seeds": list(self.seeds), "evaluations": int(len(table))}
      files.write_json(os.path.join(self.output_dir, "best.json"), out)


def _plain(value):
  return value.item() if hasattr(value, "item") else value


def _print_progress(search, elapsed):
  table = search.table()
  n = len(table)
  per = elapsed / max(n - search.resumed_at, 1)
  best = table["objective"].min() if n else float("nan")
  print(f"[stepover search] {n}/{search.evaluations} evaluations, best objective "
        f"{best:.4g}, ~{per * (search.evaluations - n) / 60:.1f} min left",
        file=sys.stderr, flush=True)


def prepare(output_dir, search_flags, resume):
  """Creates or checks OUTPUT_DIR/search.json (as a batch run's run.json)."""
  meta = os.path.join(output_dir, "search.json")
  if not store.check_resume(output_dir, "search.json", search_flags, resume, "search"):
    return
  os.makedirs(output_dir, exist_ok=True)
  files.write_json(meta, {"flags": search_flags})


def run_search(output_dir, spaces, weights, evaluations, seeds, sampler="cmaes", seed=0,
               workers=1, executor="process", scheduler=None, resume=False,
               quick=False):
  """The library entry of the command line; returns the evaluations table."""
  scale = tuning.QUICK if quick else tuning.FULL
  dimensions = [parse_space(s) for s in spaces]
  if len({d.name for d in dimensions}) != len(dimensions):
    raise ValueError("--space names a parameter twice.")
  weights = tuning.parse_weights(weights) if isinstance(weights, str) else dict(weights)
  search_flags = {"space": list(spaces), "weights": weights, "evaluations": evaluations,
                  "seeds": list(seeds), "sampler": sampler, "seed": seed,
                  "scale": dataclasses.asdict(scale)}
  prepare(output_dir, search_flags, resume)
  search = Search(output_dir, dimensions, weights, evaluations, seeds, sampler, seed,
                  scale)
  pool, client = executors.make(executor, workers, scheduler)
  try:
    search.run(pool, batch=max(1, workers), progress=_print_progress)
  finally:
    pool.shutdown(wait=True)
    if client is not None:
      client.close()
  search.write()
  return search.table()


def report(output_dir, seeds, workers=1, executor="process", scheduler=None,
           quick=False):
  """The best set and the defaults on held-out `seeds`, on every metric (those the
  search tuned on and the others: other conditions). Writes report.json."""
  with open(os.path.join(output_dir, "best.json")) as f:
    best = json.load(f)
  tuned = best["seeds"]
  if set(seeds) & set(tuned):
    raise ValueError(f"Report seeds {sorted(set(seeds) & set(tuned))} were tuning "
                     "seeds; report on others.")
  scale = tuning.QUICK if quick else tuning.FULL
  metrics = tuple(tuning.METRICS)
  sets = {"best": best["params"], "defaults": {}}
  pool, client = executors.make(executor, workers, scheduler)
  try:
    futures = {(name, seed): pool.submit(_job, (0, values, metrics, seed, scale))
               for name, values in sets.items() for seed in seeds}
    rows = {key: f.result()[2] for key, f in futures.items()}
  finally:
    pool.shutdown(wait=True)
    if client is not None:
      client.close()
  out = {"report_seeds": list(seeds), "tuning_seeds": tuned, "params": sets,
         "metrics": {name: {m: {"mean": float(np.mean([rows[(name, s)][m] for s in seeds])),
                                "per_seed": [rows[(name, s)][m] for s in seeds]}
                            for m in metrics} for name in sets}}
  with open(os.path.join(output_dir, "search.json")) as f:
    weights = json.load(f)["flags"]["weights"]
  for name in sets:
    out["metrics"][name]["objective"] = tuning.objective(
        {m: out["metrics"][name][m]["mean"] for m in weights}, weights)
  with open(os.path.join(output_dir, "report.json"), "w") as f:
    json.dump(out, f, indent=2)
  return out


FLAGS = flags.FLAGS
def define_flags():
  """Defines the command line's flags (only when it runs: importing the module defines
  none, so that modules with flags of the same names can be imported together)."""
  flags.DEFINE_multi_string("space", [], "A searched parameter: name:low:high[:log] or "
                            "name:a|b.")
  flags.DEFINE_string("weights", "single_ap_failed=1,single_ap_unclean_after=10",
                      f"Objective: metric=weight,...; metrics: {', '.join(tuning.METRICS)}.")
  flags.DEFINE_integer("evaluations", 50, "Evaluations in all.", lower_bound=1)
  flags.DEFINE_list("seeds", ["20", "21", "22"], "Tuning seeds of every evaluation.")
  flags.DEFINE_enum("sampler", "cmaes", ["cmaes", "tpe"], "optuna sampler.")
  flags.DEFINE_integer("seed", 0, "Seed of the sampler.", lower_bound=0)
  flags.DEFINE_integer("workers", os.cpu_count() or 1, "Parallel evaluations.", lower_bound=1)
  flags.DEFINE_enum("executor", "process", ["process", "dask"], "Where jobs run.")
  flags.DEFINE_string("scheduler", None, "dask scheduler address (with --executor=dask).")
  flags.DEFINE_string("output_dir", None, "Directory of the search.")
  flags.DEFINE_bool("resume", False, "Continue the search in --output_dir.")
  flags.DEFINE_list("report_seeds", ["30", "31", "32"], "Held-out seeds on which the "
                    "best set and the defaults are reported (report.json); empty: none.")
  flags.DEFINE_bool("quick", False, "Smoke-test scale (tuning.QUICK: a few short "
                    "trials per experiment); not for results.")



def _seeds(flag, values):
  try:
    return [int(s) for s in values]
  except ValueError:
    raise app.UsageError(f"--{flag} must be comma-separated integers, got "
                         f"{','.join(values)!r}") from None


def main(argv):
  if len(argv) > 1:
    raise app.UsageError(f"Unexpected arguments: {argv[1:]}")
  if not FLAGS.output_dir or not FLAGS.space:
    raise app.UsageError("--output_dir and at least one --space are required.")
  seeds = _seeds("seeds", FLAGS.seeds)
  report_seeds = _seeds("report_seeds", FLAGS.report_seeds)
  try:
    table = run_search(FLAGS.output_dir, FLAGS.space, FLAGS.weights, FLAGS.evaluations,
                       seeds, FLAGS.sampler, FLAGS.seed, FLAGS.workers, FLAGS.executor,
                       FLAGS.scheduler, FLAGS.resume, FLAGS.quick)
  except ValueError as e:
    raise app.UsageError(str(e)) from None
  best = table.loc[table["objective"].idxmin()]
  print(f"{len(table)} evaluations in {FLAGS.output_dir}; best #{int(best['number'])}: "
        f"objective {best['objective']:.4g}")
  if FLAGS.report_seeds:
    out = report(FLAGS.output_dir, report_seeds, FLAGS.workers,
                 FLAGS.executor, FLAGS.scheduler, FLAGS.quick)
    for name in ("best", "defaults"):
      m = out["metrics"][name]
      print(f"held-out seeds {out['report_seeds']}, {name}: objective "
            f"{m['objective']:.4g}; " + ", ".join(
                f"{k} {v['mean']:.3g}" for k, v in m.items() if k != "objective"))

