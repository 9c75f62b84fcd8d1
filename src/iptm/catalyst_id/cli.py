"""``iptm-catalyst-id``: identify and validate the catalyst model (Eq. 6) on your own logged drives.

    iptm-catalyst-id identify drive1.parquet drive2.csv --out params.yaml [--report fit.json]
    iptm-catalyst-id validate drive3.parquet drive4.csv --params params.yaml --table table.csv \
        [--predictions pred.parquet] [--figure fig.png --figure fig.pdf]
    iptm-catalyst-id standin --out-dir drives/      # the six SIMULATED stand-in drives

A logged drive has columns t_s, v_mps, omega_radps, tau_nm, engine_on (0/1), t_amb_c, t_cat_c.
Fit and metric settings come from the ``catalyst_id`` config group (conf/catalyst_id/default.yaml);
change them with Hydra overrides, e.g. ``-o catalyst_id.fit.method=equation_error``.
Also runnable as ``python -m iptm.catalyst_id``.
"""
from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from iptm.config import ConfigError, load_config, validate_group


def _config(overrides):
    cfg = load_config(list(overrides or []))
    return cfg, validate_group("catalyst_id", cfg["catalyst_id"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="iptm-catalyst-id", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--override", action="append", default=[], metavar="KEY=VALUE",
                    help="Hydra override of the composed config (repeatable)")
    ap.add_argument("-v", "--verbose", action="store_true", help="log progress at INFO level")
    sub = ap.add_subparsers(dest="cmd", required=True)

    p_id = sub.add_parser("identify", help="fit a1..a8, b1, b2 from logged drives")
    p_id.add_argument("drives", nargs="+", type=Path)
    p_id.add_argument("--out", required=True, type=Path, help="parameter YAML (catalyst: block)")
    p_id.add_argument("--report", type=Path, help="JSON fit report")
    p_id.add_argument("--label", default="user-logged drives",
                      help="data description written into the outputs")

    p_va = sub.add_parser("validate", help="Table 1 metrics of a parameter file on logged drives")
    p_va.add_argument("drives", nargs="+", type=Path)
    p_va.add_argument("--params", required=True, type=Path)
    p_va.add_argument("--table", required=True, type=Path, help="CSV in the layout of Table 1")
    p_va.add_argument("--predictions", type=Path, help="parquet of measured vs predicted T_cat")
    p_va.add_argument("--figure", action="append", type=Path, default=[],
                      help="figure path (.png or .pdf, repeatable)")
    p_va.add_argument("--label", default="user-logged drives",
                      help="data description written into the outputs")

    p_sd = sub.add_parser("standin", help="write the configured SIMULATED stand-in drives")
    p_sd.add_argument("--out-dir", required=True, type=Path)

    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        cfg, cat = _config(args.override)
        if args.cmd == "identify":
            from iptm.catalyst_id.identify import catalyst_from_vector, hydra_overrides
            from iptm.catalyst_id.run import run_identify

            rep = run_identify(args.drives, cat.fit, args.out, args.report, args.label)
            theta = [rep["params"][k] for k in rep["params"]]
            print(f"wrote {args.out} ({rep['method']}; rms simulation error on the fit drives "
                  f"{rep['rms_output_error_c']:.2f} C). Hydra overrides:")
            print(" ".join(hydra_overrides(catalyst_from_vector(theta))))
        elif args.cmd == "validate":
            from iptm.catalyst_id.run import run_validate

            table, pred = run_validate(args.params, args.drives, ["validate"] * len(args.drives),
                                       cat.metrics, args.table, args.predictions, args.label,
                                       subplots=[chr(ord("a") + i) for i in range(len(args.drives))],
                                       checks=cat.fit.checks)
            if args.figure:
                from iptm.report.catalyst_figures import save_identification_validation_figure

                save_identification_validation_figure(pred, table, args.label,
                                                      args.figure)
            cols = ["drive", "mae_c", "std_c", "nmae_pct"]
            print(table[cols].to_string(index=False, float_format=lambda x: f"{x:.2f}"))
        else:
            from iptm.catalyst_id.run import generate_standin_drive, standin_model_slice
            from iptm.sim import PlantSetup

            std = cfg["catalyst_id"]["standin"]
            setup, baseline = PlantSetup.from_config(cfg), validate_group("baseline", cfg["baseline"])
            for i, d in enumerate(std["drives"]):
                if d.get("trip") is not None:
                    raise ValueError(f"drive {d['name']!r} needs ego trip {d['trip']!r}: run the "
                                     "pipeline (snakemake) for trip-based stand-in drives")
                out = args.out_dir / f"{d['name']}.parquet"
                generate_standin_drive(standin_model_slice(std), d, i, cfg["seed"], setup, baseline, out)
                print(f"wrote {out} ({d['role']}) - SIMULATED stand-in data")
    except (ConfigError, ValueError, FileNotFoundError) as err:
        print(f"iptm-catalyst-id: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
