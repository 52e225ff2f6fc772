"""Figures (Figs. 6-12) and REPORT.md of a `stepover_suite.reproduce` directory.

  python analysis/make_figures.py RUN_DIR [--scale=1.0] [--repeats=5]

Reads the per-task tables under RUN_DIR (one sub-directory per task, as written by
`python -m stepover_suite.run` or `reproduce`) and writes RUN_DIR/figures/*.png and
RUN_DIR/REPORT.md. Tasks that were not run are skipped.
"""

import sys

from absl import app
from absl import flags

from stepover_suite import reproduce

_SCALE = flags.DEFINE_float("report_scale", 1.0, "Trial-count scale noted in REPORT.md.")
_REP = flags.DEFINE_integer("report_repeats", 5, "Repeats noted in REPORT.md.")


def main(argv):
  if len(argv) != 2:
    raise app.UsageError("usage: make_figures.py RUN_DIR")
  made = reproduce.make_figures(argv[1])
  report = reproduce.write_report(argv[1], _SCALE.value, _REP.value)
  print("\n".join(made + [report]))


if __name__ == "__main__":
  sys.exit(app.run(main))
