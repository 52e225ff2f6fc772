"""Stateful controllers of stepover_suite: `make(name, env)`.

- `cpg`: the CPG locomotion with the step-over reflex, no learning.
- `learning`: the paper's controller: the CPG plus the attention (FIM, novelty) and
  adaptation (STM, δ, W, bl, μ) mechanisms.
- `oracle`: the CPG whose stride the bar's exact distance plans (privileged: the task
  option `oracle=True`); the upper bound for this CPG and reflex.
- `ppo`: a trained stable-baselines3 policy sets the CPG's drive (the `rl` extra;
  `policy_path=`).
- `crossing`: `learning` for the leading leg plus a memory of the bar for the trailing
  legs (the four-leg tasks).
"""

from stepover_suite.controllers.cpg import CPG, CPGParams
from stepover_suite.common.gaits import GAITS, Gait, get_gait
from stepover_suite.controllers.crossing import CrossingPolicy
from stepover_suite.controllers.params import CrossingParams
from stepover_suite.controllers.drive import DrivePolicy
from stepover_suite.controllers.learning import LearningPolicy
from stepover_suite.controllers.oracle import OraclePolicy
from stepover_suite.controllers.ppo import PPOPolicy
from stepover_suite.controllers.params import LearningParams
from stepover_suite.controllers.policy import CPGPolicy

_FACTORIES = {
    "cpg": CPGPolicy,
    "learning": LearningPolicy,
    "oracle": OraclePolicy,
    "ppo": PPOPolicy,
    "crossing": CrossingPolicy,
}

CONTROLLERS = tuple(_FACTORIES)
# Controllers that need a four-leg task's observations (`pause`, `knee_angles`).
FOUR_LEG_CONTROLLERS = ("crossing",)


def make(name, env, **kwargs):
  """A controller for `env`, built from its specs only.

  Args:
    name: one of `CONTROLLERS`.
    env: a stepover `composer.Environment` (only its specs are read).
    **kwargs: the controller's own options.

  Raises:
    ValueError: for an unknown controller name.
  """
  if name not in _FACTORIES:
    raise ValueError(f"Unknown controller {name!r}; allowed: {list(CONTROLLERS)}.")
  return _FACTORIES[name](env.observation_spec(), env.action_spec(),
                          env.control_timestep(), **kwargs)
