"""`python -m stepover_suite.four_legs`: the four-leg experiments and FOUR_LEGS.md.

The command line; its flags and work are `stepover_suite.studies.four_legs`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import four_legs as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
