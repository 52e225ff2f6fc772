"""What the suite's command-line programs share: absl flags, `--help` that exits 0,
and errors in one line.

A usage error (a bad flag, or an `app.UsageError` from the program's `main`, which
turns the library's refusals into one) prints one line, `PROGRAM: what was wrong (what
is allowed); see --help`, and exits 2. Ctrl-C prints one line and exits 130.
"""

import os
import sys

from absl import app
from absl import flags

USAGE_EXIT = 2
INTERRUPT_EXIT = 130
_HELP = ("--help", "-h", "-?", "--helpshort", "--helpfull")


def adopt_flags_for_help(module_name):
  """Makes `module_name`'s flags the key flags of the program `sys.argv[0]`, which is
  what absl's --help lists: an installed console script is not that module."""
  for flag in flags.FLAGS.get_key_flags_for_module(module_name):
    flags.FLAGS.register_key_flag_for_module(sys.argv[0], flag)


def program_name():
  return os.path.basename(sys.argv[0]).removesuffix(".py")


def usage_exit(message):
  """Prints `message` as the program's one-line usage error and exits 2."""
  text = " ".join(str(message).split()).rstrip(".")
  sys.stderr.write(f"{program_name()}: {text}; see --help\n")
  sys.exit(USAGE_EXIT)


def _parse_flags(argv):
  """absl's flag parsing, a bad flag as one usage line."""
  try:
    return flags.FLAGS(argv)
  except flags.Error as e:
    usage_exit(e)


def console_main(main, module_name, define_flags=None):
  """Runs `main(argv)` with absl: defines the module's flags first (if it defines them
  only when run), lists them under --help (which exits 0), and turns usage errors and
  Ctrl-C into one line."""
  if define_flags is not None:
    define_flags()
  adopt_flags_for_help(module_name)
  if any(arg in _HELP for arg in sys.argv[1:]):
    full = "--helpfull" in sys.argv[1:]
    sys.stdout.write((flags.FLAGS.get_help() if full else
                      flags.FLAGS.main_module_help()) + "\n")
    sys.exit(0)

  def run(argv):
    try:
      return main(argv)
    except app.UsageError as e:
      usage_exit(e)

  try:
    app.run(run, flags_parser=_parse_flags)
  except KeyboardInterrupt as e:   # in main, or in absl's own start-up or shut-down
    sys.stderr.write(f"{program_name()}: {e or 'interrupted'}\n")
    sys.exit(INTERRUPT_EXIT)
