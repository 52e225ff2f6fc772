"""Trial schedules of the paper's experiments (paper §5).

A schedule is a tuple of `Trial`s: each trial's psl (start position as a fraction of a
stride), obstacle height (0: a 2 m walk without obstacle) and gait, and whether the
learner is reset before it. Every fresh learner begins with one no-obstacle trial that
trains the forward model; it is part of the schedule and recorded. Random schedules
draw from a `numpy.random.Generator` seeded by the task's seed.
"""

import dataclasses

import numpy as np

from stepover_suite.common import libm
from stepover_suite.common import terrain as terrain_lib


PAPER_HEIGHT = 0.0085   # m


@dataclasses.dataclass(frozen=True)
class Trial:
  """One trial of a schedule.

  Attributes:
    psl: start at base distance + psl · (nominal stride) from the obstacle, in [0, 1].
    obstacle_height: m; 0 for a walk without obstacle.
    gait: `default`, `fast` or `slow`.
    reset_learner: the runner starts a fresh learner before this trial.
    obstacle_depth: the bar's depth along x, m (None: the arena's; a pole's is its
      diameter).
    shape: the bar's `terrain.BarShape` value (`box` or `pole`; None: the arena's).
  """
  psl: float = 0.0
  obstacle_height: float = PAPER_HEIGHT
  gait: str = "default"
  reset_learner: bool = False
  obstacle_depth: float = None
  shape: str = None

  def __post_init__(self):
    if not 0.0 <= self.psl <= 1.0:
      raise ValueError(f"psl must be in [0, 1], got {self.psl!r}.")
    if not self.obstacle_height >= 0.0:
      raise ValueError(f"obstacle_height must be >= 0 m, got {self.obstacle_height!r}.")
    if self.obstacle_depth is not None and not self.obstacle_depth > 0.0:
      raise ValueError(f"obstacle_depth must be > 0 m or None, got "
                       f"{self.obstacle_depth!r}.")
    if self.shape is not None:
      object.__setattr__(self, "shape", terrain_lib.check_shape(self.shape).value)

  def bar(self):
    """The bar's overrides for `StepOverArena.place_obstacle` (height, shape and any
    depth)."""
    out = {"height": self.obstacle_height}
    if self.shape is not None:
      out["shape"] = self.shape
    if self.obstacle_depth is not None:
      out["depth"] = self.obstacle_depth
    return out

  @property
  def has_obstacle(self):
    return self.obstacle_height > 0


def fresh(trials, gait="default"):
  """A fresh learner's block: the opening no-obstacle walk, then `trials`."""
  return (Trial(0.0, 0.0, gait, reset_learner=True),) + tuple(trials)


def repeat_psl(psl, n, height=PAPER_HEIGHT, gait="default"):
  return tuple(Trial(psl, height, gait) for _ in range(n))


def single_ap(num_trials=10, height=PAPER_HEIGHT):
  """Figs. 5-7: psl = 0.57 repeated."""
  return fresh(repeat_psl(0.57, num_trials, height))


def paired(psl_a, psl_b, n=10, n_walk=5, height=PAPER_HEIGHT):
  """Figs. 8-9: n at a, n at b, n_walk without obstacle, n at a, n at b."""
  return fresh(repeat_psl(psl_a, n, height) + repeat_psl(psl_b, n, height)
                + repeat_psl(0.0, n_walk, 0.0) + repeat_psl(psl_a, n, height)
                + repeat_psl(psl_b, n, height))


PSL_SWEEP = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9)


def psl_sweep(n=10, psls=PSL_SWEEP, height=PAPER_HEIGHT):
  """Fig. 10: n trials at each psl, a fresh learner for each psl."""
  out = ()
  for psl in psls:
    out += fresh(repeat_psl(psl, n, height))
  return out


def random_psl(n_positions, num_trials, rng, height=PAPER_HEIGHT, gait="default"):
  """Fig. 11: psl = k/N with k uniform in {0 … N−1}, with replacement."""
  ks = rng.integers(0, n_positions, size=num_trials)
  return tuple(Trial(float(k) / n_positions, height, gait) for k in ks)


def random_psl_block(n_positions, num_trials, rng, height=PAPER_HEIGHT):
  return fresh(random_psl(n_positions, num_trials, rng, height))


GAIT_ORDERS = {"paper": ("default", "fast", "slow"),
               "duty08": ("default", "fast", "slow_d08")}


def gait_change(rng, counts=(100, 200, 200), n_positions=10000,
                gaits=GAIT_ORDERS["paper"]):
  """Fig. 12a: default gait, then fast, then slow (or `gaits`); N = 10000 positions."""
  trials = ()
  for gait, n in zip(gaits, counts):
    trials += random_psl(n_positions, n, rng, gait=gait)
  return fresh(trials)


SIZE_ORDERS = {"paper": (0.0085, 0.005, 0.01), "rising": (0.005, 0.0085, 0.01),
               "falling": (0.01, 0.0085, 0.005)}


def size_change(rng, counts=(100, 200, 200), n_positions=10000,
                heights=SIZE_ORDERS["paper"]):
  """Fig. 12b: blocks of `heights` (the paper: 0.85 cm, then 0.5 cm, then 1 cm);
  N = 10000 positions."""
  trials = ()
  for height, n in zip(heights, counts):
    trials += random_psl(n_positions, n, rng, height=height)
  return fresh(trials)


INTERLEAVED_HEIGHTS = (0.005, PAPER_HEIGHT, 0.01)


def size_interleaved(rng, num_trials=500, n_positions=10000, heights=INTERLEAVED_HEIGHTS):
  """The bar heights interleaved trial by trial: each of `heights` equally often (to
  within one), in a shuffled order, at psl = k/N, k uniform."""
  order = rng.permutation(np.resize(np.asarray(heights, dtype=float), num_trials))
  ks = rng.integers(0, n_positions, size=num_trials)
  return fresh(Trial(float(k) / n_positions, float(h)) for k, h in zip(ks, order))


VARIED_HEIGHTS = (0.003, 0.015)   # m: the bars' heights, uniform
VARIED_DEPTHS = (0.002, 0.03)     # m: the boxes' depths, log-uniform
POLE_FRACTION = 0.25              # of the bars that are round poles


def varied_bars(rng, num_trials=500, n_positions=10000, heights=VARIED_HEIGHTS,
                depths=VARIED_DEPTHS, pole_fraction=POLE_FRACTION):
  """A bar of a random height, depth and shape per trial: height uniform in
  `heights`, a box's depth log-uniform in `depths`, a round pole (diameter = height)
  with probability `pole_fraction`; psl = k/N, k uniform."""
  ks = rng.integers(0, n_positions, size=num_trials)
  hs = rng.uniform(*heights, size=num_trials)
  ds = libm.exp(rng.uniform(*libm.log(depths), size=num_trials))
  poles = rng.random(num_trials) < pole_fraction
  return fresh(Trial(float(k) / n_positions, float(h), obstacle_depth=float(d),
                     shape="pole" if p else "box")
               for k, h, d, p in zip(ks, hs, ds, poles))


def truncate(schedule, num_trials):
  """The first `num_trials` trials of a schedule (the opening walk included)."""
  if num_trials is None:
    return schedule
  if int(num_trials) != num_trials or num_trials < 1:
    raise ValueError(f"num_trials must be a positive integer, got {num_trials!r}.")
  return tuple(schedule[:int(num_trials)])
