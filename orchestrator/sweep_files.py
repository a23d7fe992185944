"""A sweep's files: ``sweep.csv`` written a row at a time as variants finish, the rows already
done (for ``--resume``), each variant's time series, and ``sweep.json``."""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

from .results import json_safe, write_csv
from .sweep import STATUS_OK, SweepError

TABLE, SUMMARY, SERIES = "sweep.csv", "sweep.json", "series"


def _cell(value) -> str:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


class SweepTable:
    """``DIR/sweep.csv``: the header, the rows kept from before, then each new row as it
    comes (flushed, so a crash or Ctrl-C keeps the finished rows); :meth:`SweepTable.close` rewrites it
    in variant order."""

    def __init__(self, out_dir: str | os.PathLike, columns: list[str], kept: dict[int, dict] | None = None):
        self.path = Path(out_dir) / TABLE
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.columns = columns
        self.rows = dict(kept or {})
        self._fh = open(self.path, "w", encoding="utf-8", newline="")
        self._writer = csv.DictWriter(self._fh, fieldnames=columns, extrasaction="ignore", restval="")
        self._writer.writeheader()
        for k in sorted(self.rows):
            self._write(self.rows[k])
        self._fh.flush()

    def _write(self, row):
        self._writer.writerow({k: _cell(v) for k, v in row.items()})

    def add(self, row: dict) -> None:
        self.rows[row["variant"]] = row
        self._write(row)
        self._fh.flush()

    def close(self) -> None:
        """Close the file and rewrite it sorted by variant (through a temporary file, then renamed)."""
        self._fh.close()
        tmp = self.path.with_suffix(".csv.part")
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=self.columns, extrasaction="ignore", restval="")
            writer.writeheader()
            for k in sorted(self.rows):
                writer.writerow({c: _cell(v) for c, v in self.rows[k].items()})
        os.replace(tmp, self.path)


def _same(written: str, value) -> bool:
    if isinstance(value, str):
        return written == value
    try:
        return math.isclose(float(written), float(value), rel_tol=1e-12, abs_tol=1e-300)
    except ValueError:
        return False


def done_rows(out_dir: str | os.PathLike, columns: list[str], variants: list[dict]) -> dict[int, dict]:
    """The ``ok`` rows of an earlier ``DIR/sweep.csv`` of the same sweep, by variant index.

    Raises
    ------
    SweepError
        The file has other columns, or a variant of it has other values: it was written by
        another sweep.
    """
    path = Path(out_dir) / TABLE
    if not path.exists():
        return {}
    with open(path, encoding="utf-8", newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames != columns:
            raise SweepError(f"{path}: written by another sweep (other columns); use another --out or remove it")
        rows = list(reader)
    out = {}
    for line, row in enumerate(rows, start=2):
        try:
            k = int(row["variant"])
        except (TypeError, ValueError):
            raise SweepError(f"{path}:{line}: variant {row['variant']!r} is not a number") from None
        if not 0 <= k < len(variants):
            raise SweepError(f"{path}:{line}: variant {k} is not in this sweep of {len(variants)}")
        for name, value in variants[k].items():
            if not _same(row[name], value):
                raise SweepError(f"{path}:{line}: variant {k} has {name} = {row[name]} there, {value!r} here: "
                                 "written by another sweep; use another --out or remove it")
        if row["status"] == STATUS_OK:
            parsed = dict(row)
            for c in columns:
                if c not in ("status", "message", "worker") and c not in variants[k] and row[c] != "":
                    try:
                        parsed[c] = float(row[c])
                    except ValueError:
                        pass
            parsed["variant"] = k
            parsed.update(variants[k])
            out[k] = parsed
    return out


def write_series(out_dir: str | os.PathLike, variant: int, result) -> Path:
    """``DIR/series/variant-NNNNN.csv``: one variant's recorded time series."""
    folder = Path(out_dir) / SERIES
    folder.mkdir(parents=True, exist_ok=True)
    return write_csv(result, folder / f"variant-{variant:05d}.csv")


def write_summary(out_dir: str | os.PathLike, doc: dict) -> Path:
    """``DIR/sweep.json``: the spec, the engine and the totals."""
    path = Path(out_dir) / SUMMARY
    path.write_text(json.dumps(json_safe(doc), indent=1) + "\n")
    return path
