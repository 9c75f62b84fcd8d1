"""The traffic figures are written as PNG and PDF from the stage's data."""
import numpy as np
import pandas as pd


def test_figures_written(built, tmp_path):
    from iptm.report.traffic_figures import (binned_profiles_figure, corridor_map_figure,
                                             ego_trips_figure)

    d, signals = built
    t = np.arange(0, 300.0)
    prof = pd.concat([pd.DataFrame({"bin": b, "t_rel_s": t, "v_mean_mps": 12 + np.sin(t / 30 + b),
                                    "v_std_mps": 1.0, "n": 20}) for b in range(1, 11)])
    out = binned_profiles_figure(prof, tmp_path / "profiles", signals=signals, min_n=10)
    out += corridor_map_figure(d / "network" / "corridor.net.xml", signals, tmp_path / "map")
    trip = pd.DataFrame({"t_s": t, "pos_m": 12 * t, "v_mps": 12.0})
    fc = prof[prof["bin"] == 7][["t_rel_s", "v_mean_mps", "v_std_mps", "n"]]
    out += ego_trips_figure([(7, trip, fc)], tmp_path / "egos")
    assert sorted(p.name for p in out) == sorted(f"{n}.{e}" for n in ("profiles", "map", "egos")
                                                 for e in ("png", "pdf"))
    for p in out:
        head = p.read_bytes()[:8]
        assert head.startswith(b"\x89PNG") if p.suffix == ".png" else head.startswith(b"%PDF")
