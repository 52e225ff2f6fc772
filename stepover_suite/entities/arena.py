"""The step-over arena: a long flat floor and obstacle boxes (MJCF `xml/arena.xml`).

The arena owns the obstacles (bars): one by default, the MJCF's `obstacle`, or
`num_obstacles` of them (the others built here, `obstacle_1`, ...). Each bar's height,
depth (along the walking direction), width and place are each a number or a
`composer.variation`, evaluated by `place_obstacle` at the start of an episode; a
task's schedule may pass numbers instead. Placing, resizing or lowering a bar
(`lower_obstacle`: sunk into the floor, out of reach of paws and beams) writes
`body_pos`, `geom_size`, `geom_aabb`, `geom_rbound` and the collision masks of the
compiled model: no recompilation.

The paper's obstacle is 0.85 cm tall and 0.3 cm deep ("0.3 cm wide" in the paper: the
depth along the walking direction, docs/decisions.md "The bar: 0.3 cm deep"); it is 8 cm
wide, centred on the right legs' track (y = −7.5 cm), so it blocks the right foreleg
only. The four-leg tasks use a bar across both tracks (`FULL_WIDTH`, centred). A trial
without obstacle (`height` 0) moves the box far off the floor and turns its collisions
off.
"""

import math

import numpy as np
from dm_control import composer
from dm_control.composer import variation

from stepover_suite.entities import assets
from stepover_suite.common import constants as names

DEFAULT_HEIGHT = 0.0085
DEFAULT_DEPTH = 0.003
DEFAULT_WIDTH = 0.08
RIGHT_TRACK_Y = -0.075
FULL_WIDTH = 0.30      # m: across both tracks (|y| = 7.5 cm) and the paws' width
# A lowered bar's top is this far below the floor, m: no paw or beam reaches it.
_LOWERED_DEPTH = 0.002
# Where an absent obstacle is parked: beyond the floor's end, out of every beam.
_PARKED_X = 100.0
_FLOOR_CONTYPE = 1
_FLOOR_CONAFFINITY = 2


class StepOverArena(composer.Arena):
  """Flat floor plus one box obstacle."""

  def _build(self, name=names.ARENA_MODEL, obstacle_x=1.0,
             obstacle_height=DEFAULT_HEIGHT, obstacle_depth=DEFAULT_DEPTH,
             obstacle_width=DEFAULT_WIDTH, obstacle_y=RIGHT_TRACK_Y, num_obstacles=1):
    """Builds the arena.

    Args:
      name: model name.
      obstacle_x: x of the obstacle's near face, m (a number or a variation).
      obstacle_height: box height, m; 0 for no obstacle (number or variation).
      obstacle_depth: box depth along x, m (number or variation).
      obstacle_width: box width along y, m (number or variation).
      obstacle_y: y of the box's centre, m (number or variation).
      num_obstacles: how many bars (each placed by `place_obstacle(index=k)`).
    """
    if isinstance(num_obstacles, bool) or not (isinstance(num_obstacles, int)
                                               and 1 <= num_obstacles <= 20):
      raise ValueError(f"num_obstacles must be an integer in 1..20, got "
                       f"{num_obstacles!r}.")
    super()._build(name=name, xml_path=assets.xml_path("arena.xml"))
    self._floor = self._mjcf_root.find("geom", names.FLOOR_GEOM)
    self._obstacle_body = self._mjcf_root.find("body", names.OBSTACLE_BODY)
    self._obstacle_geom = self._mjcf_root.find("geom", names.OBSTACLE_GEOM)
    self._bodies, self._geoms = [self._obstacle_body], [self._obstacle_geom]
    template = self._obstacle_geom
    for k in range(1, num_obstacles):
      body = self._mjcf_root.worldbody.add(
          "body", name=names.obstacle_body(k), pos=[_PARKED_X, 0, 0.005])
      self._bodies.append(body)
      self._geoms.append(body.add(
          "geom", name=names.obstacle_geom(k), type="box", size=template.size,
          contype=template.contype, conaffinity=template.conaffinity,
          condim=template.condim, friction=template.friction, rgba=template.rgba))
    self._obstacle_x = obstacle_x
    self._obstacle_height = obstacle_height
    self._obstacle_depth = obstacle_depth
    self._obstacle_width = obstacle_width
    self._obstacle_y = obstacle_y
    self._placed = [None] * num_obstacles

  @property
  def floor(self):
    return self._floor

  @property
  def obstacle_geom(self):
    return self._obstacle_geom

  @property
  def obstacle_body(self):
    return self._obstacle_body

  @property
  def num_obstacles(self):
    return len(self._geoms)

  @property
  def obstacle_geoms(self):
    """The bars' MJCF geoms, in index order (the first is `obstacle_geom`)."""
    return tuple(self._geoms)

  @property
  def obstacle(self):
    """The first bar as last placed: dict with x (near face), y, height, depth, width
    and lowered (sunk into the floor)."""
    return self.obstacle_at(0)

  def obstacle_at(self, index):
    """Bar `index` as last placed (see `obstacle`); None before it was placed."""
    v = self._placed[index]
    return dict(v) if v else None

  @property
  def obstacles(self):
    """Every bar as last placed, in index order (None for one never placed)."""
    return [self.obstacle_at(k) for k in range(self.num_obstacles)]

  @property
  def floor_x_range(self):
    """(x_min, x_max) of the floor plane, m."""
    x0, half = float(self._floor.pos[0]), float(self._floor.size[0])
    return x0 - half, x0 + half

  def obstacle_box(self, index=0):
    """(lower, upper) corners of bar `index` as last placed, m; None if absent or
    lowered."""
    v = self._placed[index]
    if not v or v["height"] <= 0 or v["lowered"]:
      return None
    return (np.array([v["x"], v["y"] - v["width"] / 2, 0.0]),
            np.array([v["x"] + v["depth"], v["y"] + v["width"] / 2, v["height"]]))

  def place_obstacle(self, physics, random_state, index=0, **overrides):
    """Evaluates bar `index`'s variations and writes them to the compiled model.

    Args:
      physics: the environment's physics.
      random_state: `np.random.RandomState` for the variations.
      index: which bar, in 0..num_obstacles - 1.
      **overrides: numbers replacing any of `x, y, height, depth, width` (m).

    Returns:
      The bar as placed (see `obstacle`).
    """
    self._check_index(index)
    unknown = set(overrides) - {"x", "y", "height", "depth", "width"}
    if unknown:
      raise ValueError(f"Unknown obstacle parameters {sorted(unknown)}; allowed: x, y, "
                       "height, depth, width.")
    spec = {"x": self._obstacle_x, "y": self._obstacle_y,
            "height": self._obstacle_height, "depth": self._obstacle_depth,
            "width": self._obstacle_width}
    spec.update(overrides)
    values = {k: float(variation.evaluate(v, random_state=random_state))
              for k, v in spec.items()}
    for key, value in values.items():
      if not math.isfinite(value) or (key in ("depth", "width") and value <= 0) or (
          key == "height" and value < 0):
        raise ValueError(f"Obstacle {key} must be a finite number of metres "
                         f"(height >= 0, depth and width > 0), got {value!r}.")
    values["lowered"] = False
    self._apply(physics, index, values)
    self._placed[index] = values
    return dict(values)

  def lower_obstacle(self, physics, index=0):
    """Sinks bar `index` into the floor: its top below the floor, its collisions off
    (no paw touches it, no beam sees it). Returns the bar as it was placed."""
    self._check_index(index)
    v = self._placed[index]
    if v is None:
      raise ValueError(f"Bar {index} was never placed; place_obstacle comes first.")
    v["lowered"] = True
    self._apply(physics, index, v)
    return dict(v)

  def _check_index(self, index):
    if isinstance(index, bool) or not (isinstance(index, (int, np.integer))
                                       and 0 <= index < self.num_obstacles):
      raise ValueError(f"Bar index must be an integer in 0..{self.num_obstacles - 1}, "
                       f"got {index!r}.")

  def _apply(self, physics, index, v):
    model = physics.model
    body = physics.bind(self._bodies[index]).element_id
    geom = physics.bind(self._geoms[index]).element_id
    present = v["height"] > 0 and not v["lowered"]
    half = np.array([v["depth"] / 2, v["width"] / 2, max(v["height"], 1e-4) / 2])
    model.geom_size[geom] = half
    model.geom_aabb[geom] = np.concatenate([np.zeros(3), half])
    model.geom_rbound[geom] = float(np.linalg.norm(half))
    if v["height"] > 0 and v["lowered"]:   # in place, under the floor
      model.body_pos[body] = [v["x"] + half[0], v["y"], -half[2] - _LOWERED_DEPTH]
    else:
      x = v["x"] + half[0] if present else _PARKED_X
      model.body_pos[body] = [x, v["y"], half[2]]
    model.geom_contype[geom] = _FLOOR_CONTYPE if present else 0
    model.geom_conaffinity[geom] = _FLOOR_CONAFFINITY if present else 0
