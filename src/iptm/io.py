"""Atomic file writes: write to a temporary name in the target folder, then rename.

An interrupted job therefore never leaves a half-written parquet or JSON behind, and Snakemake's
`--rerun-incomplete` sees either the old file or none.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import pandas as pd


def _tmp_in(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    return Path(tmp)


def atomic_write_parquet(df: pd.DataFrame, path: str | os.PathLike) -> Path:
    path = Path(path)
    tmp = _tmp_in(path)
    try:
        df.to_parquet(tmp, index=False)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def atomic_write_text(text: str, path: str | os.PathLike) -> Path:
    path = Path(path)
    tmp = _tmp_in(path)
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _jsonable(x: Any):
    if hasattr(x, "item"):
        return x.item()
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def atomic_write_json(obj: Any, path: str | os.PathLike) -> Path:
    return atomic_write_text(json.dumps(obj, indent=2, sort_keys=True, default=_jsonable) + "\n", path)


def atomic_savefig(fig, path: str | os.PathLike, **kwargs) -> Path:
    """Save a matplotlib figure atomically; the format follows the target's suffix."""
    path = Path(path)
    tmp = _tmp_in(path)
    try:
        fig.savefig(tmp, format=path.suffix.lstrip("."), **kwargs)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_parquet(path: str | os.PathLike, columns: list[str] | None = None) -> pd.DataFrame:
    """Read a parquet, failing with one clear message if it is missing, corrupt or lacks columns."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"expected parquet {str(path)!r} does not exist (run the stage that writes it)")
    try:
        df = pd.read_parquet(path)
    except Exception as err:  # pyarrow raises several types for corrupt files
        raise ValueError(f"cannot read parquet {str(path)!r}: {err}") from None
    if columns:
        missing = [c for c in columns if c not in df.columns]
        if missing:
            raise ValueError(f"parquet {str(path)!r} lacks columns {missing}; has {list(df.columns)}")
    return df
