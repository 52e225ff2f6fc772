"""The four-leg tasks' per-step judging of the paws near the bars, in one compiled call.

`LegJudge` keeps, per bar and leg, whether the paw has been over the bar, its lowest
and highest corner over it, the gap at the swing that brought it over, and whether it
stands past the bar; per leg, the paw's lift-offs and touchdowns (the rule of
`paws.paw_event`, for four paws at once) and the current swing's peak height. The same
call also tracks the task's stride paw (LF, `paws.PawTracker`: the strides table) and
its reflex paw (RF's reflex swing) by that rule, every step, and leaves the four toes'
x for the task's reflex checks; its contact scan also finds RF's contact with its bar.
`Crossing` calls `LegJudge.step` once per control step: the Python version of the same
bookkeeping was most of the four-leg tasks' excess cost (docs/decisions.md, "The
per-step path"). Everything is read from physics arrays (positions, touch sensors,
contacts): nothing from a controller.
"""

import functools

import numba
import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.entities import ground as ground_lib
from stepover_suite.entities import quadruped
from stepover_suite.tasks import paws

REGION = 0.40      # m: paws this close to a bar are tracked (lift-offs, peaks)
NEAR = 0.08        # m: a paw this close to a bar may touch it (or its shank)
NEAR_BIT = 16      # in `LegJudge.step`'s result: a paw near a bar and a limb within
                   # reach of it (its contacts are worth checking)
ALL_PAST_BIT = 32  # in `LegJudge.step`'s result: every paw past every bar
# In `LegJudge.step`'s result, bits 6-7: the stride paw's `paws.PawEvent` this step,
# (mask >> STRIDE_SHIFT) & STRIDE_EVENT.
STRIDE_SHIFT = 6
STRIDE_EVENT = 3
STRIDE_AIR_BIT = 256   # in `LegJudge.step`'s result: the stride paw left the floor now
# In `LegJudge.step`'s result, bits 9-10: the reflex paw's `paws.PawEvent` this step,
# (mask >> REFLEX_SHIFT) & STRIDE_EVENT.
REFLEX_SHIFT = 9
# `LegJudge.step`'s modes: the stride paw only (the bars not judged: no trial phase,
# or a fall); the paws far from every bar; the whole judging.
STRIDE_ONLY, FAR, JUDGE = 0, 1, 2

# Columns of the per-leg state (`LegJudge.paws`): the lift-off rule's (`paws`), then
# the current swing's peak height and whether the paw is over a bar now.
_STANDING, _HAS_AIR, _AIR_T, _AIR_TOE, _TOUCHDOWN = (
    paws.STANDING, paws.HAS_AIR, paws.AIR_T, paws.AIR_TOE, paws.TOUCHDOWN)
_PEAK, _OVER_NOW = paws.STATE_SIZE, paws.STATE_SIZE + 1
_PAW_COLUMNS = paws.STATE_SIZE + 2
_N_LEGS = 4
# The compiled step's three flat arrays (few arguments: each costs on the per-step
# path): its constants [n_bars, n_limbs, paw length, the ground grid's x0, y0 and
# 1 / cell (`ground.ground_at`), bar geometry (5 × n_bars: near x, far x, low y,
# high y, top), limbs (n_limbs × 2: geom, reach)], its ids [paw geoms (4), sole
# addresses (4), the stride paw, the reflex paw] and its state [tracking active, n_past, paws (4 × 7), the step's
# scratch (4 toes, 4 lowest corners, 4 ground heights), bars (5 × n_bars × 4)].
_C_GROUND, _C_BARS = 3, 6
_S_PAWS = 2
_S_SCRATCH = _S_PAWS + _N_LEGS * _PAW_COLUMNS
_S_BARS = _S_SCRATCH + 3 * _N_LEGS
# Planes of the per-bar-and-leg state (`LegJudge.bars`).
_OVER, _LOW, _HIGH, _GAP, _PAST = range(5)
_LIFTOFF, _TOUCHDOWN_EVENT = int(paws.PawEvent.LIFTOFF), int(paws.PawEvent.TOUCHDOWN)
_TOUCH = paws.TOUCH_THRESHOLD
_paw_event = paws.paw_event
_reset_paw = paws.reset_state
_AIR = paws.AIR_HEIGHT
_paw_geometry = quadruped.paw_geometry
_paw_low_over = quadruped.paw_low_over
_ground_at = ground_lib.ground_at


@numba.njit(cache=True)
def _may_touch(xpos, limbs, bar_geo, k):
  """Whether a limb's bounding sphere (rows of `limbs`: geom id, radius + margins, m)
  reaches bar `k`'s box: a necessary condition for a contact with it."""
  for i in range(limbs.shape[0]):
    g = int(limbs[i, 0])
    reach = limbs[i, 1]
    gap2 = 0.0
    for axis, lo, hi in ((0, bar_geo[0, k], bar_geo[1, k]),
                         (1, bar_geo[2, k], bar_geo[3, k]),
                         (2, -np.inf, bar_geo[4, k])):
      c = xpos[g, axis]
      if c < lo:
        gap2 += (lo - c) ** 2
      elif c > hi:
        gap2 += (c - hi) ** 2
    if gap2 <= reach * reach:
      return True
  return False


@numba.njit(cache=True)
def _judge_step(xpos, xmat, size, sensordata, consts, ids, state, g_h, stride, reflex,
                time, mode):
  """One control step of `LegJudge` at `time` (s) in `mode` (`STRIDE_ONLY`, `FAR`,
  `JUDGE`) on its three flat arrays (`_C_*`, the ids, `_S_*`), the ground grid's
  heights `g_h` (`ground.ground_at`'s) and the state rows of the stride paw `stride`
  and of the reflex paw `reflex` (`paws.PawTracker.state`, each updated by
  `paws.paw_event`); returns `LegJudge.step`'s mask."""
  n_bars, n_limbs, paw_len = int(consts[0]), int(consts[1]), consts[2]
  g_x0, g_y0, g_inv = consts[_C_GROUND], consts[_C_GROUND + 1], consts[_C_GROUND + 2]
  geoms, soles = ids[:_N_LEGS], ids[_N_LEGS:2 * _N_LEGS]
  flags = state[:_S_PAWS]
  scratch = state[_S_SCRATCH:_S_BARS].reshape((3, _N_LEGS))
  _paw_geometry(xpos, xmat, size, geoms, scratch)   # rows 0 and 1
  toes, heights, under = scratch[0], scratch[1], scratch[2]   # under: the ground, m
  under[:] = 0.0
  rough = g_h.shape[1] > 2
  if rough:
    for leg in range(_N_LEGS):
      g = geoms[leg]
      under[leg] = _ground_at(g_h, g_x0, g_y0, g_inv, xpos[g, 0], xpos[g, 1])
      heights[leg] -= under[leg]
  # The stride paw (`paws.PawTracker.update`'s rule and readings).
  sp = ids[2 * _N_LEGS]
  had_air = stride[_HAS_AIR]
  mask = _paw_event(stride, sensordata[soles[sp]] > _TOUCH, heights[sp], toes[sp],
                    time) << STRIDE_SHIFT
  if stride[_HAS_AIR] != 0.0 and had_air == 0.0:
    mask |= STRIDE_AIR_BIT
  rp = ids[2 * _N_LEGS + 1]   # the reflex paw (`paws.PawTracker.update`'s rule too)
  mask |= _paw_event(reflex, sensordata[soles[rp]] > _TOUCH, heights[rp], toes[rp],
                     time) << REFLEX_SHIFT
  if mode == STRIDE_ONLY:
    return mask
  all_past = flags[1] == n_bars * _N_LEGS
  if mode == FAR:
    # Every toe (within body_schema.REACH of the trunk) is outside every bar's region.
    flags[0] = 0.0
    return mask | ALL_PAST_BIT if all_past else mask
  bar_geo = consts[_C_BARS:_C_BARS + 5 * n_bars].reshape((5, n_bars))
  limbs = consts[_C_BARS + 5 * n_bars:_C_BARS + 5 * n_bars + 2 * n_limbs].reshape(
      (n_limbs, 2))
  paws = state[_S_PAWS:_S_SCRATCH].reshape((_N_LEGS, _PAW_COLUMNS))
  bars = state[_S_BARS:].reshape((5, n_bars, _N_LEGS))
  lo, hi = toes.min(), toes.max()
  active = False
  for k in range(n_bars):
    x = bar_geo[0, k]
    if hi >= x - REGION and lo <= x + REGION:
      active = True
      break
  # Far from every bar nothing is recorded: the paws start afresh on entering.
  if not active:
    flags[0] = 0.0
    return mask | ALL_PAST_BIT if all_past else mask
  n_legs = _N_LEGS
  if flags[0] == 0.0:
    flags[0] = 1.0
    for leg in range(n_legs):
      paw = paws[leg]
      _reset_paw(paw, heights[leg] <= _AIR, time, toes[leg])
      paw[_PEAK] = 0.0
      paw[_OVER_NOW] = 1.0   # a swing under way when entering is not counted
  near = False
  for k in range(n_bars):
    x = bar_geo[0, k]
    if hi >= x - NEAR and lo - paw_len <= x + NEAR:
      near = True
      if _may_touch(xpos, limbs, bar_geo, k):
        mask |= NEAR_BIT
        break
  for leg in range(n_legs):
    paw = paws[leg]
    loaded = sensordata[soles[leg]] > _TOUCH
    event = _paw_event(paw, loaded, heights[leg], toes[leg], time)
    if event == _LIFTOFF:
      paw[_PEAK], paw[_OVER_NOW] = 0.0, 0.0
    elif event == _TOUCHDOWN_EVENT and paw[_OVER_NOW] == 0.0:
      mask |= 1 << leg   # a swing over no bar ended: its peak is `paws[leg, _PEAK]`
    if paw[_STANDING] == 0.0 and heights[leg] > paw[_PEAK]:
      paw[_PEAK] = heights[leg]
  if not near:
    return mask | ALL_PAST_BIT if all_past else mask
  for k in range(n_bars):
    x, far = bar_geo[0, k], bar_geo[1, k]
    if not (hi >= x - NEAR and lo - paw_len <= x + NEAR):
      continue
    for leg in range(n_legs):
      paw = paws[leg]
      toe = toes[leg]
      heel = toe - paw_len
      if toe >= x and heel <= far:
        if bars[_OVER, k, leg] == 0.0:
          bars[_OVER, k, leg] = 1.0
          if paw[_STANDING] == 0.0 and paw[_HAS_AIR] != 0.0:
            bars[_GAP, k, leg] = x - paw[_AIR_TOE]
        paw[_OVER_NOW] = 1.0
        low = _paw_low_over(xpos, xmat, size, geoms[leg], x, far) - under[leg]
        if np.isfinite(low):
          bars[_LOW, k, leg] = min(bars[_LOW, k, leg], low)
          bars[_HIGH, k, leg] = max(bars[_HIGH, k, leg], low)
      if (heel > far and bars[_PAST, k, leg] == 0.0
          and sensordata[soles[leg]] > _TOUCH):
        bars[_PAST, k, leg] = 1.0
        flags[1] += 1.0
  if flags[1] == n_bars * _N_LEGS:
    mask |= ALL_PAST_BIT
  return mask


@numba.njit(cache=True)
def _new_bar_contacts(geom, geom_bar, geom_leg, touched, out, paw, bar):
  """The contacts (rows of `geom`, MuJoCo's (ncon, 2) geom pairs) of a leg's geom with
  a bar that leg had not touched yet: (contact row, bar, leg, leg's geom) into `out`,
  marked in `touched`. Returns how many, and the first row of the pair of geoms `paw`
  and `bar` (−1: none)."""
  count, hit = 0, -1
  n_bars = touched.shape[0]
  for h in range(geom.shape[0]):
    a, b = geom[h, 0], geom[h, 1]
    if hit < 0 and ((a == paw and b == bar) or (b == paw and a == bar)):
      hit = h
    bar_a, bar_b = geom_bar[a], geom_bar[b]
    if bar_a < 0 and bar_b < 0:
      continue
    k = bar_a if bar_a >= 0 else bar_b
    other = b if bar_a >= 0 else a
    leg = geom_leg[other]
    if leg >= 0 and k < n_bars and not touched[k, leg] and count < out.shape[0]:
      touched[k, leg] = True
      out[count, 0], out[count, 1], out[count, 2], out[count, 3] = h, k, leg, other
      count += 1
  return count, hit


class LegJudge:
  """The paws' progress over the bars of one trial, from physics arrays.

  Attributes (after `begin`; bars × legs unless said):
    low, high: the least and greatest height of the paw's lowest corner over the bar's
      span, m (+inf / −inf: never over it).
    gap_at_swing: the bar's near face minus the toe's x where the swing that first
      brought the paw over it left the floor, m (NaN: it was not in a swing).
    past: the paw has stood (sole loaded) with its heel past the bar's far face.
    swing_peaks: per leg, the peak height of each swing that passed over no bar's
      place, m (the tracking began within `REGION` of a bar).
    paws: per leg, the lift-off tracker's state (columns `_STANDING` ...).
  """

  def __init__(self, walker):
    self._walker = walker
    self._state = np.zeros(_S_BARS)
    self._views(0)
    self.swing_peaks = [[] for _ in range(_N_LEGS)]
    self._touched = np.zeros((0, _N_LEGS), dtype=np.bool_)
    self._contacts = np.zeros((0, 4), dtype=np.int64)

  def _views(self, n_bars):
    state = self._state
    self._flags = state[:_S_PAWS]   # tracking active, n_past
    self.paws = state[_S_PAWS:_S_SCRATCH].reshape(_N_LEGS, _PAW_COLUMNS)
    self.bars = state[_S_BARS:].reshape(5, n_bars, _N_LEGS)

  def begin(self, physics, bars, ground, stride, reflex):
    """A new trial on `physics` over `bars` (dicts with `x`, `depth`, `y`, `width`,
    `height` and `base`, m), on `ground` (the arena's `ground_grid()`): heights are
    the paws' above the ground under them. `stride` and `reflex`: the task's stride
    and reflex `paws.PawTracker`s, whose paws each `step` also tracks (their state
    rows updated by the same rule, in the same call; the reflex paw's event is read
    from the mask, and its tracker's `update` is not called)."""
    views = self._walker.indices(physics)
    bar_geo = np.array([[float(b["x"]) for b in bars],
                        [float(b["x"] + b["depth"]) for b in bars],
                        [float(b["y"] - b["width"] / 2) for b in bars],
                        [float(b["y"] + b["width"] / 2) for b in bars],
                        [float(b.get("base", 0.0) + b["height"]) for b in bars]]
                       ).reshape(5, -1)
    model = physics.model
    limbs = [physics.bind(g).element_id for leg in range(_N_LEGS)
             for g in self._walker.leg_geoms(leg)]
    # A contact needs the geoms within their margins (MuJoCo's pairs take the larger).
    margin = float(np.max(model.geom_margin)) if model.ngeom else 0.0
    reach = [[g, model.geom_rbound[g] + model.geom_margin[g] + margin] for g in limbs]
    n = len(bars)
    grid, x0, y0, inv_cell = ground
    self._consts = np.concatenate([
        [n, len(limbs), self._walker.paw_length(physics, 0), x0, y0, inv_cell],
        bar_geo.ravel(), np.ravel(reach)]).astype(float)
    self._stride = stride
    self._ids = np.concatenate([views.paw_geoms, views.sole_adr,
                                [stride.leg, reflex.leg]]).astype(np.int64)
    self._state = np.zeros(_S_BARS + 5 * n * _N_LEGS)
    self._views(n)
    self.bars[_LOW], self.bars[_HIGH], self.bars[_GAP] = np.inf, -np.inf, np.nan
    self._touched = np.zeros((n, _N_LEGS), dtype=np.bool_)
    self._contacts = np.zeros((n * _N_LEGS, 4), dtype=np.int64)   # room for all pairs
    self.swing_peaks = [[] for _ in range(_N_LEGS)]
    self._data = physics.data.ptr
    # Everything but the time and the mode bound once: the per-step call passes two.
    self._judge = functools.partial(
        _judge_step, views.geom_xpos, views.geom_xmat, views.geom_size,
        views.sensordata, self._consts, self._ids, self._state, grid, stride.state,
        reflex.state)
    self._body_xpos, self._trunk = views.xpos, int(views.trunk_body)
    self._size = n * _N_LEGS
    reach = REGION + body_schema.REACH
    self._before = min(bar_geo[0], default=np.inf) - reach
    self._after = max(bar_geo[0], default=-np.inf) + reach

  def step(self, judging):
    """One control step: the stride paw's event, and (if `judging`) the paws over
    the bars. Returns a mask: `NEAR_BIT` set if a paw is near a bar (its contacts are
    then worth checking, `new_bar_contacts`), `ALL_PAST_BIT` if every paw is past
    every bar, the stride paw's `paws.PawEvent` in bits `STRIDE_SHIFT` on (the
    `PawTracker` given to `begin` notes where the trunk was when it left the floor)
    and the reflex paw's in bits `REFLEX_SHIFT` on."""
    trunk_x = self._body_xpos[self._trunk, 0]
    if not judging:
      mode = STRIDE_ONLY
    elif trunk_x < self._before or trunk_x > self._after:
      mode = FAR   # every toe is outside every bar's region: nothing to judge
    else:
      mode = JUDGE
    mask = self._judge(self._data.time, mode)
    if mask & STRIDE_AIR_BIT:
      self._stride.left_floor_at(trunk_x)
    if mask & (NEAR_BIT - 1):
      for leg in range(_N_LEGS):
        if mask >> leg & 1:
          self.swing_peaks[leg].append(float(self.paws[leg, _PEAK]))
    return mask

  def toe(self, leg):
    """Paw `leg`'s toe x at the last `step`, m (`Quadruped.toe_x` then)."""
    return float(self._state[_S_SCRATCH + leg])

  def new_bar_contacts(self, contact, geom_bar, geom_leg, paw, bar):
    """(contact row, bar, leg, geom) of each contact now of a leg with a bar it had not
    touched before in this trial, and the first contact row of geoms `paw` and `bar`
    (−1: none); `contact`: MuJoCo's `MjData.contact`."""
    count, hit = _new_bar_contacts(contact.geom, geom_bar, geom_leg, self._touched,
                                   self._contacts, paw, bar)
    return (self._contacts[:count].tolist() if count else []), hit

  @property
  def low(self):
    return self.bars[_LOW]

  @property
  def high(self):
    return self.bars[_HIGH]

  @property
  def gap_at_swing(self):
    return self.bars[_GAP]

  @property
  def past(self):
    return self.bars[_PAST] > 0.5

  def is_past(self, bar, leg):
    """`past[bar, leg]` (without the array)."""
    return self.bars[_PAST, bar, leg] > 0.5

  def standing(self, leg):
    """Whether paw `leg` stands (as its `paws.PawTracker` would say)."""
    return bool(self.paws[leg, _STANDING])
