"""iptm: integrated power and thermal management of connected HEVs (SAE 2020-01-0590 and beyond)."""
import sys as _sys

__version__ = "0.1.0"

if "numpy" not in _sys.modules:
    # the same numpy kernels on every CPU kind (iptm.cpu_kernels), for a process that
    # imports iptm before numpy: a workflow script run on its own, `python -m iptm...`. They are
    # read when numpy loads, so a process that loaded numpy first keeps its own (the Snakefile and
    # tools/test.sh set them in the environment of everything they start)
    from iptm.cpu_kernels import pin as _pin

    _pin()
