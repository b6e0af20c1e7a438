"""Tables out of the results store: CSV always, Parquet when ``pyarrow`` is installed."""

from __future__ import annotations

import csv
import importlib.util
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from spherex_des.rundir import atomic_write_text

PARQUET_HINT = "Parquet export needs the optional package pyarrow (pip install pyarrow); the CSV files are written"


def parquet_available() -> bool:
    """Whether ``pyarrow`` can be imported."""
    return importlib.util.find_spec("pyarrow") is not None


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, list | dict):
        return json.dumps(value)
    return value


def csv_text(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> str:
    """Rows as CSV text with the given columns (missing and None cells empty)."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    for row in rows:
        writer.writerow({c: _cell(row.get(c)) for c in columns})
    return buf.getvalue()


def write_csv(rows: Sequence[dict[str, Any]], columns: Sequence[str], path: Path) -> None:
    """Write rows as CSV, atomically."""
    atomic_write_text(path, csv_text(rows, columns))


def write_parquet(rows: Sequence[dict[str, Any]], columns: Sequence[str], path: Path) -> None:
    """Write rows as a Parquet file (needs ``pyarrow``).

    Raises
    ------
    RuntimeError
        With :data:`PARQUET_HINT` when ``pyarrow`` is missing.
    """
    if not parquet_available():
        raise RuntimeError(PARQUET_HINT)
    import pyarrow as pa  # type: ignore[import-not-found,unused-ignore]
    import pyarrow.parquet as pq  # type: ignore[import-not-found,unused-ignore]

    data = {c: [_parquet_cell(row.get(c)) for row in rows] for c in columns}
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(pa.table(data), tmp)
    tmp.replace(path)


def _parquet_cell(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, list | dict) else value
