"""Observable types of the suite's entities and tasks."""

import functools

from dm_control.composer.observation import observable


class FreshGeneric(observable.Generic):
  """A Generic observable whose callable returns a new array at every call, never a
  view of the physics' buffers.

  `environment.Environment`'s fused step then reads it without a copy, and its
  callable is bound with `functools.partial` instead of composer's lambda (the
  per-step path reads seven observables at every control step).
  """

  def _callable(self, physics):
    return functools.partial(self._raw_callable, physics)

  def observation_callable(self, physics, random_state=None):
    """As composer's, with the corruptor called in one closure (no keyword call)."""
    raw, corrupt = self._raw_callable, self._corruptor
    if not corrupt:
      return functools.partial(raw, physics)

    def corrupted():
      return corrupt(raw(physics), random_state)
    return corrupted
