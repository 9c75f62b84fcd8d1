"""iptm-catalyst-id says what looks wrong: time not in seconds, T_cat in kelvin, an empty CSV, a
text cell (issue 13)."""
from __future__ import annotations

import numpy as np
import pytest

from iptm.catalyst_id.cli import main

from catalyst_synth import eq6_drive


def _run(capsys, *files, tmp_path):
    rc = main(["identify", *map(str, files), "--out", str(tmp_path / "params.yaml")])
    return rc, capsys.readouterr().err


@pytest.fixture()
def drives(vehicle):
    return [eq6_drive(vehicle, 900, 21, -7.0, -7.0), eq6_drive(vehicle, 900, 22, 5.0, 380.0)]


def test_good_drives_pass_the_checks(drives, tmp_path, capsys):
    files = []
    for i, d in enumerate(drives):
        d.to_csv(tmp_path / f"d{i}.csv", index=False)
        files.append(tmp_path / f"d{i}.csv")
    rc, err = _run(capsys, *files, tmp_path=tmp_path)
    assert rc == 0, err


def test_time_in_kiloseconds_is_refused(drives, tmp_path, capsys):
    d = drives[0].copy()
    d["t_s"] = d["t_s"] / 1000.0
    d.to_csv(tmp_path / "ks.csv", index=False)
    drives[1].to_csv(tmp_path / "ok.csv", index=False)
    rc, err = _run(capsys, tmp_path / "ks.csv", tmp_path / "ok.csv", tmp_path=tmp_path)
    assert rc == 2 and "ks.csv" in err and "median sampling step 0.001 s" in err and "kiloseconds" in err
    assert not (tmp_path / "params.yaml").exists()


def test_ambient_in_kelvin_is_refused(drives, tmp_path, capsys):
    d = drives[0].copy()
    d["t_amb_c"] += 273.15
    d.to_parquet(tmp_path / "k.parquet")
    drives[1].to_parquet(tmp_path / "ok.parquet")
    rc, err = _run(capsys, tmp_path / "k.parquet", tmp_path / "ok.parquet", tmp_path=tmp_path)
    assert rc == 2 and "'t_amb_c' spans 266.1..266.1 C" in err and "kelvin" in err


def test_catalyst_in_kelvin_is_refused_or_warned(drives, vehicle, tmp_path, capsys, caplog):
    """A hot drive's T_cat in kelvin leaves the plausible range: refused. Cold drives' T_cat in
    kelvin stays inside it, and Eq. 6 fits it (a8 absorbs the offset): the tool warns that no
    drive ever cools to ambient, the sign of kelvin."""
    d = drives[0].copy()  # reaches 957 C
    d["t_cat_c"] += 273.15
    d.to_csv(tmp_path / "hotK.csv", index=False)
    drives[1].to_csv(tmp_path / "ok.csv", index=False)
    rc, err = _run(capsys, tmp_path / "hotK.csv", tmp_path / "ok.csv", tmp_path=tmp_path)
    assert rc == 2 and "'t_cat_c' spans 266.1..1230.7 C" in err and "kelvin" in err
    files = []
    for i, (seed, t_amb, t0) in enumerate([(23, -7.0, -7.0), (24, 0.0, 100.0)]):
        k = eq6_drive(vehicle, 900, seed, t_amb, t0)
        k["t_cat_c"] += 273.15
        k.to_csv(tmp_path / f"k{i}.csv", index=False)
        files.append(tmp_path / f"k{i}.csv")
    with caplog.at_level("WARNING"):
        rc, err = _run(capsys, *files, tmp_path=tmp_path)
    assert rc == 0 and "is T_cat in kelvin?" in caplog.text


def test_bad_fit_is_refused(drives, tmp_path, capsys):
    """A T_cat log that is not this drive's (samples shuffled): no Eq. 6 fits, nothing is written."""
    files = []
    for i, d in enumerate(drives):
        d = d.copy()
        d["t_cat_c"] = d["t_cat_c"].sample(frac=1.0, random_state=i).to_numpy()
        d.to_csv(tmp_path / f"s{i}.csv", index=False)
        files.append(tmp_path / f"s{i}.csv")
    rc, err = _run(capsys, *files, tmp_path=tmp_path)
    assert rc == 2 and "fit rejected: rms simulation error" in err and "max_fit_rms_c = 30.0 C" in err
    assert not (tmp_path / "params.yaml").exists()


def test_empty_csv_names_the_file(tmp_path, capsys, drives):
    (tmp_path / "empty.csv").write_text("")
    drives[1].to_csv(tmp_path / "ok.csv", index=False)
    rc, err = _run(capsys, tmp_path / "empty.csv", tmp_path / "ok.csv", tmp_path=tmp_path)
    assert rc == 2 and f"cannot read CSV '{tmp_path / 'empty.csv'}'" in err


def test_text_cell_names_row_and_value(drives, tmp_path, capsys):
    d = drives[0].copy().astype({"tau_nm": object})
    d.loc[17, "tau_nm"] = "n/a?"
    d.to_csv(tmp_path / "txt.csv", index=False)
    drives[1].to_csv(tmp_path / "ok.csv", index=False)
    rc, err = _run(capsys, tmp_path / "txt.csv", tmp_path / "ok.csv", tmp_path=tmp_path)
    assert rc == 2 and "txt.csv" in err and "'tau_nm' is not numeric: row 17 holds 'n/a?'" in err


def _one_bad(capsys, tmp_path, drives, col, transform, cmd="identify"):
    """Write drive 0 with ``col`` transformed (drive 1 untouched) and run the tool on both."""
    d = drives[0].copy()
    d[col] = transform(d[col])
    d.to_csv(tmp_path / "bad.csv", index=False)
    drives[1].to_csv(tmp_path / "ok.csv", index=False)
    if cmd == "identify":
        return _run(capsys, tmp_path / "bad.csv", tmp_path / "ok.csv", tmp_path=tmp_path)
    good = main(["identify", str(tmp_path / "ok.csv"), str(tmp_path / "ok.csv"),
                 "--out", str(tmp_path / "params.yaml")])
    assert good == 0, capsys.readouterr().err
    capsys.readouterr()
    rc = main(["validate", str(tmp_path / "bad.csv"), "--params", str(tmp_path / "params.yaml"),
               "--table", str(tmp_path / "table.csv")])
    return rc, capsys.readouterr().err


RPM_PER_RADPS = 60.0 / (2.0 * np.pi)  # 9.549: 1 rad/s = 60 / (2 pi) rpm


@pytest.mark.parametrize("cmd", ["identify", "validate"])
def test_engine_speed_in_rpm_is_refused_with_one_error(drives, tmp_path, capsys, cmd):
    """omega_radps logged in rpm (the synthetic engine runs 105-450 rad/s, 1000-4300 rpm): beyond
    the engine's 5200 rpm = 544.5 rad/s limit. One error line names the column, the values in the
    file, the allowed range and its config key, and the conversion; nothing is written."""
    top_rpm = float(drives[0]["omega_radps"].max()) * RPM_PER_RADPS
    assert 4000.0 < top_rpm < 4400.0  # the values the issue saw: "to about 4000"
    rc, err = _one_bad(capsys, tmp_path, drives, "omega_radps", lambda s: s * RPM_PER_RADPS, cmd)
    assert rc == 2
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert f"'omega_radps' spans 0.0..{top_rpm:.1f} rad/s" in err and "allowed 0..545 rad/s" in err
    assert "catalyst_id.fit.checks.omega_max_radps" in err and "rpm?" in err and "bad.csv" in err
    assert not (tmp_path / "table.csv").exists()
    if cmd == "identify":
        assert not (tmp_path / "params.yaml").exists()


def test_engine_speed_in_rev_per_s_is_refused(drives, tmp_path, capsys):
    """omega in rev/s (Hz): 105-450 rad/s become 17-72 rev/s, all below the engine's 545 rad/s,
    but the engine would idle at a sixth of its 105 rad/s idle: the median while on says so."""
    rc, err = _one_bad(capsys, tmp_path, drives, "omega_radps", lambda s: s / (2.0 * np.pi))
    on = drives[0]["engine_on"] > 0.5
    med = float(np.median(drives[0]["omega_radps"][on] / (2.0 * np.pi)))
    assert rc == 2 and f"median of {med:.1f} rad/s while engine_on = 1" in err and "rev/s (Hz)?" in err


def test_speed_in_kmh_is_refused(drives, tmp_path, capsys):
    lo, top = (float(x) * 3.6 for x in (drives[0]["v_mps"].min(), drives[0]["v_mps"].max()))
    assert top > 100.0  # the synthetic drive reaches 30 m/s = 108 km/h
    rc, err = _one_bad(capsys, tmp_path, drives, "v_mps", lambda s: s * 3.6)
    assert rc == 2 and f"'v_mps' spans {lo:.1f}..{top:.1f} m/s" in err and "allowed 0..50 m/s" in err
    assert "km/h?" in err


def test_wheel_torque_is_refused(drives, tmp_path, capsys):
    """Torque at the wheels (x ~4 through the Prius's 3.27 final drive and the split): beyond the
    engine's 142 N m peak (+10 %)."""
    rc, err = _one_bad(capsys, tmp_path, drives, "tau_nm", lambda s: s * 4.0)
    assert rc == 2 and "'tau_nm' spans" in err and "allowed -50..160 N m" in err


def test_limits_in_config_order_and_units(cat_cfg):
    """The engine speed limit is 5200 rpm in rad/s, the idle floor half of 1000 rpm."""
    c = cat_cfg.fit.checks
    assert c.omega_max_radps == pytest.approx(5200 / RPM_PER_RADPS, abs=0.6)
    assert c.omega_on_median_min_radps == pytest.approx(500 / RPM_PER_RADPS, abs=0.4)
