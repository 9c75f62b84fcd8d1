"""Rule eco_following: how the eco vehicles drive their plans and what it costs them (issue 18)."""
import json
from pathlib import Path

from iptm.eco.stage import EcoSetup, following_report
from iptm.pipeline.script import mock_snakemake, setup_logging

if "snakemake" not in globals():  # run on its own: python workflow/scripts/eco_following.py [--help]
    snakemake = mock_snakemake("eco_following")

sm = snakemake
setup_logging(sm)
n = len(sm.params.bins)
egos = [{"ego_json": sm.input.ego[i], "summary": sm.input.ego_summary[i], "plans": sm.input.plans[i],
         "trip_eco": sm.input.trip_eco[i], "trip_normal": sm.input.trip_normal[i]} for i in range(n)]
route_length = float(json.loads(Path(sm.input.signals).read_text())["route_length_m"])
following_report(EcoSetup.from_config(sm.params), sm.input.observations,
                 sm.input.obs_normal, sm.input.leader, sm.input.traj_eco, sm.input.traj_normal,
                 route_length, egos, sm.output.csv, sm.output.ego_csv, sm.output.leader_csv)
