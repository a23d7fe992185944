"""The standalone FMUs: the whole model compiled in, nothing else needed on the target machine;
the Python FMUs' variables and results; linux64, win64 under Wine, and built from their sources."""
import math
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from tests.factories import scenario_system
from tests.fmi_hosts import FMI_HEADERS, Plan, compile_host, run_host, system_plan, wine_env

MODELS = ("Aerodynamics", "BodyDynamics", "Controller", "TypicalSection")
WAGNER = {"airfoil": "NACA0012", "n_panels": 80, "start_mode": "impulsive", "u": 20.0, "w": 20.0 * math.tan(0.05)}
# Each FMU alone: (start values, recorded outputs, step [s], steps).
ALONE = {
    "Aerodynamics": (WAGNER, ("CL", "CD", "CM", "Gamma", "CL_pressure"), 0.005, 120),
    "BodyDynamics": ({"CL": 0.4, "CM": -0.01}, ("u", "w", "q", "theta", "h"), 0.01, 100),
    "Controller": ({"mode": "pid", "theta": -0.01, "q": 0.002}, ("delta",), 0.01, 100),
    "TypicalSection": ({"alpha0": 0.02, "h0": 0.01, "L": 5.0, "M": 0.3}, ("plunge", "pitch", "q"), 0.01, 100),
}
E2_RECORD = [("body", "theta"), ("body", "q"), ("body", "h"), ("body", "u"), ("ctrl", "delta"), ("aero", "CL"),
             ("aero", "CM"), ("aero", "CD")]


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(tmp_path_factory.mktemp("c_host"))


def alone_plan(folder, fmu, model, platform="linux64"):
    start, outputs, step, steps = ALONE[model]
    return Plan(folder, platform).fmu("m", fmu, **start).record("m", *outputs).run(0.0, step, steps, 2).maps()


def interface(path) -> str:
    """The modelDescription without what names the flavour: GUID, generation tool, execution
    tool and source list."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    for key in ("guid", "generationTool"):
        root.attrib.pop(key)
    cs = root.find("CoSimulation")
    cs.attrib.pop("needsExecutionTool")
    for child in list(cs):
        cs.remove(child)
    cs.text = None
    return ET.tostring(root, encoding="unicode")


@pytest.mark.parametrize("model", MODELS)
def test_the_interface_is_the_python_fmus(built_fmus, standalone_fmus, model):
    """Every variable (name, value reference, type, causality, variability, start, unit, range,
    description), the unit definitions, capabilities and ModelStructure are the Python FMU's."""
    assert interface(standalone_fmus[model]) == interface(built_fmus[model])
    ours, theirs = (read_model_description(str(f[model])) for f in (standalone_fmus, built_fmus))
    assert ours.guid != theirs.guid
    assert [(v.name, v.valueReference, v.start) for v in ours.modelVariables] == \
           [(v.name, v.valueReference, v.start) for v in theirs.modelVariables]


def listed_sources(path) -> list[str]:
    """The C files the modelDescription's SourceFiles list."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return [f.get("name") for f in root.iter("File")]


def needed_libraries(binary: Path) -> set[str]:
    out = subprocess.run(["readelf", "-d", str(binary)], capture_output=True, text=True, check=True).stdout
    return {line.split("[")[1].rstrip("]") for line in out.splitlines() if "(NEEDED)" in line}


@pytest.mark.parametrize("model", MODELS)
def test_nothing_but_its_binary_is_needed(standalone_fmus, model):
    """needsExecutionTool is false, the binary needs only libc and libm, the FMU carries no
    Python, its sources are the ones listed, and fmpy validates it without a finding."""
    path = standalone_fmus[model]
    md = read_model_description(str(path))
    assert md.coSimulation.needsExecutionTool is False
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
        z.extract(f"binaries/linux64/{model}.so", path.parent / f"{model}_bin")
    shipped = {n.split("/", 1)[1] for n in names if n.startswith("sources/") and n.endswith(".c")}
    assert set(listed_sources(path)) == shipped
    assert not any(n.endswith((".py", ".pyc")) or "python" in n.lower() for n in names)
    assert needed_libraries(path.parent / f"{model}_bin" / "binaries" / "linux64" / f"{model}.so") <= \
        {"libc.so.6", "libm.so.6"}
    assert validate_fmu(str(path)) == []


@pytest.mark.parametrize("model", MODELS)
def test_each_runs_in_a_bare_c_host_without_python(built_fmus, standalone_fmus, host, tmp_path, model):
    """A C host with an empty environment runs the standalone FMU twice in one process without
    ever mapping a libpython, and its outputs equal the Python FMU's in the same host bit for bit."""
    (tmp_path / "sa").mkdir(), (tmp_path / "py").mkdir()
    plan = alone_plan(tmp_path / "sa", standalone_fmus[model], model)
    runs, status, log = run_host(host, plan)
    assert status == 0, log
    assert plan.python_mappings == 0
    np.testing.assert_array_equal(runs[0], runs[1])
    python = alone_plan(tmp_path / "py", built_fmus[model], model)
    theirs, status, log = run_host(host, python)
    assert status == 0, log
    assert python.python_mappings > 0  # the check sees a libpython when there is one
    np.testing.assert_array_equal(runs[0], theirs[0])


def unzip_without_binaries(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    shutil.rmtree(folder / "binaries")
    return folder


def rezip(folder: Path, target: Path) -> Path:
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(folder.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(folder).as_posix())
    return target


@pytest.fixture(scope="module")
def rebuilt_from_sources(standalone_fmus, tmp_path_factory):
    """Each standalone FMU with its binary replaced by one gcc builds from its listed sources alone
    with no flags of ours (-shared -fPIC -O2, warnings as errors), the four compiled at once."""
    from concurrent.futures import ThreadPoolExecutor
    folder = tmp_path_factory.mktemp("rebuilt")

    def rebuild(model):
        unzipped = unzip_without_binaries(standalone_fmus[model], folder / model)
        listed = [unzipped / "sources" / f for f in listed_sources(standalone_fmus[model])]
        (unzipped / "binaries" / "linux64").mkdir(parents=True)
        subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-o",
                        str(unzipped / "binaries" / "linux64" / f"{model}.so"), *map(str, listed), "-lm"],
                       check=True, capture_output=True, text=True, timeout=300)
        return model, rezip(unzipped, folder / f"{model}.fmu")
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        return dict(pool.map(rebuild, MODELS))


@pytest.mark.parametrize("model", MODELS)
def test_plain_gcc_on_the_listed_sources_builds_the_same_model(standalone_fmus, rebuilt_from_sources, host, tmp_path,
                                                               model):
    """gcc with no flags of ours on the FMU's listed sources alone builds a binary whose run
    equals the shipped binary's bit for bit."""
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    ours, s1, log1 = run_host(host, alone_plan(tmp_path / "a", rebuilt_from_sources[model], model))
    shipped, s2, log2 = run_host(host, alone_plan(tmp_path / "b", standalone_fmus[model], model))
    assert s1 == s2 == 0, log1 + log2
    np.testing.assert_array_equal(ours[0], shipped[0])


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake (the 'test' extra) is not installed")
def test_fmpy_compiles_the_sources_with_all_warnings_and_the_result_is_the_same(standalone_fmus, tmp_path):
    """fmpy's build of a source FMU (CMake, Release, -Wall -Wextra -Wpedantic) compiles the
    Aerodynamics sources without a warning, and fmpy's simulation of the result equals the
    shipped binary's."""
    from fmpy import simulate_fmu
    folder = unzip_without_binaries(standalone_fmus["Aerodynamics"], tmp_path / "unzipped")
    log = tmp_path / "build.log"
    (tmp_path / "build").mkdir()
    env = dict(os.environ)
    env.pop("CFLAGS", None)
    with open(log, "w") as out:  # in a process of its own: the compiler's messages are read back
        done = subprocess.run([sys.executable, "-c", "import sys; from fmpy.build import build_platform_binary; "
                               "build_platform_binary(sys.argv[1], sys.argv[2], all_warnings=True)",
                               str(folder.resolve()), str((tmp_path / "build").resolve())],
                              stdout=out, stderr=subprocess.STDOUT, timeout=600, env=env)
    text = log.read_text()
    assert done.returncode == 0, text[-3000:]
    assert "warning:" not in text, text[-3000:]
    rebuilt = rezip(folder, tmp_path / "Aerodynamics.fmu")
    start = dict(WAGNER)
    kw = dict(start_values=start, stop_time=0.3, output_interval=0.005, output=["CL", "CM", "Gamma"],
              fmi_call_logger=None)
    ours = simulate_fmu(str(rebuilt), **kw)
    shipped = simulate_fmu(str(standalone_fmus["Aerodynamics"]), **kw)
    for name in ("CL", "CM", "Gamma"):
        np.testing.assert_array_equal(ours[name], shipped[name])


# -- win64 under Wine ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def wine(tmp_path_factory):
    """The standalone FMUs with their win64 DLLs, the C host cross-compiled for win64 and a Wine
    prefix of the module's own (stopped afterwards)."""
    if not (shutil.which("x86_64-w64-mingw32-gcc") and shutil.which("wine")):
        pytest.skip("mingw-w64 or Wine is not installed (Debian: gcc-mingw-w64-x86-64-win32 wine64 wine)")
    from fmus.build import build_fmus
    folder = tmp_path_factory.mktemp("wine")
    fmus = {p.stem: p for p in build_fmus(folder / "fmus", standalone=True, platforms=("linux64", "win64"))}
    env = wine_env(folder / "prefix")
    yield fmus, compile_host(folder, platform="win64"), env
    subprocess.run(["wineserver", "-k"], env=env, capture_output=True, timeout=60)


def dll_imports(dll: Path) -> set[str]:
    out = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(dll)], capture_output=True, text=True,
                         check=True).stdout
    return {line.split(":", 1)[1].strip().upper() for line in out.splitlines() if "DLL Name:" in line}


def relative_error(theirs, ours) -> float:
    theirs, ours = np.asarray(theirs)[:, 1:], np.asarray(ours)[:, 1:]
    scale = np.abs(ours).max(axis=0)
    return float((np.abs(theirs - ours) / np.where(scale > 0, scale, 1.0)).max())


@pytest.mark.parametrize("model", MODELS)
def test_each_win64_dll_runs_under_wine_like_linux64(wine, host, tmp_path, model):
    """The win64 DLL needs only Windows' own KERNEL32 and msvcrt; a win64 C host under Wine runs
    it twice (a Wagner start for the Aerodynamics) and equals the linux64 binary to 1e-10 of each
    output's scale (the C libraries round the last bit of atan2, log or exp differently)."""
    fmus, exe, env = wine
    with zipfile.ZipFile(fmus[model]) as z:
        z.extract(f"binaries/win64/{model}.dll", tmp_path / "dll")
    assert dll_imports(tmp_path / "dll" / "binaries" / "win64" / f"{model}.dll") <= {"KERNEL32.DLL", "MSVCRT.DLL"}
    (tmp_path / "w").mkdir(), (tmp_path / "l").mkdir()
    theirs, status, log = run_host(exe, alone_plan(tmp_path / "w", fmus[model], model, "win64"), env)
    assert status == 0, log
    np.testing.assert_array_equal(theirs[0], theirs[1])
    ours, status, log = run_host(host, alone_plan(tmp_path / "l", fmus[model], model))
    assert status == 0, log
    assert np.asarray(theirs[0]).shape == np.asarray(ours[0]).shape
    assert relative_error(theirs[0], ours[0]) <= 1e-10


def test_e2_closed_loop_under_wine_equals_linux64(wine, host, tmp_path):
    """E2 (bang-bang flight) for 5 s, the three win64 DLLs under Wine in the C host's Jacobi loop,
    equals the same loop of the linux64 binaries to 1e-10 of each output's scale."""
    fmus, exe, env = wine
    system, _ = scenario_system("E2", fmus, stop=5.0, algorithm="jacobi")
    steps = round(system.stop / system.step)
    (tmp_path / "w").mkdir(), (tmp_path / "l").mkdir()
    theirs, status, log = run_host(exe, system_plan(tmp_path / "w", system, E2_RECORD, "win64")
                                   .run(system.start, system.step, steps), env)
    assert status == 0, log
    ours, status, log = run_host(host, system_plan(tmp_path / "l", system, E2_RECORD)
                                 .run(system.start, system.step, steps))
    assert status == 0, log
    assert len(theirs[0]) == len(ours[0]) == steps + 1
    assert relative_error(theirs[0], ours[0]) <= 1e-10


def test_a_dat_file_at_a_non_ascii_path_reads_alike_on_windows(wine, host, tmp_path):
    """The win64 DLL reads a Selig file named by a UTF-8 path with non-ASCII letters given in
    Windows form (Z:\\...\\profil_ü.dat: FMI strings are UTF-8, Windows' fopen would take the ANSI
    code page), and flies on it as the linux64 binary does."""
    from airfoil_model import Airfoil
    fmus, exe, env = wine
    folder = tmp_path / "größe"
    folder.mkdir()
    section = Airfoil.naca("2412", 60)
    path = folder / "profil_ü.dat"
    path.write_text("NACA 2412 by points\n" + "".join(f"{x:.12f} {y:.12f}\n"
                                                    for x, y in zip(section.x[::-1], section.y[::-1])),
                    encoding="utf-8")
    start = dict(WAGNER, airfoil=str(path))
    runs = {}
    for platform, program, airfoil in (("linux64", host, str(path)),
                                       ("win64", exe, "Z:" + str(path).replace("/", "\\"))):
        (tmp_path / platform).mkdir()
        plan = Plan(tmp_path / platform, platform).fmu("m", fmus["Aerodynamics"], **dict(start, airfoil=airfoil)) \
            .record("m", "CL", "CM").run(0.0, 0.005, 40)
        # Wine names Unix files in the locale's encoding: a UTF-8 one, as Windows' NTFS holds UTF-16
        rows, status, log = run_host(program, plan, dict(env, LANG="C.UTF-8") if platform == "win64" else None)
        assert status == 0, log
        runs[platform] = rows[0]
    assert relative_error(runs["win64"], runs["linux64"]) <= 1e-10
    assert runs["linux64"][-1][1] > 0.2  # a cambered section at 2.9 deg lifts


# -- the same results as the Python FMUs, scenario by scenario ------------------------------------

HEAVY = {"E1", "F1", "F2", "G3"}  # 3-9 s a flavour


def scenario_names():
    from orchestrator.cli import SCENARIO_DIR
    return sorted(p.stem.split("_")[0] for p in SCENARIO_DIR.glob("*.toml"))


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in HEAVY else n
                                  for n in scenario_names()])
def test_every_output_of_every_scenario_equals_the_python_fmus(scenario_runs, name):
    """Every output of the scenario's every FMU at every recorded step equals the Python FMUs' run
    to 1e-12 relative (1e-12 absolute near zero); wake counts and shed-panel iterations are
    identical."""
    ours, theirs = scenario_runs(name, "standalone"), scenario_runs(name, "python")
    names, names_py = ours.names, theirs.names
    ours, theirs = ours.table(), theirs.table()
    assert names == names_py and ours.shape == theirs.shape
    counts = [k for k, n in enumerate(names) if n.endswith((".n_wake", ".shed_iterations"))]
    np.testing.assert_array_equal(ours[:, counts], theirs[:, counts])
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


# -- threads ----------------------------------------------------------------------------------------

def _runtime(name):
    path = subprocess.run(["gcc", f"-print-file-name={name}"], capture_output=True, text=True).stdout.strip()
    return os.path.isabs(path) and Path(path).exists()


def test_two_instances_in_two_threads_under_thread_sanitizer(standalone_fmus, tmp_path):
    """Two Aerodynamics instances (different panels and flows, impulsive starts shedding a wake)
    stepped at once from two threads give the results of the same runs one after the other, and
    ThreadSanitizer (the FMU's sources and the host compiled with it) reports no race."""
    if not _runtime("libtsan.so"):
        pytest.skip("gcc's ThreadSanitizer runtime is not installed")
    fmu = standalone_fmus["Aerodynamics"]
    folder = tmp_path / "fmu"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    flags = ["-O1", "-g", "-fsanitize=thread", "-Wall", "-Wextra", "-Werror"]
    binary = tmp_path / "aero_tsan.so"
    subprocess.run(["gcc", "-shared", "-fPIC", *flags, "-o", str(binary),
                    *sorted(map(str, (folder / "sources").glob("*.c"))), "-lm"], check=True, capture_output=True,
                   timeout=300)
    exe = tmp_path / "threads"
    subprocess.run(["gcc", *flags, "-pthread", "-o", str(exe), str(Path(__file__).parent / "c_host" / "threads.c"),
                    f"-I{FMI_HEADERS}", "-ldl"], check=True, capture_output=True, timeout=300)
    starts = ["i", vr["n_panels"], 60, 90, "s", vr["start_mode"], "impulsive", "impulsive", "r", vr["u"], 30.0, 25.0,
              "r", vr["w"], 1.5, 2.5]
    done = subprocess.run([str(exe), str(binary), (folder / "resources").as_uri(), md.guid, "0.01", "150",
                           str(vr["CL"]), *map(str, starts)], capture_output=True, text=True, timeout=600,
                          env={"PATH": "/usr/bin:/bin", "TSAN_OPTIONS": "halt_on_error=1 exitcode=66"})
    assert done.returncode == 0, done.stderr[-4000:]
    assert "ThreadSanitizer" not in done.stderr, done.stderr[-4000:]
    runs = {tuple(line.split()[:2]): [float(x) for x in line.split()[2:]] for line in done.stdout.splitlines()}
    for k in ("0", "1"):
        assert len(runs[("concurrent", k)]) == 150
        assert runs[("concurrent", k)] == runs[("sequential", k)]
    assert runs[("concurrent", "0")] != runs[("concurrent", "1")]
