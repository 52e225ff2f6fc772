"""Composer tasks of stepover_suite, one module per experiment family."""
