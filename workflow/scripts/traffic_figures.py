"""Rule traffic_figures: binned profiles, corridor map, ego trips over their forecasts."""
import json
from pathlib import Path

from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.traffic_figures import (binned_profiles_figure, corridor_map_figure,
                                         ego_trips_figure)
from iptm.traffic.network import NET_FILE

if "snakemake" not in globals():  # run on its own: python workflow/scripts/traffic_figures.py [--help]
    snakemake = mock_snakemake("traffic_figures")

setup_logging(snakemake)
inp, out, p = snakemake.input, snakemake.output, snakemake.params
signals = json.loads(Path(inp.signals).read_text())
profiles = read_parquet(inp.profiles)
binned_profiles_figure(profiles, Path(out.profiles_png).with_suffix(""), n_bins=p.forecast["n_bins"],
                       signals=signals, min_n=p.forecast["plot_min_n"])
corridor_map_figure(Path(inp.network) / NET_FILE, signals, Path(out.map_png).with_suffix(""))
ego_trips_figure([(b, read_parquet(t), read_parquet(f)) for b, t, f in zip(p.bins, inp.trip, inp.forecast)],
                 Path(out.egos_png).with_suffix(""))
