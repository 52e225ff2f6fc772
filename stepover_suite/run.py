"""`python -m stepover_suite.run`: a batch run of one task (also `stepover-run`).

The command line; its flags and work are `stepover_suite.runner.run`.
"""

from stepover_suite.runner import cli
from stepover_suite.runner import run as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
