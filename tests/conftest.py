"""Shared test settings: no rendering backend is needed by the tests."""

import os

os.environ.setdefault("MUJOCO_GL", "disable")
