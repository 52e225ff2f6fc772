"""Where a run's numbers came from."""

from stepover_suite.runner import provenance


def test_versions_name_every_package_that_decides_a_result():
  versions = provenance.versions()
  assert set(versions) >= {"stepover_suite", "mujoco", "dm_control", "numpy", "pandas",
                           "python"}
  assert "unknown" not in (versions["dm_control"], versions["mujoco"])
