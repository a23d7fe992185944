"""Fixture factories for running our FMUs in hosts other than fmpy: a plain C host (no Python in
it, compiled here), its plans, and sanitizer builds."""
from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import fmpy
from fmpy import read_model_description

HOST_SOURCE = Path(__file__).parent / "c_host" / "host.c"
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"
BARE_ENV = {"PATH": "/usr/bin:/bin"}  # what a tool started from a desktop may have: no Python in sight


def compile_host(folder: Path, flags: tuple[str, ...] = (), platform: str = "linux64") -> Path:
    """The plain C host of tests/c_host/host.c, compiled with warnings as errors (dlopen only):
    for linux64 with gcc, for win64 with mingw-w64 (statically linked: it runs under Wine)."""
    if platform == "win64":
        exe = folder / "host.exe"
        subprocess.run(["x86_64-w64-mingw32-gcc", "-Wall", "-Wextra", "-Werror", "-O2", "-static", *flags, "-o",
                        str(exe), str(HOST_SOURCE), f"-I{FMI_HEADERS}"], check=True, capture_output=True, text=True)
        return exe
    exe = folder / "host"
    subprocess.run(["gcc", "-Wall", "-Wextra", "-Werror", *flags, "-o", str(exe), str(HOST_SOURCE),
                    f"-I{FMI_HEADERS}", "-ldl"], check=True, capture_output=True, text=True)
    return exe


class Plan:
    """A C-host plan: FMU instances (each extracted into its own folder), start values,
    connections, recorded variables and runs (see tests/c_host/host.c)."""

    def __init__(self, folder: Path, platform: str = "linux64"):
        self.folder = folder
        self.platform = platform
        self.lines: list[str] = []
        self.md: dict[str, object] = {}

    def fmu(self, name: str, path, **start) -> Plan:
        unzipped = self.folder / f"fmu_{name}"
        if unzipped.exists():
            raise ValueError(f"instance name {name} used twice in one plan")
        with zipfile.ZipFile(path) as z:
            z.extractall(unzipped)
        md = read_model_description(str(unzipped))
        self.md[name] = md
        suffix = ".dll" if self.platform == "win64" else ".so"
        binary = unzipped / "binaries" / self.platform / f"{md.coSimulation.modelIdentifier}{suffix}"
        resources = (unzipped / "resources").as_uri()
        if self.platform == "win64":  # Wine maps the Unix root to drive Z:
            binary, resources = f"Z:{binary}", f"file:///Z:{unzipped / 'resources'}"
        self.lines.append(f"fmu {name} {binary} {resources} {md.guid}")
        for var, value in start.items():
            self.start(name, var, value)
        return self

    def var(self, name: str, var: str):
        return next(v for v in self.md[name].modelVariables if v.name == var)

    def start(self, name: str, var: str, value) -> Plan:
        v = self.var(name, var)
        kind = {"Real": "real", "Integer": "int", "Boolean": "bool", "String": "string"}[v.type]
        text = {"Real": repr(float(value)) if not isinstance(value, str) else value,
                "Integer": str(int(value)) if not isinstance(value, str) else value,
                "Boolean": str(int(bool(value))), "String": str(value)}[v.type]
        self.lines.append(f"{kind} {name} {v.valueReference} {text}")
        return self

    def connect(self, src: tuple[str, str], dst: tuple[str, str]) -> Plan:
        self.lines.append(f"connect {src[0]} {self.var(*src).valueReference} {dst[0]} "
                          f"{self.var(*dst).valueReference}")
        return self

    def record(self, name: str, *variables: str) -> Plan:
        for var in variables:
            self.lines.append(f"record {name} {self.var(name, var).valueReference}")
        return self

    def run(self, start: float, step: float, steps: int, repeat: int = 1) -> Plan:
        self.lines.append(f"run {start!r} {step!r} {steps} {repeat}")
        return self

    def maps(self) -> Plan:
        """Print how many of the host's mappings are a libpython (Linux)."""
        self.lines.append("maps")
        return self

    def clear(self) -> Plan:
        self.lines.append("clear")
        return self

    def remove(self, name: str) -> Plan:
        """Delete the extraction of FMU instance ``name`` (its folder), as hosts do after a run."""
        self.lines.append(f"remove {self.folder / f'fmu_{name}'}")
        return self

    def write(self) -> Path:
        path = self.folder / "plan.txt"
        path.write_text("\n".join(self.lines) + "\n")
        return path


def wine_env(prefix: Path) -> dict:
    """The environment of a run under Wine: its own prefix (made at the first run, a few seconds),
    no debug output."""
    return dict(BARE_ENV, WINEDEBUG="-all", WINEPREFIX=str(prefix), HOME=str(prefix.parent))


def run_host(exe: Path, plan: Plan, env: dict | None = None, timeout: float = 300):
    """Run the host on the plan (a win64 host under Wine, with ``env`` from :func:`wine_env`);
    returns (runs: list of rows of floats, status, stderr)."""
    cmd = ["wine", str(exe), str(plan.write())] if exe.suffix == ".exe" else [str(exe), str(plan.write())]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=BARE_ENV if env is None else env)
    runs: list[list[list[float]]] = []
    status = None
    for line in done.stdout.splitlines():
        if line.startswith("run "):
            runs.append([])
        elif line.startswith("status "):
            status = int(line.split()[1])
        elif line.startswith("libpython "):
            plan.python_mappings = int(line.split()[1])
        elif line.strip():
            runs[-1].append([float(x) for x in line.split()])
    if done.returncode not in (0, 1) or status is None:
        raise AssertionError(f"the C host died (exit {done.returncode}): {done.stdout[-2000:]}{done.stderr[-4000:]}")
    return runs, status, done.stderr


def sanitizer_env() -> dict:
    """The environment of a sanitized run: leaks not reported (the interpreter keeps its
    memory for the life of the process), any error fatal, one line per finding."""
    env = dict(BARE_ENV, ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:halt_on_error=1",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    return env


def system_plan(folder: Path, system, record=(), platform: str = "linux64") -> Plan:
    """A plan with the components, parameters and connections of an orchestrator System (the
    ``platform`` binaries of its FMUs)."""
    plan = Plan(folder, platform)
    for c in system.components:
        plan.fmu(c.name, c.fmu, **c.parameters)
    for conn in system.connections:
        plan.connect(conn.src, conn.dst)
    for comp, var in record:
        plan.record(comp, var)
    return plan


RECORD = [("body", "theta"), ("body", "q"), ("body", "h"), ("body", "u"), ("body", "w"), ("ctrl", "delta"),
          ("aero", "CL"), ("aero", "CM")]
_EXECUTIONS = []  # libcosim executions stay alive (see tests/test_fmu_libcosim.py)


def libcosim_and_master(system, name: str, archive, step_given: bool = False):
    """The system (its algorithm set to Jacobi) run by our master and, exported as an SSP
    archive at ``archive``, by libcosim: (record, libcosim rows, master rows), one row per step
    after the start, the columns those of ``record`` (RECORD entries of the system's components)."""
    import numpy as np
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    from orchestrator.master import Master
    from orchestrator.ssp import export_ssp
    log_output_level(CosimLogLevel.ERROR)
    system.algorithm = "jacobi"
    record = [(c, v) for c, v in RECORD if c in {comp.name for comp in system.components}]
    system.record = record
    ours = Master(system).run()
    path = export_ssp(system, archive, name)
    ex = (CosimExecution.from_ssp_file(str(path), step_size=int(round(system.step * 1e9))) if step_given
          else CosimExecution.from_ssp_file(str(path)))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    fmu_of = {c.name: c.fmu for c in system.components}
    vr = {(c, v): next(x.valueReference for x in read_model_description(str(fmu_of[c])).modelVariables
                       if x.name == v) for c, v in record}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    _EXECUTIONS.append((ex, obs))
    theirs = []
    for _ in range(len(ours.times) - 1):
        if not ex.step():
            raise AssertionError(f"libcosim failed to step {name} at t = {ex.status().current_time * 1e-9} s")
        theirs.append([obs.last_real_values(index[c], [vr[(c, v)]])[0] for c, v in record])
    if ex.status().current_time != int(round(system.stop * 1e9)):
        raise AssertionError(f"libcosim ended {name} at {ex.status().current_time} ns")
    mine = np.column_stack([ours.column(f"{c}.{v}") for c, v in record])[1:]
    return record, np.array(theirs), mine
