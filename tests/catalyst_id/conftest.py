"""Fixtures of the catalyst_id tests (helpers in catalyst_synth.py)."""
from __future__ import annotations

import pytest

from iptm.config import load_config, validate_group


@pytest.fixture(scope="session")
def cat_cfg():
    return validate_group("catalyst_id", load_config()["catalyst_id"])
