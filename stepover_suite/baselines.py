"""`python -m stepover_suite.baselines`: the benchmark's reference table (cpg, oracle,
the paper's learner and PPO on the same tasks; PPO needs the `rl` extra).

The command line; its flags and work are `stepover_suite.studies.baselines`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import baselines as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
