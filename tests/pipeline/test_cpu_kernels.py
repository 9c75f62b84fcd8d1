"""The kernel pin (iptm.cpu_kernels): a process started with it imports numpy without a
warning (a name outside numpy's dispatch targets is only a warning, and then nothing is pinned)
and runs none of the targets it names, on any x86-64 CPU; a value the user set is kept; on
other architectures nothing is pinned."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from iptm import cpu_kernels

x86_only = pytest.mark.skipif(not cpu_kernels.X86_64, reason="the pin is for x86-64 CPUs only")

PROBE = ("import json; from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__; "
         "print(json.dumps({'dispatch': list(__cpu_dispatch__), "
         "'on': [t for t in __cpu_dispatch__ if __cpu_features__.get(t)]}))")


def _probe(env: dict[str, str]) -> dict[str, list[str]]:
    out = subprocess.run([sys.executable, "-W", "error", "-c", PROBE], env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr   # -W error: numpy's "cannot disable" warning fails here
    return json.loads(out.stdout)


@x86_only
def test_a_pinned_process_runs_none_of_the_named_targets_and_numpy_accepts_every_name():
    env = {k: v for k, v in os.environ.items() if k not in cpu_kernels.PINNED_ENV}
    cpu_kernels.pin(env)
    named = cpu_kernels.PINNED_ENV["NPY_DISABLE_CPU_FEATURES"].split()
    seen = _probe(env)
    assert set(named) <= set(seen["dispatch"])   # every name is one of this numpy's targets
    assert not set(named) & set(seen["on"])
    assert [t for t in seen["dispatch"] if t not in named] == ["X86_V3"]   # what is left: AVX2 + FMA3


@x86_only
def test_a_target_named_by_the_user_is_really_disabled_and_the_users_value_is_kept():
    # the mechanism itself, seen on any x86-64-v3 CPU: disabling X86_V3 turns it off
    env = {k: v for k, v in os.environ.items() if k not in cpu_kernels.PINNED_ENV}
    env["NPY_DISABLE_CPU_FEATURES"] = "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"
    in_force = cpu_kernels.pin(env)
    assert in_force["NPY_DISABLE_CPU_FEATURES"] == "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"
    assert in_force["OPENBLAS_CORETYPE"] == "Haswell"
    assert _probe(env)["on"] == []


@x86_only
def test_shell_exports_are_the_pinned_values_quoted_for_the_shell_and_keep_a_users_value():
    env = {k: v for k, v in os.environ.items() if k not in cpu_kernels.PINNED_ENV}
    show = '\nprintf "%s|%s" "$NPY_DISABLE_CPU_FEATURES" "$OPENBLAS_CORETYPE"'
    out = subprocess.run(["bash", "-c", cpu_kernels.shell_exports(env) + show], env=env,
                         capture_output=True, text=True, timeout=30)
    assert out.stdout == "X86_V4 AVX512_ICL AVX512_SPR|Haswell"
    mine = cpu_kernels.shell_exports({**env, "OPENBLAS_CORETYPE": "Zen"})
    assert "export OPENBLAS_CORETYPE=Zen" in mine and "X86_V4" in mine


@x86_only
def test_importing_iptm_before_numpy_pins_the_kernels_and_after_it_changes_nothing():
    env = {k: v for k, v in os.environ.items() if k not in cpu_kernels.PINNED_ENV}
    probe = ("import os, json; {first}; from numpy._core._multiarray_umath import __cpu_features__ as f; "
             "print(json.dumps([os.environ.get('NPY_DISABLE_CPU_FEATURES'), f.get('X86_V4')]))")
    run = lambda first: json.loads(subprocess.run(  # noqa: E731
        [sys.executable, "-W", "error", "-c", probe.format(first=first)], env=env, capture_output=True,
        text=True, timeout=120, check=True).stdout)
    assert run("import iptm, numpy") == [cpu_kernels.PINNED_ENV["NPY_DISABLE_CPU_FEATURES"], False]
    assert run("import numpy, iptm")[0] is None


def test_elsewhere_nothing_is_pinned(monkeypatch):
    """On aarch64 (Apple silicon, Graviton) the x86 names would only warn: the pin is empty there,
    and pin() leaves the environment as it is."""
    import importlib
    import platform

    monkeypatch.setattr(platform, "machine", lambda: "arm64")
    try:
        arm = importlib.reload(cpu_kernels)
        env = {"PATH": "/bin"}
        assert not arm.X86_64 and arm.PINNED_ENV == {} and arm.pin(env) == {} and env == {"PATH": "/bin"}
        assert arm.shell_exports(env) == ""
    finally:
        monkeypatch.undo()
        importlib.reload(cpu_kernels)
    assert cpu_kernels.X86_64 == (platform.machine().lower() in {"x86_64", "amd64"})
