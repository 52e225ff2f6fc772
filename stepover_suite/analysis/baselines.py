"""The baselines' table, curves and BASELINES.md, from the comparison's tables."""


def write(directory):
  raise NotImplementedError
