"""Shared by the thin rule scripts: logging to the rule's log file."""
from __future__ import annotations

import logging
import sys


def setup_logging(snakemake) -> logging.Logger:
    """Send the library's logging to the rule's ``log:`` file (and stderr)."""
    handlers = [logging.StreamHandler(sys.stderr)]
    if snakemake.log:
        handlers.append(logging.FileHandler(str(snakemake.log[0]), mode="w"))
    logging.basicConfig(level=logging.INFO, handlers=handlers, force=True,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    return logging.getLogger("iptm.workflow")
