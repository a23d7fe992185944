"""The standalone FMUs against the Python FMUs, measured in the same run.

Run: ``python benchmarks/standalone.py [--repeats N]``. Builds both flavours into a temporary
folder (timed), then prints medians over N repeats (default 5), interleaved:

- the Aerodynamics FMU's fmi2DoStep in a plain C host (``benchmarks/fmu_step.c``, compiled
  here): the two reference cases of ``benchmarks/unsteady.py --cases`` (trimmed flight, the busy
  free wake; goals <= 20 and <= 120 us), per step, median over the late steps;
- its instantiation in that host (fmi2Instantiate to fmi2ExitInitializationMode with NACA 4415,
  100 panels; goal <= 50 ms), and the first dlopen;
- E1 (600 s, 60,000 steps) through each flavour with our master (goal <= 2 s standalone);
- the FMUs' sizes.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from fmpy import read_model_description

from fmus.build import build_fmus
from orchestrator.master import Master
from tests.factories import scenario_system
from tests.fmi_hosts import BARE_ENV, FMI_HEADERS

HERE = Path(__file__).resolve().parent
TRIMMED_STEPS, BUSY_STEPS = 3000, 2000


def compile_timer(folder: Path) -> Path:
    exe = folder / "fmu_step"
    subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(HERE / "fmu_step.c"),
                    f"-I{FMI_HEADERS}", "-ldl", "-lm"], check=True)
    return exe


def unzip(fmu: Path, folder: Path) -> tuple[Path, str, str, str]:
    """The FMU extracted: (binary, resource URI, GUID, value references of the timer's inputs)."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    md = read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    refs = ",".join(str(vr[n]) for n in ("airfoil", "n_panels", "rho", "u", "w", "q", "theta", "delta"))
    return (folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so",
            (folder / "resources").as_uri(), md.guid, refs)


def trim_inputs() -> list[str]:
    """E1's trim, the inputs of the trimmed case (as benchmarks/unsteady.py computes them)."""
    from airfoil_model import Airfoil
    from airfoil_model.trim import trim_alpha_delta, trim_cg_speed
    from tests.factories import paper_body_parameters
    airfoil, params = Airfoil.naca("4415", 100), paper_body_parameters()
    trim = trim_alpha_delta(airfoil, params, trim_cg_speed(airfoil, params).speed, 0.25)
    return [repr(trim.u), repr(trim.w), repr(trim.theta), repr(trim.delta)]


def c_host_case(exe: Path, unzipped, case: str, trim: list[str]) -> dict:
    binary, uri, guid, refs = unzipped
    steps = TRIMMED_STEPS if case == "trimmed" else BUSY_STEPS
    args = [str(exe), str(binary), uri, guid, case, str(steps), refs, *(trim if case == "trimmed" else [])]
    out = subprocess.run(args, capture_output=True, text=True, check=True, env=BARE_ENV, timeout=600).stdout
    rows = {line.split()[0]: [float(x) for x in line.split()[1:]] for line in out.splitlines()}
    late = rows["steps_s"][500:] if case == "trimmed" else rows["steps_s"][steps // 2:]
    return {"step": statistics.median(late), "instantiate": rows["instantiate_s"][0], "load": rows["load_s"][0]}


def e1_run(fmus: dict) -> tuple[float, int]:
    system, _ = scenario_system("E1", fmus)
    t0 = time.perf_counter()
    result = Master(system).run()
    return time.perf_counter() - t0, len(result.times)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        t0 = time.perf_counter()
        python = {p.stem: p for p in build_fmus(tmp / "python")}
        t_python = time.perf_counter() - t0
        t0 = time.perf_counter()
        standalone = {p.stem: p for p in build_fmus(tmp / "standalone", standalone=True)}
        t_standalone = time.perf_counter() - t0
        flavours = {"standalone": standalone, "python": python}
        sizes = {k: ", ".join(f"{m} {p.stat().st_size / 1024:.0f} KiB" for m, p in sorted(f.items()))
                 for k, f in flavours.items()}
        exe = compile_timer(tmp)
        unzipped = {k: unzip(f["Aerodynamics"], tmp / f"aero_{k}") for k, f in flavours.items()}
        trim = trim_inputs()
        runs = {(k, case): [] for k in flavours for case in ("trimmed", "busy")}
        e1 = {k: [] for k in flavours}
        for _ in range(args.repeats):
            for k in flavours:
                for case in ("trimmed", "busy"):
                    runs[(k, case)].append(c_host_case(exe, unzipped[k], case, trim))
                e1[k].append(e1_run(flavours[k]))

    def med(k, case, what):
        return statistics.median(r[what] for r in runs[(k, case)])

    print(f"build: Python FMUs {t_python:.1f} s, standalone FMUs (linux64 and win64 where mingw-w64 is) "
          f"{t_standalone:.1f} s")
    for k in flavours:
        print(f"sizes, {k}: {sizes[k]}")
    print(f"Aerodynamics fmi2DoStep in a plain C host, median per step ({args.repeats} runs, medians of their "
          "late steps):")
    goal = {"trimmed": 20, "busy": 120}
    label = {"trimmed": f"trimmed flight (NACA 4415, 100 panels, dt 0.01 s, E1's trim), {TRIMMED_STEPS} steps",
             "busy": f"busy free wake (V 30 m/s, dt 0.002 s, 2 deg pitch, k = 0.2), {BUSY_STEPS} steps"}
    for case in ("trimmed", "busy"):
        sa, py = med("standalone", case, "step"), med("python", case, "step")
        spread = [r["step"] * 1e6 for r in runs[("standalone", case)]]
        print(f"  {label[case]}: standalone {sa * 1e6:.1f} us (goal <= {goal[case]}; runs {min(spread):.1f}-"
              f"{max(spread):.1f}), Python FMU {py * 1e6:.1f} us; Python / standalone {py / sa:.2f}x")
    inst = {k: statistics.median(r["instantiate"] for case in ("trimmed", "busy") for r in runs[(k, case)])
            for k in flavours}
    load = {k: statistics.median(r["load"] for case in ("trimmed", "busy") for r in runs[(k, case)]) for k in flavours}
    print(f"Aerodynamics instantiation (fmi2Instantiate to fmi2ExitInitializationMode, 100 panels), median: "
          f"standalone {inst['standalone'] * 1e3:.1f} ms (goal <= 50), Python FMU {inst['python'] * 1e3:.0f} ms "
          f"(starts the interpreter, imports numpy and scipy); dlopen {load['standalone'] * 1e3:.2f} ms / "
          f"{load['python'] * 1e3:.2f} ms")
    t_sa, n = statistics.median(t for t, _ in e1["standalone"]), e1["standalone"][0][1]
    t_py = statistics.median(t for t, _ in e1["python"])
    print(f"E1 (600 s, {n - 1} steps) with our master, median of {args.repeats}: standalone {t_sa:.2f} s (goal <= 2), "
          f"Python FMUs {t_py:.2f} s; Python / standalone {t_py / t_sa:.2f}x")


if __name__ == "__main__":
    main()
