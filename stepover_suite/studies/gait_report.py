"""Measuring a gait: stride, speed, drift, yaw, swing/stance, duty factor, leg lags.

`measure(gait, mu, ...)` walks the `walk` task with the `cpg` controller and returns the
gait's figures; `python -m stepover_suite.gait_report` prints them for one walk (the
README's first command), `benchmarks/gait.py` for the whole table with its targets.

Swing and stance are measured from the paws' motion: a paw is in swing while it moves
forward over the floor faster than `SWING_SPEED`, in a run of such motion that carries
it at least `MIN_SWING_SHARE` of a stride (an unloaded standing paw slips a few mm,
which is not a swing). The sole touch sensors do not tell swing from stance on this
robot: its rigid trunk rocks onto two or three paws, so a standing paw is often
unloaded (0 N) for 0.1-0.2 s. Leg lags are each leg's swing onsets behind LF's, as a
fraction of the stride, measured the same way (and, for reference, from the CPG's own
swing onsets).
"""

from stepover_suite.common import timing


import time

import numpy as np

from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.tasks import base

SWING_SPEED = 0.03       # m/s: a paw moving forward faster than this may be swinging.
MIN_SWING_SHARE = 0.4    # a swing carries the paw at least this share of a stride.
TRANSIENT_S = 3.0        # s of walking discarded at the start.


def _yaw_deg(quat):
  w, x, y, z = quat
  return float(np.degrees(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))))


def _swing_flags(paw_x, dt, stride):
  """Per sample and paw: in swing (see the module docstring)."""
  moving = np.gradient(paw_x, dt, axis=0) > SWING_SPEED
  for i in range(moving.shape[1]):
    col = moving[:, i]
    edges = np.flatnonzero(np.diff(col.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [col.size]])
    for a, b in zip(bounds[:-1], bounds[1:]):
      if col[a] and paw_x[b - 1, i] - paw_x[a, i] < MIN_SWING_SHARE * stride:
        col[a:b] = False
  return moving


def _events(flags_over_time):
  """Rising-edge indices of a boolean series, per column."""
  f = flags_over_time.astype(np.int8)
  return [np.flatnonzero(np.diff(f[:, i]) == 1) + 1 for i in range(f.shape[1])]


def _lags(onset_times, period):
  """Mean lag (fraction of a stride) of each leg's onsets behind LF's preceding onset."""
  lf = onset_times[0]
  lags = []
  for times in onset_times:
    values = []
    for t in times:
      before = lf[lf <= t + 1e-9]
      if before.size and t - before[-1] < period * 1.5:
        values.append(((t - before[-1]) / period) % 1.0)
    values = np.asarray(values)
    # Circular mean, so that lags near 0 and 1 average correctly.
    angle = np.angle(np.mean(np.exp(2j * np.pi * values))) if values.size else np.nan
    lags.append((angle / (2 * np.pi)) % 1.0)
  return np.array(lags)


def measure(gait="default", mu=100.0, physics_timestep=timing.DEFAULT_PHYSICS_TIMESTEP,
            seed=0, noise=True, distance=2.0):
  """Walks `distance` m and measures the gait (see the module docstring).

  Args:
    gait: `default`, `fast` or `slow`.
    mu: the CPG's μ for the whole walk, deg².
    physics_timestep: MuJoCo step, s.
    seed: environment seed.
    noise: the task's sensor and actuator noise.
    distance: walked distance, m.

  Returns:
    A dict: stride_cm (mean, after `TRANSIENT_S`), stride_sd_cm, speed_cm_s, drift_cm
    (lateral, whole walk), yaw_deg (final heading), fell, walked_m, swing_s, stance_s
    (medians over legs and strides), duty, period_s, lags and cpg_lags (4 each, LF, RF,
    LH, RH), n_strides, rtf (real-time factor of the walk).
  """
  env = suite.load("stepover", "walk", task_kwargs=dict(
      random=seed, gait=gait, noise=noise, physics_timestep=physics_timestep,
      distance=distance))
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  ctrl.cpg.reset(mu=mu)
  physics = env.physics
  walker = env.task.walker
  idx = walker.indices(physics)
  dt = env.control_timestep()
  paws, cpg_swing, times, xy = [], [], [], []
  wall = time.perf_counter()
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    paws.append(physics.data.geom_xpos[idx.paw_geoms, 0].copy())
    cpg_swing.append(ctrl.cpg.in_swing.copy())
    times.append(physics.time())
    xy.append(physics.data.qpos[idx.root_qpos:idx.root_qpos + 2].copy())
  wall = time.perf_counter() - wall
  paws, cpg_swing, times, xy = map(np.asarray, (paws, cpg_swing, times, xy))
  quat = physics.data.qpos[idx.root_qpos + 3:idx.root_qpos + 7]
  keep = times >= TRANSIENT_S
  t0 = times[keep][0]
  x0, y0 = xy[keep][0]
  x1, y1 = xy[-1]
  speed = (x1 - x0) / (times[-1] - t0)
  stride = env.task.completed_stride_lengths()
  swinging = _swing_flags(paws, dt, float(np.median(stride)))
  lift = _events(swinging[keep])
  touch = _events(~swinging[keep])
  swing, stance = [], []
  tk = times[keep]
  for i in range(4):
    for lo in lift[i]:
      td = touch[i][touch[i] > lo]
      if td.size:
        swing.append(tk[td[0]] - tk[lo])
    for td in touch[i]:
      lo = lift[i][lift[i] > td]
      if lo.size:
        stance.append(tk[lo[0]] - tk[td])
  swing_s, stance_s = float(np.median(swing)), float(np.median(stance))
  cpg_onsets = [tk[e] for e in _events(cpg_swing[keep])]
  period = float(np.median(np.diff(cpg_onsets[0])))
  strides_kept = [r["stride_length_m"] for r in env.task.stride_records()
                  if r["t_start_s"] >= TRANSIENT_S]
  return {
      "gait": gait, "mu": mu,
      "stride_cm": 100 * float(np.mean(strides_kept)) if strides_kept else np.nan,
      "stride_sd_cm": 100 * float(np.std(strides_kept)) if strides_kept else np.nan,
      "speed_cm_s": 100 * speed,
      "drift_cm": 100 * abs(y1 - y0),
      "yaw_deg": _yaw_deg(quat),
      "fell": bool(env.task.fallen),
      "walked_m": float(x1 - xy[0][0]),
      "swing_s": swing_s, "stance_s": stance_s,
      "duty": stance_s / (swing_s + stance_s),
      "period_s": period,
      "lags": _lags([tk[e] for e in lift], period),
      "cpg_lags": _lags(cpg_onsets, period),
      "n_strides": int(stride.size),
      "rtf": float(times[-1] / wall),
  }


NOMINAL_STRIDES = 12   # strides walked to measure the nominal stride


def nominal_stride(gait="default", physics_timestep=timing.DEFAULT_PHYSICS_TIMESTEP):
  """Measures psl's unit: the `cpg` controller's stride at nominal μ, m.

  Walks `NOMINAL_STRIDES` strides of the `walk` task without noise and averages the
  trunk's advance over the strides after the first `base.TRANSIENT_STRIDES`. This is
  what `calibration.json` ships (`benchmarks/nominal_stride.py` writes it).
  """
  env = suite.load("stepover", "walk", task_kwargs=dict(
      random=0, gait=gait, noise=False, distance=100.0,
      physics_timestep=physics_timestep))
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  while len(env.task.stride_records()) < NOMINAL_STRIDES:
    ts = env.step(ctrl.step(ts))
  return float(np.mean(env.task.completed_stride_lengths()[base.TRANSIENT_STRIDES:]))


def print_table(rows, physics_timestep):
  """Prints rows of `measure` as a table."""
  print(f"\nGait table, physics step {physics_timestep * 1000:g} ms "
        f"(2 m walks, the first {TRANSIENT_S:g} s discarded)")
  head = (f"{'gait':8s}{'mu':>6s}{'stride':>8s}{'sd':>6s}{'speed':>8s}{'drift':>7s}"
          f"{'yaw':>7s}{'fall':>6s}{'swing':>7s}{'stance':>7s}{'duty':>6s}"
          f"{'period':>8s}  lags LF/RF/LH/RH (paws)      (CPG)             {'RTF':>5s}")
  print(head)
  print(f"{'':8s}{'deg2':>6s}{'cm':>8s}{'cm':>6s}{'cm/s':>8s}{'cm':>7s}{'deg':>7s}"
        f"{'':6s}{'s':>7s}{'s':>7s}{'':6s}{'s':>8s}")
  for r in rows:
    lags = "/".join(f"{v:.3f}" for v in r["lags"])
    cpg = "/".join(f"{v:.3f}" for v in r["cpg_lags"])
    print(f"{r['gait']:8s}{r['mu']:6.0f}{r['stride_cm']:8.2f}{r['stride_sd_cm']:6.2f}"
          f"{r['speed_cm_s']:8.2f}{r['drift_cm']:7.2f}{r['yaw_deg']:7.2f}"
          f"{'yes' if r['fell'] else 'no':>6s}{r['swing_s']:7.3f}{r['stance_s']:7.3f}"
          f"{r['duty']:6.3f}{r['period_s']:8.3f}  {lags}  {cpg}  {r['rtf']:5.1f}")


def main(argv):
  del argv
  from absl import flags  # pylint: disable=g-import-not-at-top
  f = flags.FLAGS
  row = measure(f.gait, f.mu, f.physics_timestep, f.seed, f.noise, f.distance)
  print_table([row], f.physics_timestep)


def define_flags():
  """The command line's flags (defined only when run as a program)."""
  from absl import flags  # pylint: disable=g-import-not-at-top
  flags.DEFINE_enum("gait", "default", ["default", "fast", "slow"], "Gait.")
  flags.DEFINE_float("mu", 100.0, "CPG mu (deg^2): 100 is the nominal 7 cm stride.")
  flags.DEFINE_float("physics_timestep", timing.DEFAULT_PHYSICS_TIMESTEP, "MuJoCo step, s.")
  flags.DEFINE_integer("seed", 0, "Environment seed.")
  flags.DEFINE_bool("noise", True, "Sensor and actuator noise (task default).")
  flags.DEFINE_float("distance", 2.0, "Walked distance, m.")
