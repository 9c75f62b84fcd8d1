"""The three steps of the catalyst-identification tool, file in -> file out, shared by the CLI
(``iptm-catalyst-id``) and the Snakemake scripts (workflow/scripts/catalyst_*.py)."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd
from pydantic import ValidationError

from iptm.catalyst_id.config import PARAM_NAMES, DriveChecks, DriveSpec, FitConfig, MetricsConfig, StandinModel
from iptm.catalyst_id.identify import DriveError, identify, load_params, read_drive, vector_from_catalyst, write_params
from iptm.catalyst_id.standin import STANDIN_LABEL, make_drive
from iptm.catalyst_id.validate import validation_table
from iptm.control.rule_based import RuleBasedParams
from iptm.io import atomic_write_json, atomic_write_parquet, atomic_write_text
from iptm.sim import PlantSetup

log = logging.getLogger(__name__)


def _name(path: str | Path) -> str:
    return Path(path).stem


def standin_model_slice(standin: Mapping[str, Any]) -> dict:
    """The ``catalyst_id.standin`` config without its drive list (what one drive depends on)."""
    return {k: v for k, v in standin.items() if k != "drives"}


def generate_standin_drive(model: Mapping[str, Any], drive: Mapping[str, Any], index: int,
                           seed: int, setup: PlantSetup, baseline: RuleBasedParams, out: str | Path,
                           trip_path: str | Path | None = None) -> pd.DataFrame:
    """Write one SIMULATED stand-in drive (parquet).

    ``model``: ``catalyst_id.standin`` without ``drives`` (:func:`standin_model_slice`); ``drive``:
    one entry of its drive list, ``index`` its position (noise stream); ``setup`` and
    ``baseline``: the plant's and the rule-based controller's typed config (built by the caller,
    ``PlantSetup.from_config(cfg)``, ``validate_group("baseline", ...)``)."""
    from iptm.config import ConfigError
    from iptm.io import read_parquet

    try:
        mdl = StandinModel.model_validate(dict(model))
        spec = DriveSpec.model_validate(dict(drive))
    except ValidationError as err:
        raise ConfigError(f"invalid catalyst_id.standin config: {err}") from None
    trip = None
    if spec.trip is not None:
        if trip_path is None:
            raise ValueError(f"drive {spec.name!r} uses trip {spec.trip!r}: pass its path")
        trip = read_parquet(trip_path, ["t_s", "v_mps"])
    df = make_drive(mdl, spec, index, int(seed), setup.vehicle, setup.conditions, setup.constraints,
                    setup.plant, baseline, trip)
    atomic_write_parquet(df, out)
    return df


def run_identify(drive_paths: Sequence[str | Path], fit: FitConfig, out_params: str | Path,
                 out_report: str | Path | None = None, data_label: str = "",
                 names: Sequence[str] | None = None) -> dict:
    """Identify Eq. 6 from logged drives; write the ``catalyst:`` parameter YAML (and a JSON fit
    report). Returns the report."""
    names = list(names) if names is not None else [_name(p) for p in drive_paths]
    drives = [read_drive(p, fit.checks) for p in drive_paths]
    gap = min(float((d["t_cat_c"] - d["t_amb_c"]).min()) for d in drives)
    if gap > fit.checks.warm_gap_warn_c:
        log.warning("no drive's T_cat comes within %.0f C of its ambient (closest %.0f C above): is "
                    "T_cat in kelvin? A cold soak gives T_cat = T_amb; without a cold start the "
                    "engine-off terms (b1, b2) and the light-off are poorly identified",
                    fit.checks.warm_gap_warn_c, gap)
    res = identify(drives, fit, names)
    if not res.rms_c <= fit.checks.max_fit_rms_c:
        raise DriveError(
            f"fit rejected: rms simulation error {res.rms_c:.1f} C on drives {', '.join(names)} exceeds "
            f"catalyst_id.fit.checks.max_fit_rms_c = {fit.checks.max_fit_rms_c} C; what looks wrong: "
            "T_cat or T_amb in other units (kelvin?), t_s not in seconds, engine_on or torque not the "
            "engine's, or a sensor far from the catalyst; nothing was written")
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
                 paper_reference: bool = False,
                 checks: DriveChecks | None = None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Predict each drive from its initial T_cat with the parameter file; write the Table 1 CSV
    (and the predictions parquet). ``checks`` (the fit's DriveChecks): the drives' units and ranges
    are checked as for identification."""
    names = list(names) if names is not None else [_name(p) for p in drive_paths]
    theta = vector_from_catalyst(load_params(params_path))
    drives = [read_drive(p, checks) for p in drive_paths]
    table, pred = validation_table(theta, drives, names, roles, metrics, data_label, subplots,
                                   paper_reference)
    atomic_write_text(table.to_csv(index=False, float_format="%.6g"), out_table)
    if out_predictions is not None:
        atomic_write_parquet(pred, out_predictions)
    for _, r in table.iterrows():
        log.info("%s (%s): MAE %.2f C, std %.2f C, normalized %.2f %%", r["drive"], r["role"],
                 r["mae_c"], r["std_c"], r["nmae_pct"])
    return table, pred


__all__ = ["PARAM_NAMES", "STANDIN_LABEL", "generate_standin_drive", "run_identify", "run_validate",
           "standin_model_slice"]
