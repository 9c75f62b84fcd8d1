"""Rule eco_figures: time-space diagrams with the signal phases: normal vs eco ego trips, and six
eco-tagged vehicles of the base run against their normal-driving selves."""
import json
from pathlib import Path

from iptm.eco.stage import fleet_figure_vehicles
from iptm.io import read_parquet
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.eco_figures import write_fleet_time_space, write_time_space

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_figures.py [--help]
    snakemake = mock_snakemake("eco_figures")

sm = snakemake
setup_logging(sm)
signals = json.loads(Path(sm.input.signals).read_text())
egos = []
for i, b in enumerate(sm.params.bins):
    e = json.loads(Path(sm.input.ego[i]).read_text())
    egos.append({"bin": b, "veh_id": e["veh_id"], "depart_s": e["depart_s"],
                 "normal": read_parquet(sm.input.trip_normal[i], ["t_s", "pos_m", "v_mps"]),
                 "eco": read_parquet(sm.input.trip_eco[i], ["t_s", "pos_m", "v_mps"])})
write_time_space(signals, egos, sm.output.png, sm.output.pdf)
vehicles = fleet_figure_vehicles(sm.input.following, sm.input.traj_eco, sm.input.traj_normal, int(sm.params.n_fleet))
write_fleet_time_space(signals, vehicles, sm.output.fleet_png, sm.output.fleet_pdf)
