# Tables, claims, tolerance check and the paper's result figures (issue 6).

from iptm.run.sweep import horizons

TOLERANCES = "conf/tolerances.yaml"  # relative to the workflow: a moved checkout reruns nothing
REFERENCE = f"tests/reference/summary_{CFG['traffic']['name']}_{CFG['sweep']['name']}.csv"
SWEEP_BINS = list(CFG["sweep"]["bins"])
SWEEP_HR = horizons(SWEEP)
FIG_HR = SWEEP_HR[0]  # the per-case figures show the sweep's shortest horizon (paper: 5 s)
# per-bin figures draw the bin's representative ego (REP, traffic.smk) at the base conditions
TRAJ_FIGS = [f"{RES}/figures/trajectories_bin{b}_scenario{s}.{ext}"
             for b in SWEEP_BINS for s in ("I", "II") for ext in ("png", "pdf")]
REPORT_CONTENTS = f"{RES}/report/contents.csv"  # written by report_html.smk's rule report_pages
README_RESULTS = f"{RES}/README_results.md"      # the README's result blocks (report_html.smk)
# the default config's check compares README.md's generated blocks with this run's (iptm.report.readme)
README_CHECK = wf.is_default_config(config, OVERRIDES)
PAPER_FIGS = [f"{RES}/figures/{n}.{ext}" for n in ("fuel_summary", "engine_on_ratio", "horizon_comparison")
              for ext in ("png", "pdf")]


rule summary_table:
    input:
        summaries=expand(f"{RES}/runs/{{run_id}}/summary.json", run_id=RUN_IDS),
        code=script_code("../scripts/report_summary.py"),
    output:
        csv=f"{RES}/tables/summary.csv",
    log:
        f"{RES}/logs/summary_table.log",
    benchmark:
        f"{RES}/benchmarks/summary_table.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/report_summary.py"


rule claims_table:
    input:
        summary=rules.summary_table.output.csv,
        catalyst=rules.catalyst_validate.output.table,
        tolerances=TOLERANCES,
        code=script_code("../scripts/report_claims.py"),
    output:
        csv=f"{RES}/tables/claims.csv",
    params:
        cfg=slices("case", "sweep", "ego", "conditions"),
    log:
        f"{RES}/logs/claims_table.log",
    benchmark:
        f"{RES}/benchmarks/claims_table.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/report_claims.py"


rule tolerance_check:
    """Verdicts of the paper bands and of the regression against our committed reference (if one
    exists for this traffic config and sweep). Always written; the `check` target fails on FAIL."""
    input:
        claims=rules.claims_table.output.csv,
        summary=rules.summary_table.output.csv,
        tolerances=TOLERANCES,
        # the reference is an input when it exists (editing it reruns the check); when one
        # appears or disappears the input set changes, which reruns the check as well
        reference=[REFERENCE] if Path(BASE, REFERENCE).is_file() else [],
        readme=["README.md", README_RESULTS] if README_CHECK else [],
        code=script_code("../scripts/report_check.py"),
    output:
        csv=f"{RES}/tables/verdicts.csv",
    log:
        f"{RES}/logs/tolerance_check.log",
    benchmark:
        f"{RES}/benchmarks/tolerance_check.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/report_check.py"


rule check:
    """CI target: fails when the verdicts contain FAIL (unknown paper-band miss or regression)."""
    input:
        verdicts=rules.tolerance_check.output.csv,
    output:
        touch(f"{RES}/tables/check.ok"),
    log:
        f"{RES}/logs/check.log",
    run:
        import pandas as pd

        v = pd.read_csv(input.verdicts)
        bad = v[v.verdict == "FAIL"]
        if len(bad):
            raise ValueError(f"tolerance check failed:\n{bad.to_string(index=False)}")


rule paper_figures:
    input:
        summary=rules.summary_table.output.csv,
        tolerances=TOLERANCES,  # the fuel basis the claims use (scoring)
        code=script_code("../scripts/report_paper_figures.py"),
    output:
        PAPER_FIGS,
    params:
        cfg=slices("case", "sweep", "ego"),
        bins=SWEEP_BINS,
        trips=[REP[b] for b in SWEEP_BINS],
        horizons=SWEEP_HR,
        outdir=lambda wc, output: str(Path(output[0]).parent),
    log:
        f"{RES}/logs/paper_figures.log",
    benchmark:
        f"{RES}/benchmarks/paper_figures.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/report_paper_figures.py"


rule trajectory_figure:
    """Speed, SOC, T_cl, T_cat of one bin and scenario, its cases overlaid (paper Figs. 6-9)."""
    input:
        runs=lambda wc: [f"{RES}/runs/{rid}/trajectory.parquet"
                         for rid in scenario_runs(SWEEP, wc.scen, REP[int(wc.b)], FIG_HR).values()],
        code=script_code("../scripts/report_trajectory_figure.py"),
    output:
        png=f"{RES}/figures/trajectories_bin{{b}}_scenario{{scen}}.png",
        pdf=f"{RES}/figures/trajectories_bin{{b}}_scenario{{scen}}.pdf",
    wildcard_constraints:
        b=r"\d+",
        scen="I|II",
    params:
        labels=lambda wc: list(scenario_runs(SWEEP, wc.scen, REP[int(wc.b)], FIG_HR).keys()),
        constraints=CFG["constraints"],
        title=lambda wc: f"Ego vehicle of bin #{wc.b}, Scenario {wc.scen}, H_r = {FIG_HR} s",
    log:
        f"{RES}/logs/trajectory_figure_bin{{b}}_{{scen}}.log",
    benchmark:
        f"{RES}/benchmarks/trajectory_figure_bin{{b}}_{{scen}}.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/report_trajectory_figure.py"


rule figure_index:
    """results/figures/README.md: each figure file and the paper figure it reproduces."""
    input:
        figures=lambda wc: FIGURES,
        code=module_code("iptm.io", "iptm.report.figure_index"),
    output:
        readme=f"{RES}/figures/README.md",
    log:
        f"{RES}/logs/figure_index.log",
    benchmark:
        f"{RES}/benchmarks/figure_index.tsv"
    resources:
        runtime=1,
        mem_mb=200,
    run:
        from iptm.io import atomic_write_text
        from iptm.report.figure_index import figure_readme

        atomic_write_text(figure_readme(input.figures), output.readme)


PREVIEW_TRIP = REP.get(CFG["report"]["preview_bin"], f"bin{CFG['report']['preview_bin']}")


rule preview_figure:
    """Multi-range preview at one instant: actual speed vs the short- and long-range preview."""
    input:
        trip=f"{RES}/ego/{PREVIEW_TRIP}/trip_{CFG['report']['preview_drive']}.parquet",
        forecast=f"{RES}/ego/{PREVIEW_TRIP}/forecast.parquet",
        plans=f"{RES}/ego/{PREVIEW_TRIP}/eco_plans.parquet",
        code=script_code("../scripts/report_preview_figure.py"),
    output:
        png=f"{RES}/figures/multi_range_preview.png",
        pdf=f"{RES}/figures/multi_range_preview.pdf",
    params:
        report=CFG["report"],
        cfg=slices("vehicle", "conditions", "mpc"),
    log:
        f"{RES}/logs/preview_figure.log",
    benchmark:
        f"{RES}/benchmarks/preview_figure.tsv"
    resources:
        runtime=2,
        mem_mb=500,
    script:
        "../scripts/report_preview_figure.py"
