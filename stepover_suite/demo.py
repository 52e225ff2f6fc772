"""`python -m stepover_suite.demo`: the first-run demo (also `stepover-demo`).

The command line; its flags and work are `stepover_suite.studies.demo`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import demo as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
