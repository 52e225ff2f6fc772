"""The suite's `composer.Environment`: a control step's physics substeps in one call.

composer steps the physics one substep at a time from Python, with the substep hooks
and an observation update after each: on the `walk` task that bookkeeping is about an
eighth of a control step (`benchmarks/throughput.py`: 1.15x faster fused). Nothing of
this suite happens between substeps: its task and entities define no substep hooks,
and every observable
is sampled once per control step, at its end (update interval 1, no delay, a buffer of
one, no aggregator). `Environment` then runs the substeps as one `mj_step(nstep)` call
and tells the observation updater that they passed; the trajectory, the observations
and the random draws are the same as composer's (tests/test_environment.py runs both).
If a task, an entity or an extra hook does need the substeps, or an observable samples
within the control step, it steps exactly as composer does.
"""

from absl import logging
from dm_control import composer
from dm_control.composer import environment as composer_env
from dm_control.composer.observation import updater as updater_lib
from dm_control.rl import control
import dm_env

_SUBSTEP_HOOKS = ("before_substep", "after_substep")


class Environment(composer.Environment):
  """A `composer.Environment` that fuses the physics substeps when nothing needs them."""

  def __init__(self, task, *args, fuse_substeps=True, **kwargs):
    """As `composer.Environment`; `fuse_substeps=False` always steps as composer."""
    self._allow_fusing = bool(fuse_substeps)
    self._fuse_substeps = False
    super().__init__(task, *args, **kwargs)

  def reset(self):
    timestep = super().reset()
    self._fuse_substeps = self._allow_fusing and self._substeps_unobserved()
    return timestep

  def add_extra_hook(self, hook_name, hook_callable):
    super().add_extra_hook(hook_name, hook_callable)
    if hook_name in _SUBSTEP_HOOKS:
      self._fuse_substeps = False   # from now on, every substep runs on its own

  @property
  def fuses_substeps(self):
    """Whether the last reset found that the substeps can run as one MuJoCo call."""
    return self._fuse_substeps

  def _substeps_unobserved(self):
    hooks = self._hooks
    for name in _SUBSTEP_HOOKS:
      hook = getattr(hooks, "_" + name)
      if hook.entity_hooks or hook.extra_hooks:
        return False
      if not composer_env._callable_is_trivial(getattr(self._task, name)):  # pylint: disable=protected-access
        return False
    updater = self._observation_updater
    for enabled in updater._enabled_list:  # pylint: disable=protected-access
      if (enabled.update_interval != updater_lib.DEFAULT_UPDATE_INTERVAL
          or enabled.delay != updater_lib.DEFAULT_DELAY or enabled.buffer_size != 1
          or enabled.observable.aggregator is not None):
        return False
    return True

  def step(self, action):
    """As `composer.Environment.step`, with the substeps in one call when possible."""
    if self._reset_next_step or not self.fuses_substeps or self._n_sub_steps == 1:
      return super().step(action)
    self._hooks.before_step(self._physics_proxy, action, self._random_state)
    updater = self._observation_updater
    updater.prepare_for_next_control_step()
    try:
      self._physics.step(self._n_sub_steps)
      physics_is_divergent = False
    except control.PhysicsError as e:
      if not self._raise_exception_on_physics_error:
        logging.warning(e)
        physics_is_divergent = True
      else:
        raise
    # The skipped intermediate updates would have sampled nothing (see above).
    updater._step_counter += self._n_sub_steps - 1  # pylint: disable=protected-access
    self._hooks.after_step(self._physics_proxy, self._random_state)
    updater.update()
    if not physics_is_divergent:
      reward = self._task.get_reward(self._physics_proxy)
      discount = self._task.get_discount(self._physics_proxy)
      terminating = (self._task.should_terminate_episode(self._physics_proxy)
                     or self._physics.time() >= self._time_limit)
    else:
      reward, discount, terminating = 0.0, 0.0, True
    obs = updater.get_observation()
    if not terminating:
      return dm_env.TimeStep(dm_env.StepType.MID, reward, discount, obs)
    self._reset_next_step = True
    return dm_env.TimeStep(dm_env.StepType.LAST, reward, discount, obs)
