"""The C library's elementwise math (Python's `math`) on numpy arrays.

On a CPU with AVX-512 numpy's `tan`, `arctan2`, `exp` and `log` take vector versions
that differ from the C library's in the last bit on a few percent of arguments (its
`sin`, `cos` and `sqrt` gave the C library's bits on all of 20,000); on other CPUs
they give the C library's bits, as the compiled kernels' scalar functions do on every
CPU (docs/decisions.md, "The same seed, the same table: on one machine"). The arrays
the model makes with them at set-up (the IR beams' pitch, the memory's beam table,
the varied bars' depths, the rough ground's filter, made once per correlation length)
use these instead, so that they have the same bits on every CPU. One Python call per
element: not for the per-step path.
"""

import math

import numpy as np

tan = np.vectorize(math.tan, otypes=[float], doc="`math.tan` elementwise.")
arctan2 = np.vectorize(math.atan2, otypes=[float],
                       doc="`math.atan2(y, x)` elementwise, broadcast.")
exp = np.vectorize(math.exp, otypes=[float], doc="`math.exp` elementwise.")
log = np.vectorize(math.log, otypes=[float], doc="`math.log` elementwise.")
