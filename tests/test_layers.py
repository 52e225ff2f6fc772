"""Layers go one way: tasks never import a controller or the suite."""

import ast
import os
import subprocess
import sys
import tempfile

from stepover_suite.tasks import base

_TASKS_DIR = os.path.dirname(base.__file__)
_FORBIDDEN = ("stepover_suite.controllers", "stepover_suite.suite",
              "stepover_suite.experiment", "stepover_suite.batch")


def _imports(path):
  tree = ast.parse(open(path).read())
  for node in ast.walk(tree):
    if isinstance(node, ast.Import):
      yield from (a.name for a in node.names)
    elif isinstance(node, ast.ImportFrom) and node.module:
      yield node.module
      yield from (f"{node.module}.{a.name}" for a in node.names)


def test_no_module_under_tasks_imports_controllers_or_the_suite():
  for name in os.listdir(_TASKS_DIR):
    if name.endswith(".py"):
      bad = [m for m in _imports(os.path.join(_TASKS_DIR, name))
             if m.startswith(_FORBIDDEN)]
      assert not bad, (name, bad)


def test_importing_and_building_a_task_loads_no_controller():
  code = ("import sys\n"
          "from stepover_suite import arena, ir_array, quadruped\n"
          "from stepover_suite.tasks import schedules, stepover\n"
          "task = stepover.StepOver(quadruped.Quadruped(), ir_array.IRArray(),\n"
          "    arena.StepOverArena(), schedules.single_ap(2))\n"
          f"print(sorted(m for m in sys.modules if m.startswith({_FORBIDDEN!r})))\n")
  out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       check=True, cwd=tempfile.gettempdir()).stdout
  assert out.strip() == "[]", out
