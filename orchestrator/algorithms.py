"""Co-simulation algorithms: how one macro step from t is taken.

Each algorithm is one class with the same interface, made with the master whose exchange
primitives it uses (``step_all``: set inputs, step every FMU, read outputs, returning the
name of the first FMU that discarded; ``save``/``restore``/``free`` of all FMU states;
``coupling_outputs``). ``advance(t, h)`` returns (step taken, next step) in seconds, or
raises :class:`~orchestrator.fmu.FMUCallError` naming the FMU that failed. A new algorithm
is one new class, listed in ``ALGORITHMS``.

- Gauss–Seidel: components step in the wiring's order; each one's inputs are set from the
  latest outputs, so a feedthrough component sees its sources' values at t + h.
- Jacobi: every component steps from the outputs at t.
- Adaptive: Gauss–Seidel steps whose coupling error is estimated by step doubling (one step
  h against two of h/2 from the same saved FMU states); a step is rejected and retried
  smaller when the error exceeds the tolerance or an FMU returns fmi2Discard, rolling every
  FMU back with fmi2SetFMUstate.
"""
from __future__ import annotations


def _discarded(master, name: str, t: float, note: str | None = None):
    from . import fmu as fmulib  # here: the scenario checks and the CLI import this module, not fmpy

    messages = [m for _, m in master.instances[name].messages[-3:]]
    return fmulib.FMUCallError(name, "doStep", 2, t, ([note] if note else []) + messages)


class GaussSeidel:
    """Sequential steps in dependency order (see the module docstring)."""

    name = "gauss-seidel"
    rolls_back = False

    def __init__(self, master):
        self.master = master

    def advance(self, t: float, h: float) -> tuple[float, float]:
        failed = self.master.step_all(t, h, False)
        if failed:
            raise _discarded(self.master, failed, t)
        return h, h


class Jacobi(GaussSeidel):
    """Parallel steps from the outputs at t."""

    name = "jacobi"

    def advance(self, t: float, h: float) -> tuple[float, float]:
        failed = self.master.step_all(t, h, True)
        if failed:
            raise _discarded(self.master, failed, t)
        return h, h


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
                raise _discarded(m, name, t, "step rejected at the smallest step size")
            h = max(self.h_min, 0.5 * h)


ALGORITHMS = {cls.name: cls for cls in (GaussSeidel, Jacobi, Adaptive)}
