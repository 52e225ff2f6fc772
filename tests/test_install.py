"""A fresh venv with only the `gym` extra imports and runs the gymnasium ids."""

import os
import subprocess
import sys

import pytest

_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), os.pardir))
_CHECK = """
import importlib.util, gymnasium, numpy as np
import stepover_suite.suite.gymnasium_envs
for name in ("torch", "matplotlib", "stable_baselines3", "pytest"):
  assert importlib.util.find_spec(name) is None, name   # only the gym extra
env = gymnasium.make("stepover_suite/SingleAp-v0", flat_observation=True)
obs, _ = env.reset(seed=0)
for _ in range(5):
  obs, *_ = env.step(env.action_space.sample())
env = gymnasium.make("stepover_suite/RandomPslN10000Drive-v0")
obs, _ = env.reset(seed=0)
for _ in range(5):
  obs, *_ = env.step(np.zeros(1))
print("ok", obs.shape)
"""


@pytest.mark.slow
def test_the_gym_extra_alone_imports_and_runs_the_ids(tmp_path):
  if not os.path.exists(os.path.join(_ROOT, "setup.cfg")):
    pytest.skip("needs the source checkout")
  venv = str(tmp_path / "venv")
  subprocess.run([sys.executable, "-m", "venv", venv], check=True)
  python = os.path.join(venv, "bin", "python")
  subprocess.run([python, "-m", "pip", "install", "--quiet", f"{_ROOT}[gym]"], check=True,
                 capture_output=True, cwd=str(tmp_path))
  out = subprocess.run([python, "-c", _CHECK], check=True, capture_output=True, text=True,
                       cwd=str(tmp_path), env={"PATH": os.environ.get("PATH", ""),
                                               "MUJOCO_GL": "egl"})
  assert out.stdout.strip() == "ok (47,)"
