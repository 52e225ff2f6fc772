"""Observable types of the suite's entities and tasks."""

import functools

from dm_control.composer.observation import observable

from stepover_suite.common import noise as noise_lib


class FreshGeneric(observable.Generic):
  """A Generic observable whose callable returns a new array at every call, never a
  view of the physics' buffers.

  `environment.Environment`'s fused step then reads it without a copy, and its
  callable is bound with `functools.partial` instead of composer's lambda (the
  per-step path reads up to ten observables at every control step).

  Args:
    raw_observation_callable: as `Generic`'s, `fn(physics)`.
    bind: optional `bind(physics)`, a zero-argument callable that returns what
      `raw_observation_callable(physics)` returns, resolved once per episode.
    view: optional `view(physics)`, the array view (or None) whose copy is the
      reading: with a `noise.GaussianStream`'s corruptor the noisy reading is then
      one call (`GaussianStream.noisy`).
    **kwargs: as `Generic`'s.
  """

  def __init__(self, raw_observation_callable, bind=None, view=None, **kwargs):
    super().__init__(raw_observation_callable, **kwargs)
    self._bind, self._view = bind, view

  @classmethod
  def copy_of(cls, array, **kwargs):
    """A reading that is a copy of `array`, a buffer of the task's that it writes in
    place (not the physics'): its bound callable is `array.copy` itself."""
    return cls(lambda physics: array.copy(), bind=lambda physics: array.copy,
               **kwargs)

  def _callable(self, physics):
    if self._bind is not None:
      return self._bind(physics)
    return functools.partial(self._raw_callable, physics)

  def observation_callable(self, physics, random_state=None):
    """As composer's, with the corruptor called in one closure (no keyword call)."""
    corrupt = self._corruptor
    if not corrupt:
      return self._callable(physics)
    if isinstance(corrupt, noise_lib.AddNoise) and self._view is not None:
      view = self._view(physics)
      if view is not None:
        return corrupt.stream.noisy(view, random_state)
    read = self._callable(physics)

    def corrupted():
      return corrupt(read(), random_state)
    return corrupted
