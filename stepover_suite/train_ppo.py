"""`python -m stepover_suite.train_ppo`: PPO on a task's drive id (also
`stepover-train-ppo`; needs the `rl` extra).

The command line; its flags and work are `stepover_suite.studies.ppo_train`.
"""

from stepover_suite.runner import cli
from stepover_suite.studies import ppo_train as _impl


def console_main():
  cli.console_main(_impl.main, _impl.__name__, getattr(_impl, "define_flags", None))


if __name__ == "__main__":
  console_main()
