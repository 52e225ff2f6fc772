"""Figures and REPORT.md from the tables of a run or of a reproduce directory.

  python analysis/make_figures.py DIR

DIR is either
- a run directory of `python -m stepover_suite.run` (run.json, trials.parquet): writes
  DIR/figures/trials.png (the gap at the reflex per trial, outcomes and signals) and,
  if the run traced a cell, cell_trace.png and activation_patterns.png; or
- a reproduce directory of `python -m stepover_suite.reproduce` (one run directory per
  task): writes the paper's figures that its tasks support to DIR/figures/ and
  DIR/REPORT.md (`stepover_suite.analysis.report`), all read from the tables.
Anything else is refused with what it needs. Needs `pip install ".[figures]"`.
"""



import os
import sys

from absl import app

from stepover_suite.analysis import report
from stepover_suite.analysis import tables


def main(argv):
  if len(argv) != 2:
    raise app.UsageError("usage: python analysis/make_figures.py DIR (a run or a "
                         "reproduce directory)")
  path = argv[1]
  try:
    made = report.make_figures(path)
    if not tables.is_run_dir(path):
      made.append(report.write_report(path))
  except (FileNotFoundError, ValueError) as e:
    sys.exit(f"make_figures: {e}")
  print("\n".join(os.path.relpath(p) for p in made))


if __name__ == "__main__":
  app.run(main)
