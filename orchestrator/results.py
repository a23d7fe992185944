"""Writing run results: CSV (time first, quoted header), MATLAB .mat, JSON summary."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np


def write_csv(result, path: str | os.PathLike) -> Path:
    """Time and every recorded variable, one row per communication point."""
    path = Path(path)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(f'"{n}"' for n in ["time"] + result.names) + "\n")
        for t, row in zip(result.times, result.rows):
            fh.write(",".join(map(repr, [float(t)] + row)) + "\n")
    return path


def write_mat(result, path: str | os.PathLike) -> Path:
    """The same table as a MATLAB file: ``time`` and one array per variable (dots -> '_')."""
    from scipy.io import savemat
    path = Path(path)
    data = {"time": np.asarray(result.times)}
    table = result.table()
    for k, name in enumerate(result.names):
        data[name.replace(".", "_")] = table[:, k].copy()
    savemat(path, data, do_compression=True)
    return path


def _clean(obj):
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def write_summary(result, path: str | os.PathLike, extra: dict | None = None) -> Path:
    """Settings, statistics, wall times, final values and the failure, if any."""
    path = Path(path)
    final = dict(zip(result.names, result.table()[-1].tolist())) if result.times else {}
    doc = {"settings": result.settings, "statistics": result.stats, "failure": result.failure,
           "points": len(result.times), "end_time": result.times[-1] if result.times else None,
           "final": final}
    if extra:
        doc.update(extra)
    path.write_text(json.dumps(_clean(doc), indent=1) + "\n")
    return path


def write_all(result, out_dir: str | os.PathLike, stem: str, extra: dict | None = None) -> list[Path]:
    """CSV, .mat and JSON summary into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [write_csv(result, out / f"{stem}.csv"), write_mat(result, out / f"{stem}.mat"),
            write_summary(result, out / f"{stem}.json", extra)]
