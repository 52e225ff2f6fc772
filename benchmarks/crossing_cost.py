"""Cost of a four-leg learning trial against a one-leg one, per simulated second.

Runs, in this process and interleaved trial by trial (the machines are shared: a
ratio measured in one run is what counts), rounds of `--trials` learning trials of the
one-leg `random_psl_n6` (controller `learning`) and of each four-leg task (controller
`crossing`), each task's learner going on through its schedule from round to round.
It does so `--replays` times from fresh learners: the same seeds give the same
trials, and each trial counts the wall time of its fastest pass (a burst of load from
the machine's other users slows one pass of a trial, rarely all). It prints the wall
time per simulated second of each task and its ratio to the one-leg task's: the
median of the rounds' ratios (the target, ≤ 1.2) and the ratio over all rounds (total
wall time over total simulated time).

  python benchmarks/crossing_cost.py [--trials=4] [--seed=50] [--rounds=8]
      [--replays=3] [--breakdown] [--physics]

`--breakdown` then runs each task once more alone, timing per control step the
controller, the task's `after_step` and the physics (the rest of `env.step`: the
observations and dm_control's bookkeeping), and prints each four-leg task's excess
over the one-leg task per part: where the cost is.

`--physics` times the physics apart from everything else: it records MuJoCo's state
every few control steps of each task's trials, then replays the environment's
physics step (its substeps, as `Environment` runs them) from every state, the tasks
in turn, and prints each task's µs per control step (the fastest of the replays) and
its excess over the one-leg task's: the share of the cost that the model and the
robot's motion set, not the Python.
"""

import time

import mujoco
import numpy as np
from absl import app
from absl import flags

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.studies import reproduce

_TRIALS = flags.DEFINE_integer("trials", 4, "Learning trials per task and round.")
_SEED = flags.DEFINE_integer("seed", 50, "Task seed.")
_ROUNDS = flags.DEFINE_integer("rounds", 8, "Interleaved rounds (the ratio is their "
                               "median: the machines are shared).")
_REPLAYS = flags.DEFINE_integer("replays", 3, "Passes over the same trials (fresh "
                                "learners, same seeds); each trial counts its "
                                "fastest pass.", lower_bound=1)
_BREAKDOWN = flags.DEFINE_bool("breakdown", False, "Also time the parts of a control "
                                "step per task (a separate run: the timers cost).")
_PHYSICS = flags.DEFINE_bool("physics", False, "Also time each task's physics step "
                             "alone, replayed from states recorded in its trials.")
_EVERY = 5          # control steps between recorded states (--physics)
_PHYSICS_PASSES = 7
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION   # everything mj_step reads
_BASE = reproduce.default_base_distance()   # m: the reproduce's start
TASKS = (("random_psl_n6", "learning"), ("cross_random_psl_n6", "crossing"),
         ("cross_random_psl_n10000", "crossing"), ("course", "crossing"),
         ("memory_removed", "crossing"))


class Runner:
  """One task's environment and learner, run on through its schedule."""

  def __init__(self, task, controller, seed, trials):
    self.env = suite.load("stepover", task, task_kwargs={
        "random": seed, "num_trials": trials, "base_distance": _BASE})
    self.ctrl = controllers.make(controller, self.env)

  def trial(self):
    """(wall s, simulated s) of the schedule's next trial (the opening walk: None)."""
    env, ctrl = self.env, self.ctrl
    opening = env.task.next_trial.reset_learner
    if opening:
      ctrl.reset_learning()
    ts = env.reset()
    ctrl.begin_trial()
    start = time.perf_counter()
    while not ts.last():
      ts = env.step(ctrl.step(ts))
    wall = time.perf_counter() - start
    return None if opening else (wall, env.task.trial_record()["sim_time_s"])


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
  runner.trial()   # the opening walk (and compilation)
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
  `trials` learning trials after the opening walk."""
  runner = Runner(task, controller, seed, trials + 1)
  runner.trial()
  env, ctrl = runner.env, runner.ctrl
  model, data = env.physics.model.ptr, env.physics.data.ptr
  size, states = mujoco.mj_stateSize(model, _STATE), []
  for _ in range(trials):
    ts = env.reset()
    ctrl.begin_trial()
    step = 0
    while not ts.last():
      if step % _EVERY == 0:
        state = np.empty(size)
        mujoco.mj_getState(model, data, state, _STATE)
        states.append(state)
      ts = env.step(ctrl.step(ts))
      step += 1
  return env, states


def physics_costs(seed, trials):
  """µs per control step of each task's physics step alone: the fastest of
  `_PHYSICS_PASSES` replays from its recorded states, the tasks in turn."""
  recorded = {task: recorded_states(task, c, seed, trials) for task, c in TASKS}
  best = {task: np.inf for task, _ in TASKS}
  for _ in range(_PHYSICS_PASSES):
    for task, (env, states) in recorded.items():
      model, data = env.physics.model.ptr, env.physics.data.ptr
      step_physics = env._step_physics  # pylint: disable=protected-access
      start = time.perf_counter()
      for state in states:
        mujoco.mj_setState(model, data, state, _STATE)
        step_physics()
      best[task] = min(best[task], (time.perf_counter() - start) / len(states))
  return {task: 1e6 * t for task, t in best.items()}


def _pass(seed, rounds, trials):
  """One pass: fresh learners for every task, their `rounds` × `trials` learning
  trials run one trial of each task in turn; (wall s, simulated s) per task and
  trial, in order."""
  total = rounds * trials
  runners = {task: Runner(task, c, seed, total) for task, c in TASKS}
  for runner in runners.values():
    runner.trial()   # the opening walks (and the kernels' compilation)
  out = {task: [] for task, _ in TASKS}
  for _ in range(total):   # one trial of each task in turn: load spreads evenly
    for task, _ in TASKS:
      out[task].append(runners[task].trial())
  return out


def main(argv):
  del argv
  rounds, trials = _ROUNDS.value, _TRIALS.value
  passes = [_pass(_SEED.value, rounds, trials) for _ in range(_REPLAYS.value)]
  # The same seeds give the same trials in every pass: a trial's cost is its
  # fastest pass's wall time.
  costs = {task: [] for task, _ in TASKS}   # ms per simulated s, per round
  walls = {task: 0.0 for task, _ in TASKS}
  sims = {task: 0.0 for task, _ in TASKS}
  for task, _ in TASKS:
    for r in range(rounds):
      wall = sim = 0.0
      for i in range(r * trials, (r + 1) * trials):
        runs = [p[task][i] for p in passes]
        if len({t for _, t in runs}) != 1:
          raise RuntimeError(f"{task}: trial {i} differs between passes "
                             f"({[t for _, t in runs]} simulated s).")
        wall, sim = wall + min(w for w, _ in runs), sim + runs[0][1]
      costs[task].append(1000 * wall / sim)
      walls[task], sims[task] = walls[task] + wall, sims[task] + sim
  base = np.array(costs["random_psl_n6"])
  base_all = walls["random_psl_n6"] / sims["random_psl_n6"]
  print(f"{'task':26s} {'controller':10s} {'sim s':>8s} {'ms/sim s':>9s} "
        f"{'ratio (median of rounds)':>25s} {'all rounds':>10s}")
  worst = 0.0
  for task, controller in TASKS:
    c = np.array(costs[task])
    ratios = c / base
    overall = walls[task] / sims[task] / base_all
    if task != "random_psl_n6":
      worst = max(worst, float(np.median(ratios)))
    print(f"{task:26s} {controller:10s} {sims[task]:8.1f} {np.median(c):9.2f} "
          f"{np.median(ratios):8.2f} (rounds {ratios.min():.2f}-{ratios.max():.2f}) "
          f"{overall:10.2f}")
  print(f"worst four-leg ratio {worst:.2f} (target <= 1.2): "
        f"{'PASS' if worst <= 1.2 else 'FAIL'}")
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
    costs = physics_costs(_SEED.value, _TRIALS.value)
    print("\nthe physics step alone, µs per control step (replayed from recorded "
          "states; +: over random_psl_n6)")
    for task, cost in costs.items():
      print(f"{task:26s} {cost:7.2f} ({cost - costs['random_psl_n6']:+5.2f})")


if __name__ == "__main__":
  app.run(main)
