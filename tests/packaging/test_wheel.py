"""A plain (non-editable) install works without the source tree: conf/ is package data, so
load_config and iptm-catalyst-id run from anywhere (issue 13)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src_tree"  # build from a copy: setuptools leaves build/ and egg-info behind
    src.mkdir()
    for part in ("pyproject.toml", "README.md", "src", "conf"):
        (shutil.copytree if (REPO / part).is_dir() else shutil.copy2)(
            REPO / part, src / part, **({"symlinks": True, "ignore": shutil.ignore_patterns(
                "__pycache__", "*.egg-info")} if (REPO / part).is_dir() else {}))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(tmp / "dist"), str(src)],
                   check=True, capture_output=True, text=True)
    (wheel,) = (tmp / "dist").glob("iptm-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "iptm/conf/config.yaml" in names and "iptm/conf/vehicle/prius_2016.yaml" in names
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(tmp / "site"),
                    str(wheel)], check=True, capture_output=True, text=True)
    return tmp


def _env(site: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(site)}  # before the editable install of the checkout


def test_load_config_from_the_installed_package(installed, tmp_path):
    code = ("import iptm, iptm.config as c; cfg = c.load_config(['vehicle.mass_kg=1600']); "
            "print(iptm.__file__); print(c.CONF_DIR); print(cfg['vehicle']['mass_kg'])")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=_env(installed / "site"),
                         capture_output=True, text=True, check=True).stdout.split()
    site = str(installed / "site")
    assert out[0].startswith(site) and out[1].startswith(site) and float(out[2]) == 1600.0


def test_catalyst_tool_from_the_installed_package(installed, tmp_path, vehicle):
    sys.path.insert(0, str(REPO / "tests" / "catalyst_id"))
    from catalyst_synth import eq6_drive

    files = []
    for i, (seed, t_amb, t0) in enumerate([(31, -7.0, -7.0), (32, 5.0, 380.0)]):
        files.append(tmp_path / f"d{i}.csv")
        eq6_drive(vehicle, 600, seed, t_amb, t0).to_csv(files[-1], index=False)
    tool = installed / "site" / "bin" / "iptm-catalyst-id"
    r = subprocess.run([sys.executable, str(tool), "identify", *map(str, files), "--out", str(tmp_path / "p.yaml")],
                       cwd=tmp_path, env=_env(installed / "site"), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "vehicle.catalyst.a1=" in r.stdout and (tmp_path / "p.yaml").is_file()
