"""The C library's elementwise math on arrays: the bits of `math`'s functions, which the
model's set-up arrays take on every CPU."""

import math

import numpy as np

from stepover_suite.common import body_schema
from stepover_suite.common import libm
from stepover_suite.controllers import memory


def test_each_function_gives_maths_bits_elementwise_in_the_arrays_shape():
  x = np.random.default_rng(0).uniform(-3.0, 3.0, (40, 50))
  for fn, ref in ((libm.tan, math.tan), (libm.exp, math.exp)):
    out = fn(x)
    assert out.shape == x.shape and out.dtype == np.float64
    assert out.ravel().tolist() == [ref(v) for v in x.ravel()]
  assert libm.log(np.abs(x) + 0.1).ravel().tolist() == [
      math.log(abs(v) + 0.1) for v in x.ravel()]
  # arctan2 broadcasts a scalar against an array, as numpy's does.
  y = libm.arctan2(0.07, x[0])
  assert y.shape == (50,) and y.tolist() == [math.atan2(0.07, v) for v in x[0]]


def test_the_ir_beams_pitch_and_the_sightings_table_have_the_c_librarys_bits():
  assert body_schema.IR_PITCH.tolist() == [
      math.atan2(body_schema.IR_MOUNT_HEIGHT, d) for d in body_schema.IR_HIT_DISTANCES]
  sightings = memory.Sightings()
  pitch = body_schema.IR_PITCH[sightings.beams]
  assert sightings._table[memory._TAN].tolist() == [math.tan(p) for p in pitch]
