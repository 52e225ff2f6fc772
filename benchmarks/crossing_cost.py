"""Cost of a four-leg learning trial against a one-leg one, per simulated second.

Runs, in this process and interleaved trial by trial (the machines are shared: a
ratio measured in one run is what counts), rounds of `--trials` learning trials of the
one-leg `random_psl_n6` (controller `learning`) and of each four-leg task (controller
`crossing`), each task's learner going on through its schedule from round to round.
It does so `--replays` times from fresh learners: the same seeds give the same
trials, and each `--chunk` control steps of a trial count the wall time of their
fastest pass (a burst of load from the machine's other users slows one pass of a
chunk, rarely all; `--chunk=0`: each whole trial its fastest pass, which leaves more
of the bursts in a long trial than in a short one: docs/decisions.md, "The cost
ratio's estimator"). It prints the wall time per simulated second of each task and
its ratio to the one-leg task's: the median of the rounds' ratios (the target, ≤ 1.2)
and the ratio over all rounds (total wall time over total simulated time). From the
same passes it also prints the median ratios by whole trials, and how much more the
same chunks cost when taken in blocks as long as a one-leg trial and as a course (their
mean lengths), each block its fastest pass: the bursts that a longer block keeps.

  python benchmarks/crossing_cost.py [--trials=4] [--seed=50] [--rounds=8]
      [--replays=3] [--chunk=100] [--breakdown] [--physics] [--split]

`--breakdown` then runs each task once more alone, timing per control step the
controller, the task's `after_step` and the physics (the rest of `env.step`: the
observations and dm_control's bookkeeping), and prints each four-leg task's excess
over the one-leg task per part: where the cost is.

`--physics` times the physics apart from everything else: it records MuJoCo's state
every few control steps of each task's trials, with the bars as they were then
(placed anew each trial, lowered, their collisions pruned), then replays the
environment's physics step (its substeps, as `Environment` runs them) from every
state, the tasks in turn, and prints each task's µs per control step (the fastest of
the replays) and its excess over the one-leg task's: the share of the cost that the
model and the robot's motion set, not the Python.

`--split` splits each task's cost without timers inside the step: it records the
actions of each task's trials, then runs `--replays` passes of the whole trials
(controller and environment) and of the environment alone replaying those actions
(the task, its observations and the physics: the same trajectory, checked at each
trial's end), the tasks in turn; each chunk counts its fastest pass. It
prints µs per control step of the whole step, the environment and the controller
(the difference), and each part's excess over the one-leg task's.
"""

import functools
import time

import mujoco
import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.entities import arena as arena_lib
from stepover_suite.studies import reproduce

_TRIALS = flags.DEFINE_integer("trials", 4, "Learning trials per task and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 8, "Interleaved rounds (the ratio is their "
                               "median: the machines are shared).")
_REPLAYS = flags.DEFINE_integer("replays", 3, "Passes over the same trials (fresh "
                                "learners, same seeds); each chunk counts its "
                                "fastest pass.", lower_bound=1)
_BREAKDOWN = flags.DEFINE_bool("breakdown", False, "Also time the parts of a control "
                                "step per task (a separate run: the timers cost).")
_PHYSICS = flags.DEFINE_bool("physics", False, "Also time each task's physics step "
                             "alone, replayed from states recorded in its trials.")
_SPLIT = flags.DEFINE_bool("split", False, "Also split each task's cost into the "
                           "environment (replaying its trials' actions) and the "
                           "controller, with no timers inside the step.")
_CHUNK = flags.DEFINE_integer("chunk", 100, "Control steps per timed chunk, each its "
                              "fastest pass (0: whole trials).", lower_bound=0)
_EVERY = 5          # control steps between recorded states (--physics)
_PHYSICS_PASSES = 7
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION   # everything mj_step reads
# The compiled model's fields a trial changes (the arena places, lowers and prunes its
# bars): a recorded state is replayed with the values they had.
_MODEL_FIELDS = arena_lib.BAR_FIELDS
_BASE = reproduce.default_base_distance()   # m: the reproduce's start
TASKS = (("random_psl_n6", "learning"), ("cross_random_psl_n6", "crossing"),
         ("cross_random_psl_n10000", "crossing"), ("course", "crossing"),
         ("memory_removed", "crossing"))


class Runner:
  """One task's environment and learner, run on through its schedule."""

  def __init__(self, task, controller, seed, trials):
    self.env = _environment(task, seed, trials)
    self.ctrl = controllers.make(controller, self.env)

  def trial(self, chunk, record=None):
    """(wall s of each `chunk` control steps, simulated s) of the schedule's next
    trial (the opening walk: None); with `record` (a list), the trial's actions and
    final qpos are appended to it."""
    env, ctrl = self.env, self.ctrl
    opening = env.task.next_trial.reset_learner
    if opening:
      ctrl.reset_learning()
    ts = env.reset()
    ctrl.begin_trial()
    actions = []
    step = (ctrl.step if record is None
            else functools.partial(_kept, ctrl.step, actions.append))
    clock, times = time.perf_counter, []
    mark = chunk or -1   # the next chunk's end (never, with whole trials)
    k, start = 0, clock()
    while not ts.last():
      ts = env.step(step(ts))
      k += 1
      if k == mark:
        now = clock()
        times.append(now - start)
        start, mark = now, mark + chunk
    if not chunk or k % chunk:
      times.append(clock() - start)
    if record is not None:
      record.append((actions, env.physics.data.qpos.copy()))
    return None if opening else (np.array(times), env.task.trial_record()["sim_time_s"])


def _environment(task, seed, trials):
  """The task's environment with `trials` trials of seed `seed`, from the reproduce's
  start."""
  return suite.load("stepover", task, task_kwargs={
      "random": seed, "num_trials": trials, "base_distance": _BASE})


def _kept(step, keep, timestep):
  """`step(timestep)`, a copy of the action passed to `keep` too."""
  action = step(timestep)
  keep(action.copy())
  return action


def _timed(fn, totals, key):
  def wrapper(*args, **kwargs):
    start = time.perf_counter()
    try:
      return fn(*args, **kwargs)
    finally:
      totals[key] += time.perf_counter() - start
  return wrapper


def breakdown(task, controller, seed, trials):
  """µs per control step of the controller, the task's after_step, the physics and
  the rest of env.step, over `trials` learning trials after the opening walk."""
  runner = Runner(task, controller, seed, trials + 1)
  runner.trial(0)   # the opening walk (and compilation)
  env, ctrl = runner.env, runner.ctrl
  totals = {"controller": 0.0, "env.step": 0.0, "task.after_step": 0.0, "physics": 0.0}
  env.task.after_step = _timed(env.task.after_step, totals, "task.after_step")
  env._step_physics = _timed(env._step_physics, totals, "physics")  # pylint: disable=protected-access
  steps = 0
  for _ in range(trials):
    ts = env.reset()
    ctrl.begin_trial()
    while not ts.last():
      t0 = time.perf_counter()
      action = ctrl.step(ts)
      t1 = time.perf_counter()
      ts = env.step(action)
      totals["controller"] += t1 - t0
      totals["env.step"] += time.perf_counter() - t1
      steps += 1
  parts = {k: 1e6 * v / steps for k, v in totals.items()}
  parts["rest of env.step"] = (parts.pop("env.step") - parts["task.after_step"]
                               - parts["physics"])
  return parts


def recorded_states(task, controller, seed, trials):
  """The environment and MuJoCo's state (`_STATE`) every `_EVERY` control steps of
  `trials` learning trials after the opening walk, in runs of one model
  configuration: [(the model's `_MODEL_FIELDS` values, [states])]."""
  runner = Runner(task, controller, seed, trials + 1)
  runner.trial(0)
  env, ctrl = runner.env, runner.ctrl
  model, data = env.physics.model.ptr, env.physics.data.ptr
  size, runs = mujoco.mj_stateSize(model, _STATE), []
  for _ in range(trials):
    ts = env.reset()
    ctrl.begin_trial()
    step = 0
    while not ts.last():
      if step % _EVERY == 0:
        state = np.empty(size)
        mujoco.mj_getState(model, data, state, _STATE)
        now = [getattr(model, f).copy() for f in _MODEL_FIELDS]
        if not runs or not all(map(np.array_equal, now, runs[-1][0])):
          runs.append((now, []))
        runs[-1][1].append(state)
      ts = env.step(ctrl.step(ts))
      step += 1
  return env, runs


def physics_costs(seed, trials):
  """(µs per control step of each task's physics step alone: the fastest of
  `_PHYSICS_PASSES` replays from its recorded states, the tasks in turn, each state
  with its moment's model configuration (written untimed); each task's number of
  runs of one configuration)."""
  recorded = {task: recorded_states(task, c, seed, trials) for task, c in TASKS}
  best = {task: np.inf for task, _ in TASKS}
  for _ in range(_PHYSICS_PASSES):
    for task, (env, runs) in recorded.items():
      model, data = env.physics.model.ptr, env.physics.data.ptr
      step_physics = env._step_physics  # pylint: disable=protected-access
      elapsed, count = 0.0, 0
      for fields, states in runs:
        for name, values in zip(_MODEL_FIELDS, fields):   # the bars as they were
          getattr(model, name)[:] = values
        start = time.perf_counter()
        for state in states:
          mujoco.mj_setState(model, data, state, _STATE)
          step_physics()
        elapsed += time.perf_counter() - start
        count += len(states)
      best[task] = min(best[task], elapsed / count)
  return ({task: 1e6 * t for task, t in best.items()},
          {task: len(runs) for task, (_, runs) in recorded.items()})


def _whole_pass(task, controller, seed, trials, chunk, record=None):
  """Chunk times of the task's `trials` learning trials after the opening walk,
  controller and environment (`Runner.trial`'s `record` for every trial, the opening
  walk's too)."""
  runner = Runner(task, controller, seed, trials + 1)
  runs = [runner.trial(chunk, record) for _ in range(trials + 1)]
  return np.concatenate([w for w, _ in runs[1:]])


def _replay_pass(task, seed, trials, recorded, chunk):
  """Chunk times of the environment alone replaying `recorded` (`_whole_pass`'s),
  each trial checked to end in the state it ended in; the opening walk untimed."""
  env = _environment(task, seed, trials + 1)
  clock, times = time.perf_counter, []
  for i, (actions, qpos) in enumerate(recorded):
    env.reset()
    size = chunk or len(actions)
    for lo in range(0, len(actions), size):   # the actions known: chunk by chunk
      part = actions[lo:lo + size]
      start = clock()
      for action in part:
        env.step(action)
      if i:
        times.append(clock() - start)
    if not np.array_equal(env.physics.data.qpos, qpos):
      raise RuntimeError(f"{task}: the replay of trial {i} left another state than "
                         "the trial.")
  return np.array(times)


def split_costs(seed, trials, passes, chunk):
  """Per task: µs per control step of the whole step and of the environment alone
  (each `chunk` steps their fastest of `passes`), over `trials` learning trials."""
  recorded, steps = {}, {}
  for task, c in TASKS:
    recorded[task] = []
    _whole_pass(task, c, seed, trials, chunk, record=recorded[task])
    steps[task] = sum(len(a) for a, _ in recorded[task][1:])
  best = {}
  for p in range(passes):
    order = TASKS if p % 2 == 0 else TASKS[::-1]
    for task, c in order:
      for part, times in (("whole", _whole_pass(task, c, seed, trials, chunk)),
                          ("environment", _replay_pass(task, seed, trials,
                                                       recorded[task], chunk))):
        key = task, part
        best[key] = times if key not in best else np.minimum(best[key], times)
  return {task: {part: 1e6 * best[task, part].sum() / steps[task]
                 for part in ("whole", "environment")} for task, _ in TASKS}


def _pass(seed, rounds, trials, chunk):
  """One pass: fresh learners for every task, their `rounds` × `trials` learning
  trials run one trial of each task in turn; (chunks' wall s, simulated s) per task
  and trial, in order."""
  total = rounds * trials
  runners = {task: Runner(task, c, seed, total) for task, c in TASKS}
  for runner in runners.values():
    runner.trial(chunk)   # the opening walks (and the kernels' compilation)
  out = {task: [] for task, _ in TASKS}
  for _ in range(total):   # one trial of each task in turn: load spreads evenly
    for task, _ in TASKS:
      out[task].append(runners[task].trial(chunk))
  return out


def _round_costs(passes, rounds, trials, whole_trials):
  """Per task: ms per simulated second of each round, and (wall s, simulated s) over
  all rounds. Each trial's wall time: the sum of its chunks' fastest passes, or with
  `whole_trials` its fastest pass's (the same seeds give the same trials in every
  pass)."""
  costs, totals = {}, {}
  for task, _ in TASKS:
    costs[task], wall_all, sim_all = [], 0.0, 0.0
    for r in range(rounds):
      wall = sim = 0.0
      for i in range(r * trials, (r + 1) * trials):
        runs = [p[task][i] for p in passes]
        if len({t for _, t in runs}) != 1:
          raise RuntimeError(f"{task}: trial {i} differs between passes "
                             f"({[t for _, t in runs]} simulated s).")
        times = np.array([w for w, _ in runs])   # passes × chunks
        fastest = times.sum(axis=1).min() if whole_trials else times.min(axis=0).sum()
        wall, sim = wall + float(fastest), sim + runs[0][1]
      costs[task].append(1000 * wall / sim)
      wall_all, sim_all = wall_all + wall, sim_all + sim
    totals[task] = wall_all, sim_all
  return costs, totals


def _block_excess(passes, task, sizes):
  """Per block size in `sizes` (chunks): the sum over blocks of that many consecutive
  chunks (the task's trials in turn; the last block shorter) of each block's fastest
  pass, over the sum of each chunk's fastest pass."""
  times = np.array([np.concatenate([w for w, _ in p[task]]) for p in passes])
  by_chunk = times.min(axis=0).sum()
  out = []
  for b in sizes:
    n = times.shape[1] // b * b
    blocks = times[:, :n].reshape(len(passes), -1, b).sum(axis=2).min(axis=0).sum()
    rest = times[:, n:].sum(axis=1).min() if n < times.shape[1] else 0.0
    out.append((blocks + rest) / by_chunk)
  return out


def main(argv):
  del argv
  rounds, trials = _ROUNDS.value, _TRIALS.value
  chunk = _CHUNK.value
  passes = [_pass(_SEED.value, rounds, trials, chunk) for _ in range(_REPLAYS.value)]
  costs, totals = _round_costs(passes, rounds, trials, whole_trials=False)
  base = np.array(costs["random_psl_n6"])
  base_all = totals["random_psl_n6"][0] / totals["random_psl_n6"][1]
  print(f"{'task':26s} {'controller':10s} {'sim s':>8s} {'ms/sim s':>9s} "
        f"{'ratio (median of rounds)':>29s} {'all rounds':>10s}")
  worst = 0.0
  for task, controller in TASKS:
    c = np.array(costs[task])
    ratios = c / base
    wall, sim = totals[task]
    overall = wall / sim / base_all
    if task != "random_psl_n6":
      worst = max(worst, float(np.median(ratios)))
    print(f"{task:26s} {controller:10s} {sim:8.1f} {np.median(c):9.2f} "
          f"{np.median(ratios):8.3f} (rounds {ratios.min():.3f}-{ratios.max():.3f}) "
          f"{overall:10.3f}")
  print(f"worst four-leg ratio {worst:.3f} (target <= 1.2): "
        f"{'PASS' if worst <= 1.2 else 'FAIL'}")
  if chunk:
    # The same passes, each whole trial its fastest pass (`--chunk=0`).
    whole, _ = _round_costs(passes, rounds, trials, whole_trials=True)
    base_whole = np.array(whole["random_psl_n6"])
    print("each whole trial its fastest pass instead, median ratios: " + ", ".join(
        f"{task} {np.median(np.array(whole[task]) / base_whole):.3f}"
        for task, _ in TASKS[1:]))
    # The same work timed in longer blocks (a one-leg trial's and a course's mean
    # length): what the fastest pass of a block leaves.
    long_tasks = ("random_psl_n6", "course")
    sizes = [max(1, round(np.mean([len(w) for w, _ in passes[0][task]])))
             for task in long_tasks]
    print(f"the same chunks in blocks of {' / '.join(map(str, sizes))} chunks (a "
          "one-leg trial, a course), each block its fastest pass, over chunk by "
          "chunk: " + ", ".join(
              f"{task} " + " / ".join(f"{100 * (e - 1):+.1f}%"
                                      for e in _block_excess(passes, task, sizes))
              for task in long_tasks))
  if _BREAKDOWN.value:
    parts = {task: breakdown(task, c, _SEED.value, _TRIALS.value) for task, c in TASKS}
    names = list(parts["random_psl_n6"])
    print("\nµs per control step (each task alone; +: over random_psl_n6)")
    print(f"{'task':26s} " + " ".join(f"{n:>20s}" for n in names) + f" {'total':>14s}")
    base_parts = parts["random_psl_n6"]
    for task, p in parts.items():
      cells = [f"{p[n]:7.1f} ({p[n] - base_parts[n]:+6.1f})" for n in names]
      total, base_total = sum(p.values()), sum(base_parts.values())
      print(f"{task:26s} " + " ".join(f"{c:>20s}" for c in cells)
            + f" {total:6.1f} ({total / base_total:4.2f}x)")
  if _PHYSICS.value:
    costs, configurations = physics_costs(_SEED.value, _TRIALS.value)
    print("\nthe physics step alone, µs per control step (replayed from recorded "
          "states, each with the bars as they were then; +: over random_psl_n6)")
    for task, cost in costs.items():
      print(f"{task:26s} {cost:7.2f} ({cost - costs['random_psl_n6']:+5.2f})  "
            f"{configurations[task]} bar configurations")
  if _SPLIT.value:
    split = split_costs(_SEED.value, _TRIALS.value, _REPLAYS.value, chunk)
    unit = f"{chunk}-step chunk" if chunk else "whole trial"
    print(f"\nµs per control step, split (each {unit} its fastest of "
          f"{_REPLAYS.value} passes; +: over random_psl_n6)")
    print(f"{'task':26s} {'whole':>16s} {'environment':>16s} {'controller':>16s}")
    one = split["random_psl_n6"]
    one_ctrl = one["whole"] - one["environment"]
    for task, parts in split.items():
      ctrl_us = parts["whole"] - parts["environment"]
      print(f"{task:26s} {parts['whole']:7.2f} ({parts['whole'] - one['whole']:+6.2f}) "
            f"{parts['environment']:7.2f} ({parts['environment'] - one['environment']:+6.2f}) "
            f"{ctrl_us:7.2f} ({ctrl_us - one_ctrl:+6.2f})  "
            f"{parts['whole'] / one['whole']:.3f}x")


if __name__ == "__main__":
  app.run(main)
