"""The ``airfoil-cosim`` command line.

``airfoil-cosim`` with no arguments runs the main job on its embedded
default: scenario E2 (the paper's bang-bang controlled flight) through the FMUs. Errors are one
line on stderr and a non-zero exit status, never a traceback.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
import warnings

from . import __version__
from .algorithms import ALGORITHMS
from .cli_common import (  # noqa: F401 - re-exported: the commands' shared parts
    FMU_DIRS,
    SCENARIO_DIR,
    CliError,
    add_fmu_options,
    builtin_scenarios,
    fmu_folder,
    scenario_path,
)

EXIT_INPUT = 1  # bad input (file, designation, parameter); argparse exits with 2 for a bad command line
EXIT_INTERNAL = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CliError(f"{message} (see '{self.prog} --help')")


def parse_alpha(text: str) -> list[float]:
    """Angles [deg] from ``START:STOP:STEP`` (STOP included) or ``A,B,C``."""
    from .ranges import SweepError, parse_range
    try:
        return parse_range(text, "--alpha")
    except SweepError as exc:
        raise CliError(str(exc)) from None


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="airfoil-cosim",
                     description="Coupled aerodynamics, flight dynamics and control of a 2-D "
                                 "airfoil with a trailing-edge flap. With no command: scenario E2, "
                                 "the paper's bang-bang controlled flight, through its three FMUs.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    polar = sub.add_parser("polar", help="steady inviscid polar (panel method, loads extrapolated in the panel count)",
                           description="Steady panel-method polar: CL (Kutta-Joukowski) and CM "
                                       "(far field), extrapolated in the panel count (Richardson over "
                                       "three panel levels); the Hess-Smith loads of the given panels; "
                                       "CD (pressure integral, ideally 0).")
    polar.add_argument("airfoil", nargs="?", default="NACA4415",
                       help="NACA designation (NACA4415, NACA23012) or path to a Selig/Lednicer "
                            ".dat file (default NACA4415)")
    polar.add_argument("--alpha", default="-4:10:1",
                       help="angles of attack in degrees: START:STOP:STEP (STOP included) or "
                            "A,B,C; negative start as --alpha=-4:8:1 (default -4:10:1)")
    polar.add_argument("--panels", type=int, default=None,
                       help="number of panels (default 200 for NACA sections; a file keeps its "
                            "own points unless given)")
    polar.add_argument("--hinge", type=float, default=None,
                       help="flap hinge as chord fraction, on the mean line (default 0.75 when "
                            "--delta is given)")
    polar.add_argument("--delta", type=float, default=None,
                       help="flap deflection in degrees, positive trailing edge up")
    polar.add_argument("--moment-ref", type=float, default=0.25,
                       help="moment reference point as chord fraction (default 0.25)")
    polar.add_argument("--format", choices=("table", "csv", "json"), default="table")
    polar.add_argument("--output", "-o", default=None, help="write to FILE instead of stdout")
    run = sub.add_parser("run", help="run a co-simulation scenario (default: E2, the paper's bang-bang case)",
                         description="Run a scenario (a TOML file, or a name from the built-in set: "
                                     f"{', '.join(builtin_scenarios())}) through the FMUs.")
    run.add_argument("scenario", nargs="?", default="E2", help="scenario name or .toml path (default E2)")
    run.add_argument("--out", default=None, help="results folder (default results/<scenario>)")
    run.add_argument("--step", type=float, default=None, help="communication step in seconds")
    run.add_argument("--algorithm", choices=list(ALGORITHMS), default=None)
    run.add_argument("--plot", action="store_true",
                     help="write the paper's figure set as PNG, and the flap at its extreme deflections with the "
                          "surface cp at three instants (through the FMI 3.0 FMUs; needs matplotlib)")
    add_fmu_options(run)
    run.add_argument("--check", action="store_true",
                     help="compare the run with the scenario's [expect] table; exit 1 if a check fails")
    anim = sub.add_parser("animate", help="render a scenario's flow: the airfoil, its flap, the wake and cp",
                          description="Run a scenario through the FMI 3.0 standalone FMUs and draw its own flow "
                                      "at evenly spaced instants: the contour with its deflected flap, the free "
                                      "vortices coloured by circulation, the surface cp, and the recorded time "
                                      "histories with a cursor (needs matplotlib).")
    anim.add_argument("scenario", nargs="?", default="E2", help="scenario name or .toml path (default E2)")
    anim.add_argument("--out", default=None,
                      help="FILE.gif (pillow), FILE.mp4 (needs ffmpeg), FILE.html (a page with a slider) or "
                           "FILE.png (the last frame); default results/<scenario>/<scenario>.mp4 where ffmpeg is "
                           "found, else .gif")
    anim.add_argument("--fps", type=int, default=20, help="frames per second (default 20)")
    anim.add_argument("--frames", type=int, default=150, help="frames, evenly in time (default 150)")
    anim.add_argument("--stop", type=float, default=None, help="end of the run in seconds (default the scenario's)")
    anim.add_argument("--frame", choices=("body", "earth"), default="body",
                      help="body: the wake streams back from the airfoil; earth: the airfoil flies through a "
                           "wake that stays where it was shed")
    anim.add_argument("--fmu-dir", default=None, help="where the FMUs are built (default build/fmus-standalone)")
    ssp = sub.add_parser("export-ssp", help="export a coupled scenario as an SSP 1.0 archive",
                         description="Write SystemStructure.ssd, the FMUs and the parameter values of a "
                                     "coupled scenario into an .ssp archive.")
    ssp.add_argument("scenario", help="scenario name or .toml path")
    ssp.add_argument("-o", "--output", default="system.ssp", help="archive to write (default system.ssp)")
    add_fmu_options(ssp)
    from .sweep_command import add_parser as add_sweep_parser
    add_sweep_parser(sub)
    build = sub.add_parser("build", help="build the FMUs (Aerodynamics, BodyDynamics, Controller, TypicalSection)",
                           description="Build the four FMI 2.0 co-simulation FMUs: the Python ones (they need "
                                       "this Python environment at run time), or with --standalone the ones whose "
                                       "binaries hold the whole model (nothing needed at run time; linux64 and "
                                       "win64 binaries and their C sources).")
    build.add_argument("--standalone", action="store_true", help="build the standalone FMUs")
    build.add_argument("--out", default=None,
                       help=f"output folder (default {FMU_DIRS[False]}, with --standalone {FMU_DIRS[True]})")
    build.add_argument("--platforms", default=None, metavar="LIST",
                       help="with --standalone: the binaries' platforms, comma-separated (default linux64,win64; "
                            "win64 needs mingw-w64)")
    build.add_argument("--fmi", default="2", metavar="LIST",
                       help="with --standalone: FMI versions, 2 and/or 3 comma-separated (default 2); the FMI 3.0 "
                            "FMUs go into the fmi3/ subfolder of the output folder")
    return parser


COLUMNS = ("alpha_deg", "cl", "cm", "cl_panels", "cm_panels", "cd", "cl_pressure", "cm_pressure")


def _format(rows: list[dict], fmt: str, title: str) -> str:
    if fmt == "json":
        return json.dumps(rows, indent=1) + "\n"
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: repr(row[k]) for k in COLUMNS})
        return buf.getvalue()
    lines = [title, "  ".join(f"{c:>12}" for c in COLUMNS)]
    for row in rows:
        lines.append("  ".join(f"{row[c]:12.4f}" if c == "alpha_deg" else f"{row[c]:12.6f}"
                               for c in COLUMNS))
    return "\n".join(lines) + "\n"


def run_polar(args) -> int:
    """The ``polar`` command."""
    from airfoil_model import Airfoil, SteadyPanelSolver  # the CLI may dispatch to the library

    alphas = parse_alpha(args.alpha)
    if not math.isfinite(args.moment_ref):
        raise CliError(f"--moment-ref {args.moment_ref!r}: must be finite")
    airfoil = Airfoil.from_spec(args.airfoil, n_panels=args.panels)
    title = f"# {airfoil.name}, {airfoil.n_panels} panels, CM about x/c = {args.moment_ref:g}"
    if args.delta is not None or args.hinge is not None:
        hinge = 0.75 if args.hinge is None else args.hinge
        delta = 0.0 if args.delta is None else args.delta
        airfoil = airfoil.with_flap(hinge, delta)
        title += f", flap {delta:g} deg at x/c = {hinge:g}"
    result = SteadyPanelSolver(airfoil).polar(alphas, x_ref=args.moment_ref)
    rows = [{k: float(result[k][i]) for k in COLUMNS} for i in range(len(alphas))]
    text = _format(rows, args.format, title)
    if args.output:
        try:
            with open(args.output, "w", encoding="utf-8") as fh:
                fh.write(text)
        except OSError as exc:
            raise CliError(f"cannot write {args.output}: {exc.strerror or exc}") from None
        print(f"wrote {len(rows)} angles to {args.output}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def run_build(args) -> int:
    """The ``build`` command."""
    from pathlib import Path

    from fmus.build import BuildError, build_fmus  # the CLI may dispatch to the build

    out = args.out or FMU_DIRS[args.standalone]
    platforms = None
    if args.platforms is not None:
        if not args.standalone:
            raise CliError("--platforms is an option of the standalone build: add --standalone")
        platforms = tuple(dict.fromkeys(p.strip() for p in args.platforms.split(",") if p.strip()))
        if not platforms:
            raise CliError(f"--platforms {args.platforms!r}: name at least one of linux64, win64")
    versions = tuple(dict.fromkeys(v.strip() for v in args.fmi.split(",") if v.strip()))
    if not versions or any(v not in ("2", "3") for v in versions):
        raise CliError(f"--fmi {args.fmi!r}: expected 2, 3 or 2,3")
    if "3" in versions and not args.standalone:
        raise CliError("--fmi 3: the FMI 3.0 FMUs are the standalone ones: add --standalone")
    try:
        paths = build_fmus(out, standalone=args.standalone, platforms=platforms, fmi=tuple(map(int, versions)))
    except BuildError as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        where = f" ({exc.filename})" if exc.filename else ""
        raise CliError(f"cannot build the FMUs into {out}: {exc.strerror or exc}{where}") from None
    for path in paths:
        shown = path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path
        print(f"wrote {shown} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


def fmu_resolver(fmu_dir: str, standalone: bool = False, fmi: int = 2):
    """Map a model name to a built FMU in ``fmu_dir``, (re)building the FMUs (the standalone ones
    if ``standalone``, of FMI version ``fmi``) when one is missing, stale or of the other kind."""
    from pathlib import Path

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


def _progress():
    """A progress bar on a terminal (else None): percent, simulated time, the rate (simulated
    seconds per second) and the time left at that rate."""
    if not sys.stderr.isatty():
        return None
    import time
    last, wall0 = [-1], [None]

    def show(t, t0, t1):
        now = time.perf_counter()
        if wall0[0] is None:
            wall0[0] = (now, t)
        pct = int(100 * (t - t0) / (t1 - t0))
        if pct != last[0]:
            last[0] = pct
            bar = "#" * (pct // 4)
            elapsed, done = now - wall0[0][0], t - wall0[0][1]
            rate = done / elapsed if elapsed > 0 and done > 0 else 0.0
            left = f", {(t1 - t) / rate:.0f} s left" if rate > 0 else ""
            speed = f"  {rate:.3g} s/s{left}" if rate > 0 else ""
            sys.stderr.write(f"\r[{bar:<25}] {pct:3d}%  t = {t:.2f} s{speed}   ")
            sys.stderr.flush()
            if pct >= 100:
                sys.stderr.write("\n")
    return show


def _override(system, args) -> None:
    """The ``run`` command's --step and --algorithm, put into the scenario's system."""
    if args.step is not None:
        if not (math.isfinite(args.step) and args.step > 0):
            raise CliError(f"--step {args.step!r}: must be finite and > 0")
        system.step = args.step
    if args.algorithm:
        system.algorithm = args.algorithm


def run_scenario(args) -> int:
    """The ``run`` command."""
    from pathlib import Path

    from .master import Master, RunError
    from .results import write_all
    from .scenario import load
    from .system import ScenarioError

    path = scenario_path(args.scenario)
    try:
        system, info = load(path, fmu_resolver(fmu_folder(args), args.standalone, args.fmi))
    except ScenarioError as exc:
        raise CliError(str(exc)) from None
    _override(system, args)
    out = Path(args.out or Path("results") / info["name"])
    stem = info["name"]
    failed = None
    try:
        if "sweep" in info:
            from .fmu_polar import run_polar_sweep
            result = run_polar_sweep(system, info["sweep"])
        else:
            import signal
            master = Master(system)

            def stop(signum, frame):  # finish the current step, then stop: never inside an FMU
                master.interrupted = True
                signal.signal(signal.SIGINT, signal.default_int_handler)

            previous = signal.signal(signal.SIGINT, stop)
            try:
                result = master.run(progress=_progress())
            finally:
                signal.signal(signal.SIGINT, previous)
    except RunError as exc:
        if exc.invalid:  # refused before anything ran: nothing to write
            raise CliError(f"invalid scenario {path}: {exc}") from None
        result, failed = exc.result, str(exc)
    except ScenarioError as exc:
        raise CliError(f"invalid scenario {path}: {exc}") from None
    files = write_all(result, out, stem, extra={"scenario": str(path), "description": info["description"]})
    if args.plot:
        try:
            from .plots import plot_result
            files += plot_result(result, out, stem)
        except ImportError:
            raise CliError("--plot needs matplotlib: pip install 'airfoil-cosim[plot]'") from None
        if "sweep" not in info and not failed:
            files += _flow_figure(args, path, out, stem)
    span = "sweep points" if "sweep" in info else \
        f"points to t = {result.times[-1] if result.times else 0:g} s"
    print(f"{stem}: {len(result.times)} {span}; wrote {', '.join(str(f) for f in files)}")
    if failed:
        raise CliError(f"{stem} stopped: {failed} (results so far are written)")
    if args.check:
        from .expect import check
        checks = check(result, info["expect"])
        for what, passed, detail in checks:
            print(f"check {what}: {'ok' if passed else 'FAILED'} ({detail})")
        if not checks:
            print(f"check: {stem} has no [expect] table")
        if not all(passed for _, passed, _ in checks):
            raise CliError(f"{stem}: {sum(not p for _, p, _ in checks)} expectation(s) not met")
    return 0


def _flow_figure(args, path, out, stem) -> list:
    """``run --plot``'s figure of the flap and the surface cp: the scenario again, through the FMI
    3.0 standalone FMUs (whose results equal the FMI 2.0 ones' to the last bit, tested), recording
    their arrays at evenly spaced instants. A scenario without an Aerodynamics FMU has none; a
    machine that cannot build those FMUs gets a one-line note and the other figures."""
    from fmus.build import BuildError

    from .animate import AnimationError, run_flow
    from .master import RunError
    from .plots import FLOW_FRAMES, plot_flow
    from .scenario import load
    from .system import ScenarioError
    folder = args.fmu_dir if args.standalone and args.fmu_dir else FMU_DIRS[True]
    try:
        system, _ = load(path, fmu_resolver(folder, True, 3))
        _override(system, args)
        steps = max(1, round((system.stop - system.start) / system.step))
        flow = run_flow(system, min(FLOW_FRAMES, steps + 1))
    except AnimationError:
        return []                                   # nothing aerodynamic to draw
    except (CliError, BuildError, RunError, ScenarioError, OSError) as exc:  # the run's files are written
        print(f"{stem}: the flap and cp figure was not drawn: {exc}", file=sys.stderr)
        return []
    return [plot_flow(flow, out, stem)]


def run_animate(args) -> int:
    """The ``animate`` command."""
    from pathlib import Path

    from .master import RunError
    from .scenario import load
    from .system import ScenarioError
    try:
        import matplotlib  # noqa: F401 - the drawing's

        from .animate import FORMATS, AnimationError, default_suffix, run_flow, write
    except ImportError:
        raise CliError("animate needs matplotlib: pip install 'airfoil-cosim[plot]'") from None
    if args.fps < 1 or args.frames < 2:
        raise CliError(f"--fps {args.fps} and --frames {args.frames}: at least 1 frame per second and 2 frames")
    if args.stop is not None and not (math.isfinite(args.stop) and args.stop > 0):
        raise CliError(f"--stop {args.stop!r}: must be finite and > 0 (seconds)")
    path = scenario_path(args.scenario)
    try:
        system, info = load(path, fmu_resolver(args.fmu_dir or FMU_DIRS[True], True, 3))
    except ScenarioError as exc:
        raise CliError(str(exc)) from None
    if "sweep" in info:
        raise CliError(f"{info['name']} is a polar sweep: it has no flow in time to animate")
    out = Path(args.out or Path("results") / info["name"] / f"{info['name']}{default_suffix()}")
    if out.suffix.lower() not in FORMATS:
        raise CliError(f"--out {out}: write a {', '.join(FORMATS)} file")
    if args.stop is not None and args.stop <= system.start:
        raise CliError(f"--stop {args.stop:g}: must be after the scenario's start, {system.start:g} s")
    try:
        flow = run_flow(system, args.frames, args.stop, progress=_progress())
        written = write(flow, out, fps=args.fps, frame=args.frame)
    except (AnimationError, ScenarioError) as exc:
        raise CliError(str(exc)) from None
    except RunError as exc:
        raise CliError(f"{info['name']} stopped: {exc}: nothing was drawn") from None
    print(f"{info['name']}: {len(flow.times)} frames of t = {flow.times[0]:g} to {flow.times[-1]:g} s "
          f"({args.frame} frame); wrote {written}")
    return 0


def run_export_ssp(args) -> int:
    """The ``export-ssp`` command."""
    from .scenario import load
    from .ssp import export_ssp
    from .system import ScenarioError

    path = scenario_path(args.scenario)
    if args.fmi == 3:
        raise CliError("export-ssp: the SSP 1.0 archive is written with the FMI 2.0 FMUs: drop --fmi 3")
    try:
        system, info = load(path, fmu_resolver(fmu_folder(args), args.standalone, args.fmi))
        if "sweep" in info:
            raise ScenarioError("a sweep has no SSP form: export a coupled scenario")
        out = export_ssp(system, args.output, info["name"])
    except ScenarioError as exc:
        raise CliError(f"{path}: {exc}") from None
    except OSError as exc:
        raise CliError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KiB)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``airfoil-cosim`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    with warnings.catch_warnings():  # a warning is one line, like an error
        warnings.showwarning = lambda message, *rest: print(f"airfoil-cosim: warning: {message}", file=sys.stderr)
        return _dispatch(argv)


def _dispatch(argv: list[str]) -> int:
    from airfoil_model import AirfoilError

    try:
        args = _build_parser().parse_args(argv)
        if args.command is None:  # the main job on its embedded default: scenario E2
            args = _build_parser().parse_args(["run"])
        if args.command == "build":
            return run_build(args)
        if args.command == "run":
            return run_scenario(args)
        if args.command == "export-ssp":
            return run_export_ssp(args)
        if args.command == "animate":
            return run_animate(args)
        if args.command == "sweep":
            from .sweep_command import run as run_sweep
            return run_sweep(args, fmu_resolver)
        return run_polar(args)
    except (CliError, AirfoilError) as exc:
        print(f"airfoil-cosim: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("airfoil-cosim: interrupted", file=sys.stderr)
        return 130
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except Exception as exc:  # noqa: BLE001 - never a traceback on the command line
        print(f"airfoil-cosim: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
