"""The README's "Bring your own policy" example runs as written."""

import os
import re

import pytest

pytest.importorskip("stable_baselines3")

_README = os.path.join(os.path.dirname(__file__), os.pardir, "README.md")


def test_the_bring_your_own_policy_example_runs(capsys):
  text = open(_README).read()
  section = text[text.index("## Baselines, and bring your own policy"):]
  code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
  exec(compile(code, "README.md", "exec"), {})   # pylint: disable=exec-used
  out = capsys.readouterr().out
  assert re.fullmatch(r"\d clean of 5\n", out), out
