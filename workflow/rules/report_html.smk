# The HTML report (issue 21): `snakemake --report <file>.html` after `snakemake all` shows every
# figure and table of `all` with its caption (workflow/report/captions/, chosen by the file's entry
# in iptm.report.contents), the claims with their verdicts and the provenance. Included after
# `rule all`, whose inputs it reads: a figure or table added to `all` is reported, or, without an
# entry and caption, stops the workflow with an error naming it.
# PNGs are reported as they are (the PDF beside each is the same figure); each CSV table as an
# HTML page (the report views PNG and HTML, other files only download). Front page:
# workflow/report/workflow.rst (the `report:` directive of the Snakefile).

ALL_FILES = [str(f) for f in rules.all.input]
REPORT_FIGURES = list(dict.fromkeys(f for f in ALL_FILES if f.endswith(".png")))
# the tables of `all`, and three that its rules write beside them: Table 1 (catalyst), the egos of
# the sweep and the MPC-vs-DP loss windows
REPORT_TABLES = sorted({f for f in ALL_FILES if f.endswith(".csv") and f != REPORT_CONTENTS}
                       | {rules.catalyst_validate.output.table, rules.traffic_egos.output.table,
                          rules.optimum_gap.output.loss})
REPORT_PAGES = {t: f"{RES}/report/tables/{Path(t).stem}.html" for t in REPORT_TABLES}
REPORT_PROVENANCE = f"{RES}/report/provenance.html"


rule report_pages:
    """HTML pages of every table of `all` (claims with their check verdicts and known-miss
    analyses), the provenance page, and RES/report/contents.csv listing what the report shows."""
    input:
        figures=[wf.report_item(f, BASE) for f in REPORT_FIGURES],
        tables=REPORT_TABLES,
        tolerances=TOLERANCES,
        provenance=expand(f"{RES}/runs/{{run_id}}/provenance.json", run_id=RUN_IDS + DP_RUN_IDS + ECMS_RUN_IDS),
        code=script_code("../scripts/report_pages.py"),
    output:
        pages=[wf.report_item(p, BASE, name=Path(t).name) for t, p in REPORT_PAGES.items()],
        provenance=wf.report_item(REPORT_PROVENANCE, BASE),
        contents=REPORT_CONTENTS,
    params:
        figures=REPORT_FIGURES,
        tables=REPORT_TABLES,
        settings={"results_dir": RES, "overrides": " ".join(OVERRIDES) or "(none)",
                  "traffic": CFG["traffic"]["name"], "sweep": CFG["sweep"]["name"], "seed": CFG["seed"]},
    log:
        f"{RES}/logs/report_pages.log",
    benchmark:
        f"{RES}/benchmarks/report_pages.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/report_pages.py"


rule readme_results:
    """RES/README_results.md: the README's result blocks from this run's tables
    (`python -m iptm.report.readme write` copies them into README.md; the default config's
    tolerance check compares them)."""
    input:
        claims=rules.claims_table.output.csv,
        gap=rules.optimum_gap.output.csv,
        convergence=rules.optimum_convergence.output.csv,
        calibration=rules.plant_calibration.output.table,
        tolerances=TOLERANCES,
        stats=[STATS_OUT["stats"]] if STATS_ON else [],
        conditions=[COND_OUT["table"]] if CONDITIONS_ON else [],
        code=script_code("../scripts/readme_results.py"),
    output:
        md=README_RESULTS,
    log:
        f"{RES}/logs/readme_results.log",
    benchmark:
        f"{RES}/benchmarks/readme_results.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/readme_results.py"
