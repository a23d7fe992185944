"""Readers for airfoil coordinate files in the UIUC database formats.

Selig format: a title line, then ``x y`` pairs running from the trailing edge
over one surface to the leading edge and back over the other.
Lednicer format: a title line, a line with the point counts of the upper and
lower surfaces (``61. 61.``), then the upper surface from leading to trailing
edge and the lower surface from leading to trailing edge, blocks separated
by blank lines.
"""
from __future__ import annotations

import os

import numpy as np

from .errors import AirfoilError


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        return None


def read_dat(path: str | os.PathLike) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """Read a Selig or Lednicer ``.dat`` file.

    Parameters
    ----------
    path : str or path-like
        The file to read.

    Returns
    -------
    name : str
        The title line (the file's stem when it has none).
    x, y : ndarray
        Coordinates in the file's units, as a single contour running from one
        trailing-edge point round the leading edge to the other (the order of
        the file for Selig; upper surface reversed, then lower, for Lednicer).
    lines : ndarray of int
        The 1-based line number of each point, for error messages.

    Raises
    ------
    AirfoilError
        If the file cannot be read, is empty, or has a non-numeric line or a
        line without exactly two numbers.
    """
    label = os.fspath(path)
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            raw = fh.read().splitlines()
    except OSError as exc:
        raise AirfoilError(f"{label}: cannot read airfoil file ({exc.strerror or exc})") from None
    content = [(k + 1, line.strip()) for k, line in enumerate(raw) if line.strip()]
    if not content:
        raise AirfoilError(f"{label}: empty file")
    name = os.path.splitext(os.path.basename(label))[0]
    if _numbers(content[0][1]) is None:
        name = content[0][1]
        content = content[1:]
    if not content:
        raise AirfoilError(f"{label}: no coordinates after the title line")
    rows = []
    for lineno, text in content:
        values = _numbers(text)
        if values is None:
            raise AirfoilError(f"{label}:{lineno}: non-numeric line {text[:60]!r}")
        if len(values) != 2:
            raise AirfoilError(f"{label}:{lineno}: expected two numbers 'x y', found {len(values)}")
        rows.append((lineno, values[0], values[1]))
    data = np.array(rows, dtype=float)
    lines, x, y = data[:, 0].astype(int), data[:, 1], data[:, 2]

    # Lednicer: the first numeric line gives the two point counts.
    nu, nl = x[0], y[0]
    if nu >= 2 and nl >= 2 and np.isfinite(nu) and np.isfinite(nl) and nu == int(nu) and nl == int(nl):
        nu, nl = int(nu), int(nl)
        if nu + nl != x.size - 1:
            raise AirfoilError(f"{label}:{lines[0]}: Lednicer header announces {nu} + {nl} points, "
                               f"the file has {x.size - 1}")
        up = slice(1, 1 + nu)
        lo = slice(1 + nu, None)
        xu, yu, lu = x[up][::-1], y[up][::-1], lines[up][::-1]
        xl, yl, ll = x[lo], y[lo], lines[lo]
        # Both blocks start at the leading edge: keep that point once.
        if np.hypot(xu[-1] - xl[0], yu[-1] - yl[0]) <= 1e-12 * max(np.ptp(x[1:]), 1e-300):
            xl, yl, ll = xl[1:], yl[1:], ll[1:]
        x, y, lines = np.concatenate([xu, xl]), np.concatenate([yu, yl]), np.concatenate([lu, ll])
    return name, x, y, lines
