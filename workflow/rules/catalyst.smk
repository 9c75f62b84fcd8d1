# Catalyst model (Eq. 6) identification and validation on SIMULATED stand-in drives (issue 7,
# SPEC 10.4): stand-in drives -> identification (params.yaml) -> Table 1 (validation CSV) -> figure.
# For your own logged drives use the CLI instead: iptm-catalyst-id identify/validate (see
# src/iptm/catalyst_id/cli.py).

CAT_ID = CFG["catalyst_id"]
CAT_DRIVES = {d["name"]: d for d in CAT_ID["standin"]["drives"]}
CAT_ORDER = [d["name"] for d in CAT_ID["standin"]["drives"]]
CAT_IDENTIFY = [n for n in CAT_ORDER if CAT_DRIVES[n]["role"] == "identify"]
CAT_MODEL = {k: v for k, v in CAT_ID["standin"].items() if k != "drives"}


rule catalyst_standin_drive:
    """One SIMULATED "logged" drive: plant + rule-based baseline along the drive's speed trace give
    the engine operating points; the higher-fidelity stand-in catalyst model with sensor lag and
    noise gives the logged T_cat."""
    input:
        unpack(lambda wc: wf.catalyst_trip(wc, CAT_DRIVES, RES)),
        code=script_code("../scripts/catalyst_standin.py"),
    output:
        drive=f"{RES}/catalyst_id/drives/{{drive}}.parquet",
    wildcard_constraints:
        drive="|".join(CAT_ORDER),
    params:
        model=CAT_MODEL,
        drive=lambda wc: CAT_DRIVES[wc.drive],
        index=lambda wc: CAT_ORDER.index(wc.drive),
        seed=CFG["seed"],
        slices={k: CFG[k] for k in ("vehicle", "conditions", "constraints", "plant", "baseline")},
    log:
        f"{RES}/logs/catalyst_id/standin_{{drive}}.log",
    benchmark:
        f"{RES}/benchmarks/catalyst_id/standin_{{drive}}.tsv"
    resources:
        runtime=10,
        mem_mb=1000,
    script:
        "../scripts/catalyst_standin.py"


rule catalyst_identify:
    """Constrained least squares of a1..a8, b1, b2 on the identification drives."""
    input:
        drives=[f"{RES}/catalyst_id/drives/{n}.parquet" for n in CAT_IDENTIFY],
        code=script_code("../scripts/catalyst_identify.py"),
    output:
        params=f"{RES}/catalyst_id/params.yaml",
        report=f"{RES}/catalyst_id/fit_report.json",
    params:
        fit=CAT_ID["fit"],
        names=CAT_IDENTIFY,
    log:
        f"{RES}/logs/catalyst_id/identify.log",
    benchmark:
        f"{RES}/benchmarks/catalyst_id/identify.tsv"
    resources:
        runtime=10,
        mem_mb=1000,
    script:
        "../scripts/catalyst_identify.py"


rule catalyst_validate:
    """Predict every drive from its initial T_cat with the identified parameters: Table 1."""
    input:
        params=rules.catalyst_identify.output.params,
        drives=[f"{RES}/catalyst_id/drives/{n}.parquet" for n in CAT_ORDER],
        code=script_code("../scripts/catalyst_validate.py"),
    output:
        table=f"{RES}/tables/catalyst_validation.csv",
        predictions=f"{RES}/catalyst_id/predictions.parquet",
    params:
        metrics=CAT_ID["metrics"],
        checks=CAT_ID["fit"]["checks"],
        names=CAT_ORDER,
        roles=[CAT_DRIVES[n]["role"] for n in CAT_ORDER],
    log:
        f"{RES}/logs/catalyst_id/validate.log",
    benchmark:
        f"{RES}/benchmarks/catalyst_id/validate.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/catalyst_validate.py"


rule catalyst_figure:
    """Identification (a, b) and validation (c-f) panels in the style of the paper's figure."""
    input:
        table=rules.catalyst_validate.output.table,
        predictions=rules.catalyst_validate.output.predictions,
        code=script_code("../scripts/catalyst_figure.py"),
    output:
        png=f"{RES}/figures/catalyst_identification_validation.png",
        pdf=f"{RES}/figures/catalyst_identification_validation.pdf",
    log:
        f"{RES}/logs/catalyst_id/figure.log",
    benchmark:
        f"{RES}/benchmarks/catalyst_id/figure.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/catalyst_figure.py"
