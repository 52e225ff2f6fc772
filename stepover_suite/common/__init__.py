"""The suite's shared vocabulary, below every other layer: MJCF names and observation
keys, gaits, records and their enums, noise levels, the calibration table, the leg and
beam geometry, observable types and text overrides. Imports nothing of the suite."""
