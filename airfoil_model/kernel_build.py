"""Compiling the model core (``airfoil_model/core/*.c``) into the shared library that
:mod:`airfoil_model.compiled` loads: at install time (``setup.py``) and when the FMUs are built,
never at run time. The master's fixed-step loop (``orchestrator/fixed_steps.c``) is compiled with
the same call at install time, and the standalone FMUs' binaries from the same sources.

Standard library only: ``setup.py`` loads this file by path, without numpy.
"""
from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
from pathlib import Path

CORE = Path(__file__).resolve().with_name("core")
LIBRARY = "_afc_core.so"
# No contraction into fused multiply-adds (the sources also say so with a pragma): the results
# then round alike on every CPU; -O2 vectorises nothing that would change a result.
CFLAGS = ("-O2", "-ffp-contract=off", "-fno-math-errno", "-Wall", "-Wextra", "-Werror")
SHARED = ("-shared", "-fPIC")


def core_sources(folder: Path = CORE) -> list[Path]:
    """The core's C sources (sorted, so every build and digest sees one order)."""
    return sorted(Path(folder).glob("*.c"))


def core_files(folder: Path = CORE) -> list[Path]:
    """The core's sources and headers."""
    return sorted([*Path(folder).glob("*.c"), *Path(folder).glob("*.h")])


def source_digest(folder: Path = CORE) -> str:
    """The digest a library compiled from the core in ``folder`` carries (and its loader checks)."""
    h = hashlib.sha256()
    for path in core_files(folder):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def compile_library(sources, out: Path, flags, purpose: str, includes=(), libs=(), cc: str | None = None) -> Path:
    """Compile C sources (one path or several) into ``out`` with ``flags`` (``cc``, else ``CC``,
    default gcc; ``AFC_EXTRA_CFLAGS`` adds flags, e.g. the tests' sanitizers). Raises RuntimeError
    naming the cause (``purpose`` says what the compiler was wanted for)."""
    sources = [Path(sources)] if isinstance(sources, (str, os.PathLike)) else [Path(s) for s in sources]
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cc = cc or os.environ.get("CC", "gcc")
    extra = shlex.split(os.environ.get("AFC_EXTRA_CFLAGS", "")) if cc == os.environ.get("CC", "gcc") else []
    cmd = [cc, *flags, *extra, *(f"-I{d}" for d in includes), "-o", str(out), *map(str, sources), *libs]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError:
        raise RuntimeError(f"no C compiler '{cc}' {purpose}") from None
    except subprocess.CalledProcessError as exc:
        raise RuntimeError(f"compiling {', '.join(s.name for s in sources[:3])} failed: {exc.stderr.strip()[:800]}") \
            from None
    return out


def compile_core(out: Path, folder: Path = CORE) -> Path:
    """Compile the core in ``folder`` into the shared library ``out``, carrying the sources' digest
    as AFC_SOURCE_DIGEST (warnings are errors). Raises RuntimeError naming the cause."""
    flags = (*SHARED, *CFLAGS, f'-DAFC_SOURCE_DIGEST="{source_digest(folder)}"')
    return compile_library(core_sources(folder), out, flags, "for the model core", libs=("-lm",))


def compile_kernels(out: Path, source: Path) -> Path:
    """Compile one self-contained C source (the master's fixed-step loop) into the shared library
    ``out``, carrying the source's own digest (sha256, 16 hex digits) as AFC_SOURCE_DIGEST."""
    digest = hashlib.sha256(Path(source).read_bytes()).hexdigest()[:16]
    return compile_library(source, out, (*SHARED, *CFLAGS, f'-DAFC_SOURCE_DIGEST="{digest}"'),
                           f"for {Path(source).name}", libs=("-lm",))
