# Optimum references and the gap to them (issue 12): the DP optimum and the A-ECMS of every ego
# trip of the sweep (normal and eco), the table and figures of every run's gap to the DP; and,
# behind its own target (`snakemake -j1 spread`), the MPC's closed-loop spread over solvers and
# initialisations. Needs runs.smk (RUNS) and the traffic/eco stages included before this file.
# run ids: <trip>-<normal|eco>-dp, <trip>-<normal|eco>-ecms, <mpc run id>-<fatrop|ipopt><warm|cold>

from iptm.run.spec import SOLVERS, run_id, solver_tag

OPT_TRIPS = wf.optimum_trips(SWEEP, RUNS, REP)   # every ego trip, or each bin's representative (sweep.optimum)
GAP_RUN_IDS = [r.run_id for r in RUNS if (r.trip, r.drive) in set(OPT_TRIPS)]
DP_RUN_IDS = [run_id(t, d, "dp") for t, d in OPT_TRIPS]
CONV_TRIPS = wf.convergence_trips(SWEEP, OPT_TRIPS)   # those re-solved on the refined grid (sweep.convergence_bins)
ECMS_RUN_IDS = [run_id(t, d, "ecms") for t, d in OPT_TRIPS]
MPC_RUN_IDS = [r.run_id for r in RUNS if r.controller == "mpc"]
# solver x initialisation; the config's own combination is the ordinary (untagged) run
SPREAD_BASE = solver_tag(CFG["mpc"]["solver"], CFG["mpc"]["warm_start"])
SPREAD_VARIANTS = [t for t in (solver_tag(s, w) for s in sorted(SOLVERS) for w in (True, False)) if t != SPREAD_BASE]
OPT_FIGS = [f"{RES}/figures/{n}.{ext}" for n in ("optimum_gap", "optimum_mpc_vs_dp") for ext in ("png", "pdf")]


rule optimum_run:
    """DP optimum (whole trip known) or A-ECMS of one ego trip, simulated on the plant."""
    input:
        unpack(lambda wc: wf.run_inputs(wc, RES, RUN_CODE)),
    output:
        trajectory=f"{RES}/runs/{{run_id}}/trajectory.parquet",
        summary=f"{RES}/runs/{{run_id}}/summary.json",
        config=f"{RES}/runs/{{run_id}}/config.yaml",
        provenance=f"{RES}/runs/{{run_id}}/provenance.json",  # package versions, git commit
    wildcard_constraints:
        run_id=r"[A-Za-z0-9_.]+-(normal|eco)-(dp|ecms)",
    params:
        runs=lambda wc: {wc.run_id: wf.run_params(wc, CFG)},   # run id -> its config (run_case.py)
    priority: 20  # a DP is the longest run: longest first, so that none is left for the end of a sweep
    log:
        f"{RES}/logs/runs/{{run_id}}.log",
    benchmark:
        f"{RES}/benchmarks/runs/{{run_id}}.tsv"
    resources:
        runtime=20,
        mem_mb=4000,
    script:
        "../scripts/run_case.py"


rule optimum_refine:
    """The DP of one ego trip at the refined grid (dp.check_refine), for the convergence table."""
    input:
        trip=f"{RES}/ego/{{trip}}/trip_{{drive}}.parquet",
        code=script_code("../scripts/optimum_refine.py"),
    output:
        json=f"{RES}/optimum/refine/{{trip}}-{{drive}}.json",
    wildcard_constraints:
        drive="normal|eco",
    params:
        cfg=slices("vehicle", "conditions", "constraints", "plant", "dp"),
    priority: 20  # a long job (longest first): started among the first ready, none is left for the end
    log:
        f"{RES}/logs/optimum_refine/{{trip}}-{{drive}}.log",
    benchmark:
        f"{RES}/benchmarks/optimum_refine/{{trip}}-{{drive}}.tsv"
    resources:
        runtime=30,
        mem_mb=4000,
    script:
        "../scripts/optimum_refine.py"


rule optimum_convergence:
    """The DP's grid convergence on the checked trips (every optimum trip unless
    sweep.convergence_bins): default vs refined grid, V_0 beside the policy's value."""
    input:
        default=[f"{RES}/runs/{run_id(t, d, 'dp')}/summary.json" for t, d in CONV_TRIPS],
        refined=[f"{RES}/optimum/refine/{t}-{d}.json" for t, d in CONV_TRIPS],
        code=script_code("../scripts/optimum_convergence.py"),
    output:
        csv=f"{RES}/tables/optimum_convergence.csv",
    log:
        f"{RES}/logs/optimum_convergence.log",
    benchmark:
        f"{RES}/benchmarks/optimum_convergence.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/optimum_convergence.py"


rule optimum_gap:
    """Every run's fuel (raw and SOC-corrected) relative to the DP optimum of its trip; figures of
    the gaps and of where along the trip the exact-preview MPC loses against the DP."""
    input:
        summaries=expand(f"{RES}/runs/{{run_id}}/summary.json", run_id=GAP_RUN_IDS + DP_RUN_IDS + ECMS_RUN_IDS),
        trajectories=expand(f"{RES}/runs/{{run_id}}/trajectory.parquet",
                            run_id=DP_RUN_IDS + [r for r in MPC_RUN_IDS if "-exact-" in r and r in GAP_RUN_IDS]),
        convergence=rules.optimum_convergence.output.csv,
        code=script_code("../scripts/optimum_gap.py"),
    output:
        csv=f"{RES}/tables/optimum_gap.csv",
        loss=f"{RES}/tables/optimum_mpc_loss.csv",
        figs=OPT_FIGS,
    params:
        cfg=slices("case", "vehicle", "constraints"),
    log:
        f"{RES}/logs/optimum_gap.log",
    benchmark:
        f"{RES}/benchmarks/optimum_gap.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/optimum_gap.py"


rule spread_run:
    """One paper MPC case with another solver / initialisation (tag: fatrop|ipopt + warm|cold)."""
    input:
        unpack(lambda wc: wf.run_inputs(wc, RES, RUN_CODE, nlp=NLP_REPORT)),
    output:
        trajectory=f"{RES}/runs/{{run_id}}/trajectory.parquet",
        summary=f"{RES}/runs/{{run_id}}/summary.json",
        config=f"{RES}/runs/{{run_id}}/config.yaml",
        provenance=f"{RES}/runs/{{run_id}}/provenance.json",  # package versions, git commit
    wildcard_constraints:
        run_id=r"[A-Za-z0-9_.]+-(normal|eco)-mpc-(exact|estimated)-hr\d+-(fatrop|ipopt)(warm|cold)",
    params:
        runs=lambda wc: {wc.run_id: wf.run_params(wc, CFG)},  # the solver and initialisation of the id's tag
    log:
        f"{RES}/logs/runs/{{run_id}}.log",
    benchmark:
        f"{RES}/benchmarks/runs/{{run_id}}.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        "../scripts/run_case.py"


rule spread_table:
    """Closed-loop fuel of every paper MPC case over solvers and initialisations: the spread."""
    input:
        base=expand(f"{RES}/runs/{{run_id}}/summary.json", run_id=MPC_RUN_IDS),
        variants=expand(f"{RES}/runs/{{run_id}}-{{v}}/summary.json", run_id=MPC_RUN_IDS, v=SPREAD_VARIANTS),
        code=script_code("../scripts/optimum_spread.py"),
    output:
        csv=f"{RES}/tables/mpc_spread.csv",
    params:
        base_variant=SPREAD_BASE,
    log:
        f"{RES}/logs/spread_table.log",
    script:
        "../scripts/optimum_spread.py"


rule spread:
    """`snakemake -j1 spread`: the MPC spread table (not part of `all`: ~4 x the MPC runs)."""
    input:
        rules.spread_table.output.csv,
