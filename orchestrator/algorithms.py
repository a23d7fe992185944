"""Co-simulation algorithms: how one macro step from t is taken.

Each algorithm is one class with the same interface, made with the master whose exchange
primitives it uses (``step_all``: set inputs, step every FMU, read outputs, returning the
name of the first FMU that discarded; ``save``/``restore``/``free`` of all FMU states;
``coupling_outputs``). ``advance(t, h)`` returns (step taken, next step) in seconds, or
raises :class:`~orchestrator.fmu.FMUCallError` naming the FMU that failed. A new algorithm
is one new class, listed in ``ALGORITHMS``. One whose ``fixed_step`` is true takes each
macro step as exactly ``step_all(t, h, jacobi)`` and raises :func:`discarded` for a discard,
nothing else: the master may then take many of its steps at once in its compiled loop.

- Gauss–Seidel: components step in the wiring's order; each one's inputs are set from the
  latest outputs, so a feedthrough component sees its sources' values at t + h.
- Jacobi: every component steps from the outputs at t.
- Adaptive: Gauss–Seidel steps whose coupling error is estimated by step doubling (one step
  h against two of h/2 from the same saved FMU states); a step is rejected and retried
  smaller when the error exceeds the tolerance or an FMU returns fmi2Discard, rolling every
  FMU back with fmi2SetFMUstate.
- Iterative (strong coupling): each macro step is repeated from the FMU states saved at t as
  Gauss–Seidel passes, the components that step first fed from an estimate of the coupling
  variables at t + h, until a pass reproduces the estimate (a fixed point, updated with
  Aitken's dynamic relaxation); it fails, naming the variables, when ``max_iterations``
  passes do not converge.
"""
from __future__ import annotations

import math


class CouplingError(RuntimeError):
    """The coupling variables of a macro step did not converge (message names them)."""


def discarded(master, name: str, t: float, note: str | None = None):
    """The error of a step from t [s] that the instance ``name`` discarded, with its last messages."""
    from . import fmu as fmulib  # here: the scenario checks and the CLI import this module, not fmpy

    messages = [m for _, m in master.instances[name].messages[-3:]]
    return fmulib.FMUCallError(name, "doStep", 2, t, ([note] if note else []) + messages)


class GaussSeidel:
    """Sequential steps in dependency order (see the module docstring)."""

    name = "gauss-seidel"
    rolls_back = False
    fixed_step = True
    jacobi = False

    def __init__(self, master):
        self.master = master

    def advance(self, t: float, h: float) -> tuple[float, float]:
        failed = self.master.step_all(t, h, self.jacobi)
        if failed:
            raise discarded(self.master, failed, t)
        return h, h


class Jacobi(GaussSeidel):
    """Parallel steps from the outputs at t."""

    name = "jacobi"
    jacobi = True


class Adaptive:
    """Step doubling on the coupling outputs with rollback (see the module docstring)."""

    name = "adaptive"
    rolls_back = True

    def __init__(self, master):
        s = master.system
        self.master = master
        self.tolerance = s.tolerance
        self.h_min = s.min_step or s.step * 1e-4
        self.h_max = s.max_step or s.step * 16
        self.rejected = 0

    def advance(self, t: float, h: float) -> tuple[float, float]:
        m = self.master
        while True:
            saved = m.save()
            failed = m.step_all(t, h, False)
            if not failed:
                big = m.coupling_outputs()
                m.restore(saved)
                failed = m.step_all(t, 0.5 * h, False) or m.step_all(t + 0.5 * h, 0.5 * h, False)
            if not failed:
                small = m.coupling_outputs()
                err = max((abs(a - b) / (self.tolerance * (1.0 + abs(b))) for a, b in zip(big, small)),
                          default=0.0)
                if err <= 1.0:
                    m.free(saved)
                    grow = min(2.0, 0.9 * (1.0 / max(err, 1e-10)) ** 0.5)
                    return h, min(self.h_max, max(h * grow, self.h_min))
            m.restore(saved)
            m.free(saved)
            self.rejected += 1
            if h <= self.h_min * (1 + 1e-12):
                name = failed or m.order[-1]
                raise discarded(m, name, t, "step rejected at the smallest step size")
            h = max(self.h_min, 0.5 * h)


class Iterative:
    """Fixed-point iteration of each macro step with Aitken relaxation (see the module docstring).

    Convergence: every coupling variable changes by at most ``tolerance`` times its scale (its
    largest magnitude so far in the run, at least 1e-12) between two passes. Aitken's factor
    (Irons & Tuck 1969; Küttler & Wall 2008) is computed on the scaled residuals and kept in
    [-2, 2]; the first pass of a step is the plain Gauss–Seidel step. (Block Jacobi passes
    would alternate which variables change, which stalls Aitken's factor.)

    A coupling variable that only feeds inputs without direct feedthrough (a load into a
    structure that integrates it over the step) is fed as the mean of its values at t and at
    t + h: the trapezoidal rule over the step, so the converged coupling is second order in h
    where holding either end value would be first order.
    """

    name = "iterative"
    rolls_back = True
    OMEGA_LIMIT = 2.0

    def __init__(self, master):
        s = master.system
        self.master = master
        self.tolerance = s.tolerance
        self.max_iterations = s.max_iterations
        self.iterations: list[int] = []
        self._scale: list[float] | None = None
        feeds = {}
        for c in s.connections:
            feeds.setdefault(c.src, []).append(c.dst[1] in master.instances[c.dst[0]].feedthrough_inputs)
        self._mean = [not any(feeds[src]) for src in dict.fromkeys(c.src for c in s.connections)]

    def advance(self, t: float, h: float) -> tuple[float, float]:
        m = self.master
        saved = m.save()
        try:
            x0 = m.coupling_outputs()
            x = list(x0)
            if self._scale is None:
                self._scale = [max(abs(v), 1e-12) for v in x]
            omega, r_prev = 1.0, None
            for it in range(1, self.max_iterations + 1):
                if it > 1:
                    m.restore(saved)
                m.set_coupling_outputs([0.5 * (a + b) if mean else b for a, b, mean in zip(x0, x, self._mean)])
                failed = m.step_all(t, h, False)
                if failed:
                    raise discarded(m, failed, t, f"in coupling iteration {it}")
                y = m.coupling_outputs()
                for k, v in enumerate(y):
                    if abs(v) > self._scale[k]:
                        self._scale[k] = abs(v)
                r = [(b - a) / sc for a, b, sc in zip(x, y, self._scale)]
                worst = max((abs(v) for v in r), default=0.0)
                if worst <= self.tolerance:
                    self.iterations.append(it)
                    return h, h
                if r_prev is not None:
                    dr = [a - b for a, b in zip(r, r_prev)]
                    den = sum(d * d for d in dr)
                    if den > 0.0:
                        omega = -omega * sum(a * d for a, d in zip(r_prev, dr)) / den
                        omega = max(-self.OMEGA_LIMIT, min(self.OMEGA_LIMIT, omega))
                x = [a + omega * rk * sc for a, rk, sc in zip(x, r, self._scale)]
                r_prev = r
            names = [n for n, v in zip(m.coupling_names, r) if abs(v) > self.tolerance]
            raise CouplingError(f"coupling did not converge in {self.max_iterations} iterations at t = {t:.6g} s "
                                f"(tolerance {self.tolerance:g}): {', '.join(names)} still change by up to "
                                f"{worst:.3g} of their scale")
        finally:
            m.free(saved)

    def statistics(self) -> dict:
        """Iterations per macro step: mean, largest, total."""
        n = self.iterations
        return {"iterations_mean": sum(n) / len(n) if n else math.nan, "iterations_max": max(n, default=0),
                "iterations_total": sum(n)}


ALGORITHMS = {cls.name: cls for cls in (GaussSeidel, Jacobi, Adaptive, Iterative)}
