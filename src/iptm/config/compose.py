"""Compose the ``conf/`` tree with Hydra's compose API.

``CONF_DIR`` is the package's ``iptm/conf`` (package data: in the source tree a link to the
repository's ``conf/``, in a wheel a copy of it), so a plain ``pip install .`` composes the same
tree; a caller (the Snakefile, a test) may pass another directory.
"""
from __future__ import annotations

from pathlib import Path
from collections.abc import Mapping, Sequence
from typing import Any

from omegaconf import OmegaConf, open_dict
from omegaconf.errors import OmegaConfBaseException

from iptm.config.cross import check_cross, check_ignored_overrides
from iptm.config.schema import ConfigError, validate_config

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def compose(overrides: Sequence[str] = (), config_dir: Path | str | None = None,
            config_name: str = "config", values: Mapping[str, Any] | None = None,
            for_sweep: bool = False) -> dict[str, Any]:
    """Compose ``config_name`` with Hydra ``overrides`` and return a plain, resolved dict.

    ``values`` (nested group values, e.g. from a Snakemake ``--configfile``) are merged over the
    composed tree before interpolations resolve; a key the tree does not have is an error.
    With ``for_sweep`` (the pipeline: the sweep decides what runs), an ``mpc.h_r`` override that
    the sweep ignores is an error too (see ``check_ignored_overrides``); from Python (a single MPC,
    a test) ``mpc.h_r`` is the horizon of that MPC and is always honoured.
    """
    # Hydra is imported here, not at the top: a job that only reads a config it is handed (every
    # run, by way of the schemas) would pay its 0.2 s import for nothing, 500 times in a sweep
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.errors import HydraException

    cdir = Path(config_dir).resolve() if config_dir is not None else CONF_DIR  # Hydra wants it absolute
    if not cdir.is_dir():
        raise ConfigError(f"config directory {str(cdir)!r} does not exist")
    try:
        with initialize_config_dir(config_dir=str(cdir), version_base="1.3"):
            cfg = hydra_compose(config_name=config_name, overrides=list(overrides))
    except HydraException as err:
        raise ConfigError(f"cannot compose config with overrides {list(overrides)}: {err}") from None
    if values:
        # the controller catalogue takes new entries (a user's controller), a sweep the list of
        # them to run (sweep.controllers); their schemas check them (iptm.control.plugin_config)
        if "controllers" in cfg:
            OmegaConf.set_struct(cfg.controllers, False)
        if "sweep" in cfg and "controllers" not in cfg.sweep and "controllers" in (values.get("sweep") or {}):
            with open_dict(cfg.sweep):
                cfg.sweep.controllers = []
        try:
            cfg = OmegaConf.merge(cfg, OmegaConf.create(dict(values)))  # type: ignore[assignment]
        except OmegaConfBaseException as err:
            key = getattr(err, "full_key", None) or "?"
            first = str(err).splitlines()[0] if str(err) else type(err).__name__
            raise ConfigError(f"config value {key!r} from the config file: {first}; "
                              "allowed: the keys of conf/ (see conf/<group>/*.yaml)") from None
    sweep_raw = OmegaConf.to_container(cfg.sweep, resolve=False) if "sweep" in cfg else {}
    out: dict[str, Any] = OmegaConf.to_container(cfg, resolve=True)  # type: ignore[assignment]
    if for_sweep and "sweep" in out and "mpc" in out:
        check_ignored_overrides(overrides, sweep_raw, out)  # type: ignore[arg-type]
    return out


def load_config(overrides: Sequence[str] = (), config_dir: Path | str | None = None,
                config_name: str = "config", values: Mapping[str, Any] | None = None,
                for_sweep: bool = False) -> dict[str, Any]:
    """Compose and validate: each group against its schema, then the rules between groups
    (``iptm.config.cross``). Returns the plain dict (validated models are built where needed)."""
    cfg = compose(overrides, config_dir, config_name, values, for_sweep)
    validate_config(cfg)
    if all(g in cfg for g in ("forecast", "ego", "sweep", "report", "traffic", "conditions", "constraints")):
        check_cross(cfg)
    return cfg
