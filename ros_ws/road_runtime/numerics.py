"""One float computation for highway-env on every x86-64 CPU, so a seed gives the same episode.

numpy and its OpenBLAS pick their kernels by CPU. On an AVX-512 CPU, numpy's tan, arctan, arcsin,
arctan2, exp and power come from its own SIMD library (SVML) instead of the C library, and
OpenBLAS's SkylakeX ``ddot`` (highway-env's lane coordinates) sums 2-vectors with a fused
multiply-add: both differ from an AVX2 CPU's results in the last bits (measured on an Intel Xeon
with AVX-512: 17-430 of 8000 arguments per function, 4977 of 20000 dot products), and highway-env's
traffic amplifies a last-bit difference to millimetres within an episode. Stock highway-env on such
a CPU then no longer replays what it did on another machine, and the vector core (numba, whose
math is the C library's) no longer matches it bit for bit.

:func:`pin_portable_math` selects numpy's C-library paths and OpenBLAS's Haswell kernels (whose
``ddot`` of a 2-vector is ``x0*y0 + x1*y1``) before numpy is imported. It changes nothing on AVX2
CPUs, and nothing the user has set: a variable already in the environment is left as it is.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

NUMPY_AVX512_FEATURES = "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"
"""numpy's dispatch targets that select its SVML math (features a CPU lacks are ignored)."""
OPENBLAS_PORTABLE_CORE = "Haswell"


def _cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


def pin_portable_math(environ=os.environ) -> bool:
    """Set the two variables when it can still matter; True when numpy is not imported yet.

    OpenBLAS's Haswell kernels need AVX2 and FMA, so the core type is set only on CPUs that have
    them (elsewhere OpenBLAS already runs older kernels); numpy's variable is set unless the user
    chose its features with ``NPY_ENABLE_CPU_FEATURES`` (numpy refuses both at once)."""
    if "numpy" in sys.modules:
        return False
    if "NPY_ENABLE_CPU_FEATURES" not in environ:
        environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_AVX512_FEATURES)
    if {"avx2", "fma"} <= _cpu_flags():
        environ.setdefault("OPENBLAS_CORETYPE", OPENBLAS_PORTABLE_CORE)
    return True
