# Plant calibration against public data: the 2016 Prius plant and the rule-based baseline on the
# EPA procedures of its test data (4-bag FTP at 75 F and 20 F, HWFET, US06, the 20 F warm-up), every
# target ours vs public with its residual. The fit itself is `python -m iptm.control.calibrate --write`
# (conf/calibration, README); this rule reports the committed parameters.


rule plant_calibration:
    """Plant + rule-based baseline on the 4-bag FTP-75 (75 F no heating, 20 F heating), HWFET and
    US06; table of every target ours vs public with its residual (csv and the markdown the README
    quotes) and its figure."""
    input:
        code=script_code("../scripts/plant_calibration.py"),
    output:
        table=f"{RES}/tables/plant_calibration.csv",
        markdown=f"{RES}/tables/plant_calibration.md",
        png=f"{RES}/figures/plant_calibration.png",
        pdf=f"{RES}/figures/plant_calibration.pdf",
    params:
        cfg=slices("vehicle", "constraints", "plant", "baseline", "calibration"),
    log:
        f"{RES}/logs/plant_calibration.log",
    benchmark:
        f"{RES}/benchmarks/plant_calibration.tsv"
    resources:
        runtime=5,
        mem_mb=1000,
    script:
        "../scripts/plant_calibration.py"
