# Eco-driving stage (issue 4): green windows from SPaT + CV data, eco-trajectory planning, eco
# vehicles in SUMO, the ego counterfactual, and the comparison with SUMO's GLOSA device.
# Library: iptm.eco (stage.py is what the scripts call). Needs the traffic stage's rules
# (traffic_network, traffic_egos) to be included before this file.

ECO_BINS = list(CFG["ego"]["bins"])
ECO_REP = [REP[b] for b in ECO_BINS]   # per-bin tables and figures: the representative ego
ECO_MODES = ["normal", "glosa", "eco"]
# the `eco` run of the comparison is the traffic stage's base run (rule traffic_simulate)
ECO_RUN = {m: {"trajectories": f"{RES}/eco/compare/{m}/trajectories.parquet",
               "summary": f"{RES}/eco/compare/{m}/summary.json",
               "queue_est": f"{RES}/eco/compare/{m}/queue_est.parquet",
               "queue_xml": f"{RES}/eco/compare/{m}/queue_output.xml",
               "observations": f"{RES}/eco/compare/{m}/observations.parquet"} for m in ECO_MODES}
ECO_RUN["eco"]["trajectories"] = f"{RES}/traffic/trajectories.parquet"
ECO_RUN["eco"]["summary"] = f"{RES}/traffic/sim_summary.json"


rule eco_compare_run:
    """Full corridor run with the 50 eco-tagged vehicles driving normally / with GLOSA (the run
    with our plans is traffic_simulate); the queue estimator logs beside SUMO's --queue-output."""
    input:
        network=rules.traffic_network.output.network,
        signals=rules.traffic_network.output.signals,
        code=script_code("../scripts/eco_compare_run.py"),
    output:
        trajectories=f"{RES}/eco/compare/{{mode}}/trajectories.parquet",
        summary=f"{RES}/eco/compare/{{mode}}/summary.json",
        queue_est=f"{RES}/eco/compare/{{mode}}/queue_est.parquet",
        queue_xml=f"{RES}/eco/compare/{{mode}}/queue_output.xml",  # read by eco_table: not temp()
        observations=f"{RES}/eco/compare/{{mode}}/observations.parquet",
    wildcard_constraints:
        mode="normal|glosa",
    params:
        traffic=CFG["traffic"],
        eco=CFG["eco"],
    priority: 20  # a long job (longest first): started among the first ready, none is left for the end
    log:
        main=f"{RES}/logs/eco_compare_run_{{mode}}.log",
        sumo=f"{RES}/logs/eco_compare_run_{{mode}}_sumo.log",
    benchmark:
        f"{RES}/benchmarks/eco_compare_run_{{mode}}.tsv"
    resources:
        runtime=30,
        mem_mb=3000,
    script:
        "../scripts/eco_compare_run.py"


rule eco_egos:
    """Ego counterfactuals: same seed and departure, the ego drives eco; its trip and its plans.
    One run carries them all: it forks each ego's counterfactual just before that ego departs
    (iptm.eco.experiments.run_egos), so each simulates its own trip, not the run up to it."""
    input:
        network=rules.traffic_network.output.network,
        signals=rules.traffic_network.output.signals,
        ego=expand(f"{RES}/ego/{{t}}/ego.json", t=EGO_LABELS),
        code=script_code("../scripts/eco_egos.py"),
    output:
        trip=expand(f"{RES}/ego/{{t}}/trip_eco.parquet", t=EGO_LABELS),
        plans=expand(f"{RES}/ego/{{t}}/eco_plans.parquet", t=EGO_LABELS),
        summary=expand(f"{RES}/eco/ego/{{t}}/summary.json", t=EGO_LABELS),
        carrier=f"{RES}/eco/ego/carrier.json",
    params:
        traffic=CFG["traffic"],
        eco=CFG["eco"],
    priority: 40  # the critical path: every eco run waits for it, so it starts before any ready run
    log:
        main=f"{RES}/logs/eco_egos.log",
        sumo=f"{RES}/logs/eco_egos_sumo.log",
    benchmark:
        f"{RES}/benchmarks/eco_egos.tsv"
    resources:
        runtime=60,
        mem_mb=3000,
    script:
        "../scripts/eco_egos.py"


rule eco_table:
    """RES/tables/eco_comparison.csv and its figure: no planning / GLOSA / ours for the eco-tagged
    fleet and the egos (travel time, stops, traction, rule-based fuel, cut-ins); queue-estimator
    error table."""
    input:
        trajectories=[ECO_RUN[m]["trajectories"] for m in ECO_MODES],
        summaries=[ECO_RUN[m]["summary"] for m in ECO_MODES],
        queue_est=[ECO_RUN[m]["queue_est"] for m in ECO_MODES],
        queue_xml=[ECO_RUN[m]["queue_xml"] for m in ECO_MODES],
        observations=[ECO_RUN[m]["observations"] for m in ECO_MODES],
        ego=[f"{RES}/ego/{b}/ego.json" for b in ECO_REP],
        ego_summary=[f"{RES}/eco/ego/{b}/summary.json" for b in ECO_REP],
        trip_normal=[f"{RES}/ego/{b}/trip_normal.parquet" for b in ECO_REP],
        trip_eco=[f"{RES}/ego/{b}/trip_eco.parquet" for b in ECO_REP],
        signals=rules.traffic_network.output.signals,
        code=script_code("../scripts/eco_table.py"),
    output:
        csv=f"{RES}/tables/eco_comparison.csv",
        queue_csv=f"{RES}/tables/eco_queue_error.csv",
        json=f"{RES}/eco/comparison.json",
        png=f"{RES}/figures/eco_comparison.png",
        pdf=f"{RES}/figures/eco_comparison.pdf",
    params:
        plant=slices("vehicle", "conditions", "constraints", "plant", "baseline"),
        traffic=CFG["traffic"],
        eco=CFG["eco"],
        modes=ECO_MODES,
        bins=ECO_BINS,
    log:
        f"{RES}/logs/eco_table.log",
    benchmark:
        f"{RES}/benchmarks/eco_table.tsv"
    resources:
        runtime=10,
        mem_mb=3000,
    script:
        "../scripts/eco_table.py"


rule eco_figures:
    """Time-space diagrams with red/green bars per signal: normal vs eco trips of each ego, and of
    six eco-tagged vehicles of the base run against their normal-driving selves."""
    input:
        signals=rules.traffic_network.output.signals,
        ego=[f"{RES}/ego/{b}/ego.json" for b in ECO_REP],
        trip_normal=[f"{RES}/ego/{b}/trip_normal.parquet" for b in ECO_REP],
        trip_eco=[f"{RES}/ego/{b}/trip_eco.parquet" for b in ECO_REP],
        traj_eco=ECO_RUN["eco"]["trajectories"],
        traj_normal=ECO_RUN["normal"]["trajectories"],
        following=f"{RES}/tables/eco_following.csv",
        code=script_code("../scripts/eco_figures.py"),
    output:
        png=f"{RES}/figures/eco_time_space.png",
        pdf=f"{RES}/figures/eco_time_space.pdf",
        fleet_png=f"{RES}/figures/eco_time_space_fleet.png",
        fleet_pdf=f"{RES}/figures/eco_time_space_fleet.pdf",
    params:
        bins=ECO_BINS,
        n_fleet=6,
    log:
        f"{RES}/logs/eco_figures.log",
    benchmark:
        f"{RES}/benchmarks/eco_figures.tsv"
    resources:
        runtime=5,
        mem_mb=2000,
    script:
        "../scripts/eco_figures.py"
