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


def check_resume(output_dir, meta_name, run_flags, resume, what="run"):
  """Whether `output_dir` is new (True) or holds a run to resume with the same flags
  (False); `app.UsageError` for a non-empty directory without `resume`, one that is
  not a `what` directory, or one made with other flags."""
  import json  # pylint: disable=g-import-not-at-top
  import os  # pylint: disable=g-import-not-at-top
  if not (os.path.exists(output_dir) and os.listdir(output_dir)):
    return True
  if not resume:
    raise app.UsageError(f"--output_dir {output_dir!r} exists and is not empty; pass "
                         f"--resume to continue that {what}, or choose a new directory.")
  meta_path = os.path.join(output_dir, meta_name)
  if not os.path.exists(meta_path):
    raise app.UsageError(f"--resume: {output_dir!r} has no {meta_name}; it is not a "
                         f"{what} directory.")
  with open(meta_path) as f:
    saved = json.load(f)["flags"]
  differ = {k: (saved.get(k), v) for k, v in run_flags.items() if saved.get(k) != v}
  if differ:
    raise app.UsageError(f"--resume with other flags than the {what} in {output_dir!r}: "
                         + ", ".join(f"{k}: was {a!r}, now {b!r}"
                                     for k, (a, b) in differ.items()))
  return False
