"""The ``airfoil-cosim`` command line.

``airfoil-cosim`` with no arguments runs the main job on its embedded
default (a NACA 4415 polar until the co-simulation lands). Errors are one
line on stderr and a non-zero exit status, never a traceback.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys

from . import __version__

EXIT_INPUT = 1  # bad input (file, designation, parameter)
EXIT_USAGE = 2  # bad command line (argparse's own code)
EXIT_INTERNAL = 3


class CliError(Exception):
    """A user-facing error: printed as one line, exit status EXIT_INPUT."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump
        raise CliError(f"{message} (see '{self.prog} --help')")


def parse_alpha(text: str) -> list[float]:
    """Angles [deg] from ``START:STOP:STEP`` (STOP included) or ``A,B,C``."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3:
                raise ValueError
            start, stop, step = parts
            if step == 0 or not all(map(math.isfinite, parts)):
                raise CliError(f"--alpha {text!r}: STEP must be finite and non-zero")
            count = (stop - start) / step
            if count < -1e-9:
                raise CliError(f"--alpha {text!r}: STEP {step:g} does not go from {start:g} to {stop:g}")
            n = int(math.floor(count + 1e-9)) + 1
            if n > 100000:
                raise CliError(f"--alpha {text!r}: {n} angles is more than 100000")
            return [round(start + k * step, 12) for k in range(n)]
        values = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise CliError(f"--alpha {text!r}: expected START:STOP:STEP or A,B,C in degrees") from None
    if not values or not all(map(math.isfinite, values)):
        raise CliError(f"--alpha {text!r}: expected finite angles in degrees")
    return values


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="airfoil-cosim",
                     description="Coupled aerodynamics, flight dynamics and control of a 2-D "
                                 "airfoil with a trailing-edge flap. With no command: a NACA 4415 "
                                 "polar.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    polar = sub.add_parser("polar", help="steady inviscid polar (Hess-Smith panel method)",
                           description="Steady Hess-Smith polar: CL (Kutta-Joukowski), CM "
                                       "(far field), CD (pressure integral, ideally 0).")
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
    build = sub.add_parser("build", help="build Aerodynamics.fmu, BodyDynamics.fmu, Controller.fmu",
                           description="Build the three FMI 2.0 co-simulation FMUs.")
    build.add_argument("--out", default="build/fmus", help="output folder (default build/fmus)")
    return parser


COLUMNS = ("alpha_deg", "cl", "cm", "cd", "cl_pressure", "cm_pressure")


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
    result = SteadyPanelSolver(airfoil).polar(alphas, moment_ref_x=args.moment_ref)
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
    from fmus.build import BuildError, build_fmus  # the CLI may dispatch to the build

    try:
        paths = build_fmus(args.out)
    except BuildError as exc:
        raise CliError(str(exc)) from None
    except OSError as exc:
        raise CliError(f"cannot write the FMUs to {args.out}: {exc.strerror or exc}") from None
    for path in paths:
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``airfoil-cosim`` console script."""
    from airfoil_model import AirfoilError

    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = _build_parser().parse_args(argv)
        if args.command is None:  # the main job on its embedded default
            args = _build_parser().parse_args(["polar"])
        if args.command == "build":
            return run_build(args)
        return run_polar(args)
    except (CliError, AirfoilError) as exc:
        print(f"airfoil-cosim: error: {exc}", file=sys.stderr)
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
