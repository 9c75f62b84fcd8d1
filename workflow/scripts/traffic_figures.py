"""Rule traffic_figures: binned profiles, corridor map, ego trips over their forecasts."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _common import setup_logging  # noqa: E402

from iptm.io import read_parquet  # noqa: E402
from iptm.report.traffic_figures import (binned_profiles_figure, corridor_map_figure,  # noqa: E402
                                         ego_trips_figure)
from iptm.traffic.network import NET_FILE  # noqa: E402

setup_logging(snakemake)  # noqa: F821
inp, out, p = snakemake.input, snakemake.output, snakemake.params  # noqa: F821
signals = json.loads(Path(inp.signals).read_text())
profiles = read_parquet(inp.profiles)
binned_profiles_figure(profiles, Path(out.profiles_png).with_suffix(""), n_bins=p.forecast["n_bins"],
                       signals=signals, min_n=p.forecast["plot_min_n"])
corridor_map_figure(Path(inp.network) / NET_FILE, signals, Path(out.map_png).with_suffix(""))
ego_trips_figure([(b, read_parquet(t), read_parquet(f)) for b, t, f in zip(p.bins, inp.trip, inp.forecast)],
                 Path(out.egos_png).with_suffix(""))
