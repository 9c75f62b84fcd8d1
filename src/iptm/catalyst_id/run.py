"""The three steps of the catalyst-identification tool, file in -> file out, shared by the CLI
(``iptm-catalyst-id``) and the Snakemake scripts (workflow/scripts/catalyst_*.py)."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd

from iptm.catalyst_id.config import PARAM_NAMES, CatalystIdConfig, FitConfig, MetricsConfig
from iptm.catalyst_id.identify import identify, load_params, read_drive, vector_from_catalyst, write_params
from iptm.catalyst_id.standin import STANDIN_LABEL, make_drive
from iptm.catalyst_id.validate import validation_table
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text

log = logging.getLogger(__name__)


def _name(path: str | Path) -> str:
    return Path(path).stem


def generate_standin_drive(cfg: Mapping[str, Any], drive_name: str, out: str | Path,
                           trip_path: str | Path | None = None) -> pd.DataFrame:
    """Write one stand-in drive (parquet). ``cfg`` holds the validated-able slices ``catalyst_id``,
    ``vehicle``, ``conditions``, ``constraints``, ``plant``, ``baseline`` and ``seed``."""
    from iptm.config import validate_group
    from iptm.io import read_parquet

    cat: CatalystIdConfig = validate_group("catalyst_id", cfg["catalyst_id"])  # type: ignore[assignment]
    names = [d.name for d in cat.standin.drives]
    if drive_name not in names:
        raise ValueError(f"unknown stand-in drive {drive_name!r}; configured: {names}")
    idx = names.index(drive_name)
    spec = cat.standin.drives[idx]
    trip = None
    if spec.trip is not None:
        if trip_path is None:
            raise ValueError(f"drive {drive_name!r} uses trip {spec.trip!r}: pass its path")
        trip = read_parquet(trip_path, ["t_s", "v_mps"])
    g = {k: validate_group(k, cfg[k]) for k in ("vehicle", "conditions", "constraints", "plant",
                                                "baseline")}
    df = make_drive(cat.standin, spec, idx, int(cfg["seed"]), g["vehicle"], g["conditions"],
                    g["constraints"], g["plant"], g["baseline"], trip)
    atomic_write_parquet(df, out)
    return df


def run_identify(drive_paths: Sequence[str | Path], fit: FitConfig, out_params: str | Path,
                 out_report: str | Path | None = None, data_label: str = "",
                 names: Sequence[str] | None = None) -> dict:
    """Identify Eq. 6 from logged drives; write the ``catalyst:`` parameter YAML (and a JSON fit
    report). Returns the report."""
    names = list(names) if names is not None else [_name(p) for p in drive_paths]
    drives = [read_drive(p) for p in drive_paths]
    res = identify(drives, fit, names)
    report = {**res.as_dict(), "data": data_label, "inputs": [str(p) for p in drive_paths]}
    header = [f"Eq. 6 catalyst parameters identified by iptm.catalyst_id, method: {res.method}",
              f"from drives: {', '.join(names)} ({res.n_samples} samples); rms simulation error "
              f"on them {res.rms_c:.2f} C",
              *([f"DATA: {data_label}"] if data_label else []),
              "Load: copy the catalyst: block into conf/vehicle/<name>.yaml, or pass the overrides",
              "vehicle.catalyst.a1=... (iptm-catalyst-id identify prints them)."]
    write_params(res.catalyst, out_params, header)
    if out_report is not None:
        atomic_write_json(report, out_report)
    return report


def run_validate(params_path: str | Path, drive_paths: Sequence[str | Path], roles: Sequence[str],
                 metrics: MetricsConfig, out_table: str | Path,
                 out_predictions: str | Path | None = None, data_label: str = "",
                 names: Sequence[str] | None = None,
                 subplots: Sequence[str] | None = None,
                 paper_reference: bool = False) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Predict each drive from its initial T_cat with the parameter file; write the Table 1 CSV
    (and the predictions parquet)."""
    names = list(names) if names is not None else [_name(p) for p in drive_paths]
    theta = vector_from_catalyst(load_params(params_path))
    drives = [read_drive(p) for p in drive_paths]
    table, pred = validation_table(theta, drives, names, roles, metrics, data_label, subplots,
                                   paper_reference)
    atomic_write_text(table.to_csv(index=False, float_format="%.6g"), out_table)
    if out_predictions is not None:
        atomic_write_parquet(pred, out_predictions)
    for _, r in table.iterrows():
        log.info("%s (%s): MAE %.2f C, std %.2f C, normalized %.2f %%", r["drive"], r["role"],
                 r["mae_c"], r["std_c"], r["nmae_pct"])
    return table, pred


__all__ = ["PARAM_NAMES", "STANDIN_LABEL", "generate_standin_drive", "run_identify", "run_validate"]
