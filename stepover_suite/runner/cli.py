"""What the suite's command-line programs share."""

import sys

from absl import app
from absl import flags


def adopt_flags_for_help(module_name):
  """Makes `module_name`'s flags the key flags of the program `sys.argv[0]`, which is
  what absl's --help lists: an installed console script is not that module."""
  for flag in flags.FLAGS.get_key_flags_for_module(module_name):
    flags.FLAGS.register_key_flag_for_module(sys.argv[0], flag)


def console_main(main, module_name, define_flags=None):
  """Runs `main` with absl: defines the module's flags first (if it defines them only
  when run) and lists them under --help."""
  if define_flags is not None:
    define_flags()
  adopt_flags_for_help(module_name)
  app.run(main)

