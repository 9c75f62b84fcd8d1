# Statistics over several egos per bin (SPEC 10.2, conf/sweep/bins_all.yaml) and savings per
# condition (SPEC 10.3, conf/sweep/conditions.yaml). Library: iptm.pipeline.stats,
# iptm.report.stats_figures. Needs report.smk (summary_table) included before.

STATS_ON = len(EGO_LABELS) > len(EGO_BINS)          # several egos per bin
CONDITIONS_ON = bool(CFG["sweep"].get("conditions"))
STATS_OUT = {"trips": f"{RES}/tables/stats_trip_savings.csv",
             "stats": f"{RES}/tables/stats_savings.csv",
             "png": f"{RES}/figures/stats_savings.png", "pdf": f"{RES}/figures/stats_savings.pdf"}
COND_OUT = {"table": f"{RES}/tables/conditions_savings.csv",
            "png": f"{RES}/figures/conditions_savings.png", "pdf": f"{RES}/figures/conditions_savings.pdf"}


rule stats_savings:
    """Per-ego savings; their mean and CI per bin and overall beside the paper's values; figure."""
    input:
        summary=rules.summary_table.output.csv,
        tolerances=TOLERANCES,  # the fuel basis of a pair (scoring), as the claims compare
        code=script_code("../scripts/stats_savings.py"),
    output:
        **STATS_OUT,
    params:
        cfg=slices("case", "sweep", "ego", "conditions", "stats"),
    log:
        f"{RES}/logs/stats_savings.log",
    benchmark:
        f"{RES}/benchmarks/stats_savings.tsv"
    resources:
        runtime=2,
        mem_mb=1000,
    script:
        "../scripts/stats_savings.py"


rule conditions_savings:
    """Savings per condition (ambient, warm / cold start) and bin; figure of savings vs ambient."""
    input:
        summary=rules.summary_table.output.csv,
        tolerances=TOLERANCES,
        code=script_code("../scripts/conditions_savings.py"),
    output:
        **COND_OUT,
    params:
        cfg=slices("case", "sweep", "ego", "conditions", "stats"),
    log:
        f"{RES}/logs/conditions_savings.log",
    benchmark:
        f"{RES}/benchmarks/conditions_savings.tsv"
    resources:
        runtime=2,
        mem_mb=1000,
    script:
        "../scripts/conditions_savings.py"


STATS_TARGETS = ([*STATS_OUT.values()] if STATS_ON else []) + ([*COND_OUT.values()] if CONDITIONS_ON else [])
