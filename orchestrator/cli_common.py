"""What the commands share (``cli.py``, ``sweep_command.py``): the one-line error, the options
naming the FMUs and their folders, and the built-in scenarios. (The resolver that builds the FMUs
on first use is ``cli.fmu_resolver``: only the CLI's entry module dispatches to the build.)"""
from __future__ import annotations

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
