"""Compiling the flow kernels (``flow_kernels.c``) into the shared library ``flow_kernels``
loads: at install time (``setup.py``) and when the FMUs are built, never at run time. The
master's fixed-step loop (``orchestrator/fixed_steps.c``) is compiled with the same call at
install time.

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


def compile_library(source: Path, out: Path, flags, purpose: str, includes=(), libs=()) -> Path:
    """Compile one C source into the shared library ``out`` with ``flags`` (``CC``, default gcc;
    ``AFC_EXTRA_CFLAGS`` adds flags, e.g. the tests' sanitizers). Raises RuntimeError naming the
    cause (``purpose`` says what the compiler was wanted for)."""
    source, out = Path(source), Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cc = os.environ.get("CC", "gcc")
    cmd = [cc, *flags, *shlex.split(os.environ.get("AFC_EXTRA_CFLAGS", "")), *(f"-I{d}" for d in includes),
           "-o", str(out), str(source), *libs]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError:
        raise RuntimeError(f"no C compiler '{cc}' {purpose}") from None
    except subprocess.CalledProcessError as exc:
        raise RuntimeError(f"compiling {source.name} failed: {exc.stderr.strip()[:500]}") from None
    return out


def compile_kernels(out: Path, source: Path = SOURCE) -> Path:
    """Compile ``source`` (default: the flow kernels) into the shared library ``out``, carrying
    the source's digest as AFC_SOURCE_DIGEST (warnings are errors). Raises RuntimeError naming
    the cause."""
    flags = (*CFLAGS, f'-DAFC_SOURCE_DIGEST="{source_digest(source)}"')
    return compile_library(source, out, flags, "for the flow kernels", libs=("-lm",))
