"""The ``airfoil-cosim sweep`` command: a scenario's variants on Dask, their table, summary and
plots (see :mod:`orchestrator.sweep` for the engine, :mod:`orchestrator.sweep_spec` for the
sweep file)."""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from . import sweep as sw
from . import sweep_files as files
from .sweep_spec import SweepSpec, is_sweep_file, load_sweep_file, parse_vary


def add_parser(sub) -> None:
    """The ``sweep`` subcommand's options."""
    p = sub.add_parser(
        "sweep", help="run many variants of a scenario on Dask (local worker processes or a cluster)",
        description="Run every variant of a scenario (a full grid of the --vary lists, or --samples points "
                    "of a Sobol'/Latin-hypercube design) on Dask worker processes, and write one row per "
                    "variant to DIR/sweep.csv as each finishes. Exit status 1 when some variant failed.")
    p.add_argument("spec", help="scenario name or .toml file, or a sweep file (.toml with [vary])")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=VALUES",
                   help="component.parameter as in the scenario (_deg suffix for degrees) and its values: "
                        "START:STOP:STEP (STOP included) or A,B,C; repeat for more names")
    p.add_argument("--samples", type=int, default=None, help="N points of a design instead of the full grid")
    p.add_argument("--method", choices=sw.SAMPLING, default=None, help="design of --samples (default sobol)")
    p.add_argument("--seed", type=int, default=None, help="seed of the design (default 0)")
    engine = p.add_mutually_exclusive_group()
    engine.add_argument("--workers", type=int, default=None,
                        help="local worker processes (default: the CPU count)")
    engine.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on the Dask cluster of this scheduler (tcp://HOST:PORT) instead")
    p.add_argument("--stop", type=float, default=None, help="end time of every run [s] (default the scenario's)")
    p.add_argument("--out", default=None, help="results folder (default results/<scenario>-sweep)")
    p.add_argument("--resume", action="store_true", help="skip the variants already ok in DIR/sweep.csv")
    p.add_argument("--keep-series", action="store_true", help="also write each variant's time series")
    p.add_argument("--plot", action="store_true", help="metric maps as PNG (needs matplotlib)")
    from .cli_common import add_fmu_options
    add_fmu_options(p)


def _spec(args) -> SweepSpec:
    from .cli_common import scenario_path

    if str(args.spec).endswith(".toml") and Path(args.spec).exists() and is_sweep_file(args.spec):
        spec = load_sweep_file(args.spec)
        spec.vary.update(parse_vary(args.vary))
    else:
        scenario_path(args.spec)  # an unknown scenario is refused before anything else
        spec = SweepSpec(args.spec, parse_vary(args.vary))
    for attr in ("samples", "seed", "method", "stop"):
        if getattr(args, attr) is not None:
            setattr(spec, attr, getattr(args, attr))
    return SweepSpec(**vars(spec))  # checked again with the options applied


class _Progress:
    """variants done / total, failures, rate and ETA on a terminal; quiet otherwise."""

    def __init__(self, total: int, stream=None):
        self.total, self.done, self.failed = total, 0, 0
        self.stream, self.t0 = stream or sys.stderr, time.perf_counter()
        self.live = self.stream.isatty()

    def update(self, row):
        self.done += 1
        self.failed += row["status"] != sw.STATUS_OK
        if not self.live:
            return
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        bar = "#" * int(25 * self.done / max(self.total, 1))
        self.stream.write(f"\r[{bar:<25}] {self.done}/{self.total} variants, {self.failed} failed, "
                          f"{rate:.2f}/s, ETA {eta:.0f} s ")
        self.stream.flush()
        if self.done == self.total:
            self.stream.write("\n")


def run(args, fmu_resolver) -> int:
    """Run the ``sweep`` command; returns the exit status (raises CliError on bad input).
    ``fmu_resolver(folder, standalone, fmi)`` resolves the scenario's FMUs (``cli.fmu_resolver``:
    the CLI's entry module is the one that may build them)."""
    from .cli_common import CliError, fmu_folder, scenario_path
    from .scenario import load
    from .system import ScenarioError

    try:
        spec = _spec(args)
        path = scenario_path(spec.scenario)
        system, info = load(path, fmu_resolver(fmu_folder(args), args.standalone, args.fmi))
        if "sweep" in info:
            raise sw.SweepError(f"{path} is a polar ([sweep] table), not a coupled run")
        if spec.stop is not None:
            system.stop = float(spec.stop)
        varied = sw.resolve(system, list(spec.vary))
        integers = {n for n, v in varied.items() if v.kind in ("Integer", "Boolean")}
        variants = spec.variants(integers)
        for v in variants:
            for name, value in v.items():
                sw.check_value(varied[name], value)
        recorded = sw.recorded_names(system)
        for m in spec.metrics:
            if m.of not in recorded:
                raise sw.SweepError(f"metric {m.name}: {m.of} is not recorded (recorded: {', '.join(recorded)})")
        if args.workers is not None and args.workers < 1:
            raise sw.SweepError(f"--workers {args.workers}: expected 1 or more")
        out = Path(args.out or Path("results") / f"{info['name']}-sweep")
        columns = sw.columns(list(spec.vary), recorded, spec.metrics)
        kept = files.done_rows(out, columns, variants) if args.resume else {}
    except ScenarioError as exc:
        raise CliError(str(exc)) from None
    if args.plot:
        try:
            import matplotlib  # noqa: F401 - checked before the runs, used after
        except ImportError:
            raise CliError("--plot needs matplotlib: pip install 'airfoil-cosim[plot]'") from None
    try:  # the engine first: an unreachable scheduler is bad input, and nothing is written
        engine = sw.Engine.start(args.workers, args.scheduler)
    except sw.SweepError as exc:
        raise CliError(str(exc)) from None
    table = files.SweepTable(out, columns, kept)
    progress = _Progress(len(variants) - len(kept))
    wall0 = time.perf_counter()
    doc = {"spec": spec.to_dict(), "scenario_file": str(path), "columns": columns,
           "engine": {"kind": engine.kind, "address": engine.address, "workers": engine.workers}}
    interrupted = False
    try:
        with engine:
            def finished(row, series):
                table.add(row)
                if series is not None:
                    files.write_series(out, row["variant"], series)
                progress.update(row)
            sw.sweep(system, variants, client=engine.client, metrics=spec.metrics,
                     keep_series=args.keep_series, on_result=finished, skip=set(kept))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        table.close()
        rows = [table.rows[k] for k in sorted(table.rows)]
        failed = [r for r in rows if r["status"] != sw.STATUS_OK]
        doc["totals"] = {"variants": len(variants), "finished": len(rows), "ok": len(rows) - len(failed),
                         "failed": len(failed), "resumed": len(kept), "interrupted": interrupted,
                         "wall_s": time.perf_counter() - wall0,
                         "run_s": sum(r["wall_s"] for r in rows if isinstance(r.get("wall_s"), float)
                                      and r["variant"] not in kept)}
        files.write_summary(out, doc)
    if interrupted:
        raise KeyboardInterrupt
    written = [out / files.TABLE, out / files.SUMMARY]
    if args.plot:
        from .plots import plot_sweep
        written += plot_sweep(rows, list(spec.vary), plot_metrics(spec, recorded, system), out, spec.is_grid)
    t = doc["totals"]
    print(f"{info['name']} sweep: {t['ok']} ok, {t['failed']} failed of {t['variants']} variants "
          f"({t['resumed']} resumed) in {t['wall_s']:.1f} s on {doc['engine']['workers']} worker(s); "
          f"wrote {', '.join(str(p) for p in written)}")
    if failed:
        first = failed[0]
        raise CliError(f"{len(failed)} of {len(variants)} variants failed (first: variant {first['variant']}: "
                       f"{first['message']}); all rows are in {out / files.TABLE}")
    return 0


def plot_metrics(spec: SweepSpec, recorded: list[str], system) -> list[str]:
    """The metrics the sweep file names, or each recorded variable's final value (an input fed
    by a connection is its source, so it is left out)."""
    if spec.metrics:
        return [m.name for m in spec.metrics]
    fed = {f"{c.dst[0]}.{c.dst[1]}" for c in system.connections}
    return [f"{x}.final" for x in recorded if x not in fed]
