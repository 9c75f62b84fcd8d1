# Realism of the corridor and plan following of the eco vehicles (issue 11). Needs the traffic and
# eco rules to be included before this file.


rule traffic_realism:
    """Per signal and lane group v/c, HCM delay / LOS, SUMO queues (mean, p95); ego-direction delay,
    stops per signal and bin; paper Remark 3 check at signal 1; insertion backlog."""
    input:
        trajectories=rules.traffic_simulate.output.trajectories,
        summary=rules.traffic_simulate.output.summary,
        signals=rules.traffic_network.output.signals,
        network=rules.traffic_network.output.network,
        arrivals=rules.traffic_bins.output.arrivals,
        queue_xml=rules.traffic_simulate.output.queue_xml,
        code=script_code("../scripts/traffic_realism.py"),
    output:
        lane_groups=f"{RES}/tables/traffic_lane_groups.csv",
        ego_signals=f"{RES}/tables/traffic_ego_signals.csv",
        bins=f"{RES}/tables/traffic_bins_signals.csv",
        remark3=f"{RES}/tables/traffic_remark3.csv",
        json=f"{RES}/traffic/realism.json",
        png=f"{RES}/figures/traffic_realism.png",
        pdf=f"{RES}/figures/traffic_realism.pdf",
    params:
        traffic=CFG["traffic"],
        eco=CFG["eco"],
    log:
        f"{RES}/logs/traffic_realism.log",
    benchmark:
        f"{RES}/benchmarks/traffic_realism.tsv"
    resources:
        runtime=10,
        mem_mb=3000,
    script:
        "../scripts/traffic_realism.py"


rule eco_following:
    """Per eco vehicle and for the fleet: off-plan shares (both directions), plan error 5 / 10 /
    20 s ahead, travel time, stops, traction, slow time, cut-ins against its normal-driving self;
    the egos (with the MPC's eco-preview error); the leader predictor's error."""
    input:
        observations=rules.traffic_simulate.output.observations,
        leader=rules.traffic_simulate.output.leader,
        obs_normal=f"{RES}/eco/compare/normal/observations.parquet",
        traj_eco=rules.traffic_simulate.output.trajectories,
        traj_normal=f"{RES}/eco/compare/normal/trajectories.parquet",
        signals=rules.traffic_network.output.signals,
        ego=[f"{RES}/ego/{t}/ego.json" for t in ECO_REP],
        ego_summary=[f"{RES}/eco/ego/{t}/summary.json" for t in ECO_REP],
        plans=[f"{RES}/ego/{t}/eco_plans.parquet" for t in ECO_REP],
        trip_eco=[f"{RES}/ego/{t}/trip_eco.parquet" for t in ECO_REP],
        trip_normal=[f"{RES}/ego/{t}/trip_normal.parquet" for t in ECO_REP],
        code=script_code("../scripts/eco_following.py"),
    output:
        csv=f"{RES}/tables/eco_following.csv",
        ego_csv=f"{RES}/tables/eco_following_egos.csv",
        leader_csv=f"{RES}/tables/eco_leader_error.csv",
    params:
        traffic=CFG["traffic"],
        eco=CFG["eco"],
        vehicle=CFG["vehicle"],
        bins=ECO_BINS,
    log:
        f"{RES}/logs/eco_following.log",
    benchmark:
        f"{RES}/benchmarks/eco_following.tsv"
    resources:
        runtime=5,
        mem_mb=2000,
    script:
        "../scripts/eco_following.py"
