"""The suite's observables: readings that are new arrays, bound once per episode."""

import numpy as np

from stepover_suite.entities import observables


def test_a_copy_of_reading_follows_its_buffer_and_is_a_new_array():
  buffer = np.zeros(2)
  reading = observables.FreshGeneric.copy_of(buffer)
  read = reading.observation_callable(physics=None)
  before = read()
  buffer[0] = 3.0   # the task writes its buffer in place
  after = read()
  assert before[0] == 0.0 and after[0] == 3.0
  after[1] = 5.0    # a reading is the caller's: the buffer is untouched
  assert buffer[1] == 0.0 and after is not read()
  # composer's own path, the raw callable, reads the same.
  np.testing.assert_array_equal(reading._raw_callable(None), read())  # pylint: disable=protected-access
