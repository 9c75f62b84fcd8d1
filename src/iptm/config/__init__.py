"""Config composition (Hydra) and validation (pydantic schemas, one per config group).

Every number a user may change lives in ``conf/``. This module composes the tree with Hydra's
compose API (so ``snakemake --config overrides=[...]`` and plain Python agree), then validates each
group against the schema its stage module declares. Validation errors name the key, the value and
what is allowed, in one message.
"""
from iptm.config.compose import CONF_DIR, compose, load_config
from iptm.config.schema import ConfigError, GROUP_SCHEMAS, Groups, Strict, validate_config, validate_group

__all__ = [
    "CONF_DIR",
    "ConfigError",
    "GROUP_SCHEMAS",
    "Groups",
    "Strict",
    "compose",
    "load_config",
    "validate_config",
    "validate_group",
]
