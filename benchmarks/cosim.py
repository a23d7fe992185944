"""Co-simulation benchmark on scenario E1 (trimmed flight, dt = 0.01 s).

Run: ``python benchmarks/cosim.py [--steps N]`` (default 60,000: the paper's
600 s). Times the same run five ways and prints the ratios:

1. our master (Gauss–Seidel) through the three FMUs, in its compiled loop, and again in its
   Python loop (``Master(system, loop="python")``);
2. the direct in-process loop over the airfoil_model objects (same order, step),
   recording the same quantities at every step as the master does (u, w, q,
   theta, CL, CM and E1's requested h, x, V, alpha, h_dot): the same run;
3. a bare hand-written fmpy FMU2Slave loop on the same FMUs (no checks, no recording);
4. libcosim (libcosimpy, if installed) on the same FMUs.

Goals: E1 through the FMUs <= 6 s; FMU route <= 1.10x the direct loop;
our master <= 1.05x the bare loop and no slower than libcosim.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from array import array

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from airfoil_model import Airfoil, UnsteadyPanelSolver
from airfoil_model.dynamics import BodyParameters, RigidBody2D
from fmus.build import build_fmus
from orchestrator.master import Master
from tests.factories import scenario_system
from tests.fmu_helpers import OpenFMU


def direct(system, steps):
    aero_p = system.components[0].parameters
    p = system.components[1].parameters
    body = RigidBody2D(BodyParameters(p["m"], p["I"], p["rho"], p["chord"], p["span"], p["g"]),
                       p["u0"], p["w0"], p["q0"], p["theta0"], p["x0"], p["h0"])
    aero = UnsteadyPanelSolver(Airfoil.naca("4415", 100), hinge_x=0.75, x_ref=0.25, chord=1.0, rho=1.0)
    delta = aero_p["delta"]
    o = body.outputs()
    r = aero.initialize(o["u"], o["w"], o["q"], o["theta"], delta)
    times, values = [], array("d")  # stored as the master stores its results
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        body.step(0.01, r.cl, 0.0, r.cm)
        o = body.outputs()
        r = aero.step(0.01, o["u"], o["w"], o["q"], o["theta"], delta)
        # The same results as the master records (each distinct quantity once).
        times.append((k + 1) * 0.01)
        values.extend([o["u"], o["w"], o["q"], o["theta"], r.cl, r.cm, o["h"], o["x"], o["V"], o["alpha"],
                       o["h_dot"]])
    return time.perf_counter() - t0, time.process_time() - c0, values[-11 + 6]  # h of the last row


def bare(system, paths, steps):
    aero_p = dict(system.components[0].parameters)
    body_p = dict(system.components[1].parameters)
    a = OpenFMU(paths["Aerodynamics"], "aero")
    b = OpenFMU(paths["BodyDynamics"], "body")
    for f, params in ((a, aero_p), (b, body_p)):
        f.fmu.setupExperiment(startTime=0.0)
        f.fmu.enterInitializationMode()
        f.set(**params)
    b.fmu.exitInitializationMode()
    kin = [b.vr[n] for n in ("u", "w", "q", "theta")]
    a.fmu.setReal([a.vr[n] for n in ("u", "w", "q", "theta")], b.fmu.getReal(kin))
    a.fmu.exitInitializationMode()
    loads_out = [a.vr["CL"], a.vr["CM"]]
    loads_in = [b.vr["CL"], b.vr["CM"]]
    kin_in = [a.vr[n] for n in ("u", "w", "q", "theta")]
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        b.fmu.setReal(loads_in, a.fmu.getReal(loads_out))
        b.fmu.doStep(k * 0.01, 0.01)
        a.fmu.setReal(kin_in, b.fmu.getReal(kin))
        a.fmu.doStep(k * 0.01, 0.01)
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    h = b.get("h")
    a.close()
    b.close()
    return elapsed, cpu, h


def libcosim(system, paths, steps):
    try:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave
    except ImportError:
        return None
    from fmpy import read_model_description
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=int(0.01 * 1e9))
    idx, vr = {}, {}
    for c in system.components:
        model = {"aero": "Aerodynamics", "body": "BodyDynamics"}[c.name]
        idx[c.name] = ex.add_local_slave(CosimLocalSlave(fmu_path=str(paths[model]), instance_name=c.name))
        md = read_model_description(str(paths[model]))
        vr[c.name] = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
        for name, value in c.parameters.items():
            ref, typ = vr[c.name][name]
            {"Real": ex.real_initial_value, "Integer": ex.integer_initial_value,
             "String": ex.string_initial_value, "Boolean": ex.boolean_initial_value}[typ](idx[c.name], ref, value)
    for conn in system.connections:
        ex.connect_real_variables(idx[conn.src[0]], vr[conn.src[0]][conn.src[1]][0],
                                  idx[conn.dst[0]], vr[conn.dst[0]][conn.dst[1]][0])
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    t0 = time.perf_counter()
    ex.simulate_until(target_time=int(round(steps * 0.01 * 1e9)))
    elapsed = time.perf_counter() - t0
    h = obs.last_real_values(idx["body"], [vr["body"]["h"][0]])[0]
    _KEEP.append((ex, obs))  # destroying a libcosim execution here can crash (see the FMU tests)
    return elapsed, h


_KEEP = []


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=60000)
    parser.add_argument("--repeat", type=int, default=5, help="interleaved repeats; medians are printed")
    args = parser.parse_args()
    import statistics
    with tempfile.TemporaryDirectory() as tmp:
        paths = {p.stem: p for p in build_fmus(tmp)}
        system, _ = scenario_system("E1", paths, stop=args.steps * 0.01)
        routes = ("master", "python", "direct", "bare")
        wall, cpu, total = {k: [] for k in routes}, {k: [] for k in routes}, []
        for _ in range(args.repeat):  # the master and the direct loop one after the other: the ratio's pair
            result = Master(system).run()
            wall["master"].append(result.stats["step_time"])  # the stepping loop, like the others
            cpu["master"].append(result.stats["step_cpu_time"])
            total.append(result.stats["wall_time"])
            t, c, h_direct = direct(system, args.steps)
            wall["direct"].append(t)
            cpu["direct"].append(c)
            python = Master(system, loop="python").run().stats
            wall["python"].append(python["step_time"])
            cpu["python"].append(python["step_cpu_time"])
            t, c, h_bare = bare(system, paths, args.steps)
            wall["bare"].append(t)
            cpu["bare"].append(c)
        med = statistics.median
        t_master, t_python, t_direct, t_bare = (med(wall[k]) for k in routes)
        t_total = med(total)

        def ratio(a, b, clock=wall):  # per interleaved repeat, then their median: drifts cancel
            r = sorted(x / y for x, y in zip(clock[a], clock[b]))
            return med(r), r[0], r[-1]

        r_direct, r_lo, r_hi = ratio("master", "direct")
        c_direct, c_lo, c_hi = ratio("master", "direct", cpu)
        r_python = ratio("python", "direct")[0]
        r_bare = ratio("master", "bare")[0]
        lc = libcosim(system, paths, args.steps)
        print(f"E1, {args.steps} steps of 0.01 s, NACA 4415, 100 panels; medians of {args.repeat} "
              "interleaved repeats (ratios: median of the per-repeat ratios; libcosim: one run)")
        print(f"our master through the FMUs: {t_master:7.2f} s   stepping in its {result.stats['loop']} loop "
              f"({t_total:.2f} s with loading and initialization; goal <= 6 s for 60,000 steps)")
        print(f"  the same in its Python loop: {t_python:5.2f} s   (/ direct = {r_python:.3f})")
        print(f"direct in-process loop:      {t_direct:7.2f} s   FMU route / direct = {r_direct:.3f} "
              f"(goal <= 1.10; repeats {r_lo:.3f}-{r_hi:.3f}); in CPU time {c_direct:.3f} ({c_lo:.3f}-{c_hi:.3f})")
        print(f"bare fmpy loop:              {t_bare:7.2f} s   master / bare = {r_bare:.3f} (goal <= 1.05)")
        if lc:
            print(f"libcosim:                    {lc[0]:7.2f} s   master / libcosim = {t_master / lc[0]:.3f} "
                  "(goal <= 1)")
        per = [1e6 * x / args.steps for x in (t_master, t_direct, t_bare)]
        fixed, fixed_cpu = (1e6 * med(m - d for m, d in zip(clock["master"], clock["direct"])) / args.steps
                            for clock in (wall, cpu))  # per repeat, as the ratios
        print(f"per step: master {per[0]:.1f} us, direct {per[1]:.1f} us, bare {per[2]:.1f} us; the FMU route's "
              f"fixed cost {fixed:.1f} us per step (master - direct, median of the repeats; in CPU time "
              f"{fixed_cpu:.1f} us)")
        h_m = result.column("body.h")[-1]
        print(f"final altitude: master {h_m:.9f}, direct {h_direct:.9f}, bare {h_bare:.9f}"
              + (f", libcosim {lc[1]:.9f}" if lc else ""))


if __name__ == "__main__":
    main()
