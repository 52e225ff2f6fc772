"""Terrain and sensor-fault levels: checked when made, with one-line errors."""

import pytest

from stepover_suite.common import terrain


def test_defaults_are_flat_and_faultless():
  assert terrain.make_terrain(None).flat
  assert not terrain.make_faults(None).any


def test_dicts_make_the_dataclasses():
  t = terrain.make_terrain({"roughness_m": 0.003, "slope_deg": -2})
  assert t.rough and t.slope_deg == -2.0 and not t.flat
  assert terrain.make_faults({"gain_sd": 0.05}).any


@pytest.mark.parametrize("bad, match", [
    ({"roughness_m": -0.001}, "roughness_m must be in"),
    ({"roughness_m": 0.5}, "roughness_m must be in"),
    ({"slope_deg": 45}, "slope_deg must be in"),
    ({"correlation_m": 0}, "correlation_m must be in"),
    ({"bumpiness": 1}, "Unknown terrain fields"),
    ({"roughness_m": "rough"}, "must be a finite number"),
])
def test_bad_terrain_names_what_is_allowed(bad, match):
  with pytest.raises(ValueError, match=match):
    terrain.make_terrain(bad)


def test_bad_faults_and_shapes():
  with pytest.raises(ValueError, match="gain_sd must be in"):
    terrain.make_faults({"gain_sd": 2})
  with pytest.raises(ValueError, match="sensor_faults must be None, a dict"):
    terrain.make_faults(0.1)
  with pytest.raises(ValueError, match=r"bar shape must be one of \['box', 'pole'\]"):
    terrain.check_shape("triangle")


def test_ground_contact_is_an_enum():
  assert terrain.make_terrain({"contact": "heightfield"}).contact is (
      terrain.GroundContact.HEIGHTFIELD)
  with pytest.raises(ValueError, match=r"Terrain.contact must be one of \['pads'"):
    terrain.make_terrain({"contact": "mesh"})
