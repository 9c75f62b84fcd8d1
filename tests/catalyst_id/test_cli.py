"""The user-facing tool end to end on small Eq. 6 drives: identify -> params file -> validate."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from iptm.catalyst_id.cli import main
from iptm.catalyst_id.identify import load_params, vector_from_catalyst

from catalyst_synth import eq6_drive


@pytest.fixture()
def drive_files(vehicle, tmp_path):
    paths = []
    for i, (seed, t_amb, t0) in enumerate([(11, -7.0, -7.0), (12, 5.0, 380.0), (13, 0.0, 250.0)]):
        d = eq6_drive(vehicle, 900, seed, t_amb, t0)
        p = tmp_path / f"drive{i}.{'csv' if i == 1 else 'parquet'}"
        d.to_csv(p, index=False) if i == 1 else d.to_parquet(p)
        paths.append(p)
    return paths


def test_identify_then_validate(vehicle, drive_files, tmp_path, capsys):
    params = tmp_path / "params.yaml"
    rc = main(["identify", str(drive_files[0]), str(drive_files[1]), "--out", str(params),
               "--report", str(tmp_path / "fit.json")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "vehicle.catalyst.a1=" in out
    np.testing.assert_allclose(vector_from_catalyst(load_params(params)),
                               vector_from_catalyst(vehicle.catalyst), rtol=1e-2)
    table = tmp_path / "t.csv"
    rc = main(["validate", str(drive_files[2]), "--params", str(params), "--table", str(table),
               "--figure", str(tmp_path / "f.png")])
    assert rc == 0
    t = pd.read_csv(table)
    assert list(t["drive"]) == ["drive2"] and t.loc[0, "mae_c"] < 0.1
    assert t.loc[0, "data"] == "user-logged drives" and np.isnan(t.loc[0, "paper_mae_c"])
    assert (tmp_path / "f.png").stat().st_size > 10000


def test_malformed_drive_exits_with_one_clear_message(drive_files, tmp_path, capsys):
    bad = pd.read_parquet(drive_files[0]).drop(columns="t_amb_c")
    p = tmp_path / "bad.parquet"
    bad.to_parquet(p)
    rc = main(["identify", str(p), "--out", str(tmp_path / "x.yaml")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "missing column(s) ['t_amb_c']" in err and "bad.parquet" in err
    assert not (tmp_path / "x.yaml").exists()


def test_bad_override_is_a_config_error(drive_files, tmp_path, capsys):
    rc = main(["-o", "catalyst_id.fit.method=magic", "identify", str(drive_files[0]),
               "--out", str(tmp_path / "x.yaml")])
    assert rc == 2
    assert "catalyst_id.fit.method" in capsys.readouterr().err
