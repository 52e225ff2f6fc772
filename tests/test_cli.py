"""The command-line modules import together; their console scripts list their flags."""

import os
import subprocess
import sys

import pytest


def test_the_command_line_modules_import_together():
  code = ("import stepover_suite.reproduce, stepover_suite.search, "
          "stepover_suite.sensitivity, stepover_suite.demo, stepover_suite.run, "
          "stepover_suite.four_legs, stepover_suite.gait_report, "
          "stepover_suite.train_ppo, stepover_suite.baselines")
  subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


@pytest.mark.parametrize("script, flag", [("stepover-demo", "--trials"),
                                          ("stepover-search", "--space"),
                                          ("stepover-sensitivity", "--params"),
                                          ("stepover-train-ppo", "--budget")])
def test_console_scripts_show_their_flags_under_help(script, flag):
  path = os.path.join(os.path.dirname(sys.executable), script)
  if not os.path.exists(path):
    pytest.skip(f"{script} is not installed beside this Python")
  result = subprocess.run([path, "--help"], capture_output=True, text=True)
  assert flag in result.stdout + result.stderr
