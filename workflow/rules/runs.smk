# Control runs (issue 5/6): every run of the sweep (conf/sweep/, cases from conf/case/).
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


# One job of rule run_<drive> makes every run of that drive on one ego trip (and condition): a
# run takes 1-10 s, and as a job of its own paid ~2 s more (iptm.pipeline.workflow.RunBatch).
# Asking for one run's file makes its batch: .venv/bin/snakemake -j2 results/runs/<run_id>/summary.json
RUN_BATCHES = wf.run_batches(RUNS)


_RUN_FILES = ("trajectory.parquet", "summary.json", "config.yaml", "provenance.json")  # provenance:
# package versions, git commit

for _batch in RUN_BATCHES.values():   # one rule per drive (and conditions): each keeps its batch (b=)

    rule:
        """Every closed-loop run of one ego trip in this rule's drive (and condition), one process."""
        name:
            _batch.rule
        input:
            # an MPC run also waits for the compiled NLPs (mpc_compile)
            unpack(lambda wc, b=_batch: wf.batch_inputs(wc, b, RES, RUN_CODE, nlp=NLP_REPORT, sweep=SWEEP)),
        output:
            [f"{RES}/runs/{_batch.run_id_pattern(k)}/{f}" for k in _batch.kinds for f in _RUN_FILES],
        wildcard_constraints:
            trip=wf.TRIP_PATTERN,
            tag=wf.CONDITION_TAG_PATTERN,
        params:
            # run id -> its config (iptm.run.config.run_config): an MPC run also depends on conf/mpc
            # (H_r from the run id), a rule run not; the conditions are the variant of the id's tag
            runs=lambda wc, b=_batch: wf.batch_params(wc, b, CFG),
        log:
            f"{RES}/logs/{_batch.rule}/{_batch.name}.log",
        benchmark:
            f"{RES}/benchmarks/{_batch.rule}/{_batch.name}.tsv"
        resources:
            runtime=30,
            mem_mb=2000,
        script:
            "../scripts/run_case.py"
