"""`python -m stepover_suite.gait_report`: one walk's gait figures.

The command line; its flags and work are `stepover_suite.studies.gait_report`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import gait_report as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
