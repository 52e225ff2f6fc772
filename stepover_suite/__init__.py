"""stepover_suite: a dm_control task suite reproducing Silva, Matos & Santos (2014).

The package's folders are its layers, each importing only those below it
(docs/architecture.md; the contracts in setup.cfg, checked by `lint-imports`):

  common/        constants, gaits, records, noise, calibration, body geometry
  entities/      the quadruped, its IR array, the arena (composer entities)
  tasks/         the trial protocols, judged from physics alone
  controllers/   the CPG and the learners, from observations alone (beside tasks)
  suite/         `suite.load`, the environment, the gymnasium ids
  runner/        `experiment.run`, batch runs, executors, videos
  analysis/      tables, figures, REPORT.md
  studies/       reproduce, four legs, search, sensitivity, gait, demo

The modules at this level are the command lines (`python -m stepover_suite.run`, …).
`from stepover_suite import experiment` is `stepover_suite.runner.experiment`.
"""

import importlib

from stepover_suite.common import display as _display

_display.quiet_default()   # before anything imports dm_control: no GL warnings headless
_ALIASES = {"experiment": "stepover_suite.runner.experiment"}


def __getattr__(name):
  if name in _ALIASES:
    return importlib.import_module(_ALIASES[name])
  raise AttributeError(f"module 'stepover_suite' has no attribute {name!r}")
