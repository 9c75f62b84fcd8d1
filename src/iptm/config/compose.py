"""Compose the ``conf/`` tree with Hydra's compose API.

``CONF_DIR`` is the repository's ``conf/`` (the package is installed editable from the repo); a
caller (the Snakefile, a test) may pass another directory.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from hydra import compose as hydra_compose
from hydra import initialize_config_dir
from hydra.errors import HydraException
from omegaconf import OmegaConf

from iptm.config.schema import ConfigError, validate_config

CONF_DIR = Path(__file__).resolve().parents[3] / "conf"


def compose(overrides: Sequence[str] = (), config_dir: Path | str | None = None,
            config_name: str = "config") -> dict[str, Any]:
    """Compose ``config_name`` with Hydra ``overrides`` and return a plain, resolved dict."""
    cdir = Path(config_dir) if config_dir is not None else CONF_DIR
    if not cdir.is_dir():
        raise ConfigError(f"config directory {str(cdir)!r} does not exist")
    try:
        with initialize_config_dir(config_dir=str(cdir), version_base="1.3"):
            cfg = hydra_compose(config_name=config_name, overrides=list(overrides))
    except HydraException as err:
        raise ConfigError(f"cannot compose config with overrides {list(overrides)}: {err}") from None
    return OmegaConf.to_container(cfg, resolve=True)  # type: ignore[return-value]


def load_config(overrides: Sequence[str] = (), config_dir: Path | str | None = None,
                config_name: str = "config") -> dict[str, Any]:
    """Compose and validate. Returns the plain dict (validated models are built where needed)."""
    cfg = compose(overrides, config_dir, config_name)
    validate_config(cfg)
    return cfg
