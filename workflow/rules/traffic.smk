# Traffic stage: SUMO corridor from config -> 4 h CV trajectories -> arrival-phase bins -> egos.
# Files and columns: docs/interfaces.md. Library: iptm.traffic.stage.

EGO_BINS = list(CFG["ego"]["bins"])
EGO_TRIPS = sweep_trips(SWEEP)                # one ego per bin, or one per ego.energy_quantiles
EGO_LABELS = [t.label for t in EGO_TRIPS]    # bin7, or bin7_q10 ... (RES/ego/<label>/)
REP = representative(EGO_TRIPS)              # bin -> the ego drawn in per-bin figures
REP_LABELS = [REP[b] for b in EGO_BINS]


rule traffic_network:
    """Plain-XML corridor + netconvert + fixed-time signal programs + seeded demand."""
    input:
        code=script_code("../scripts/traffic_network.py"),
    output:
        network=directory(f"{RES}/traffic/network"),
        signals=f"{RES}/traffic/signals.json",
    params:
        traffic=CFG["traffic"],
    log:
        f"{RES}/logs/traffic_network.log",
    benchmark:
        f"{RES}/benchmarks/traffic_network.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/traffic_network.py"


rule traffic_simulate:
    """The corridor's base run in libsumo over the whole demand: 1 Hz trajectories of the
    ego-route vehicles, the 50 eco-tagged ones driving their eco plans (SPEC 3, issue 4), with the
    queue estimator logging beside SUMO's --queue-output (this is the eco-driving comparison's
    `eco` run, so it is not simulated twice)."""
    input:
        network=rules.traffic_network.output.network,
        signals=rules.traffic_network.output.signals,
        code=script_code("../scripts/traffic_simulate.py"),
    output:
        trajectories=f"{RES}/traffic/trajectories.parquet",
        summary=f"{RES}/traffic/sim_summary.json",
        queue_est=f"{RES}/eco/compare/eco/queue_est.parquet",
        queue_xml=f"{RES}/eco/compare/eco/queue_output.xml",  # read by eco_table: not temp()
        observations=f"{RES}/eco/compare/eco/observations.parquet",
        leader=f"{RES}/eco/compare/eco/leader_checks.parquet",
    params:
        traffic=CFG["traffic"],
        eco=CFG["eco"],
    priority: 60  # the critical path: every later stage waits for this run, so it starts first
    log:
        main=f"{RES}/logs/traffic_simulate.log",
        sumo=f"{RES}/logs/traffic_simulate_sumo.log",
    benchmark:
        f"{RES}/benchmarks/traffic_simulate.tsv"
    resources:
        runtime=30,
        mem_mb=3000,
    script:
        "../scripts/traffic_simulate.py"


rule traffic_bins:
    """Predicted arrival at intersection 1, phase, bin; per-bin 1 Hz mean/std speed profiles."""
    input:
        trajectories=rules.traffic_simulate.output.trajectories,
        summary=rules.traffic_simulate.output.summary,
        signals=rules.traffic_network.output.signals,
        code=script_code("../scripts/traffic_bins.py"),
    output:
        arrivals=f"{RES}/bins/arrivals.parquet",
        profiles=f"{RES}/bins/profiles.parquet",
        stops=f"{RES}/bins/stops_intersection1.csv",
    params:
        forecast=CFG["forecast"],
    priority: 60  # the critical path, as traffic_simulate
    log:
        f"{RES}/logs/traffic_bins.log",
    benchmark:
        f"{RES}/benchmarks/traffic_bins.tsv"
    resources:
        runtime=10,
        mem_mb=3000,
    script:
        "../scripts/traffic_bins.py"


rule traffic_egos:
    """Egos of each configured bin: ego.json, its normal 1 Hz trip, its bin forecast (ego
    excluded); the ego table (traction energy, stops and their percentiles within the bin)."""
    input:
        trajectories=rules.traffic_simulate.output.trajectories,
        summary=rules.traffic_simulate.output.summary,
        arrivals=rules.traffic_bins.output.arrivals,
        code=script_code("../scripts/traffic_egos.py"),
    output:
        ego=expand(f"{RES}/ego/{{t}}/ego.json", t=EGO_LABELS),
        trip=expand(f"{RES}/ego/{{t}}/trip_normal.parquet", t=EGO_LABELS),
        forecast=expand(f"{RES}/ego/{{t}}/forecast.parquet", t=EGO_LABELS),
        table=f"{RES}/tables/egos.csv",
    params:
        ego=CFG["ego"],
        forecast=CFG["forecast"],
        traffic=CFG["traffic"],
        vehicle=CFG["vehicle"],
        eco=CFG["eco"],
        ego_root=lambda wc, output: str(Path(output.ego[0]).parent.parent),  # RES/ego
    priority: 60  # the critical path, as traffic_simulate
    log:
        f"{RES}/logs/traffic_egos.log",
    benchmark:
        f"{RES}/benchmarks/traffic_egos.tsv"
    resources:
        runtime=10,
        mem_mb=3000,
    script:
        "../scripts/traffic_egos.py"


rule traffic_figures:
    """Binned speed profiles (10 panels + aggregated), corridor map, ego trips over forecasts."""
    input:
        profiles=rules.traffic_bins.output.profiles,
        signals=rules.traffic_network.output.signals,
        network=rules.traffic_network.output.network,
        trip=[f"{RES}/ego/{t}/trip_normal.parquet" for t in REP_LABELS],
        forecast=[f"{RES}/ego/{t}/forecast.parquet" for t in REP_LABELS],
        code=script_code("../scripts/traffic_figures.py"),
    output:
        profiles_png=f"{RES}/figures/binned_speed_profiles.png",
        profiles_pdf=f"{RES}/figures/binned_speed_profiles.pdf",
        map_png=f"{RES}/figures/corridor_map.png",
        map_pdf=f"{RES}/figures/corridor_map.pdf",
        egos_png=f"{RES}/figures/ego_trips_normal.png",
        egos_pdf=f"{RES}/figures/ego_trips_normal.pdf",
    params:
        forecast=CFG["forecast"],
        bins=EGO_BINS,
    log:
        f"{RES}/logs/traffic_figures.log",
    benchmark:
        f"{RES}/benchmarks/traffic_figures.tsv"
    resources:
        runtime=5,
        mem_mb=2000,
    script:
        "../scripts/traffic_figures.py"
