"""The memory of a bar the fore legs stepped over, carried by the body's own movement.

The IR array cannot see under the trunk, so the trailing legs step over from a memory
(docs/model.md, "Four legs"; docs/decisions.md, "Memory of the bar"):

- `Odometry`: the trunk's travel, integrated from the stance paws' backward motion in
  the trunk frame, from the hip and knee angle readings (proprioception;
  `body_schema`), never from the simulator.
- `Sightings`: where the IR beams last saw a bar. A beam's reading jumps back up to
  the floor's once the bar's far top edge passes under the beam (the ray then misses
  the bar's back); from the jump's size (the bar's height over the beam's sine) and
  the beam's pitch the edge's place ahead of the bracket follows, and the odometry
  carries it. Sightings fade after `lifetime` s: seeing alone makes no lasting memory.
- `BarMemory`: each remembered bar's near face in that odometric frame. A bar enters
  it when the right fore leg's reflex swing begins: at the sightings ahead of the
  standing right fore toe, or, with none, `reflex_gap` ahead of it. Each leg's
  estimate of its gap to it carries a bias b_i that the leg learns from its own
  touches.
"""

import numba
import numpy as np

from stepover_suite import body_schema

NUM_LEGS = body_schema.NUM_LEGS
_paw_x_into = body_schema.paw_x_into


@numba.njit(cache=True)
def _odometry_step(hip, knee, sole, th, toe, sole_x, new_sole, stance, fresh):
  """Each paw's place (`body_schema.paw_x_into`) into toe/sole_x, and the stance
  paws' mean backward motion since the last step (0 if none or `fresh`): one call on
  the hot path."""
  _paw_x_into(hip, knee, toe, new_sole)
  total, count = 0.0, 0
  for i in range(4):
    now = sole[i] > th
    if not fresh and now and stance[i]:
      total += new_sole[i] - sole_x[i]
      count += 1
    sole_x[i] = new_sole[i]
    stance[i] = now
  return total / count if count else 0.0


class Odometry:
  """Trunk travel x̂ (m) from the stance paws, and each toe's place in that frame."""

  def __init__(self, gain=body_schema.ODOMETRY_GAIN, touch_threshold=0.05):
    self.gain = float(gain)
    self._th = float(touch_threshold)
    self.x = 0.0
    self.toe = np.zeros(NUM_LEGS)        # toe x in the trunk frame, m
    self._sole_x = np.zeros(NUM_LEGS)
    self._new_sole = np.zeros(NUM_LEGS)   # scratch for the kernel
    self._stance = np.zeros(NUM_LEGS, bool)
    self._fresh = True

  def reset(self):
    self.x = 0.0
    self.toe[:] = 0.0
    self._sole_x[:] = 0.0
    self._stance[:] = False
    self._fresh = True

  def update(self, hip, knee, sole):
    """One control step: hip and knee readings (rad), sole loads (N)."""
    moved = _odometry_step(
        np.asarray(hip, dtype=float), np.asarray(knee, dtype=float),
        np.asarray(sole, dtype=float), self._th, self.toe, self._sole_x,
        self._new_sole, self._stance, self._fresh)
    self.x -= self.gain * moved
    self._fresh = False

  def toe_world(self, leg):
    """Toe `leg`'s x in the odometric frame, m."""
    return self.x + self.toe[leg]

  def state_dict(self):
    return {"odometry": np.concatenate([[self.x, float(self._fresh)], self.toe,
                                        self._sole_x, self._stance.astype(float)])}

  def load_state_dict(self, state):
    v = np.asarray(state["odometry"], dtype=float)
    n = NUM_LEGS
    self.x, self._fresh = float(v[0]), bool(v[1])
    self.toe[:], self._sole_x[:] = v[2:2 + n], v[2 + n:2 + 2 * n]
    self._stance[:] = v[2 + 2 * n:2 + 3 * n] > 0.5


class Sightings:
  """Bar edges seen by the IR beams, in the odometric frame (m), with their times (s).

  Args:
    beams: 0-based indices of the beams used (their rays pass well ahead of the
      swinging fore paws).
    jump: a reading rising by at least this much in one control step is a bar edge
      leaving the beam, m (at most `max_jump`: more is no bar of the suite's sizes).
    depth: the bar depth assumed from the far edge to the near face, m.
    lifetime: a sighting is forgotten after this long, s.
  """

  MAX = 64

  def __init__(self, beams=(3, 4, 5, 6, 7), jump=0.005, max_jump=0.03, depth=0.003,
               lifetime=3.0):
    self.beams = np.asarray(beams, dtype=int)
    self.jump, self.max_jump = float(jump), float(max_jump)
    self.depth, self.lifetime = float(depth), float(lifetime)
    pitch = body_schema.IR_PITCH[self.beams]
    self._sin, self._tan = np.sin(pitch), np.tan(pitch)
    self._ahead = body_schema.IR_MOUNT_X + body_schema.IR_HIT_DISTANCES[self.beams]
    # Plain floats for the per-step loop (a few beams: cheaper than numpy there).
    self._beam_list = [int(b) for b in self.beams]
    self._geometry = [(float(a), float(si), float(ta)) for a, si, ta in
                      zip(self._ahead, self._sin, self._tan)]
    self._last = None
    self.seen = []   # (time s, near face x m, beam)

  def reset(self):
    self._last = None
    self.seen = []

  def update(self, ranges, x, time):
    """One control step: the IR readings (m), the odometric trunk x (m), time (s)."""
    r = [float(ranges[b]) for b in self._beam_list]
    last = self._last
    if last is not None:
      for k, (now, before) in enumerate(zip(r, last)):
        rise = now - before
        if self.jump <= rise <= self.max_jump:
          ahead, sin_k, tan_k = self._geometry[k]
          far = ahead - rise * sin_k / tan_k
          self.seen.append((time, x + far - self.depth, self._beam_list[k]))
    self._last = r
    if self.seen and (time - self.seen[0][0] > self.lifetime
                      or len(self.seen) > self.MAX):
      self.seen = [v for v in self.seen[-self.MAX:] if time - v[0] <= self.lifetime]

  def bar_between(self, low, high, min_beams=2, spread=0.015):
    """The near face (m) of a bar seen between `low` and `high` by at least
    `min_beams` beams agreeing within `spread`, the nearest such; else None."""
    xs = sorted((v[1], v[2]) for v in self.seen if low <= v[1] <= high)
    for i, (x0, _) in enumerate(xs):
      group = [(x, b) for x, b in xs[i:] if x - x0 <= spread]
      if len({b for _, b in group}) >= min_beams:
        return float(np.median([x for x, _ in group]))
    return None

  def state_dict(self):
    seen = np.full((self.MAX, 3), np.nan)
    if self.seen:
      seen[:len(self.seen)] = np.array(self.seen[-self.MAX:], dtype=float)
    last = np.full(self.beams.size, np.nan) if self._last is None else self._last
    return {"sightings": seen, "sightings_last": np.array(last, dtype=float)}

  def load_state_dict(self, state):
    seen = np.asarray(state["sightings"], dtype=float)
    self.seen = [(float(t), float(x), int(b)) for t, x, b in seen if np.isfinite(t)]
    last = np.asarray(state["sightings_last"], dtype=float)
    self._last = None if not np.all(np.isfinite(last)) else [float(v) for v in last]


class BarMemory:
  """Remembered bars (near face, odometric frame) and each leg's progress over them.

  Attributes:
    bars: remembered near faces, m, in the order met.
    next_bar: per leg, the index of the first bar it has not yet crossed.
    bias: per leg, the learned correction b_i added to its gap estimates, m.
  """

  MAX_BARS = 32

  def __init__(self):
    self.bars = []
    self.next_bar = np.zeros(NUM_LEGS, int)
    self.bias = np.zeros(NUM_LEGS)

  def reset_learning(self):
    self.bias[:] = 0.0
    self.forget()

  def forget(self):
    """A new trial: no bar remembered (the learned biases stay)."""
    self.bars = []
    self.next_bar[:] = 0

  def remember(self, near_face):
    if len(self.bars) >= self.MAX_BARS:
      raise ValueError(f"BarMemory holds at most {self.MAX_BARS} bars per trial.")
    self.bars.append(float(near_face))

  def gap(self, leg, toe):
    """Leg `leg`'s estimated gap to its next bar from toe x `toe` (m), or None."""
    k = self.next_bar[leg]
    if k >= len(self.bars):
      return None
    return self.bars[k] - toe + self.bias[leg]

  def pending(self, leg):
    """Whether a remembered bar lies ahead of leg `leg` (not yet crossed)."""
    return self.next_bar[leg] < len(self.bars)

  def any_pending(self, legs):
    """Whether a remembered bar lies ahead of any of `legs` (the per-step check)."""
    n = len(self.bars)
    if n:
      for leg in legs:
        if self.next_bar[leg] < n:
          return True
    return False

  def crossed(self, leg):
    self.next_bar[leg] += 1

  def state_dict(self):
    bars = np.full(self.MAX_BARS, np.nan)
    bars[:len(self.bars)] = self.bars
    return {"memory_bars": bars, "memory_next": self.next_bar.astype(float),
            "memory_bias": self.bias.copy()}

  def load_state_dict(self, state):
    bars = np.asarray(state["memory_bars"], dtype=float)
    self.bars = [float(b) for b in bars[np.isfinite(bars)]]
    self.next_bar[:] = np.asarray(state["memory_next"]).astype(int)
    self.bias[:] = state["memory_bias"]
