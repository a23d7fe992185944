"""What the commands share (``cli.py``, ``sweep_command.py``): the one-line error, the options
naming the FMUs and their folders, the built-in scenarios, and the resolver that builds the FMUs
on first use."""
from __future__ import annotations

import sys
from pathlib import Path


class CliError(Exception):
    """A user-facing error: printed as one line, exit status EXIT_INPUT."""


FMU_DIRS = {False: "build/fmus", True: "build/fmus-standalone"}  # by standalone


def add_fmu_options(parser) -> None:
    """The options naming which FMUs a command runs: --standalone and --fmu-dir."""
    parser.add_argument("--standalone", action="store_true",
                        help="run through the standalone FMUs (the model compiled in) instead of the Python ones")
    parser.add_argument("--fmu-dir", default=None,
                        help=f"where the FMUs are built (default {FMU_DIRS[False]}, with --standalone "
                             f"{FMU_DIRS[True]})")
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                        help="the FMUs' FMI version (default 2; 3 needs --standalone: the FMI 3.0 FMUs in the "
                             "fmi3/ subfolder of the FMU folder)")


def fmu_folder(args) -> str:
    """The FMU folder a command's options name."""
    if getattr(args, "fmi", 2) == 3 and not args.standalone:
        raise CliError("--fmi 3: the FMI 3.0 FMUs are the standalone ones: add --standalone")
    return args.fmu_dir or FMU_DIRS[args.standalone]


SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


def builtin_scenarios() -> list[str]:
    """The built-in scenarios' names (A, B1, ...), from the scenario folder."""
    return [f.stem.split("_")[0] for f in sorted(SCENARIO_DIR.glob("*.toml"))]


def scenario_path(spec: str):
    """A scenario file from a path or a built-in name (``E2``, ``E2_bang_bang``)."""
    from pathlib import Path
    p = Path(spec)
    if p.suffix == ".toml" or p.exists():
        return p
    for f in sorted(SCENARIO_DIR.glob("*.toml")):
        if f.stem == spec or f.stem.split("_")[0].upper() == spec.upper():
            return f
    raise CliError(f"unknown scenario {spec!r}: give a .toml path or one of {', '.join(builtin_scenarios())}")


def fmu_resolver(fmu_dir: str, standalone: bool = False, fmi: int = 2):
    """Map a model name to a built FMU in ``fmu_dir``, (re)building the FMUs (the standalone ones
    if ``standalone``, of FMI version ``fmi``) when one is missing, stale or of the other kind."""
    from fmus.build import MODELS, ensure_built, fmu_path  # the CLI may dispatch to the build

    state = {}

    def resolve(name: str, base: Path) -> Path:
        if name.endswith(".fmu"):
            p = Path(name) if Path(name).is_absolute() or Path(name).exists() else base / name
            if not p.exists():
                raise CliError(f"FMU {name!r} not found")
            return p
        if name not in MODELS:
            raise CliError(f"unknown FMU {name!r}: expected one of {', '.join(MODELS)} or an .fmu path")
        if "paths" not in state:
            state["paths"] = ensure_built(fmu_dir, say=lambda text: print(text, file=sys.stderr),
                                          standalone=standalone, fmi=fmi)
        return fmu_path(fmu_dir, name, fmi)

    return resolve
