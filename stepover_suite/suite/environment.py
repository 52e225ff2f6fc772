"""The suite's `composer.Environment`: a control step's physics substeps fused.

composer steps the physics one substep at a time from Python, with the substep hooks
and an observation update after each. Nothing of this suite happens between substeps:
its task and entities define no substep hooks, and every observable is sampled once
per control step, at its end (update interval 1, no delay, a buffer of one, no
aggregator). `Environment` then
- runs the substeps as two `mj_step` calls, the first `n - 1` with MuJoCo's sensors
  off (nothing reads them before the last substep; they cost about a fifth of a
  substep here, the ten rangefinders most of it), and checks MuJoCo's warning
  counters once per control step instead of through `check_invalid_state`'s context
  manager (the same `PhysicsError`);
- reads each observable's callable directly instead of going through composer's
  observation buffers (same order, so the same noise draws), without a copy for the
  suite's `FreshGeneric` observables, which return new arrays.
The trajectory, the observations and the random draws are the same as composer's
(tests/test_environment.py runs both, step by step). If a task, an entity or an extra
hook does need the substeps, or an observable samples within the control step, it
steps exactly as composer does. `benchmarks/throughput.py` measures the gain.
"""

from absl import logging
from dm_control import composer
from dm_control.composer import environment as composer_env
from dm_control.composer.observation import updater as updater_lib
from dm_control.mujoco import engine
from dm_control.rl import control
import dm_env
import mujoco
import numpy as np

from stepover_suite.entities import observables as observables_lib

_SUBSTEP_HOOKS = ("before_substep", "after_substep")
_SENSOR_OFF = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


class Environment(composer.Environment):
  """A `composer.Environment` that fuses the physics substeps when nothing needs them."""

  def __init__(self, task, *args, fuse_substeps=True, **kwargs):
    """As `composer.Environment`; `fuse_substeps=False` always steps as composer."""
    self._allow_fusing = bool(fuse_substeps)
    self._fuse_substeps = False
    self._direct_hooks = False
    self._fast_observations = None
    super().__init__(task, *args, **kwargs)

  def reset(self):
    timestep = super().reset()
    self._fuse_substeps = self._allow_fusing and self._substeps_unobserved()
    self._direct_hooks = self._only_task_step_hooks()
    self._fast_observations = (self._fast_observation_list() if self._fuse_substeps
                               else None)   # (dict type, [(name, callable)]) or None
    model = self._physics.model.ptr
    data = self._physics.data.ptr
    # The warning counters that `Physics.check_invalid_state` watches (a view).
    warnings = self._physics._warnings  # pylint: disable=protected-access
    self._raw = (model, data, model.opt, int(model.opt.disableflags), warnings)
    self._warnings_seen = warnings.tobytes()   # the counters as last checked
    return timestep

  def add_extra_hook(self, hook_name, hook_callable):
    super().add_extra_hook(hook_name, hook_callable)
    self._direct_hooks = False
    if hook_name in _SUBSTEP_HOOKS:
      self._fuse_substeps = False   # from now on, every substep runs on its own

  def _only_task_step_hooks(self):
    """Whether no entity or extra hook runs before or after a step (composer's hook
    object then only calls the task)."""
    hooks = self._hooks
    return all(not getattr(hooks, "_" + name).entity_hooks
               and not getattr(hooks, "_" + name).extra_hooks
               for name in ("before_step", "after_step"))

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

  def _fast_observation_list(self):
    """(dict type, [(name, callable)]) of the observables if the updater can be
    bypassed, else None.

    With every observable sampled once per control step into a buffer of one (checked
    by `_substeps_unobserved`), a flat structure and the singleton buffer dimension
    stripped, composer's observation is just each callable's value, read in the
    updater's order (so the noise draws come in the same order too).
    """
    updater = self._observation_updater
    if updater._is_nested or not updater._strip_singleton_buffer_dim:  # pylint: disable=protected-access
      return None
    structure = updater._enabled_structure  # pylint: disable=protected-access
    # (name, callable, copy): a `FreshGeneric`'s reading is a new array already.
    return type(structure), [
        (name, enabled.observation_callable,
         not isinstance(enabled.observable, observables_lib.FreshGeneric))
        for name, enabled in structure.items()]

  def _step_physics(self):
    """The control step's substeps in MuJoCo calls, sensors only in the last one.

    MuJoCo computes the sensors in each substep's forward pass, and nothing reads them
    before the last: the first `n - 1` substeps run with `mjDSBL_SENSOR`. Each
    substep's dynamics do not depend on the sensors, so the trajectory is unchanged
    and `sensordata` after the step is exactly what `physics.step(n)` leaves.
    """
    physics = self._physics
    if physics.legacy_step:   # its mj_step2 / mj_step1 split: leave it to dm_control
      physics.step(self._n_sub_steps)
      return
    model, data, opt, flags, warnings = self._raw   # resolved at reset (compiles)
    opt.disableflags = flags | _SENSOR_OFF
    try:
      mujoco.mj_step(model, data, self._n_sub_steps - 1)
    finally:
      opt.disableflags = flags
    mujoco.mj_step(model, data, 1)
    # `physics.check_invalid_state()`, cheaper: MuJoCo's warning counters only grow,
    # so a new warning shows as changed bytes.
    now = warnings.tobytes()
    if now != self._warnings_seen:
      new = warnings > np.frombuffer(self._warnings_seen, dtype=warnings.dtype)
      self._warnings_seen = now
      if new.any():
        names = np.compress(new, list(mujoco.mjtWarning.__members__))
        message = engine._INVALID_PHYSICS_STATE.format(  # pylint: disable=protected-access
            warning_names=", ".join(names))
        if physics._warnings_cause_exception:  # pylint: disable=protected-access
          raise control.PhysicsError(message)
        logging.warn(message)

  def step(self, action):
    """As `composer.Environment.step`, with the substeps in one call when possible."""
    if self._reset_next_step or not self.fuses_substeps or self._n_sub_steps == 1:
      return super().step(action)
    hooks = self._hooks
    if self._direct_hooks:   # only the task has step hooks: call it directly
      hooks._episode_step_count += 1  # pylint: disable=protected-access
      self._task.before_step(self._physics_proxy, action, self._random_state)
    else:
      hooks.before_step(self._physics_proxy, action, self._random_state)
    updater = self._observation_updater
    fast = self._fast_observations
    if fast is None:
      updater.prepare_for_next_control_step()
    try:
      self._step_physics()
      physics_is_divergent = False
    except control.PhysicsError as e:
      if not self._raise_exception_on_physics_error:
        logging.warning(e)
        physics_is_divergent = True
      else:
        raise
    if self._direct_hooks:
      self._task.after_step(self._physics_proxy, self._random_state)
    else:
      hooks.after_step(self._physics_proxy, self._random_state)
    if fast is None:
      # The skipped intermediate updates would have sampled nothing (see above).
      updater._step_counter += self._n_sub_steps - 1  # pylint: disable=protected-access
      updater.update()
    else:
      # The updater's clock still advances, so that composer's stepping can take over
      # (after `add_extra_hook`) with a consistent schedule.
      updater._step_counter += self._n_sub_steps  # pylint: disable=protected-access
    if not physics_is_divergent:
      reward = self._task.get_reward(self._physics_proxy)
      discount = self._task.get_discount(self._physics_proxy)
      terminating = (self._task.should_terminate_episode(self._physics_proxy)
                     or self._raw[1].time >= self._time_limit)
    else:
      reward, discount, terminating = 0.0, 0.0, True
    if fast is None:
      obs = updater.get_observation()
    else:
      obs_type, readers = fast
      obs = obs_type([(name, np.array(read()) if copy else read())
                      for name, read, copy in readers])
    if not terminating:
      return dm_env.TimeStep(dm_env.StepType.MID, reward, discount, obs)
    self._reset_next_step = True
    return dm_env.TimeStep(dm_env.StepType.LAST, reward, discount, obs)
