"""What every figure and table of the pipeline is: one entry per file-name pattern.

One table serves the figure index (``results/figures/README.md``, rule ``figure_index``) and the
HTML report (``snakemake --report``, workflow/rules/report_html.smk): each entry names the
report's category, the rst caption (``workflow/report/captions/<caption>.rst``: what the file
shows and which paper figure or table it matches), a short title and the one-line description of
the index. A figure or table of ``all`` that no entry matches is an error that names it (the
report would otherwise leave it out silently).

Categories are sorted by name in the report; their numbers give the reading order.
"""
from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass
from pathlib import Path

CLAIMS = "1 Claims and verdicts"
TRAFFIC = "2 Corridor, traffic and forecasts"
ECO = "3 Eco-driving"
RESULTS = "4 Paper results: fuel and engine use"
TRAJ = "5 Paper results: trajectories"
CATALYST = "6 Catalyst model (Table 1)"
PLANT = "7 Plant calibration"
OPTIMUM = "8 Beyond the paper: optimum and A-ECMS"
STATS = "9 Beyond the paper: statistics and conditions"
PROVENANCE = "Provenance"


@dataclass(frozen=True)
class Entry:
    pattern: str            # fnmatch pattern of the file name
    kind: str               # figure | table | page
    category: str
    caption: str            # caption file stem under workflow/report/captions/
    title: str              # short title: the report's label column
    index: str              # one line for figures/README.md (figures) or the table list
    subcategory: str | None = None


ENTRIES: tuple[Entry, ...] = (
    # figures
    Entry("corridor_map.*", "figure", TRAFFIC, "corridor_map", "corridor map",
          "Corridor map from the SUMO network, intersections marked (paper: Plymouth Rd map figure)"),
    Entry("binned_speed_profiles.*", "figure", TRAFFIC, "binned_speed_profiles", "binned speed profiles",
          "Binned CV speed profiles, 10 panels mean +- std + aggregated view (paper: FinalFig_1to10_withAggregated)"),
    Entry("ego_trips_normal.*", "figure", TRAFFIC, "ego_trips_normal", "ego trips vs forecast",
          "Ego trips (normal driving) against their bin's forecast (paper: panel (a) of Figs. Page4/Page5, normal)"),
    Entry("multi_range_preview.*", "figure", TRAFFIC, "multi_range_preview", "multi-range preview",
          "Multi-range preview at one instant: actual vs short- and long-range preview (paper: MH_concept)"),
    Entry("traffic_realism.*", "figure", TRAFFIC, "traffic_realism", "corridor realism",
          "Beyond the paper: corridor realism (v/c per lane group, stops per bin and signal, insertion backlog)"),
    Entry("eco_time_space_fleet.*", "figure", ECO, "eco_time_space_fleet", "eco fleet time-space",
          "Beyond the paper: six eco-tagged vehicles of the base run against their normal-driving selves"),
    Entry("eco_comparison.p*", "figure", ECO, "eco_comparison_figure", "eco vs GLOSA vs normal",
          "Beyond the paper: our eco planner vs SUMO's GLOSA device vs no planning, fleet and egos"),
    Entry("eco_time_space.*", "figure", ECO, "eco_time_space", "eco vs normal time-space",
          "Normal vs eco ego trajectories against the signal phases (paper: panel (a) of the eco trajectory figures)"),
    Entry("fuel_summary.*", "figure", RESULTS, "fuel_summary", "fuel per case",
          "Fuel per case on the basis the claims use, Scenario I (A, B, C) and II (I-IV), per bin "
          "(paper: Results_ND_50_250_5 and Results_50_250_5)"),
    Entry("engine_on_ratio.*", "figure", RESULTS, "engine_on_ratio", "engine-on ratio",
          "Engine-on time ratio per case (paper: Case3_EngineOnTime)"),
    Entry("horizon_comparison.*", "figure", RESULTS, "horizon_comparison", "H_r 5 vs 20 s",
          "Cases III and IV at H_r = 5 and 20 s, the fuel gap |IV - III| the claim R8 reads "
          "(paper: short-range horizon study)"),
    Entry("trajectories_bin*_scenarioI.*", "figure", TRAJ, "trajectories_scenario_I", "Scenario I trajectories",
          "Speed, SOC, T_cl, T_cat, Scenario I cases overlaid (paper: Page4_a_ND_updated / Page5_a_ND_updated)",
          "Scenario I (normal driving)"),
    Entry("trajectories_bin*_scenarioII.*", "figure", TRAJ, "trajectories_scenario_II", "Scenario II trajectories",
          "Speed, SOC, T_cl, T_cat, Scenario II cases overlaid (paper: Page4_a_updated / Page5_a_updated)",
          "Scenario II (eco-driving)"),
    Entry("catalyst_identification_validation.*", "figure", CATALYST, "catalyst_identification_validation",
          "T_cat identification and validation",
          "T_cat model identification and validation on SIMULATED stand-in drives "
          "(paper: T_cat validation figure, Table 1)"),
    Entry("plant_calibration.*", "figure", PLANT, "plant_calibration", "plant vs public data",
          "Beyond the paper: plant + baseline on EPA FTP-75/HWFET and a -7 C warm-up against public data"),
    Entry("cycle_*_baseline_trajectory.*", "figure", PLANT, "cycle_baseline_trajectory", "baseline on a standard cycle",
          "Beyond the paper: rule-based baseline on a standard cycle (foundation check)"),
    Entry("optimum_gap.*", "figure", OPTIMUM, "optimum_gap", "gap to the DP optimum",
          "Beyond the paper: every run's fuel above the DP optimum of its trip, raw and SOC-corrected"),
    Entry("optimum_mpc_vs_dp.*", "figure", OPTIMUM, "optimum_mpc_vs_dp", "MPC vs DP along the trip",
          "Beyond the paper: cumulative fuel of the exact-preview MPC minus the DP's, along each trip"),
    Entry("stats_savings.*", "figure", STATS, "stats_savings", "savings with CIs",
          "Beyond the paper: each saving's mean and 95 % CI per bin and overall over several egos per bin, "
          "beside the paper's two-vehicle values"),
    Entry("conditions_savings.*", "figure", STATS, "conditions_savings", "savings vs ambient",
          "Beyond the paper: savings vs ambient temperature, warm and cold start"),
    # tables (rendered as HTML pages by the report_pages rule; the CSV beside it in tables/)
    Entry("claims.csv", "table", CLAIMS, "claims", "claims", "Every claim of the paper: ours, the band, the verdict"),
    Entry("verdicts.csv", "table", CLAIMS, "verdicts", "check verdicts",
          "The tolerance check: paper bands (known misses named) and the regression against our reference"),
    Entry("summary.csv", "table", RESULTS, "summary", "run summary", "One row per closed-loop run"),
    Entry("traffic_lane_groups.csv", "table", TRAFFIC, "traffic_lane_groups", "lane groups",
          "v/c, HCM delay and LOS, SUMO queues per lane group"),
    Entry("traffic_ego_signals.csv", "table", TRAFFIC, "traffic_ego_signals", "ego stops per signal",
          "Each ego's stops and delay per signal"),
    Entry("traffic_bins_signals.csv", "table", TRAFFIC, "traffic_bins_signals", "stops per bin and signal",
          "Stops per bin and signal over the bins' vehicles"),
    Entry("traffic_remark3.csv", "table", TRAFFIC, "traffic_remark3", "Remark 3 check",
          "The paper's Remark 3 (vehicles of a bin share their stops) on our corridor"),
    Entry("egos.csv", "table", TRAFFIC, "egos", "ego vehicles", "Every ego placed within its bin"),
    Entry("eco_comparison.csv", "table", ECO, "eco_comparison", "eco vs GLOSA vs normal",
          "The eco-tagged vehicles driving normally, with GLOSA and with our plans"),
    Entry("eco_queue_error.csv", "table", ECO, "eco_queue_error", "queue estimator error",
          "Queue estimator against SUMO's queue output"),
    Entry("eco_following.csv", "table", ECO, "eco_following", "eco following",
          "Eco vehicles behind their leaders: held below command, plan error, smoothness"),
    Entry("eco_leader_error.csv", "table", ECO, "eco_leader_error", "leader model error",
          "The eco planner's leader prediction against the recorded leaders at 5, 10 and 20 s"),
    Entry("eco_following_egos.csv", "table", ECO, "eco_following_egos", "eco egos' following",
          "The ego counterfactuals' following and the MPC's eco short-range preview error"),
    Entry("catalyst_validation.csv", "table", CATALYST, "catalyst_validation", "Table 1",
          "Table 1 in the paper's layout on the stand-in drives"),
    Entry("plant_calibration.csv", "table", PLANT, "plant_calibration_table", "calibration table",
          "Ours vs public data, with sources"),
    Entry("optimum_gap.csv", "table", OPTIMUM, "optimum_gap_table", "gap table",
          "Every run's raw and SOC-corrected fuel relative to the DP of its trip"),
    Entry("optimum_convergence.csv", "table", OPTIMUM, "optimum_convergence", "DP convergence",
          "The DP's default grid against its refinement on every trip: value, policy, CPU, memory"),
    Entry("optimum_mpc_loss.csv", "table", OPTIMUM, "optimum_mpc_loss", "MPC loss windows",
          "The 30 s windows where the exact-preview MPC loses most against the DP"),
    Entry("stats_savings.csv", "table", STATS, "stats_savings_table", "savings statistics",
          "n, mean, std and CI of each saving per bin and overall"),
    Entry("stats_trip_savings.csv", "table", STATS, "stats_trip_savings", "per-ego savings",
          "Each saving on each ego's own trip"),
    Entry("conditions_savings.csv", "table", STATS, "conditions_savings_table", "savings per condition",
          "Mean saving per condition and bin"),
    Entry("provenance.html", "page", PROVENANCE, "provenance", "provenance",
          "Commit, package versions and config of the runs"),
)


class ContentsError(KeyError):
    """A figure or table with no entry (or an entry without a caption file)."""

    def __str__(self) -> str:  # KeyError would print the message quoted
        return str(self.args[0])


def entry(name: str) -> Entry:
    """The entry of a file name (its first matching pattern)."""
    for e in ENTRIES:
        if fnmatch.fnmatch(name, e.pattern):
            return e
    raise ContentsError(f"{name!r} has no entry in iptm.report.contents.ENTRIES; allowed: a file name "
                        "matching one of " + ", ".join(e.pattern for e in ENTRIES)
                        + " (add an entry and its caption to report a new figure or table)")


def labels(path: str | Path) -> dict[str, str]:
    """The report's label columns of a file: its title, and bin for a per-bin figure."""
    name = Path(path).name
    e = entry(name)
    out = {"title": e.title}
    m = re.search(r"bin(\d+)", name)
    if e.kind == "figure" and m:
        out["bin"] = m.group(1)
    return out


def caption_file(e: Entry, captions_dir: str | Path) -> Path:
    p = Path(captions_dir) / f"{e.caption}.rst"
    if not p.is_file():
        raise ContentsError(f"caption {str(p)!r} of {e.pattern!r} does not exist")
    return p
