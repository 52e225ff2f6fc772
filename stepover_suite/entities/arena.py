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

Off flat ground (`terrain`, a `terrain.Terrain`): a rough floor is a heightfield
(`ground.py`), drawn afresh from the episode's random state by `initialize_ground`
and written to the compiled model's `hfield_data`; a slope tilts gravity (the world
is the slope's frame). A bar stands on the ground under it: its top `height` above the
mean ground under its footprint (`base`), its bottom below the lowest. A bar's
`shape` is a box or a round pole (diameter = height), switched in the compiled model
too.
"""

import math

import numpy as np
from dm_control import composer
from dm_control.composer import variation

from dm_control.mujoco.wrapper.mjbindings import enums
from dm_control.mujoco.wrapper.mjbindings import mjlib

from stepover_suite.common import constants as names
from stepover_suite.common import terrain as terrain_lib
from stepover_suite.entities import assets
from stepover_suite.entities import ground as ground_lib

DEFAULT_HEIGHT = 0.0085
DEFAULT_DEPTH = 0.003
DEFAULT_WIDTH = 0.08
RIGHT_TRACK_Y = -0.075
FULL_WIDTH = 0.30      # m: across both tracks (|y| = 7.5 cm) and the paws' width
# The compiled model's fields that placing, lowering and pruning a bar write
# (`place_obstacle`, `lower_obstacle`, `set_collides`).
BAR_FIELDS = ("body_pos", "body_quat", "body_contype", "body_conaffinity", "geom_type",
              "geom_size", "geom_aabb", "geom_rbound", "geom_contype",
              "geom_conaffinity")
# A lowered bar's top is this far below the floor, m: no paw or beam reaches it.
_LOWERED_DEPTH = 0.002
# Where an absent obstacle is parked: beyond the floor's end, out of every beam.
_PARKED_X = 100.0
_FLOOR_CONTYPE = 1
_FLOOR_CONAFFINITY = 2
# Rough ground: paw k stands on pad k, a plane that meets only geoms whose contype has
# bit `_PAD_BIT << k` (the task sets it on paw k, `paw_pad_bit`).
_PAD_BIT = 8
_GRAVITY = 9.81
# A bar's bottom is this far below the lowest ground under it, m (rough ground).
_SINK = 0.001
_POLE_QUAT = np.array([math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0])   # axis along y
_BOX_QUAT = np.array([1.0, 0.0, 0.0, 0.0])
_SHAPES = ("x", "y", "height", "depth", "width", "shape")


class StepOverArena(composer.Arena):
  """Flat floor plus one box obstacle."""

  def _build(self, name=names.ARENA_MODEL, obstacle_x=1.0,
             obstacle_height=DEFAULT_HEIGHT, obstacle_depth=DEFAULT_DEPTH,
             obstacle_width=DEFAULT_WIDTH, obstacle_y=RIGHT_TRACK_Y, num_obstacles=1,
             obstacle_shape=terrain_lib.BarShape.BOX, terrain=None):
    """Builds the arena.

    Args:
      name: model name.
      obstacle_x: x of the obstacle's near face, m (a number or a variation).
      obstacle_height: box height, m; 0 for no obstacle (number or variation).
      obstacle_depth: box depth along x, m (number or variation).
      obstacle_width: box width along y, m (number or variation).
      obstacle_y: y of the box's centre, m (number or variation).
      num_obstacles: how many bars (each placed by `place_obstacle(index=k)`).
      obstacle_shape: a `terrain.BarShape` (or its value, or a variation of them).
      terrain: the ground, a `terrain.Terrain` or a dict of its fields (None: flat).
    """
    if isinstance(num_obstacles, bool) or not (isinstance(num_obstacles, int)
                                               and 1 <= num_obstacles <= 20):
      raise ValueError(f"num_obstacles must be an integer in 1..20, got "
                       f"{num_obstacles!r}.")
    super()._build(name=name, xml_path=assets.xml_path("arena.xml"))
    self._terrain = terrain_lib.make_terrain(terrain)
    self._floor = self._mjcf_root.find("geom", names.FLOOR_GEOM)
    self._hfield = self._hfield_geom = None
    self._pads = []         # the paws' pad bodies (rough floors with pads)
    self._followed = None   # (paw geom ids, pad body ids) once `follow_paws` ran
    if self._terrain.rough:
      self._build_heightfield()
    self._ground = None   # the episode's `ground.Ground` (rough floors)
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
    self._obstacle_shape = obstacle_shape
    self._placed = [None] * num_obstacles

  def _build_heightfield(self):
    """A heightfield floor over the walking strip; the plane sunk below it (it still
    catches beams beside the strip)."""
    ny, nx = ground_lib.grid_shape()
    (x0, x1), half = ground_lib.X_RANGE, ground_lib.HALF_WIDTH
    self._span = span = ground_lib.z_span(self._terrain.roughness_m)
    self._hfield = self._mjcf_root.asset.add(
        "hfield", name=names.TERRAIN_HFIELD, nrow=ny, ncol=nx,
        size=[(x1 - x0) / 2, half, span, ground_lib.BASE])
    floor = self._floor
    pads = self._terrain.contact is terrain_lib.GroundContact.PADS
    # With pads: seen (beams, camera), never touched.
    self._hfield_geom = self._mjcf_root.worldbody.add(
        "geom", name=names.TERRAIN_GEOM, type="hfield", hfield=self._hfield,
        pos=[(x0 + x1) / 2, 0.0, -span / 2], material=floor.material,
        contype=0 if pads else floor.contype,
        conaffinity=0 if pads else floor.conaffinity, condim=floor.condim,
        friction=floor.friction)
    floor.pos = [floor.pos[0], floor.pos[1], -span / 2 - ground_lib.BASE]
    # Touched, never seen (rays skip invisible geoms).
    for k in range(len(names.LEGS) if pads else 0):
      body = self._mjcf_root.worldbody.add("body", name=names.paw_pad(k))
      body.add("geom", name=names.paw_pad(k), type="plane", size=[0.05, 0.05, 0.01],
               rgba=[0, 0, 0, 0], contype=0, conaffinity=self.paw_pad_bit(k),
               condim=floor.condim, friction=floor.friction)
      self._pads.append(body)

  @staticmethod
  def paw_pad_bit(k):
    """The contype bit paw `k` needs to stand on its pad (rough ground)."""
    return _PAD_BIT << k

  def follow_paws(self, physics, paw_geoms):
    """Makes pad k follow the paw geom `paw_geoms[k]` (ids in `physics`): `place_pads`
    puts it on the ground's tangent plane under that paw. No-op on a plane."""
    if not self.pads:
      return
    pads = np.array([physics.bind(b).element_id for b in self._pads], dtype=np.int64)
    self._followed = (np.asarray(paw_geoms, dtype=np.int64), pads)

  def place_pads(self, physics):
    """Puts each pad on the ground's tangent plane under its paw now (the task calls
    it before each control step: a paw moves at most ≈ 3 mm in one)."""
    if self._followed is not None and self._ground is not None:
      ground_lib.place_pads(physics.data.geom_xpos, self._followed[0],
                            *self._ground.grid(), physics.model.body_pos,
                            physics.model.body_quat, self._followed[1])

  @property
  def terrain(self):
    """The `terrain.Terrain` the arena was built with."""
    return self._terrain

  @property
  def ground(self):
    """The episode's rough ground (`ground.Ground`), or None on a plane."""
    return self._ground

  def ground_grid(self):
    """The episode's ground as (heights, x0, y0, 1 / cell) for `ground.ground_at`
    (a flat grid of zeros on a plane)."""
    return self._ground.grid() if self._ground is not None else ground_lib.FLAT_GRID

  def ground_height(self, x, y):
    """Ground height under (x, y), m (0 on a plane)."""
    return self._ground.height_at(x, y) if self._ground is not None else 0.0

  def initialize_ground(self, physics, random_state):
    """Draws the episode's ground and writes it to the compiled model: a new
    heightfield (rough floors; its draws come from `random_state`) and gravity
    tilted by the slope. Draws nothing on a flat floor."""
    t = self._terrain
    theta = math.radians(t.slope_deg)
    physics.model.opt.gravity[:] = [-_GRAVITY * math.sin(theta), 0.0,
                                    -_GRAVITY * math.cos(theta)]
    if not t.rough:
      return
    self._ground = ground_lib.Ground(ground_lib.rough_field(
        t.roughness_m, t.correlation_m, random_state), self._span)
    hfield = physics.bind(self._hfield)
    adr, n = int(hfield.adr), int(hfield.nrow) * int(hfield.ncol)
    physics.model.hfield_data[adr:adr + n] = self._ground.hfield_data()
    # A renderer's copy of the heightfield, if one was made (`physics.contexts`
    # would make one).
    if getattr(physics, "_contexts", None):
      with physics.contexts.gl.make_current() as ctx:
        ctx.call(mjlib.mjr_uploadHField, physics.model.ptr,
                 physics.contexts.mujoco.ptr, int(hfield.element_id))

  @property
  def rough(self):
    """Whether the floor is a heightfield."""
    return self._hfield is not None

  @property
  def pads(self):
    """Whether the paws stand on pads (a rough floor with `GroundContact.PADS`)."""
    return bool(self._pads)

  @property
  def floor(self):
    """The floor geom: the heightfield on rough ground, else the plane."""
    return self._hfield_geom if self._hfield_geom is not None else self._floor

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
    """The first bar as last placed: dict with x (near face), y, height, depth, width,
    shape (a `terrain.BarShape`), base (the ground's height under it, m) and lowered
    (sunk into the floor)."""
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
    if not _present(v):
      return None
    return (np.array([v["x"], v["y"] - v["width"] / 2, v["bottom"]]),
            np.array([v["x"] + v["depth"], v["y"] + v["width"] / 2,
                      v["base"] + v["height"]]))

  def place_obstacle(self, physics, random_state, index=0, **overrides):
    """Evaluates bar `index`'s variations and writes them to the compiled model.

    Args:
      physics: the environment's physics.
      random_state: `np.random.RandomState` for the variations.
      index: which bar, in 0..num_obstacles - 1.
      **overrides: numbers replacing any of `x, y, height, depth, width` (m), or
        `shape` (a `terrain.BarShape`); a pole's depth is its diameter, `height`.

    Returns:
      The bar as placed (see `obstacle`).
    """
    self._check_index(index)
    unknown = set(overrides) - set(_SHAPES)
    if unknown:
      raise ValueError(f"Unknown obstacle parameters {sorted(unknown)}; allowed: "
                       f"{', '.join(_SHAPES)}.")
    spec = {"x": self._obstacle_x, "y": self._obstacle_y,
            "height": self._obstacle_height, "depth": self._obstacle_depth,
            "width": self._obstacle_width}
    shape = overrides.pop("shape", self._obstacle_shape)
    spec.update(overrides)
    values = {k: float(variation.evaluate(v, random_state=random_state))
              for k, v in spec.items()}
    shape = terrain_lib.check_shape(variation.evaluate(shape, random_state=random_state))
    for key, value in values.items():
      if not math.isfinite(value) or (key in ("depth", "width") and value <= 0) or (
          key == "height" and value < 0):
        raise ValueError(f"Obstacle {key} must be a finite number of metres "
                         f"(height >= 0, depth and width > 0), got {value!r}.")
    if shape is terrain_lib.BarShape.POLE:
      values["depth"] = values["height"]
    values["shape"] = shape
    values["base"], values["bottom"] = 0.0, 0.0
    if self._ground is not None and values["height"] > 0:
      mean, low = self._ground.under_box(
          values["x"], values["x"] + values["depth"], values["y"] - values["width"] / 2,
          values["y"] + values["width"] / 2)
      values["base"], values["bottom"] = mean, low - _SINK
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

  def set_collides(self, physics, index, on):
    """Turns bar `index`'s collisions on or off in the compiled model, its place and
    its beam readings unchanged (a task's pruning of bars beyond the robot's reach);
    a bar absent or lowered stays off."""
    geom = physics.bind(self._geoms[index]).element_id
    _write_collides(physics.model, geom, on and _present(self._placed[index]))

  def _check_index(self, index):
    if isinstance(index, bool) or not (isinstance(index, (int, np.integer))
                                       and 0 <= index < self.num_obstacles):
      raise ValueError(f"Bar index must be an integer in 0..{self.num_obstacles - 1}, "
                       f"got {index!r}.")

  def _apply(self, physics, index, v):
    model = physics.model
    body = physics.bind(self._bodies[index]).element_id
    geom = physics.bind(self._geoms[index]).element_id
    present = _present(v)
    top, bottom = v["base"] + max(v["height"], 1e-4), v["bottom"]
    half = np.array([v["depth"] / 2, v["width"] / 2, (top - bottom) / 2])
    if v["shape"] is terrain_lib.BarShape.POLE:
      r = max(v["height"], 1e-4) / 2
      bottom = top - 2 * r
      model.geom_type[geom] = enums.mjtGeom.mjGEOM_CYLINDER
      model.body_quat[body] = _POLE_QUAT   # the geom keeps its body's frame
      model.geom_size[geom] = [r, v["width"] / 2, 0.0]
      aabb = np.array([r, r, v["width"] / 2])
    else:
      model.geom_type[geom] = enums.mjtGeom.mjGEOM_BOX
      model.body_quat[body] = _BOX_QUAT
      model.geom_size[geom] = half
      aabb = half
    model.geom_aabb[geom] = np.concatenate([np.zeros(3), aabb])
    model.geom_rbound[geom] = float(np.linalg.norm(aabb))
    centre_z = (top + bottom) / 2
    if v["height"] > 0 and v["lowered"]:   # in place, under the floor
      model.body_pos[body] = [v["x"] + half[0], v["y"],
                              centre_z - top + bottom - _LOWERED_DEPTH]
    else:
      x = v["x"] + half[0] if present else _PARKED_X
      model.body_pos[body] = [x, v["y"], centre_z]
    _write_collides(model, geom, present)


def _present(v):
  """Whether a placed bar (`_placed`'s dict, or None) stands above the floor."""
  return bool(v) and v["height"] > 0 and not v["lowered"]


def _write_collides(model, geom, on):
  """Bar geom `geom` meets the robot as the floor does (on) or nothing (off); its
  body's masks (MuJoCo's broadphase filters bodies by them; the bar is its body's
  only geom) follow."""
  contype, conaffinity = (_FLOOR_CONTYPE, _FLOOR_CONAFFINITY) if on else (0, 0)
  model.geom_contype[geom] = contype
  model.geom_conaffinity[geom] = conaffinity
  body = model.geom_bodyid[geom]
  model.body_contype[body] = contype
  model.body_conaffinity[body] = conaffinity
