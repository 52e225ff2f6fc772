"""The trailing legs' memory: odometry from the paws, IR sightings, remembered bars."""

import math

import numpy as np
import pytest

from stepover_suite.common import body_schema
from stepover_suite.common import constants
from stepover_suite import controllers
from stepover_suite import suite
from stepover_suite.controllers import memory


def test_odometry_integrates_the_stance_paws_backward_motion():
  odo = memory.Odometry(gain=1.0)
  hip = np.zeros(4)
  knee = np.zeros(4)
  loaded = np.full(4, 1.0)
  odo.update(hip, knee, loaded)
  _, sole0 = body_schema.paw_x(hip, knee)
  # The paws swing back in the trunk frame by d: the trunk went forward by d.
  for step in range(1, 11):
    hip_now = np.full(4, -0.01 * step)
    odo.update(hip_now, knee, loaded)
  _, sole1 = body_schema.paw_x(np.full(4, -0.1), knee)
  assert odo.x == pytest.approx(float(np.mean(sole0 - sole1)))
  # A paw in the air does not count.
  x = odo.x
  odo.update(np.full(4, -0.2), knee, np.zeros(4))
  assert odo.x == x


@pytest.mark.parametrize("gait", ["default", "slow"])
def test_odometry_follows_the_trunk_within_one_percent_on_flat_ground(gait):
  env = suite.walk(random=60, distance=1.0, gait=gait)   # a report seed
  env.task.walker.observables.knee_angles.enabled = True
  ctrl = controllers.make("cpg", env)
  odo = memory.Odometry()
  ts = env.reset()
  ctrl.begin_trial()
  physics = env.physics
  trunk = env.task.walker.indices(physics).trunk_body
  x0 = float(physics.data.xpos[trunk, 0])
  while not ts.last():
    obs = ts.observation
    odo.update(obs["hip_angles"], obs["quadruped/knee_angles"], obs["sole_touch"])
    ts = env.step(ctrl.step(ts))
  travelled = float(env.physics.data.xpos[trunk, 0]) - x0
  assert odo.x == pytest.approx(travelled, rel=0.01)


def test_sightings_place_a_bar_from_the_reading_jumping_back():
  sight = memory.Sightings()
  flat = np.full(10, 0.3)
  drop = 0.0113   # a 0.85 cm bar shortens a beam by about h / sin(pitch)
  pitch = body_schema.IR_PITCH

  def near_face(k, x):
    return (x + body_schema.IR_MOUNT_X + body_schema.IR_HIT_DISTANCES[k]
            - drop * np.sin(pitch[k]) / np.tan(pitch[k]) - sight.depth)

  # The robot walks on: the bar leaves the farther beam 5 first, then beam 4.
  x5 = 0.0
  x4 = near_face(4, x5) - near_face(3, 0.0)
  t = 0.0
  for k, x in ((4, x5), (3, x4)):
    shortened = flat.copy()
    shortened[k] -= drop
    sight.update(flat, x, t)
    sight.update(shortened, x, t + 0.008)
    assert not [v for v in sight.seen if v[2] == k]   # entering: no jump up
    sight.update(flat, x, t + 0.016)
    t += 0.1
  assert len(sight.seen) == 2
  np.testing.assert_allclose([v[1] for v in sight.seen], near_face(4, x5))
  assert sight.bar_between(0.0, 1.0) == pytest.approx(near_face(4, x5))
  assert sight.bar_between(0.0, 1.0, min_beams=3) is None
  assert sight.bar_between(0.0, 0.1) is None


def test_a_single_noisy_jump_is_not_a_bar_and_sightings_fade():
  sight = memory.Sightings(lifetime=1.0)
  sight.update(np.full(10, 0.3), 0.0, 0.0)
  jump = np.full(10, 0.3)
  jump[5] += 0.006
  sight.update(jump, 0.0, 0.008)
  assert len(sight.seen) == 1 and sight.bar_between(-1, 1) is None
  sight.update(jump, 0.0, 2.0)
  assert sight.seen == []


def test_bar_memory_gaps_advance_bar_by_bar():
  mem = memory.BarMemory()
  assert mem.gap(2, 0.1) is None
  mem.remember(0.5)
  mem.remember(1.3)
  assert mem.gap(2, 0.4) == pytest.approx(0.1)
  mem.crossed(2)
  assert mem.gap(2, 1.0) == pytest.approx(0.3)
  assert mem.any_pending((2,)) and mem.any_pending((2, 3))
  mem.crossed(2)
  assert mem.gap(2, 1.0) is None
  assert mem.any_pending((2, 3)) and not mem.any_pending((2,))
  for _ in range(2):
    mem.crossed(3)
  assert not mem.any_pending((2, 3))
  state = mem.state_dict()
  other = memory.BarMemory()
  other.load_state_dict(state)
  assert other.bars == mem.bars
  np.testing.assert_array_equal(other.next_bar, mem.next_bar)
  mem.forget()
  assert mem.bars == [] and not mem.any_pending((2, 3))


@pytest.mark.parametrize("heading_frame", [False, True])
def test_sense_step_is_the_odometry_then_the_sightings_in_one_call(heading_frame):
  rng = np.random.default_rng(4)
  one, other = ((memory.Odometry(heading_frame=heading_frame), memory.Sightings()),
                (memory.Odometry(heading_frame=heading_frame), memory.Sightings()))
  ranges = np.full(10, 0.3)
  arrays = one[0].array, one[1].array
  for step in range(300):
    hip, knee = rng.uniform(-0.4, 0.4, 4), rng.uniform(-0.3, 0.3, 4)
    sole = rng.uniform(0.0, 2.0, 4) * (rng.random(4) > 0.3)
    psi = 0.5 * math.sin(0.02 * step)   # rad: the heading swings ±29°
    ranges = ranges.copy()
    ranges[3 + step % 5] += 0.01 if step % 7 == 0 else -0.002   # jumps: sightings
    see = step % 11 != 0   # a pause: the odometry only
    t = 0.008 * step
    x = memory.sense_step(*arrays, hip, knee, sole, ranges, t, see, psi)
    other[0].update(hip, knee, sole, psi)
    c, s = (math.cos(psi), math.sin(psi)) if heading_frame else (1.0, 0.0)
    if see:   # the bracket's place across the trunk, and the beams' heading
      other[1].update(ranges, other[0].x - body_schema.IR_MOUNT_Y * s, t, c)
    assert x == other[0].x
  assert one[0].x == other[0].x and one[0].x != 0.0
  np.testing.assert_array_equal(one[0].toe, other[0].toe)
  assert one[1].seen == other[1].seen and len(one[1].seen) > 5


def test_the_heading_frame_turns_the_travel_and_the_toes_by_psi():
  # One stance step: the paws' backward motion of 1 cm along the trunk, with the
  # trunk turned 30° to the right of the first heading.
  psi = -math.pi / 6
  trunk, turned = memory.Odometry(gain=1.0), memory.Odometry(gain=1.0,
                                                              heading_frame=True)
  hip, sole = np.zeros(4), np.ones(4)
  for odometry in (trunk, turned):
    odometry.update(hip, np.zeros(4), sole, psi)
  start = body_schema.paw_x(hip, np.zeros(4))[1]
  knee = np.zeros(4)
  # The hip angle that moves each sole 1 cm back (R(a) turns the thigh and shank).
  hip = np.full(4, -0.1)
  moved = float(np.mean(body_schema.paw_x(hip, knee)[1] - start))
  for odometry in (trunk, turned):
    odometry.update(hip, knee, sole, psi)
  assert trunk.x == pytest.approx(-moved)
  assert turned.x == pytest.approx(-moved * math.cos(psi))
  assert trunk.frame == (1.0, 0.0)
  assert turned.frame == pytest.approx((math.cos(psi), math.sin(psi)))
  toe = body_schema.paw_x(hip, knee)[0]
  for leg in range(4):
    assert trunk.toe_world(leg) == pytest.approx(trunk.x + toe[leg])
    assert turned.toe_world(leg) == pytest.approx(
        turned.x + toe[leg] * math.cos(psi) - body_schema.HIP_Y[leg] * math.sin(psi))
  # Turned right, the left hind toe lies farther ahead along the first heading than
  # the right hind toe.
  assert turned.toe_world(2) - turned.toe_world(3) == pytest.approx(
      -2 * 0.075 * math.sin(psi))


def test_sightings_state_round_trips():
  sight = memory.Sightings()
  ranges = np.full(10, 0.3)
  for step in range(40):
    ranges = ranges.copy()
    ranges[4] += 0.01 if step % 5 == 0 else -0.002
    sight.update(ranges, 0.01 * step, 0.008 * step)
  again = memory.Sightings()
  again.load_state_dict(sight.state_dict())
  assert again.seen == sight.seen and sight.seen
  ranges[4] += 0.01
  sight.update(ranges, 0.5, 1.0)
  again.update(ranges, 0.5, 1.0)
  assert again.seen == sight.seen


def test_sightings_give_the_bars_height_from_the_jump():
  sight = memory.Sightings()
  flat = np.full(10, 0.3)
  h = 0.012
  sin = np.sin(body_schema.IR_PITCH)
  for step, k in enumerate((3, 4, 5)):   # three beams see the far edge leave
    shortened = flat.copy()
    shortened[k] -= h / sin[k]
    sight.update(shortened, 0.0, 0.1 * step)
    sight.update(flat, 0.0, 0.1 * step + 0.008)
  bar = sight.bar_seen(-1.0, 1.0, min_beams=3, spread=1.0)
  assert bar.height == pytest.approx(h)
  assert bar.time == pytest.approx(0.208)


def test_a_seen_bar_guides_the_legs_only_once_rf_passed_it_and_fades():
  mem = memory.BarMemory(seen_tau=2.0)
  mem.remember(0.5, 0.01, time=1.0, stepped=False)
  assert not mem.any_pending((0, 2, 3)) and mem.gap(2, 0.3) is None
  assert not mem.pass_rf(0.45)   # RF not past it yet
  assert mem.pass_rf(0.55)
  assert mem.gap(2, 0.3) == pytest.approx(0.2)
  assert mem.next_bar[1] == 1   # RF has crossed it
  assert mem.strength(0, 1.0) == 1.0
  assert mem.strength(0, 3.0) == pytest.approx(np.exp(-1.0))
  mem.remember(1.2, 0.005, time=4.0, stepped=True)   # a stepped bar: ready at once
  assert mem.ready == 2 and mem.strength(1, 600.0) == 1.0   # it never fades
  state = mem.state_dict()
  other = memory.BarMemory(seen_tau=2.0)
  other.load_state_dict(state)
  assert (other.bars, other.heights, other.since, other.stepped, other.ready) == (
      mem.bars, mem.heights, mem.since, mem.stepped, mem.ready)


def test_a_seen_bar_guides_an_early_leg_from_its_sighting_and_the_others_later():
  lf, rf, lh = (constants.LEGS.index(n) for n in ("LF", "RF", "LH"))
  mem = memory.BarMemory(seen_tau=2.0, early=(lf,))
  mem.remember(0.5, 0.01, time=1.0, stepped=False)
  assert mem.gap(lf, 0.3) == pytest.approx(0.2) and mem.pending(lf)
  assert mem.gap(lh, 0.3) is None and not mem.pending(lh)
  assert mem.any_pending((lf,)) and not mem.any_pending((lh,))
  mem.crossed(lf)   # LF crosses the seen bar; then RF's reflex replaces it
  mem.truncate(0)
  assert mem.bars == [] and mem.next_bar[lf] == 0 and not mem.any_pending((lf,))
  mem.remember(0.6, 0.01, time=2.0, stepped=True)
  assert mem.gap(lf, 0.3) == pytest.approx(0.3)
  assert mem.gap(lh, 0.3) == pytest.approx(0.3)
  assert mem.next_bar[rf] == 0 and mem.limit.tolist() == [1, 1, 1, 1]
  plain = memory.BarMemory(seen_tau=2.0)   # no early leg: LF waits like the others
  plain.remember(0.5, 0.01, time=1.0, stepped=False)
  assert plain.gap(lf, 0.3) is None and plain.limit.tolist() == [0, 0, 0, 0]


def test_a_stepped_bar_fades_with_its_own_time_constant():
  mem = memory.BarMemory(seen_tau=2.0, stepped_tau=60.0)
  mem.remember(0.5, 0.01, time=0.0, stepped=False)
  mem.step_over(0, 0.51, float("nan"), 10.0)
  assert mem.stepped == [True] and mem.heights == [0.01] and mem.bars == [0.51]
  assert mem.strength(0, 70.0) == pytest.approx(np.exp(-1.0))
