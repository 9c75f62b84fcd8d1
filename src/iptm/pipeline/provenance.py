"""What made a result: versions of the key packages, Python, the numpy kernels in use
(iptm.cpu_kernels), and the git commit of the checkout.

Written beside each run (``runs/<run_id>/provenance.json``) so a result folder says which code and
libraries produced it. The commit comes from ``git rev-parse`` in the working directory (the
workflow folder); outside a git checkout it is recorded as unknown, with the reason.
"""
from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

from iptm.cpu_kernels import kernels_in_use

KEY_PACKAGES = ("iptm", "numpy", "scipy", "pandas", "pyarrow", "casadi", "hydra-core", "omegaconf",
                "pydantic", "snakemake", "eclipse-sumo", "libsumo", "sumolib", "matplotlib")


def package_versions(names: tuple[str, ...] = KEY_PACKAGES) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for n in names:
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            out[n] = None
    return out


def git_state(folder: str | Path = ".") -> dict[str, Any]:
    """``{"commit": sha, "dirty": bool}`` or ``{"commit": None, "reason": ...}``."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True,
                              check=True, timeout=30).stdout.strip()
    try:
        sha = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError) as err:
        return {"commit": None, "reason": f"not a git checkout or git unavailable: {type(err).__name__}"}
    return {"commit": sha, "dirty": dirty}


def cpu_model() -> str:
    """The CPU's model name (Linux: /proc/cpuinfo; elsewhere the architecture)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.machine()


def provenance(folder: str | Path = ".") -> dict[str, Any]:
    return {"python": sys.version.split()[0], "platform": platform.platform(),
            "cpu": cpu_model(), "kernels": kernels_in_use(),
            "packages": package_versions(), "git": git_state(folder)}
