"""The step-over arena: a long flat floor and one obstacle box (MJCF `xml/arena.xml`).

The arena owns the obstacle. Its height, depth (along the walking direction), width
and place are each a number or a `composer.variation`, evaluated by `place_obstacle`
at the start of an episode; a task's schedule may pass numbers instead. Placing or
resizing the obstacle writes `body_pos`, `geom_size`, `geom_aabb` and `geom_rbound` of
the compiled model: no recompilation (≈ 0.2 ms against ≈ 70 ms).

The paper's obstacle is 0.85 cm tall and 0.3 cm deep ("0.3 cm wide" in the paper: the
depth along the walking direction, docs/decisions.md "The bar: 0.3 cm deep"); it is 8 cm
wide, centred on the right legs' track (y = −7.5 cm), so it blocks the right foreleg
only. A trial without obstacle (`height` 0) moves the box far off the floor and turns
its collisions off.
"""

import math

import numpy as np
from dm_control import composer
from dm_control.composer import variation

from stepover_suite import assets
from stepover_suite import constants as names

DEFAULT_HEIGHT = 0.0085
DEFAULT_DEPTH = 0.003
DEFAULT_WIDTH = 0.08
RIGHT_TRACK_Y = -0.075
# Where an absent obstacle is parked: beyond the floor's end, out of every beam.
_PARKED_X = 100.0
_FLOOR_CONTYPE = 1
_FLOOR_CONAFFINITY = 2


class StepOverArena(composer.Arena):
  """Flat floor plus one box obstacle."""

  def _build(self, name=names.ARENA_MODEL, obstacle_x=1.0,
             obstacle_height=DEFAULT_HEIGHT, obstacle_depth=DEFAULT_DEPTH,
             obstacle_width=DEFAULT_WIDTH, obstacle_y=RIGHT_TRACK_Y):
    """Builds the arena.

    Args:
      name: model name.
      obstacle_x: x of the obstacle's near face, m (a number or a variation).
      obstacle_height: box height, m; 0 for no obstacle (number or variation).
      obstacle_depth: box depth along x, m (number or variation).
      obstacle_width: box width along y, m (number or variation).
      obstacle_y: y of the box's centre, m (number or variation).
    """
    super()._build(name=name, xml_path=assets.xml_path("arena.xml"))
    self._floor = self._mjcf_root.find("geom", names.FLOOR_GEOM)
    self._obstacle_body = self._mjcf_root.find("body", names.OBSTACLE_BODY)
    self._obstacle_geom = self._mjcf_root.find("geom", names.OBSTACLE_GEOM)
    self._obstacle_x = obstacle_x
    self._obstacle_height = obstacle_height
    self._obstacle_depth = obstacle_depth
    self._obstacle_width = obstacle_width
    self._obstacle_y = obstacle_y
    self._current = None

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
  def obstacle(self):
    """The obstacle as last placed: dict with x (near face), y, height, depth, width."""
    return dict(self._current) if self._current else None

  @property
  def floor_x_range(self):
    """(x_min, x_max) of the floor plane, m."""
    x0, half = float(self._floor.pos[0]), float(self._floor.size[0])
    return x0 - half, x0 + half

  def obstacle_box(self):
    """(lower, upper) corners of the obstacle as last placed, m; None if absent."""
    v = self._current
    if not v or v["height"] <= 0:
      return None
    return (np.array([v["x"], v["y"] - v["width"] / 2, 0.0]),
            np.array([v["x"] + v["depth"], v["y"] + v["width"] / 2, v["height"]]))

  def place_obstacle(self, physics, random_state, **overrides):
    """Evaluates the obstacle's variations and writes them to the compiled model.

    Args:
      physics: the environment's physics.
      random_state: `np.random.RandomState` for the variations.
      **overrides: numbers replacing any of `x, y, height, depth, width` (m).

    Returns:
      The obstacle as placed (see `obstacle`).
    """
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
    self._apply(physics, values)
    self._current = values
    return dict(values)

  def _apply(self, physics, v):
    model = physics.model
    body = physics.bind(self._obstacle_body).element_id
    geom = physics.bind(self._obstacle_geom).element_id
    present = v["height"] > 0
    half = np.array([v["depth"] / 2, v["width"] / 2, max(v["height"], 1e-4) / 2])
    model.geom_size[geom] = half
    model.geom_aabb[geom] = np.concatenate([np.zeros(3), half])
    model.geom_rbound[geom] = float(np.linalg.norm(half))
    x = v["x"] + half[0] if present else _PARKED_X
    model.body_pos[body] = [x, v["y"], half[2]]
    model.geom_contype[geom] = _FLOOR_CONTYPE if present else 0
    model.geom_conaffinity[geom] = _FLOOR_CONAFFINITY if present else 0
