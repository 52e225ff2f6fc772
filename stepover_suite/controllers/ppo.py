"""The `ppo` controller: a trained stable-baselines3 policy sets the drive.

Needs the `rl` extra (stable-baselines3, torch). The policy is one that
`python -m stepover_suite.train_ppo` saved (or any SB3 policy trained on a drive id:
its observation is `drive.DrivePolicy.observation`'s vector, its action the drive).
At every CPG phase boundary the policy's deterministic action (its mean) sets the
drive for the next phase, exactly as the drive ids' `step` does. The observation is
first normalised with the training run's running mean and variance, saved beside the
policy as `<name>.obs_norm.npz` (`normalizer_path`; the same formula as SB3's
`VecNormalize`: (x − mean) / √(var + 1e-8), clipped to ±10). Torch runs on the
CPU with one thread (`torch.set_num_threads(1)`), so that it does not fight the
simulation for the cores.
"""

import os

import numpy as np

from stepover_suite.controllers import drive as drive_lib

CLIP_OBS = 10.0    # VecNormalize's default clip
_EPSILON = 1e-8    # VecNormalize's default epsilon


def normalizer_path(policy_path):
  """Where the observation statistics of the policy at `policy_path` (.zip) lie."""
  root = policy_path[:-4] if policy_path.endswith(".zip") else policy_path
  return root + ".obs_norm.npz"


def save_normalizer(path, mean, var, count):
  """Writes observation statistics (`VecNormalize.obs_rms`'s) to `path` (.npz)."""
  np.savez(path, mean=np.asarray(mean, np.float64), var=np.asarray(var, np.float64),
           count=np.asarray(count, np.float64))


def read_normalizer(path):
  """(mean, var, count) written by `save_normalizer`.

  Raises:
    FileNotFoundError: no file at `path`.
  """
  if not os.path.exists(path):
    raise FileNotFoundError(f"No observation statistics at {path!r} (they are saved "
                            "beside the policy by python -m stepover_suite.train_ppo).")
  with np.load(path, allow_pickle=False) as data:
    return data["mean"], data["var"], float(data["count"])


def normalize(obs, mean, var):
  """`obs` normalised as `VecNormalize` does (float32)."""
  return np.clip((obs - mean) / np.sqrt(var + _EPSILON), -CLIP_OBS,
                 CLIP_OBS).astype(np.float32)


def load_model(path):
  """The SB3 PPO model saved at `path` (a `.zip`), on the CPU.

  Raises:
    FileNotFoundError: no file at `path`.
    ImportError: the `rl` extra is not installed.
  """
  if not path or not os.path.exists(path):
    raise FileNotFoundError(f"No saved PPO policy at {path!r} (train one with "
                            "python -m stepover_suite.train_ppo).")
  try:
    import torch  # pylint: disable=g-import-not-at-top
    from stable_baselines3 import PPO  # pylint: disable=g-import-not-at-top
  except ImportError as e:
    raise ImportError("The ppo controller needs the rl extra: pip install "
                      "'stepover_suite[rl]'.") from e
  torch.set_num_threads(1)
  return PPO.load(path, device="cpu")


class PPOPolicy(drive_lib.DrivePolicy):
  """The drive from a trained PPO policy (deterministic), once per CPG phase."""

  def __init__(self, observation_spec, action_spec, control_timestep, policy_path=None,
               cpg_params=None):
    """Builds the controller.

    Args:
      observation_spec, action_spec, control_timestep: the environment's specs.
      policy_path: the saved policy (`.zip`), its statistics beside it.
      cpg_params: `CPGParams` of the locomotion.
    """
    super().__init__(observation_spec, action_spec, control_timestep, cpg_params)
    self.model = load_model(policy_path)
    self._mean, self._var, _ = read_normalizer(normalizer_path(policy_path))
    shape = tuple(self.model.observation_space.shape)
    if shape != (self.observation_size,):
      raise ValueError(f"The policy observes vectors of shape {shape}; this task's "
                       f"drive observation has shape ({self.observation_size},).")

  def decide(self, observation):
    obs = normalize(self.observation(observation), self._mean, self._var)
    action, _ = self.model.predict(obs, deterministic=True)
    return float(action.reshape(-1)[0])
