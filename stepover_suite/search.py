"""`python -m stepover_suite.search`: the parameter search (also `stepover-search`).

The command line; its flags and work are `stepover_suite.studies.search`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import search as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
