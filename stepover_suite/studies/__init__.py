"""Studies built on the runner and the analysis: the paper's reproduction, the
four-leg experiments, parameter search and sensitivity, gait measurement, the demo."""
