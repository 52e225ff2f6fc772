"""`python -m stepover_suite.terrain`: the off-flat-ground sweeps and TERRAIN.md.

The command line; its flags and work are `stepover_suite.studies.terrain`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import terrain as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
