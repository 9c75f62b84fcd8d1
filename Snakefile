# iptm pipeline: config -> traffic -> bins -> ego trips -> runs -> tables -> figures and checks.
# Rules only; the science is in src/iptm, one thin script per rule in workflow/scripts.
#
#   snakemake -j2 all
#   snakemake -j2 all --config 'overrides=["sweep=bins_all"]'      # 10 bins x 5 egos, H_r 5 and 20
#   snakemake -j2 all --config 'overrides=["sweep=conditions"]'    # ambient x warm/cold start
#   snakemake -j2 all --config results_dir=results_cold 'overrides=["conditions=cold_start"]'
#   snakemake -j2 all --configfile my.yaml     (results_dir, overrides, or conf/ group values:
#                                               `vehicle: {mass_kg: 1700}`)
#
# Config: Snakemake's config is checked against workflow/schemas/config.schema.yaml (and its keys
# against the conf/ groups), then composed with Hydra and validated once, here, before any job:
# every group by its schema (src/iptm/config/schema.py, GROUP_SCHEMAS), then the rules between
# groups (src/iptm/config/cross.py). A bad value stops with a message naming key, value, allowed.
#
# Writing a rule (the idioms; helpers live in src/iptm/pipeline/workflow.py, not here, so that
# `snakemake --lint` stays clean):
#   input:  code=script_code("../scripts/<name>.py"),   # the same string as in `script:`
#   params: cfg=slices("vehicle", "mpc"),                # only the config groups the rule uses
# script_code() computes the code inputs from the script's actual imports, transitively within
# iptm, as paths relative to the workflow: moving the checkout reruns nothing, a
# change in a module reruns exactly the rules that import it. A `run:` block names its modules:
# code=module_code("iptm.io", ...). Converting a rule written with the former hand-listed
# `code=code("pkg", ...)` is one line: `code=script_code("<its script: string>")`.
# Every file a rule reads is an input (references included); no temp() output a later rule reads.
from pathlib import Path

from snakemake.utils import validate

from iptm import cpu_kernels
from iptm.io import clean_stale_tmp
from iptm.pipeline import workflow as wf
from iptm.run.sweep import SweepSetup
from iptm.run.sweep import expand as expand_runs
from iptm.run.sweep import scenario_runs, sweep_trips
from iptm.traffic.ego import representative

cpu_kernels.pin()  # every job's numpy and OpenBLAS run the same kernels on every x86-64-v3 CPU
wf.check_snakemake_keys(config)  # a typo (results_dri=) names the allowed keys
validate(config, "workflow/schemas/config.schema.yaml")
CFG, RES, OVERRIDES = wf.snakemake_config(config, workflow.basedir)  # composed and validated once
SWEEP = SweepSetup.from_config(CFG)  # the sweep's typed config (case, sweep, ego, ...), built once
BASE = workflow.basedir
script_code = lambda script: wf.code_deps(script, BASE)  # noqa: E731
module_code = lambda *modules: wf.module_deps(*modules, workflow_dir=BASE)  # noqa: E731
slices = lambda *groups: wf.slices(CFG, *groups)  # noqa: E731


onstart:
    clean_stale_tmp(RES)  # half-written .tmp files of a killed run (writes are atomic)


include: "workflow/rules/cycle.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/traffic.smk"
include: "workflow/rules/eco.smk"
include: "workflow/rules/realism.smk"
include: "workflow/rules/catalyst.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/optimum.smk"


# every figure the pipeline draws (the figure index and `all` list them)
FIGURES = [
    *rules.cycle_figure.output,
    rules.plant_calibration.output.png,
    rules.plant_calibration.output.pdf,
    *rules.catalyst_figure.output,
    *[f for k, f in rules.traffic_figures.output.items()],
    *rules.eco_figures.output,
    rules.eco_table.output.png,
    rules.eco_table.output.pdf,
    rules.traffic_realism.output.png,
    rules.traffic_realism.output.pdf,
]


include: "workflow/rules/report.smk"
include: "workflow/rules/stats.smk"


FIGURES += [*PAPER_FIGS, *TRAJ_FIGS, *rules.preview_figure.output, *OPT_FIGS,
            *[f for f in STATS_TARGETS if "/figures/" in f]]


rule all:
    default_target: True
    input:
        FIGURES,
        rules.figure_index.output,
        rules.eco_table.output,
        rules.plant_calibration.output.table,
        rules.traffic_realism.output,
        rules.eco_following.output,
        rules.summary_table.output,
        rules.claims_table.output,
        rules.tolerance_check.output,
        rules.optimum_gap.output.csv,
        rules.optimum_convergence.output.csv,
        STATS_TARGETS,
        REPORT_CONTENTS,  # the HTML report's pages
        README_RESULTS,   # the README's result blocks (iptm.report.readme)


include: "workflow/rules/report_html.smk"  # after `all`: it reports every figure and table of `all`


report: "workflow/report/workflow.rst"  # front page of `snakemake --report` (report_html.smk)
