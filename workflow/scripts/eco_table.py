"""Rule eco_table: no planning / GLOSA / ours for the eco-tagged fleet and the egos (travel time,
stops, traction, rule-based fuel, cut-ins), its figure, and the queue estimator's error against
SUMO's --queue-output."""
import json
from pathlib import Path

from iptm.eco.comparison import comparison_tables
from iptm.eco.stage import EcoSetup
from iptm.pipeline.script import mock_snakemake, setup_logging
from iptm.report.eco_figures import write_comparison

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_table.py [--help]
    snakemake = mock_snakemake("eco_table")

sm = snakemake
setup_logging(sm)
modes = list(sm.params.modes)
runs = {m: {"trajectories": sm.input.trajectories[i], "summary": sm.input.summaries[i],
            "queue_est": sm.input.queue_est[i], "queue_xml": sm.input.queue_xml[i],
            "observations": sm.input.observations[i]}
        for i, m in enumerate(modes)}
egos = [{"ego_json": sm.input.ego[i], "trip_normal": sm.input.trip_normal[i],
         "trip_eco": sm.input.trip_eco[i], "summary": sm.input.ego_summary[i]}
        for i in range(len(sm.params.bins))]
route_length = float(json.loads(Path(sm.input.signals).read_text())["route_length_m"])
setup = EcoSetup.from_config({"traffic": sm.params.traffic, "eco": sm.params.eco,
                              "vehicle": sm.params.plant["vehicle"]})
table = comparison_tables(setup, sm.params.plant, runs, egos, route_length,
                          sm.output.csv, sm.output.queue_csv, sm.output.json)
write_comparison(table, sm.output.png, sm.output.pdf)
