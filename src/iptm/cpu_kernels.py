"""Pin the SIMD kernels that numpy and its OpenBLAS pick at run time, so results do not depend on
the CPU kind.

numpy chooses its ufunc loops when it is imported, by the CPU's features: with AVX-512 it runs the
SVML kernels for ``power``, ``exp``, ``log`` and the like, which differ from the AVX2 / libm
results in the last bit, and its OpenBLAS (built with DYNAMIC_ARCH) picks SkylakeX instead of
Haswell GEMM kernels. The base traffic run is chaotic: the eco hook drives 50 vehicles with numpy
arithmetic and feeds their speeds to SUMO, so a last-bit difference becomes a different trip by the
time bin 8's ego departs (docs/notes/cpu_dependence.md: the same commit gave bin 8's rule-based
normal trip 104.30 g on an AVX-512 machine and 102.34 g on an AMD EPYC without AVX-512).

The pin makes every machine with AVX2 and FMA3 (x86-64-v3: Intel since Haswell 2013, AMD since
Zen 2017) run the same kernels as one without AVX-512:
- ``NPY_DISABLE_CPU_FEATURES`` turns off numpy's AVX-512 dispatch targets (numpy's "CPU build
  options" docs, runtime dispatch: the names are those of
  ``numpy._core._multiarray_umath.__cpu_dispatch__``; a target the CPU lacks is accepted and
  changes nothing);
- ``OPENBLAS_CORETYPE=Haswell`` fixes the core type of numpy's and scipy's OpenBLAS (OpenBLAS's
  README, "Setting the target at run time"; on an AVX2 AMD EPYC it already reports Haswell).
CasADi's own OpenBLAS is a fixed CORE2 build and its BLASFEO the generic target; the compiled NLPs
are built with -O2 and no -march: none of them depends on the CPU.

Both are read when the library loads, so they must be in the environment before the process
imports numpy: the Snakefile sets them for every job it starts, ``tools/test.sh`` exports them
for the test session (``eval "$(python -c 'from iptm.cpu_kernels import shell_exports;
print(shell_exports())')"``: ``python -m iptm.cpu_kernels`` prints the same, but runpy warns that
``iptm`` imported the module first), and importing ``iptm`` before
numpy sets them in that process (``iptm/__init__.py``: a workflow script run on its own). A value
the user has already set is kept.
"""
from __future__ import annotations

import os
import platform
import shlex
from collections.abc import MutableMapping
from typing import Any

# The pin is for x86-64, where the CPU kinds differ in AVX-512. Elsewhere (aarch64: Apple silicon,
# Graviton) these names mean nothing (numpy would warn at every import, OpenBLAS has no Haswell
# core): nothing is pinned there, and its results are a kind of their own.
X86_64 = platform.machine().lower() in {"x86_64", "amd64"}
PINNED_ENV: dict[str, str] = {} if not X86_64 else {
    # numpy 2.4's AVX-512 dispatch targets (its __cpu_dispatch__ is X86_V3 X86_V4 AVX512_ICL
    # AVX512_SPR; X86_V4 is AVX-512 F/CD/VL/BW/DQ). A name outside that list is not an error but
    # a warning and no pin at all (older numpy's AVX512F / AVX512_SKX names are such names):
    # tests/pipeline/test_cpu_kernels.py imports numpy with warnings as errors.
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Haswell",
}


def pin(environ: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """Set the pinned variables in ``environ`` (default ``os.environ``) where they are not set;
    returns the values in force."""
    env = os.environ if environ is None else environ
    for key, value in PINNED_ENV.items():
        env.setdefault(key, value)
    return {key: env[key] for key in PINNED_ENV}


def kernels_in_use() -> dict[str, Any]:
    """What this process's numpy runs: the dispatch targets it uses (``X86_V3`` alone on a pinned
    or an AVX2 machine) and its OpenBLAS core; for provenance."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    in_use = [target for target in __cpu_dispatch__ if __cpu_features__.get(target)]
    return {"numpy_dispatch_in_use": in_use, "openblas_core": _openblas_core(),
            "pinned_env": {key: os.environ.get(key) for key in PINNED_ENV}}


def _openblas_core() -> str | None:
    """The core type numpy's bundled OpenBLAS chose (scipy-openblas exports its getter)."""
    import ctypes
    from pathlib import Path

    import numpy as np

    libs = sorted((Path(np.__file__).parent.parent / "numpy.libs").glob("libscipy_openblas*.so"))
    for lib_path in libs:
        lib = ctypes.CDLL(str(lib_path))
        for name in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename"):
            getter = getattr(lib, name, None)
            if getter is not None:
                getter.restype = ctypes.c_char_p
                return getter().decode()
    return None


def shell_exports(environ: MutableMapping[str, str] | None = None) -> str:
    """``export NAME=value`` lines for a shell, keeping values already set in ``environ``
    (default: this process's environment, which is not changed)."""
    in_force = pin(dict(os.environ if environ is None else environ))
    return "\n".join(f"export {key}={shlex.quote(value)}" for key, value in in_force.items())


if __name__ == "__main__":
    print(shell_exports())
