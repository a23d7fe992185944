"""Compiling the flow kernels (``flow_kernels.c``) into the shared library ``flow_kernels``
loads: at install time (``setup.py``) and when the FMUs are built, never at run time.

Standard library only: ``setup.py`` loads this file by path, without numpy.
"""
from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
from pathlib import Path

SOURCE = Path(__file__).resolve().with_name("flow_kernels.c")
LIBRARY = "_flow_kernels.so"
# No contraction into fused multiply-adds: the results then round as numpy's do, on every CPU.
CFLAGS = ("-shared", "-fPIC", "-O2", "-ffp-contract=off", "-fno-math-errno", "-Wall", "-Wextra", "-Werror")


def source_digest(source: Path = SOURCE) -> str:
    """The digest a library compiled from ``source`` carries (and its loader checks)."""
    return hashlib.sha256(Path(source).read_bytes()).hexdigest()[:16]


def compile_kernels(out: Path, source: Path = SOURCE) -> Path:
    """Compile ``source`` into the shared library ``out`` (``CC``, default gcc; warnings are
    errors; ``AFC_EXTRA_CFLAGS`` adds flags). Raises RuntimeError naming the cause."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cc = os.environ.get("CC", "gcc")
    cmd = [cc, *CFLAGS, *shlex.split(os.environ.get("AFC_EXTRA_CFLAGS", "")),
           f'-DAFC_SOURCE_DIGEST="{source_digest(source)}"', "-o", str(out), str(source), "-lm"]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError:
        raise RuntimeError(f"no C compiler '{cc}' for the flow kernels") from None
    except subprocess.CalledProcessError as exc:
        raise RuntimeError(f"compiling {source.name} failed: {exc.stderr.strip()[:500]}") from None
    return out
