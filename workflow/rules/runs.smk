# Control runs (issue 5/6): one job per run of the sweep (conf/sweep/, cases from conf/case/).
# run_id: <trip>-<normal|eco>-rule[-<tag>] or <trip>-<normal|eco>-mpc-<exact|estimated>-hr<H_r>[-<tag>]
# (a plug-in controller of sweep.controllers, conf/controller/, likewise by its entry's name);
# trip bin<b> or bin<b>_q<pct> (several egos per bin), tag a condition of a conditions sweep.
from iptm.run.config import conditions_for

RUNS = expand_runs(SWEEP)
RUN_IDS = [r.run_id for r in RUNS]


RUN_CODE = script_code("../scripts/run_case.py")
# the NLP structures of the sweep's MPC runs: one ladder per (H_r, conditions, preview), whatever the trip
MPC_VARIANTS = sorted({(r.h_r, r.tag or "", r.preview) for r in RUNS if r.controller == "mpc"})
NLP_REPORT = f"{RES}/mpc/nlp_compile.json"


rule mpc_compile:
    """Compile the MPC's NLP structures of the sweep that the cache lacks (iptm.control.nlp_compile):
    needs no trip, so it runs beside the traffic simulation; a second run compiles nothing."""
    input:
        code=script_code("../scripts/mpc_compile.py"),
    output:
        report=NLP_REPORT,
    params:
        cfg=slices("vehicle", "constraints", "plant", "baseline", "mpc"),
        variants=[(h, conditions_for(CFG, t or None), pv) for h, t, pv in MPC_VARIANTS],
    priority: 50  # first among the ready jobs: it needs no trip, so it runs beside the traffic simulation
    log:
        f"{RES}/logs/mpc_compile.log",
    benchmark:
        f"{RES}/benchmarks/mpc_compile.tsv"
    resources:
        runtime=30,
        mem_mb=2000,
    script:
        "../scripts/mpc_compile.py"


rule run:
    """One closed-loop run of a controller on an ego trip."""
    input:
        # an MPC run also waits for the compiled NLPs (mpc_compile)
        unpack(lambda wc: wf.run_inputs(wc, RES, RUN_CODE, nlp=NLP_REPORT, sweep=SWEEP)),
    output:
        trajectory=f"{RES}/runs/{{run_id}}/trajectory.parquet",
        summary=f"{RES}/runs/{{run_id}}/summary.json",
        config=f"{RES}/runs/{{run_id}}/config.yaml",
        provenance=f"{RES}/runs/{{run_id}}/provenance.json",  # package versions, git commit
    wildcard_constraints:
        run_id=wf.run_rule_pattern(SWEEP),   # rule, mpc and the plug-ins of sweep.controllers
    params:
        cfg=lambda wc: wf.run_params(wc, CFG),  # iptm.run.config.run_config: an MPC run also depends on
        # conf/mpc (H_r from the run id), a rule run not; the conditions are the variant of the id's tag
    log:
        f"{RES}/logs/runs/{{run_id}}.log",
    benchmark:
        f"{RES}/benchmarks/runs/{{run_id}}.tsv"
    resources:
        runtime=20,
        mem_mb=2000,
    script:
        "../scripts/run_case.py"
