"""Sweeps and Monte Carlo studies of a scenario on Dask distributed.

A sweep is a :class:`~orchestrator.system.System` and a list of *variants*: values for some of
its parameters (and inputs given a value), named ``component.parameter`` as in a scenario file,
with the ``_deg`` (``_deg_s``) suffix for degrees (degrees per second). Each variant is one
master run on a Dask worker process; each FMU file travels to each worker once, by content,
and is cached there. One row per variant: its values, ``status`` (``ok`` | ``failed``), a
one-line ``message``, the ``worker``, the run's wall time ``wall_s`` [s], and for every recorded
variable ``X`` its ``X.final``, ``X.min``, ``X.max`` and ``X.rms`` (time-weighted root mean
square over the run) in SI units, then any named metric (:class:`Metric`).

The engine is a :class:`distributed.LocalCluster` of worker processes, one thread each
(Python FMUs share their process's interpreter, so parallel runs need processes), or any
running Dask cluster through a :class:`distributed.Client`.
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import math
import os
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import fmu as fmulib
from .ranges import MAX_VARIANTS, SweepError, parse_range  # noqa: F401 - re-exported
from .system import ScenarioError, System
from .wiring import plan

STATUS_OK, STATUS_FAILED = "ok", "failed"
SAMPLING = ("sobol", "lhs")
# Suffix, factor to SI, and the SI unit the variable must have.
_DEGREE_SUFFIXES = (("_deg_s", math.pi / 180, "rad/s"), ("_deg", math.pi / 180, "rad"))
# The local cluster's settings: a variant that kills its worker fails once, not on every worker
# in turn; the workers' sampling profiler (every 10 ms) and their frequent monitors take the GIL
# from the run (the profiler alone slows it by about a third).
LOCAL_CONFIG = {"distributed.scheduler.allowed-failures": 0,
                "distributed.worker.profile.enabled": False,
                "distributed.admin.tick.interval": "500ms",
                "distributed.worker.memory.monitor-interval": "1s",
                "distributed.admin.system-monitor.interval": "2s"}


def _si_name(key: str) -> tuple[str, float, str | None]:
    """(variable name, factor to SI, the unit it needs) of a possibly degree-suffixed name."""
    for suffix, factor, unit in _DEGREE_SUFFIXES:
        if key.endswith(suffix):
            return key[: -len(suffix)], factor, unit
    return key, 1.0, None


@dataclass(frozen=True)
class Varied:
    """One varied name: ``name`` as written (``ctrl.delta_pos_deg``), the FMU variable it sets
    (``component``, ``variable``), the factor to SI, the variable's type, and its declared
    limits (SI, None: none)."""

    name: str
    component: str
    variable: str
    factor: float = 1.0
    kind: str = "Real"
    limits: tuple = (None, None)

    def si(self, value):
        """The value in the variable's own (SI) unit."""
        if self.kind == "String":
            return str(value)
        if self.kind in ("Integer", "Boolean"):
            return int(value)
        return float(value) * self.factor


def resolve(system: System, names, describe=fmulib.describe) -> dict[str, Varied]:
    """Check that every name can be varied in ``system`` and say what it sets.

    Parameters
    ----------
    system : System
    names : iterable of str
        ``component.parameter`` names (scenario convention, ``_deg`` suffix for degrees).
    describe : callable
        FMU path -> (variables, feedthrough inputs), see :func:`orchestrator.fmu.describe`.

    Raises
    ------
    SweepError
        A malformed name, an unknown component or variable, or one fixed by the system's
        structure: an output or local, a constant, or an input that a connection or a signal
        drives.
    """
    components = {c.name: c for c in system.components}
    connected = {conn.dst for conn in system.connections}
    out = {}
    described = {}
    for name in names:
        if not isinstance(name, str) or name.count(".") != 1 or not all(name.split(".")):
            raise SweepError(f"varied name {name!r} is not 'component.parameter'")
        comp, key = name.split(".")
        if comp not in components:
            raise SweepError(f"varied name {name}: unknown component {comp!r} "
                             f"(components: {', '.join(components)})")
        var, factor, unit = _si_name(key)
        if comp not in described:
            described[comp] = describe(components[comp].fmu)[0]
        v = described[comp].get(var)
        if v is None:
            raise SweepError(f"varied name {name}: component {comp!r} has no variable {var!r}")
        if v.causality not in ("parameter", "structuralParameter", "input") or v.variability == "constant":
            raise SweepError(f"varied name {name}: {var!r} is {v.variability} {v.causality}, fixed by the "
                             "model; only parameters and inputs given a value can be varied")
        if (comp, var) in connected or (comp, var) in system.signals:
            how = "a connection" if (comp, var) in connected else "a signal"
            raise SweepError(f"varied name {name}: input {comp}.{var} is driven by {how}, fixed by the "
                             "system's structure")
        if unit is not None and (v.type != "Real" or v.unit != unit):
            raise SweepError(f"varied name {name}: {var!r} is in {v.unit or v.type}, not {unit}: "
                             f"name it {comp}.{var}")
        if any(other.component == comp and other.variable == var for other in out.values()):
            raise SweepError(f"varied name {name}: {comp}.{var} is varied twice")
        out[name] = Varied(name, comp, var, factor, v.type, (v.min, v.max))
    return out


def check_value(var: Varied, value) -> None:
    """Refuse a value the variable cannot take (type, whole number, the FMU's declared range)."""
    where = f"varied name {var.name} = {value!r}"
    if var.kind == "String":
        if not isinstance(value, str):
            raise SweepError(f"{where}: {var.variable!r} takes text")
        return
    if isinstance(value, str):
        raise SweepError(f"{where}: {var.variable!r} is {var.kind}: expected a number")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SweepError(f"{where}: not a finite number")
    if var.kind in ("Integer", "Boolean") and float(value) != int(value):
        raise SweepError(f"{where}: {var.variable!r} is {var.kind}, not a whole number")
    lo, hi = var.limits
    si = var.si(value)
    if (lo is not None and si < lo) or (hi is not None and si > hi):
        rng = f"[{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}]"
        raise SweepError(f"{where}: {var.variable} = {si:g} is outside the FMU's range {rng} (SI)")


def grid(vary: dict[str, list]) -> list[dict]:
    """Every combination of the values (the first name varies slowest)."""
    names = list(vary)
    return [dict(zip(names, combo)) for combo in itertools.product(*(vary[n] for n in names))]


def sample(vary: dict[str, list], n: int, seed: int = 0, method: str = "sobol",
           integers: set[str] = frozenset()) -> list[dict]:
    """``n`` points of a scrambled Sobol' or Latin-hypercube design over each list's [min, max].

    Parameters
    ----------
    vary : dict
        name -> values (only their min and max are used), in the name's unit.
    n : int
        Number of points (>= 1). Sobol' designs are balanced for powers of two.
    seed : int
        Seed of the scrambling (the same seed gives the same points).
    method : {"sobol", "lhs"}
    integers : set of str
        Names whose values are rounded to whole numbers.
    """
    from scipy.stats import qmc

    if method not in SAMPLING:
        raise SweepError(f"sampling {method!r}: expected one of {', '.join(SAMPLING)}")
    if not (isinstance(n, int) and 1 <= n <= MAX_VARIANTS):
        raise SweepError(f"samples = {n!r}: expected a whole number from 1 to {MAX_VARIANTS}")
    names = list(vary)
    for name in names:
        if any(isinstance(v, str) for v in vary[name]):
            raise SweepError(f"varied name {name}: text values cannot be sampled; list them as a grid")
    engine = qmc.Sobol(len(names), scramble=True, seed=seed) if method == "sobol" else \
        qmc.LatinHypercube(len(names), seed=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # Sobol' balance for n not a power of two
        unit = engine.random(n)
    lo = np.array([min(vary[k]) for k in names], dtype=float)
    hi = np.array([max(vary[k]) for k in names], dtype=float)
    points = qmc.scale(unit, lo, hi) if np.all(hi > lo) else lo + unit * (hi - lo)
    out = []
    for row in points:
        out.append({k: (float(round(x)) if k in integers else float(x)) for k, x in zip(names, row)})
    return out


def apply(system: System, variant: dict, varied: dict[str, Varied]) -> System:
    """A copy of ``system`` with the variant's values set (converted to SI)."""
    out = copy.deepcopy(system)
    comps = {c.name: c for c in out.components}
    for name, value in variant.items():
        var = varied[name]
        comps[var.component].parameters[var.variable] = var.si(value)
    return out


# ---------------------------------------------------------------------------- metrics
#: The statistics a metric takes of a recorded series (see :func:`statistic`).
STATS = ("final", "initial", "min", "max", "mean", "rms", "change", "range", "absmax", "std", "decrement",
         "frequency")


@dataclass(frozen=True)
class Metric:
    """A named figure of one recorded variable over a time window.

    Parameters
    ----------
    name : str
        Column name in ``sweep.csv``.
    of : str
        Recorded variable, ``component.variable``.
    stat : str
        One of :data:`~orchestrator.sweep.STATS`: final, initial, min, max, mean and rms (time-weighted), change
        (final - initial), range (max - min), absmax, std (time-weighted), decrement (the
        logarithmic decrement of the oscillation's peaks about the mean: positive when it decays,
        negative when it grows [1]) and frequency (of those peaks [rad/s]).
    window : (float, float), optional
        Times [s] (inclusive); default the whole run.
    """

    name: str
    of: str
    stat: str = "final"
    window: tuple[float, float] | None = None

    def __post_init__(self):
        if self.stat not in STATS:
            raise SweepError(f"metric {self.name}: stat {self.stat!r}: expected one of {', '.join(STATS)}")
        if self.window is not None:
            w = self.window
            if len(w) != 2 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in w) or w[1] < w[0]:
                raise SweepError(f"metric {self.name}: window {list(w)!r} must be [t0, t1] with t0 <= t1 [s]")


def _time_mean(t, x):
    if x.size == 1 or t[-1] == t[0]:
        return float(x.mean())
    return float(np.trapezoid(x, t) / (t[-1] - t[0]))


def _peaks(t, x) -> tuple[float, float]:
    """(logarithmic decrement [1], angular frequency [rad/s]) of the peaks of x - mean(x): a line
    fitted to the logarithm of the peak values against their times; NaN with fewer than 3."""
    y = x - x.mean()
    k = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0)) + 1
    if k.size < 3:
        return math.nan, math.nan
    slope = np.polyfit(t[k], np.log(y[k]), 1)[0]
    period = float(np.mean(np.diff(t[k])))
    return float(-slope * period), 2 * math.pi / period


def statistic(t, x, stat: str) -> float:
    """One of :data:`~orchestrator.sweep.STATS` of the series x(t) (time-weighted by the trapezoid rule)."""
    if x.size == 0:
        return math.nan
    if stat == "final":
        return float(x[-1])
    if stat == "initial":
        return float(x[0])
    if stat == "min":
        return float(x.min())
    if stat == "max":
        return float(x.max())
    if stat == "mean":
        return _time_mean(t, x)
    if stat == "rms":
        return math.sqrt(max(_time_mean(t, x * x), 0.0))
    if stat == "change":
        return float(x[-1] - x[0])
    if stat == "range":
        return float(x.max() - x.min())
    if stat == "absmax":
        return float(np.abs(x).max())
    if stat in ("decrement", "frequency"):
        return _peaks(t, x)[0 if stat == "decrement" else 1]
    mean = _time_mean(t, x)
    return math.sqrt(max(_time_mean(t, (x - mean) ** 2), 0.0))


def metrics_of(result, metrics=()) -> dict[str, float]:
    """``X.final``, ``X.min``, ``X.max``, ``X.rms`` of every recorded X, then each metric."""
    t = np.asarray(result.times, dtype=float)
    table = result.table() if result.times else np.zeros((0, len(result.names)))
    out = {}
    for k, name in enumerate(result.names):
        x = table[:, k]
        for stat in ("final", "min", "max", "rms"):
            out[f"{name}.{stat}"] = statistic(t, x, stat)
    for m in metrics:
        if m.of not in result.names:
            out[m.name] = math.nan
            continue
        x = table[:, result.names.index(m.of)]
        if m.window is not None:
            keep = (t >= m.window[0] - 1e-12) & (t <= m.window[1] + 1e-12)
            out[m.name] = statistic(t[keep], x[keep], m.stat)
        else:
            out[m.name] = statistic(t, x, m.stat)
    return out


def recorded_names(system: System, describe=fmulib.describe) -> list[str]:
    """The names a run of ``system`` records (``component.variable``), from the FMUs'
    model descriptions alone."""
    desc = {c.name: describe(c.fmu) for c in system.components}
    wiring = plan(system, {n: d[0] for n, d in desc.items()}, {n: d[1] for n, d in desc.items()})
    return [f"{c}.{v}" for c, v in wiring.record]


def columns(varied_names, recorded, metrics=()) -> list[str]:
    """The columns of ``sweep.csv``, in order."""
    head = ["variant", *varied_names, "status", "message", "worker", "wall_s"]
    return head + [f"{x}.{s}" for x in recorded for s in ("final", "min", "max", "rms")] + [m.name for m in metrics]


# ----------------------------------------------------------------------- worker side
_WORKER_FMUS: dict[str, str] = {}


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:32]


def fmu_on_worker(digest: str, data: bytes) -> str:
    """The local path of an FMU sent by content: written once per machine (atomically, so
    worker processes that share a temporary folder share the file) and kept."""
    path = _WORKER_FMUS.get(digest)
    if path and os.path.exists(path):
        return path
    folder = Path(tempfile.gettempdir()) / "airfoil-cosim-fmus"
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{digest}.fmu"
    if not (target.exists() and target.stat().st_size == len(data)):
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".part")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, target)
    _WORKER_FMUS[digest] = str(target)
    return str(target)


def _worker_address() -> str:
    try:
        from distributed import get_worker
        return get_worker().address
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def run_variant(task: dict, *blobs: bytes) -> dict:
    """Run one variant (on a worker) and return its row; never raises for a failed run.

    ``task``: ``variant`` (index), ``values`` (name -> value as written), ``system`` (with
    each component's ``fmu`` replaced by the digest of its file), ``varied``, ``metrics``,
    ``keep_series``, ``digests`` (in the order of ``blobs``, the FMU files' bytes).
    """
    from .master import Master, RunError

    row = {"variant": task["variant"], **task["values"], "status": STATUS_FAILED, "message": "",
           "worker": _worker_address(), "wall_s": math.nan}
    series = None
    t0 = time.perf_counter()
    try:
        paths = {d: fmu_on_worker(d, b) for d, b in zip(task["digests"], blobs)}
        system = apply(task["system"], task["values"], task["varied"])
        for c in system.components:
            c.fmu = paths[c.fmu]
        try:
            result = Master(system).run()
            row["status"] = STATUS_OK
        except RunError as exc:
            result = exc.result
            row["message"] = " ".join(str(exc).split())
        row.update(metrics_of(result, task["metrics"]))
        if task["keep_series"]:
            series = result
    except (ScenarioError, fmulib.FMUCallError, OSError, ValueError) as exc:
        row["message"] = " ".join(f"{type(exc).__name__}: {exc}".split())
    row["wall_s"] = time.perf_counter() - t0
    return {"row": row, "series": series}


# ------------------------------------------------------------------------ client side
@dataclass
class Engine:
    """Where the variants run: a Dask client, and whether this module started its cluster."""

    client: object
    kind: str  # "local" or "scheduler"
    address: str
    workers: int
    _cluster: object = field(default=None, repr=False)

    @classmethod
    def start(cls, workers: int | None = None, scheduler: str | None = None, timeout: float = 10.0) -> Engine:
        """A LocalCluster of ``workers`` processes (default: the CPU count), or a client of the
        running scheduler at ``scheduler`` (``tcp://HOST:PORT``)."""
        import dask
        from distributed import Client, LocalCluster

        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=timeout)
            except (OSError, TimeoutError) as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            n = len(client.scheduler_info(n_workers=-1)["workers"])
            if n == 0:
                client.close()
                raise SweepError(f"the Dask scheduler at {scheduler} has no workers: start some with "
                                 f"'dask worker {scheduler} --nthreads 1'")
            return cls(client, "scheduler", scheduler, n)
        n = (os.cpu_count() or 1) if workers is None else int(workers)
        if n < 1:
            raise SweepError(f"workers = {workers!r}: expected 1 or more")
        import logging
        with dask.config.set(LOCAL_CONFIG):
            # No dashboard; its HTTP server (health checks) on a free port, not on 8787.
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None, silence_logs=logging.CRITICAL,
                                   scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
        client = Client(cluster, timeout=timeout)
        return cls(client, "local", cluster.scheduler_address, n, cluster)

    def close(self):
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def sweep(system: System, variants: list[dict], client=None, workers: int | None = None,
          metrics=(), keep_series: bool = False, on_result=None, skip=frozenset()) -> list[dict]:
    """Run every variant of ``system`` on Dask and return the rows (see the module docstring).

    Parameters
    ----------
    system : System
        The scenario, with FMU paths; the variants' values replace its parameters.
    variants : list of dict
        Each ``{name: value}``, names as in a scenario file (``ctrl.delta_pos_deg``).
    client : distributed.Client, optional
        A running cluster's client; default a LocalCluster of ``workers`` processes, started
        and stopped here.
    workers : int, optional
        Worker processes of the LocalCluster (default: the CPU count).
    metrics : sequence of Metric
        Further columns over a time window.
    keep_series : bool
        Also return each run's :class:`~orchestrator.results.Result` (``on_result``'s second
        argument).
    on_result : callable, optional
        ``on_result(row, series)`` as each variant finishes (in completion order).
    skip : set of int
        Variant indices not to run (e.g. already done).

    Returns
    -------
    list of dict
        The rows of the variants run, in variant order.

    Raises
    ------
    SweepError
        A name that cannot be varied or a value out of the FMU's range, before anything runs.
    """
    names = list(dict.fromkeys(k for v in variants for k in v))
    varied = resolve(system, names)
    for v in variants:
        for name, value in v.items():
            check_value(varied[name], value)
    engine = None if client is not None else Engine.start(workers)
    try:
        return _submit(engine.client if engine else client, system, variants, varied, list(metrics),
                       keep_series, on_result, set(skip))
    finally:
        if engine is not None:
            engine.close()


def _submit(client, system, variants, varied, metrics, keep_series, on_result, skip):
    from distributed import as_completed

    blobs, digests, shipped = {}, {}, copy.deepcopy(system)
    for c in shipped.components:
        path = os.path.abspath(c.fmu)
        if path not in digests:
            data = Path(path).read_bytes()
            digests[path] = _digest(data)
            blobs[digests[path]] = data
        c.fmu = digests[path]
    order = list(blobs)
    futures_of_blobs = [client.scatter(blobs[d], broadcast=True, hash=True) for d in order]
    futures = {}
    for k, values in enumerate(variants):
        if k in skip:
            continue
        task = {"variant": k, "values": dict(values), "system": shipped, "varied": varied,
                "metrics": metrics, "keep_series": keep_series, "digests": order}
        fut = client.submit(run_variant, task, *futures_of_blobs, pure=False,
                            key=f"airfoil-cosim-variant-{k}-{os.urandom(4).hex()}")
        futures[fut] = (k, values)
    rows = []
    try:
        for fut, out in as_completed(list(futures), with_results=True, raise_errors=False):
            k, values = futures[fut]
            if isinstance(out, BaseException) or not isinstance(out, dict):
                row = {"variant": k, **values, "status": STATUS_FAILED, "worker": "", "wall_s": math.nan,
                       "message": " ".join(f"worker lost running this variant ({type(out).__name__}: {out})"
                                           .split())}
                out = {"row": row, "series": None}
            rows.append(out["row"])
            if on_result is not None:
                on_result(out["row"], out["series"])
            fut.release()
    finally:
        client.cancel(list(futures))  # Ctrl-C or an error here: the rest is not run
    return sorted(rows, key=lambda r: r["variant"])
