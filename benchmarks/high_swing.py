"""Clean window of the trailing legs' high swing, per leg, over the gap it starts from.

For each trailing leg (LF, LH, RH) and each high swing (hip μ, knee flexion in units
of θ_sw): a walk on flat ground with the `cpg` controller; after `--settle_strides`
strides, at a touchdown of the leg, an 8 cm bar is placed on that leg's track `gap`
ahead of its toe and the leg's next swing is made high (`CPG.arm_swing`, held at
its end until the paw is placed). The run's outcome, from physics: `collision` (any
geom of the leg touched the bar; where), `clean` (its heel landed past the bar's far
face), `short`. It prints, per leg and swing, the gaps that were clean and the widest
run of clean gaps (the clean window); `--seeds` repeats each gap with other noise.

  python benchmarks/high_swing.py [--legs=LF,LH,RH] [--mus=100,225,400]
      [--knees=2,3,4] [--carries=0,0.1] [--holds=1,0] [--step=0.005] [--seeds=50] [--height=0.0085]
"""



import numpy as np
from absl import app
from absl import flags

from stepover_suite.entities import arena as arena_lib
from stepover_suite.common import constants as names
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import cpg as cpg_lib
from stepover_suite.tasks import paws

_LEGS = flags.DEFINE_list("legs", ["LF", "LH", "RH"], "Legs to sweep.")
_MUS = flags.DEFINE_list("mus", ["100", "225", "400"], "High-swing hip mu, deg^2.")
_KNEES = flags.DEFINE_list("knees", ["2", "3", "4"], "Knee flexion, units of theta_sw.")
_CARRIES = flags.DEFINE_list("carries", ["0"], "Carry times, s: the knee stays flexed "
                             "that long into the hold.")
_STEP = flags.DEFINE_float("step", 0.005, "Gap step, m.")
_MAX_GAP = flags.DEFINE_float("max_gap", 0.10, "Largest gap, m.")
_SEEDS = flags.DEFINE_list("seeds", ["50"], "Noise seeds (tuning seeds: 50-52).")
_HEIGHT = flags.DEFINE_float("height", 0.0085, "Bar height, m.")
_SETTLE = flags.DEFINE_integer("settle_strides", 4, "Strides walked before the bar.")
_HOLDS = flags.DEFINE_list("holds", ["1"], "1: the hip is held at the swing's end "
                           "until the paw is placed; 0: the leg runs on at once.")
_AFTER = 0.3   # s after the high swing's touchdown


def run_one(leg, mu, knee, gap, seed, height, carry=0.0, hold=True):
  """One high swing of `leg` from `gap` (m): (outcome, contact) from physics."""
  env = suite.walk(random=seed, distance=3.0)
  ctrl = controllers.make("cpg", env)
  ts = env.reset()
  ctrl.begin_trial()
  physics, task = env.physics, env.task
  walker = task.walker
  paw = paws.PawTracker(walker, leg)
  paw.reset(physics, standing=None)
  geoms = {int(physics.bind(g).element_id) for g in walker.leg_geoms(leg)}
  paw_geom = int(walker.indices(physics).paw_geoms[leg])
  bar_geom = int(physics.bind(task.arena.obstacle_geom).element_id)
  y = arena_lib.RIGHT_TRACK_Y * (1 if names.LEGS[leg][0] == "R" else -1)
  stage, bar, contact, t_down = "walk", None, None, None
  while not ts.last():
    ts = env.step(ctrl.step(ts))
    event = paw.update()
    if stage == "walk" and event == paws.PawEvent.TOUCHDOWN and (
        ctrl.cpg.stride >= _SETTLE.value):
      bar = task.arena.place_obstacle(physics, env.random_state,
                                      x=walker.toe_x(physics, leg) + gap, y=y,
                                      height=height)
      ctrl.cpg.arm_swing(leg, mu, knee, carry)
      stage = "armed"
    elif stage == "armed" and event == paws.PawEvent.LIFTOFF:
      stage = "swing"
    elif stage == "swing" and event == paws.PawEvent.TOUCHDOWN:
      stage, t_down = "landed", physics.data.time
    if ctrl.cpg.swing_state(leg) == cpg_lib.SWING_LANDING and (
        not hold or walker.sole_load(physics, leg) > paws.TOUCH_THRESHOLD):
      ctrl.cpg.clear_swing(leg)
    if stage in ("armed", "swing", "landed") and contact is None:
      for g in physics.data.contact.geom:
        a, b = int(g[0]), int(g[1])
        if bar_geom in (a, b) and (a in geoms or b in geoms):
          contact = "paw" if paw_geom in (a, b) else "limb"
          break
    if stage == "landed" and physics.data.time - t_down >= _AFTER:
      break
  if contact is not None:
    return "collision", contact
  if bar is None or t_down is None:
    return "none", ""
  heel = walker.toe_x(physics, leg) - walker.paw_length(physics, leg)
  return ("clean" if heel > bar["x"] + bar["depth"] else "short"), ""


def widest(clean, gaps):
  """(low, high) of the widest run of consecutive clean gaps, m, or None."""
  best, start = None, None
  for k, ok in enumerate(list(clean) + [False]):
    if ok and start is None:
      start = k
    elif not ok and start is not None:
      if best is None or k - start > best[1] - best[0]:
        best = (start, k)
      start = None
  return None if best is None else (gaps[best[0]], gaps[best[1] - 1])


def main(argv):
  del argv
  gaps = np.round(np.arange(0.0, _MAX_GAP.value + 1e-9, _STEP.value), 4)
  seeds = [int(s) for s in _SEEDS.value]
  for name in _LEGS.value:
    leg = names.LEGS.index(name)
    for mu, knee, carry, hold in ((float(m), float(k), float(c), h == "1")
                                  for m in _MUS.value for k in _KNEES.value
                                  for c in _CARRIES.value for h in _HOLDS.value):
        marks, clean = [], []
        for gap in gaps:
          outs = [run_one(leg, mu, knee, float(gap), s, _HEIGHT.value, carry, hold)
                  for s in seeds]
          ok = all(o == "clean" for o, _ in outs)
          clean.append(ok)
          marks.append("o" if ok else ("x" if any(o == "collision" for o, _ in outs)
                                       else "s"))
        window = widest(clean, gaps)
        text = (f"{100 * window[0]:.1f}-{100 * window[1]:.1f} cm" if window else "none")
        print(f"{name} mu {mu:5.0f} knee {knee:3.1f} carry {carry:4.2f} hold {hold:d}  "
              f"{''.join(marks)}  window {text}", flush=True)
  print(f"gaps 0-{100 * gaps[-1]:.1f} cm step {100 * _STEP.value:.1f} cm; o clean, "
        "x collision, s short")


if __name__ == "__main__":
  app.run(main)
