"""Coupled Hopf-oscillator CPG on the hip swing joints (paper §4.3; docs/model.md).

Hip swing joint i in (LF, RF, LH, RH) follows x_i, in degrees, of a Hopf oscillator
integrated by Euler at `dt` (1 ms):

    u = x - O,  r = sqrt(u² + z²)
    du/dt = α(μ − r²) u − ω z + k Σ_{j≠i} [R(θ_ij) (u_j, z_j)/r_j]_0
    dz/dt = α(μ − r²) z + ω u + k Σ_{j≠i} [R(θ_ij) (u_j, z_j)/r_j]_1
    θ_ij = 2π(φ_i − φ_j),  ω = ω_stance/(1 + e^{bz}) + ω_swing/(1 + e^{−bz})

With ω < 0, u rises while z > 0: swing is z > 0 (a positive hip angle swings the paw
forward). The amplitude is √μ degrees. Knees are flexed by θ_sw from their stance
reference θ_st while their hip swings (z > 0), in the leg's flexion direction.

Each hip's command can be scaled about its offset (`set_hip_gains`, 1 by default):
the four-leg controller steers with it (`heading.Heading`).

Swing modifiers, one per leg (`SwingState`): an armed leg's next swing runs with its
own μ on its oscillator, its own knee flexion (a factor of θ_sw) and its own
relaxation rate, for that one swing; at the swing's end its hip is held until the
policy reports the paw placed (`place_swing`), or `reflex_hold_max` plus the leg's
carry time has passed (its knee stays flexed for the carry time).

The step-over reflex is the right foreleg's modifier: once armed (`arm_reflex`), RF's
next swing runs with μ = `mu_reflex` (2 a_k squared, 400) and knee flexion
`reflex_knee_factor` · θ_sw (2 θ_sw in the paper). From the moment the reflex swing
begins (or from the cue, `nominal_mu_from`) the other hips run at the nominal μ: the
adapted μ shapes the approach, and the step-over itself is the same motor act from
every gap. The four-leg controller arms the trailing legs' high swings the same way.

The stride phase: a stride starts at LF's swing onset (LF's z crossing 0 upwards); the
phase is the time since then over the stride period, cut into `n_phases` bins of
equal time: 75 ms each at the default gait. The period is
the duration of the previous stride as the CPG itself timed it (the commanded
π/|ω_sw| + π/|ω_st| until one stride has passed, and after a gait change): the coupling
and the smooth frequency switch make the real period ≈ 1% shorter than the commanded
one, which would otherwise shorten the last bin by ≈ 12%.

The per-control-step work (`substeps` Euler steps, the events, the phase and the
12-joint action) is one numba-compiled call (docs/decisions.md, "The per-step path").
The module is longer than most: the kernel and the class share the layouts of the
parameter and state vectors, which are written once, here.
"""

import dataclasses
import enum
import math

import numba
import numpy as np

from stepover_suite.common import constants
from stepover_suite.common import gaits as gaits_lib

NUM_LEGS = len(constants.LEGS)
RF = constants.RIGHT_FORE_INDEX
_LF, _LH, _RH = (constants.LEGS.index(n) for n in ("LF", "LH", "RH"))



class SwingState(enum.IntEnum):
  """A leg's swing modifier's state (ints: the numba kernel keeps it in a float
  array). RF's is the step-over reflex's (`CPG.reflex_state`)."""
  IDLE = 0      # not armed
  ARMED = 1     # the leg's next swing is modified (RF: the cue came)
  ACTIVE = 2    # the modified swing is under way
  DONE = 3      # over; the leg's oscillator runs on
  LANDING = 4   # the swing has ended; the hip is held until the paw is placed
                # (`CPG.place_swing`) or its hold has run out, then DONE


SWING_IDLE, SWING_ARMED, SWING_ACTIVE, SWING_DONE, SWING_LANDING = (
    int(SwingState.IDLE), int(SwingState.ARMED), int(SwingState.ACTIVE),
    int(SwingState.DONE), int(SwingState.LANDING))


class NominalMuFrom(str, enum.Enum):
  """When the other hips leave the adapted μ for the nominal one
  (`CPGParams.nominal_mu_from`)."""
  REFLEX = "reflex"   # at the reflex swing's onset
  CUE = "cue"         # when the reflex is armed

# Event bits returned by `CPG.step`; a swing event of leg i is its bit << i
# (`swing_event`).
EVENT_STRIDE = 1           # LF swing onset: a new stride began.
EVENT_SWING_START = 2      # leg i's modified swing began
EVENT_SWING_END = 32       # leg i's modified swing ended (its hip at the swing's end)
EVENT_SWING_RELEASED = 512  # leg i's held oscillator runs on (paw placed, or hold over)


def swing_event(event, leg):
  """The bit of swing event `event` (`EVENT_SWING_*`) of leg `leg`."""
  return event << leg


EVENT_REFLEX_START = swing_event(EVENT_SWING_START, RF)       # RF's reflex swing began
EVENT_REFLEX_END = swing_event(EVENT_SWING_END, RF)           # ... ended
EVENT_REFLEX_PLACED = swing_event(EVENT_SWING_RELEASED, RF)   # RF runs on after it

# Layout of the float parameter vector passed to the kernel.
_P_ALPHA, _P_GAIN, _P_B, _P_DT, _P_WSW, _P_WST, _P_THSW, _P_THST, _P_MUREF, \
    _P_KREF, _P_NPH, _P_HOLD, _P_MUNOM, _P_ADAPTED_BELOW = range(14)
_P_OFFSET = 14           # 4 hip offsets O_i, deg.
_P_SIGN = 18             # 4 knee flexion signs.
_P_AMP = 22              # 4 hip output gains (1: the oscillator's swing; steering).
_P_SIZE = 26

# Layout of the scalar state vector.
_S_T, _S_STRIDE, _S_MU, _S_PHASE, _S_TIME, _S_PERIOD = range(6)
_S_SIZE = 6
# The layout saved before the reflex became RF's swing modifier: its state and hold
# timer then sat at these indices of an 8-vector.
_OLD_S = {"size": 8, "reflex": 2, "held": 7,
          "map": {_S_T: 0, _S_STRIDE: 1, _S_MU: 3, _S_PHASE: 4, _S_TIME: 5, _S_PERIOD: 6}}
# CPGParams.nominal_mu_from: the adapted μ applies while RF's state is below this.
_NOMINAL_FROM = {NominalMuFrom.CUE: SWING_ARMED, NominalMuFrom.REFLEX: SWING_ACTIVE}


@dataclasses.dataclass(frozen=True)
class CPGParams:
  """Parameters of the CPG (docs/model.md; departures: docs/decisions.md).

  Attributes:
    alpha: Hopf relaxation gain, 1/deg² /s.
    coupling_gain: gain k of the coupling terms, deg/s per unit vector.
    b: steepness of the swing/stance frequency switch, 1/deg.
    dt: Euler step, s.
    hip_offsets_deg: O_i, centre of each hip's oscillation, deg (LF, RF, LH, RH).
    knee_flex_sign: direction of knee flexion per leg (+1 fore, -1 hind).
    theta_swing_deg: θ_sw, knee flexion during swing from the stance reference, deg.
    theta_stance_deg: θ_st, the knees' stance reference, deg.
    mu_nominal: μ = a_k² of an unadapted stride, deg² (100: 10° amplitude, ≈ 7 cm).
    mu_reflex: μ of RF during the reflex swing, deg² ((2 a_k)² = 400).
    reflex_knee_factor: knee flexion of the reflex swing in units of θ_sw (paper 2;
      docs/decisions.md "Reflex knee 1.25 θ_sw").
    reflex_hold_max: after the reflex swing RF's hip is held until the policy reports
      the paw placed (`place_reflex`, on a sole load) or this long has passed, s; 0:
      no hold (docs/decisions.md "Reflex hold").
    nominal_mu_from: when the other hips leave the adapted μ for the nominal one:
      "reflex", at the reflex swing's onset (the adapted μ applies outside the reflex
      swing), or "cue", when the reflex is armed.
    n_phases: number of equal-time stride phases n_p.
  """
  alpha: float = 0.05
  coupling_gain: float = 1.0
  b: float = 5.0
  dt: float = 0.001
  hip_offsets_deg: tuple = gaits_lib.HIP_OFFSETS_DEG
  knee_flex_sign: tuple = gaits_lib.KNEE_FLEX_SIGN
  theta_swing_deg: float = gaits_lib.THETA_SWING_DEG
  theta_stance_deg: float = gaits_lib.THETA_STANCE_DEG
  mu_nominal: float = gaits_lib.MU_NOMINAL
  mu_reflex: float = 400.0
  reflex_knee_factor: float = 1.25
  reflex_hold_max: float = 0.2
  nominal_mu_from: NominalMuFrom = NominalMuFrom.REFLEX
  n_phases: int = 16

  def __post_init__(self):
    for field in ("alpha", "dt", "mu_nominal", "mu_reflex", "b"):
      value = getattr(self, field)
      if not (math.isfinite(value) and value > 0):
        raise ValueError(f"CPGParams.{field} must be a positive number, got {value!r}.")
    if not (math.isfinite(self.reflex_hold_max) and self.reflex_hold_max >= 0):
      raise ValueError(f"CPGParams.reflex_hold_max must be a number of seconds >= 0, got "
                       f"{self.reflex_hold_max!r}.")
    if len(self.hip_offsets_deg) != NUM_LEGS or len(self.knee_flex_sign) != NUM_LEGS:
      raise ValueError("hip_offsets_deg and knee_flex_sign need one value per leg "
                       f"{constants.LEGS}.")
    try:
      object.__setattr__(self, "nominal_mu_from", NominalMuFrom(self.nominal_mu_from))
    except ValueError:
      raise ValueError(f"CPGParams.nominal_mu_from must be one of "
                       f"{[m.value for m in NominalMuFrom]}, got "
                       f"{self.nominal_mu_from!r}.") from None
    if int(self.n_phases) != self.n_phases or self.n_phases < 1:
      raise ValueError(f"n_phases must be a positive integer, got {self.n_phases!r}.")


@numba.njit(cache=True)
def write_side_gains(gains, left, right):
  """`CPG.set_side_gains` on `CPG.hip_gain_view` (`gains`): the left hips' gain
  `left`, the right hips' `right`."""
  gains[_LF] = gains[_LH] = left
  gains[RF] = gains[_RH] = right


@numba.njit(cache=True)
def _integrate(u, z, s, p, cos_t, sin_t, substeps, action, lower, upper, legs, leg_p):
  """`substeps` Euler steps of the network; writes the 12-joint action (rad),
  clipped to [lower, upper].

  `legs` holds each leg's swing modifier state (a `SwingState`, ints 0-4) in [0:4]
  and its hold timer in [4:8]; `leg_p` each leg's modified swing's μ in [0:4], knee
  factor in [4:8], carry time in [8:12] (the knee stays flexed that long into the
  hold) and relaxation rate factor in [12:16] (× α in its swing).

  Returns the OR of the EVENT_* bits that occurred.
  """
  alpha, gain, b, dt = p[_P_ALPHA], p[_P_GAIN], p[_P_B], p[_P_DT]
  w_sw, w_st = p[_P_WSW], p[_P_WST]
  events = 0
  ur = np.empty(4)
  zr = np.empty(4)
  du = np.empty(4)
  dz = np.empty(4)
  z_old = np.empty(4)
  for _ in range(substeps):
    # The adapted μ shapes the approach; then the step-over is the reflex's
    # (`CPGParams.nominal_mu_from`: the reflex swing's onset, or the cue).
    mu_adapted = s[_S_MU] if legs[RF] < p[_P_ADAPTED_BELOW] else p[_P_MUNOM]
    for i in range(4):
      r = math.sqrt(u[i] * u[i] + z[i] * z[i])
      if r < 1e-9:
        r = 1e-9
      ur[i] = u[i] / r
      zr[i] = z[i] / r
    for i in range(4):
      state = legs[i]
      if state == SWING_LANDING:
        du[i] = 0.0   # held at the end of its modified swing
        dz[i] = 0.0
        continue
      mu = mu_adapted
      rate = 1.0
      if state == SWING_ACTIVE:
        mu = leg_p[i]
        rate = leg_p[12 + i]
      r2 = u[i] * u[i] + z[i] * z[i]
      bz = b * z[i]
      if bz > 50.0:
        w = w_sw
      elif bz < -50.0:
        w = w_st
      else:
        w = w_st / (1.0 + math.exp(bz)) + w_sw / (1.0 + math.exp(-bz))
      cu = 0.0
      cz = 0.0
      for j in range(4):
        cu += cos_t[i, j] * ur[j] - sin_t[i, j] * zr[j]
        cz += sin_t[i, j] * ur[j] + cos_t[i, j] * zr[j]
      g = alpha * (mu - r2)
      if rate != 1.0:
        g *= rate   # a modified swing's faster relaxation to its μ
      du[i] = g * u[i] - w * z[i] + gain * cu
      dz[i] = g * z[i] + w * u[i] + gain * cz
    z_lf_old = z[0]
    for i in range(4):
      z_old[i] = z[i]
      u[i] += dt * du[i]
      z[i] += dt * dz[i]
    s[_S_T] += dt
    s[_S_TIME] += dt
    if z_lf_old <= 0.0 < z[0]:
      events |= EVENT_STRIDE
      s[_S_STRIDE] += 1.0
      s[_S_PERIOD] = s[_S_T]
      s[_S_T] = 0.0
    for i in range(4):   # each leg's swing modifier
      state = legs[i]
      if state == SWING_IDLE or state == SWING_DONE:
        continue
      if state == SWING_ARMED and z_old[i] <= 0.0 < z[i]:
        legs[i] = SWING_ACTIVE
        events |= EVENT_SWING_START << i
      elif state == SWING_ACTIVE and z_old[i] > 0.0 >= z[i]:
        events |= EVENT_SWING_END << i
        if p[_P_HOLD] > 0.0:
          legs[i] = SWING_LANDING
          legs[4 + i] = 0.0
        else:
          legs[i] = SWING_DONE
          events |= EVENT_SWING_RELEASED << i
      elif state == SWING_LANDING:
        legs[4 + i] += dt
        if legs[4 + i] >= p[_P_HOLD] + leg_p[8 + i]:
          legs[i] = SWING_DONE
          events |= EVENT_SWING_RELEASED << i
  phase = int(s[_S_T] / s[_S_PERIOD] * p[_P_NPH])
  if phase > p[_P_NPH] - 1:
    phase = int(p[_P_NPH]) - 1
  s[_S_PHASE] = phase
  deg = math.pi / 180.0
  for i in range(4):
    factor = 0.0
    if z[i] > 0.0:
      factor = 1.0
      if legs[i] == SWING_ACTIVE:
        factor = leg_p[4 + i]
    if legs[i] == SWING_LANDING and legs[4 + i] < leg_p[8 + i]:
      factor = leg_p[4 + i]   # carried: the knee still flexed in the hold
    action[3 * i] = 0.0
    action[3 * i + 1] = (p[_P_OFFSET + i] + p[_P_AMP + i] * u[i]) * deg
    action[3 * i + 2] = p[_P_SIGN + i] * (p[_P_THST] + p[_P_THSW] * factor) * deg
  for k in range(action.size):
    if action[k] < lower[k]:
      action[k] = lower[k]
    elif action[k] > upper[k]:
      action[k] = upper[k]
  return events


class CPG:
  """The coupled Hopf network, its knee rule, the reflex hook and the stride phase.

  All angles are degrees inside, the action is radians (12 joint targets in the MJCF's
  actuator order, LF, RF, LH, RH × roll, pitch, knee). The state is explicit:
  `state_dict()` / `load_state_dict()` give and take plain arrays.
  """

  def __init__(self, params=None, gait="default"):
    self.params = params or CPGParams()
    self._p = np.zeros(_P_SIZE)
    self._cos = np.zeros((NUM_LEGS, NUM_LEGS))
    self._sin = np.zeros((NUM_LEGS, NUM_LEGS))
    self.u = np.zeros(NUM_LEGS)
    self.z = np.zeros(NUM_LEGS)
    self._s = np.zeros(_S_SIZE)
    self.action = np.zeros(3 * NUM_LEGS)
    self._lower = np.full(3 * NUM_LEGS, -np.inf)
    self._upper = np.full(3 * NUM_LEGS, np.inf)
    self._legs = np.zeros(2 * NUM_LEGS)     # swing modifier state, hold timer per leg
    self._swing_view = self._legs[:NUM_LEGS]
    self._swing_view.flags.writeable = False
    self._gain_view = self._p[_P_AMP:_P_AMP + NUM_LEGS]
    self._leg_p = np.zeros(4 * NUM_LEGS)    # modified swing μ, knee factor, carry, rate
    self.gait = None
    self._set_static_params()
    self.set_gait(gait)
    self.reset()

  def _set_static_params(self):
    prm = self.params
    p = self._p
    p[_P_ALPHA], p[_P_GAIN], p[_P_B], p[_P_DT] = prm.alpha, prm.coupling_gain, prm.b, prm.dt
    p[_P_THSW], p[_P_THST] = prm.theta_swing_deg, prm.theta_stance_deg
    p[_P_MUREF], p[_P_KREF] = prm.mu_reflex, prm.reflex_knee_factor
    p[_P_NPH] = prm.n_phases
    p[_P_HOLD] = prm.reflex_hold_max
    p[_P_MUNOM] = prm.mu_nominal
    p[_P_ADAPTED_BELOW] = _NOMINAL_FROM[prm.nominal_mu_from]
    p[_P_OFFSET:_P_OFFSET + 4] = prm.hip_offsets_deg
    p[_P_SIGN:_P_SIGN + 4] = prm.knee_flex_sign
    p[_P_AMP:_P_AMP + 4] = 1.0

  def set_gait(self, gait):
    """Sets the oscillator frequencies and the coupling angles of a `Gait` (or name)."""
    gait = gaits_lib.get_gait(gait)
    if gait == self.gait:
      return
    self.gait = gait
    self._p[_P_WSW], self._p[_P_WST] = gait.omega_swing, gait.omega_stance
    self._s[_S_PERIOD] = gait.period   # until the next stride is measured
    lags = gait.lags
    theta = 2.0 * np.pi * (lags[:, None] - lags[None, :])
    self._cos[:] = np.cos(theta)
    self._sin[:] = np.sin(theta)
    np.fill_diagonal(self._cos, 0.0)
    np.fill_diagonal(self._sin, 0.0)

  def reset(self, lags=None, mu=None):
    """Puts every oscillator on its limit cycle at its lag behind LF
    (`gaits.oscillator_start`: LF at its swing onset, so a stride begins at t = 0).

    Args:
      lags: optional lags behind LF, fractions of a stride (default: the gait's).
      mu: optional starting μ (default: `params.mu_nominal`).
    """
    mu = self.params.mu_nominal if mu is None else float(mu)
    u, z = gaits_lib.oscillator_start(self.gait, mu, lags)
    self.u[:] = u
    self.z[:] = z
    self._s[:] = 0.0
    self._s[_S_MU] = mu
    self._s[_S_STRIDE] = 0.0
    self._s[_S_PERIOD] = self.gait.period
    self._legs[:] = 0.0
    # Output for t = 0 without moving the oscillators.
    self.step(0)

  # -- Inputs --------------------------------------------------------------------

  def set_action_bounds(self, lower, upper):
    """Clips the action to these bounds (rad; e.g. the action spec's)."""
    self._lower[:] = lower
    self._upper[:] = upper
    self.step(0)

  @property
  def mu(self):
    """The adapted μ applied to every hip outside the reflex swing, deg²."""
    return self._s[_S_MU]

  def set_mu(self, mu):
    """Sets the adapted μ (deg²) of every hip oscillator outside the reflex swing."""
    mu = float(mu)
    if not (math.isfinite(mu) and mu > 0):
      raise ValueError(f"mu must be a positive finite number (deg²), got {mu!r}.")
    self._s[_S_MU] = mu

  def set_hip_gains(self, gains):
    """Scales each hip's commanded swing about its offset O_i from the next step on
    (LF, RF, LH, RH; 1: the oscillator's own): x_i = O_i + gain_i · u_i. The
    oscillators themselves, and so the timing and the phases, are unchanged."""
    self._p[_P_AMP:_P_AMP + NUM_LEGS] = gains

  def set_side_gains(self, left, right):
    """`set_hip_gains((left, right, left, right))`: the left hips' gain and the right
    hips'."""
    write_side_gains(self._gain_view, left, right)

  @property
  def hip_gain_view(self):
    """The hips' output gains, a writable view of the CPG's own parameters (for
    compiled writers on the per-step path: `write_side_gains`)."""
    return self._gain_view

  @property
  def hip_gains(self):
    """The hips' output gains of `set_hip_gains` (a copy)."""
    return self._p[_P_AMP:_P_AMP + NUM_LEGS].copy()

  def arm_swing(self, leg, mu, knee_factor, carry=0.0, rate=1.0):
    """Makes leg `leg`'s next swing a modified one: μ `mu` (deg²) on its oscillator
    and knee flexion `knee_factor` · θ_sw for that swing, its oscillator relaxing
    towards μ at `rate` · α (a step's length changes within the swing); its hip is
    then held, its knee still flexed for the first `carry` s (the trunk carries the
    paw on), until `place_swing` or `carry` + `reflex_hold_max`. A no-op unless the
    leg is IDLE or DONE.
    """
    leg = int(leg)
    if not 0 <= leg < NUM_LEGS:
      raise ValueError(f"arm_swing takes a leg index in 0..{NUM_LEGS - 1}, got {leg!r}.")
    if not (math.isfinite(mu) and mu > 0 and math.isfinite(knee_factor)
            and knee_factor >= 0 and math.isfinite(carry) and carry >= 0
            and math.isfinite(rate) and rate > 0):
      raise ValueError(f"A modified swing needs mu > 0 (deg²), knee_factor >= 0, carry "
                       f">= 0 (s) and rate > 0, got {mu!r}, {knee_factor!r}, "
                       f"{carry!r}, {rate!r}.")
    if self._legs[leg] in (SWING_IDLE, SWING_DONE):
      self._legs[leg] = SWING_ARMED
      self._leg_p[leg], self._leg_p[NUM_LEGS + leg] = mu, knee_factor
      self._leg_p[2 * NUM_LEGS + leg] = carry
      self._leg_p[3 * NUM_LEGS + leg] = rate

  def place_swing(self, leg):
    """Leg `leg`'s paw is placed: its held oscillator runs on (LANDING → DONE).
    Returns whether it was LANDING."""
    if self._legs[leg] == SWING_LANDING:
      self._legs[leg] = SWING_DONE
      return True
    return False

  def clear_swing(self, leg):
    """Leg `leg`'s modifier is IDLE again (its next swing is ordinary)."""
    self._legs[leg] = SWING_IDLE

  def swing_state(self, leg):
    """Leg `leg`'s modifier state, an int equal to a `SwingState`."""
    return int(self._legs[leg])

  @property
  def swing_state_view(self):
    """Every leg's `swing_state` as floats, a read-only view of the CPG's own array
    (it changes as the CPG steps; for compiled readers on the per-step path)."""
    return self._swing_view

  def swing_states(self):
    """Every leg's `swing_state`, a list of floats equal to `SwingState`s (one call:
    the per-step path)."""
    return self._legs[:NUM_LEGS].tolist()

  # The step-over reflex: RF's modifier with the reflex's μ and knee flexion.

  def arm_reflex(self):
    """Arms the step-over reflex for RF's next swing; a no-op once armed or used."""
    if self._legs[RF] == SWING_IDLE:
      self.arm_swing(RF, self._p[_P_MUREF], self._p[_P_KREF])

  def clear_reflex(self):
    self.clear_swing(RF)

  def place_reflex(self):
    """The reflex paw is placed: RF's held oscillator runs on (a no-op unless
    LANDING). Returns whether it was LANDING."""
    return self.place_swing(RF)

  @property
  def reflex_state(self):
    """The reflex's state (RF's modifier), an int equal to a `SwingState`."""
    return int(self._legs[RF])

  # -- Integration -----------------------------------------------------------------

  def step(self, substeps):
    """Integrates `substeps` Euler steps; returns the OR of the EVENT_* bits.

    The new joint targets are in `self.action` (a buffer reused between calls).
    """
    return _integrate(self.u, self.z, self._s, self._p, self._cos, self._sin,
                      substeps, self.action, self._lower, self._upper, self._legs,
                      self._leg_p)

  # -- Read-outs ---------------------------------------------------------------------

  @property
  def hip_angles_deg(self):
    """Commanded hip swing angles x_i = O_i + gain_i · u_i, deg."""
    return self._p[_P_AMP:_P_AMP + NUM_LEGS] * self.u + np.asarray(
        self.params.hip_offsets_deg)

  @property
  def in_swing(self):
    """Boolean per leg: z > 0."""
    return self.z > 0.0

  @property
  def amplitude(self):
    """r per oscillator, deg."""
    return np.hypot(self.u, self.z)

  @property
  def phase(self):
    """Current stride phase bin, 0-based in [0, n_phases)."""
    return int(self._s[_S_PHASE])

  def phase_and_stride(self):
    """(`phase`, `stride`) in one call (the learner reads both every control step)."""
    s = self._s
    return int(s[_S_PHASE]), int(s[_S_STRIDE])

  @property
  def time_in_stride(self):
    """Time since LF's last swing onset, s."""
    return self._s[_S_T]

  @property
  def period(self):
    """Stride period used for the phase bins, s (the last stride's duration)."""
    return self._s[_S_PERIOD]

  @property
  def time(self):
    """Integrated time since `reset`, s."""
    return self._s[_S_TIME]

  @property
  def stride(self):
    """Number of LF swing onsets since `reset` (the stride index)."""
    return int(self._s[_S_STRIDE])

  def state_dict(self):
    """The CPG state as plain arrays (for `.npz`)."""
    return {"cpg_u": self.u.copy(), "cpg_z": self.z.copy(), "cpg_s": self._s.copy(),
            "cpg_legs": self._legs.copy(), "cpg_leg_p": self._leg_p.copy()}

  def load_state_dict(self, state):
    """Restores `state_dict()`. Older layouts load too: a state without the per-leg
    modifiers (every leg other than RF IDLE), without their rates (rate 1), and with
    the reflex kept in the scalar state (moved to RF's modifier)."""
    state = dict(state)
    legs = np.asarray(state.get("cpg_legs", np.zeros(2 * NUM_LEGS)), dtype=float).copy()
    leg_p = np.asarray(state.get("cpg_leg_p", np.zeros(4 * NUM_LEGS)), dtype=float)
    if leg_p.shape == (3 * NUM_LEGS,):
      leg_p = np.concatenate([leg_p, np.ones(NUM_LEGS)])
    s = np.asarray(state["cpg_s"], dtype=float)
    if s.shape == (_OLD_S["size"],):
      legs[RF], legs[NUM_LEGS + RF] = s[_OLD_S["reflex"]], s[_OLD_S["held"]]
      if legs[RF] != SWING_IDLE:   # the reflex's μ and knee flexion, no carry
        leg_p = leg_p.copy()
        leg_p[RF], leg_p[NUM_LEGS + RF] = self._p[_P_MUREF], self._p[_P_KREF]
        leg_p[2 * NUM_LEGS + RF], leg_p[3 * NUM_LEGS + RF] = 0.0, 1.0
      s = np.array([s[_OLD_S["map"][k]] for k in range(_S_SIZE)])
    state.update(cpg_s=s, cpg_legs=legs, cpg_leg_p=leg_p)
    for key, target in (("cpg_u", self.u), ("cpg_z", self.z), ("cpg_s", self._s),
                        ("cpg_legs", self._legs), ("cpg_leg_p", self._leg_p)):
      value = np.asarray(state[key], dtype=float)
      if value.shape != target.shape or not np.all(np.isfinite(value)):
        raise ValueError(f"CPG state {key!r}: expected {target.shape} finite values, got "
                         f"shape {value.shape}.")
      target[:] = value
