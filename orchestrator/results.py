"""Run results: the recorded table (:class:`~orchestrator.results.Result`) and its files (CSV with the time first and a
quoted header, MATLAB .mat, JSON summary)."""
from __future__ import annotations

import json
import math
import os
import re
from array import array
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Result:
    """Recorded time series and statistics of a run.

    The table is kept flat in ``values``, a raw row of ``width`` values per
    time (8 bytes a value, no Python object each); ``columns`` gives the raw
    column of each name (None: one column per name, in order).

    ``stats`` of a master's run: ``accepted``, ``rejected``, ``min_step``, ``max_step`` [s];
    ``step_time`` and ``step_cpu_time`` (the stepping's wall-clock and process CPU seconds),
    ``wall_time`` (the whole run, loading included) and ``wall_time_per_fmu`` (seconds in each
    instance's fmi2DoStep and its calls through fmpy); ``loop`` ("compiled" or "python": who took the steps); and the
    algorithm's own (the iterative one's ``iterations_mean``, ``iterations_max``,
    ``iterations_total``).
    """

    names: list[str]
    times: list[float] = field(default_factory=list)
    values: array = field(default_factory=lambda: array("d"))
    stats: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    failure: str | None = None
    width: int | None = None
    columns: list[int] | None = None

    def add(self, t: float, row) -> None:
        """Append one communication point: time [s] and a value per name (SI units)."""
        if self.columns is not None or len(row) != len(self.names):
            raise ValueError(f"row of {len(row)} values for {len(self.names)} names")
        self.times.append(t)
        self.values.extend(row)

    def table(self):
        """The values as a (times, names) numpy array."""
        width = len(self.names) if self.width is None else self.width
        raw = np.frombuffer(self.values, dtype=float)[:len(self.times) * width]
        raw = raw.reshape(len(self.times), width)
        return raw if self.columns is None else raw[:, self.columns]

    @property
    def rows(self) -> list[list[float]]:
        """The table as a list of rows (a copy)."""
        return self.table().tolist()

    def column(self, name: str):
        """One recorded variable over time (a numpy array, SI units)."""
        if name not in self.names:
            raise KeyError(f"{name} was not recorded (recorded: {', '.join(self.names)}); connect it "
                           "or list it in the system's record")
        return self.table()[:, self.names.index(name)].copy()

    @property
    def time(self):
        return np.array(self.times)


def write_csv(result, path: str | os.PathLike) -> Path:
    """Time and every recorded variable, one row per communication point."""
    path = Path(path)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(",".join(f'"{n}"' for n in ["time"] + result.names) + "\n")
        for t, row in zip(result.times, result.rows):
            fh.write(",".join(map(repr, [float(t)] + row)) + "\n")
    return path


def write_mat(result, path: str | os.PathLike) -> Path:
    """The same table as a MATLAB file: ``time`` and one array per variable (dots -> '_'); an
    array variable's elements (``aero.cp[1]`` ...) make one matrix, a row per time."""
    from scipy.io import savemat
    path = Path(path)
    data = {"time": np.asarray(result.times)}
    table = result.table()
    arrays: dict[str, list[int]] = {}
    for k, name in enumerate(result.names):
        element = _ELEMENT.match(name)
        if element:
            arrays.setdefault(element.group(1), []).append(k)
        else:
            data[name.replace(".", "_")] = table[:, k].copy()
    for name, columns in arrays.items():
        data[name.replace(".", "_")] = table[:, columns].copy()
    savemat(path, data, do_compression=True)
    return path


_ELEMENT = re.compile(r"^(.+)\[(\d+)\]$")  # an array's element in the result's names


def json_safe(obj):
    """``obj`` with non-finite floats as None and keys as text (for JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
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
    path.write_text(json.dumps(json_safe(doc), indent=1) + "\n")
    return path


def write_all(result, out_dir: str | os.PathLike, stem: str, extra: dict | None = None) -> list[Path]:
    """CSV, .mat and JSON summary into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [write_csv(result, out / f"{stem}.csv"), write_mat(result, out / f"{stem}.mat"),
            write_summary(result, out / f"{stem}.json", extra)]
