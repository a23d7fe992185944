"""Build the four FMUs: pythonfmu packaging, our FMU binary and Python bridge, a complete modelDescription.xml.

Each FMU carries the model code it was built with, vendored under a package
named after the content hash of the sources (``_afc_<hash>``), and a slave
script with a unique name per model and build. So FMUs of different builds
loaded in one process, or a host with its own ``airfoil_model``, never mix
code (all pythonfmu FMUs share one interpreter and one ``sys.modules``).
"""
from __future__ import annotations

import hashlib
import math
import os
import shutil
import subprocess
import sys
import tempfile
import uuid
import warnings
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
MODELS = {"Aerodynamics": "aerodynamics", "BodyDynamics": "body_dynamics", "Controller": "controller",
          "TypicalSection": "typical_section"}

# SI base-unit exponents of every unit the FMUs use, and display units.
UNITS = {
    "1": {}, "m": {"m": 1}, "s": {"s": 1}, "kg": {"kg": 1}, "rad": {"rad": 1},
    "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2}, "kg/m3": {"kg": 1, "m": -3},
    "kg.m2": {"kg": 1, "m": 2}, "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "m2/s": {"m": 2, "s": -1}, "rad/s": {"rad": 1, "s": -1}, "1/s": {"s": -1},
    "rad/m": {"rad": 1, "m": -1}, "rad.s/m": {"rad": 1, "s": 1, "m": -1},
    "rad/(m.s)": {"rad": 1, "m": -1, "s": -1}, "kg.m": {"kg": 1, "m": 1}, "N/m": {"kg": 1, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1}, "N.s/m": {"kg": 1, "s": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
}
DISPLAY = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("deg/s", 180.0 / math.pi)}
TOOL = "airfoil-cosim"  # the name of our ScalarVariable annotations


class BuildError(RuntimeError):
    """The FMUs could not be built (message says why)."""


def source_hash(extra: tuple[Path, ...] = ()) -> str:
    """Content hash of everything that goes into an FMU: the library, the adapters and the
    binary's sources, and any extra adapter files (``AFC_BUILD_TAG`` overrides it)."""
    if os.environ.get("AFC_BUILD_TAG"):
        return os.environ["AFC_BUILD_TAG"]
    h = hashlib.sha256()
    for folder in ("airfoil_model", "fmus"):
        for path in sorted((ROOT / folder).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".c", ".h") and "__pycache__" not in path.parts:
                h.update(str(path.relative_to(ROOT)).encode())
                h.update(path.read_bytes())
    for path in extra:
        h.update(Path(path).name.encode())
        h.update(Path(path).read_bytes())
    return h.hexdigest()[:12]


CFLAGS = ["-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror"]


def _compile(workdir: Path, sources, out_name: str, includes: list[str], libs: list[str]) -> Path:
    """Compile C sources of fmus/guard (names, or paths) into a shared library (warnings are
    errors; ``AFC_EXTRA_CFLAGS`` adds flags, e.g. the sanitizers for the tests)."""
    from airfoil_model.kernel_build import compile_library
    sources = [sources] if isinstance(sources, str) else sources
    paths = [HERE / "guard" / s if isinstance(s, str) else s for s in sources]
    try:
        return compile_library(paths, workdir / out_name, CFLAGS, "to build the FMU binary (install gcc)", includes,
                               libs)
    except RuntimeError as exc:
        raise BuildError(str(exc)) from None


def fmi_headers() -> Path:
    """The folder of the FMI 2.0 headers (fmpy's copy of the standard's)."""
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


def _bridges(workdir: Path) -> tuple[Path, Path]:
    """Compile the Python bridge (python_bridge.c, limited API) and the embedding library
    (python_embed.c, full API of this interpreter: it starts one in hosts without Python).
    Neither is linked with libpython."""
    import sysconfig
    guard_dir = str(HERE / "guard")
    python_h = Path(sysconfig.get_paths()["include"]) / "Python.h"
    if not python_h.exists():
        raise BuildError(f"the Python headers are missing ({python_h}): install the python3-dev package "
                         "of this interpreter")
    bridge = _compile(workdir, "python_bridge.c", "afc_python.so", [str(python_h.parent), guard_dir], [])
    embed = _compile(workdir, "python_embed.c", "afc_embed.so", [str(python_h.parent), guard_dir], [])
    return bridge, embed


def _front_binary(workdir: Path, model: str, cls, guid: str) -> Path:
    """The Python FMU's binary: the FMI front end (fmi2_front.c) over the Python backend
    (python_backend.c) with the model's variable table (generated from its declarations)."""
    from .cgen import variables_c
    table = workdir / f"{model}_variables.c"
    table.write_text(variables_c(model, cls.VARIABLES, guid, _declared_in(cls)))
    return _compile(workdir, ["fmi2_front.c", "front_common.c", "python_backend.c", table], f"{model}.so",
                    [str(fmi_headers()), str(HERE / "guard")], ["-ldl", "-lm", "-lpthread"])


def _declared_in(cls) -> str:
    """Where a model's declarations are (for the generated files' headers)."""
    return f"fmus/{cls.__module__.rsplit('.', 1)[-1]}.py"


def python_runtime() -> dict[str, str]:
    """The Python runtime a host without Python loads to run the FMUs: this interpreter's
    shared libpython (empty if it has none), its executable as given (a venv's python is
    not resolved to its base, so the venv's packages are found), version and prefix."""
    import sysconfig
    cfg = sysconfig.get_config_var
    names = [n for n in (cfg("INSTSONAME"), cfg("LDLIBRARY")) if n]
    folders = [Path(d) for d in (cfg("LIBDIR"), Path(sys.base_prefix) / "lib") if d]
    library = next((str(d / n) for d in folders for n in names
                    if ".so" in n and (d / n).is_file()), "")
    return {"library": library, "executable": sys.executable,
            "version": f"{sys.version_info.major}.{sys.version_info.minor}", "prefix": sys.prefix}


SCRIPT = '''"""Slave script of {model} (airfoil-cosim build {digest}): generated."""
try:
    from {package}.fmus.{module} import {model}
except ImportError as _exc:  # report what is missing through the logger
    import sys as _sys
    from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability
    from pythonfmu.enums import Fmi2Status
    from pythonfmu.variables import Integer

    _MISSING = getattr(_exc, "name", None) or ""
    if isinstance(_exc, ModuleNotFoundError) and _MISSING and not _MISSING.startswith("{package}"):
        _REASON = ("{model} needs the Python package %r in the interpreter %s (Python %d.%d): install it "
                   "with %s -m pip install %s" % (_MISSING.split(".")[0], _sys.executable,
                   _sys.version_info[0], _sys.version_info[1], _sys.executable, _MISSING.split(".")[0]))
    else:  # installing would not help: the FMU's own code or a broken package
        _REASON = ("{model} could not import its model code (%s: %s); the FMU's resources folder may be "
                   "incomplete or deleted, or a package of this interpreter is broken" %
                   (type(_exc).__name__, _exc))

    class {model}(Fmi2Slave):
        def __init__(self, **kwargs):
            kwargs.pop("real_buffer", None)
            kwargs.pop("guid", None)
            super().__init__(**kwargs)
            self.fmu_status = 2
            self.register_variable(Integer("fmu_status", causality=Fmi2Causality.local,
                                           variability=Fmi2Variability.discrete,
                                           getter=lambda: self.fmu_status))
            self.log(_REASON, Fmi2Status.error)

        def do_step(self, current_time, step_size):
            return False
'''


def _core_library(workdir: Path) -> Path:
    """The compiled model core (airfoil_model.kernel_build), which travels in the Python FMUs."""
    from airfoil_model.kernel_build import LIBRARY, compile_core
    try:
        return compile_core(workdir / LIBRARY)
    except RuntimeError as exc:
        raise BuildError(str(exc)) from None


def _vendor(tmp: Path, package: str, kernels: Path, extra: tuple[Path, ...] = ()) -> Path:
    """The library with its compiled core and the adapters (and extra adapter files) as the FMU's
    own package."""
    pkg = tmp / package
    pkg.mkdir()
    (pkg / "__init__.py").write_text('"""Model code vendored into an airfoil-cosim FMU."""\n')
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.so", "build.py", "guard", "native", "standalone.py",
                                    "cgen.py")  # the build's own parts: not needed at run time
    shutil.copytree(ROOT / "airfoil_model", pkg / "airfoil_model", ignore=ignore)
    shutil.copy(kernels, pkg / "airfoil_model" / kernels.name)
    shutil.copytree(HERE, pkg / "fmus", ignore=ignore)
    for path in extra:
        shutil.copy(path, pkg / "fmus" / Path(path).name)
    return pkg


def guid_of(model: str, digest: str, standalone: bool = False) -> str:
    """The GUID of a model's FMU of one build (and flavour)."""
    kind = "standalone/" if standalone else ""
    return "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"airfoil-cosim/{kind}{model}/{digest}")) + "}"


def units_and_categories(root, variables, cls, units: tuple[str, ...] = ()) -> None:
    """The UnitDefinitions of the units ``variables`` use (and ``units``), the LogCategories and
    the DefaultExperiment of a modelDescription (FMI 2.0 and 3.0 alike)."""
    defined = ET.SubElement(root, "UnitDefinitions")
    for name in sorted({v.unit for v in variables if v.unit} | set(units)):
        unit = ET.SubElement(defined, "Unit", {"name": name})
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
        if name in DISPLAY:
            ET.SubElement(unit, "DisplayUnit", {"name": DISPLAY[name][0], "factor": repr(DISPLAY[name][1])})
    cats = ET.SubElement(root, "LogCategories")
    for name, text in cls.log_categories.items():
        ET.SubElement(cats, "Category", {"name": name, "description": text})
    ET.SubElement(root, "DefaultExperiment", {"startTime": "0.0", "stopTime": "1.0", "stepSize": "0.01"})


def start_text(v) -> str:
    """A variable's start value as the modelDescription writes it."""
    if v.type == "Boolean":
        return "true" if v.start else "false"
    return repr(float(v.start)) if v.type == "Real" else str(v.start)


def unit_and_range(v) -> dict[str, str]:
    """A variable's unit, display unit and declared range, as attributes (FMI 2.0 and 3.0 alike)."""
    attrs = {}
    if v.type == "Real":
        if v.unit:
            attrs["unit"] = v.unit
        if v.display_unit:
            attrs["displayUnit"] = v.display_unit
    if v.type in ("Real", "Integer"):
        fmt = (lambda x: repr(float(x))) if v.type == "Real" else (lambda x: str(int(x)))
        if v.min is not None:
            attrs["min"] = fmt(v.min)
        if v.max is not None:
            attrs["max"] = fmt(v.max)
    return attrs


def model_description(model: str, cls, guid: str, digest: str, sources: tuple[str, ...] | None = None) -> bytes:
    """The modelDescription.xml of a model from its declarations: the Python FMU's, or (with the C
    ``sources`` listed) the standalone FMU's, which needs no execution tool."""
    from importlib.metadata import version

    from .glue import initial_dependencies
    tool = "airfoil-cosim build --standalone" if sources is not None else \
        f"airfoil-cosim build (pythonfmu {version('pythonfmu')})"
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model, "guid": guid,
        "description": cls.description, "author": "airfoil-cosim", "license": "MIT",
        "version": digest, "generationTool": tool,
        "variableNamingConvention": "flat", "numberOfEventIndicators": "0"})
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model, "needsExecutionTool": "false" if sources is not None else "true",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false"})
    if sources:  # a tool can compile the model for its own platform from these (FMI 2.0 section 4.3.1)
        files = ET.SubElement(cs, "SourceFiles")
        for name in sources:
            ET.SubElement(files, "File", {"name": name})
    units_and_categories(root, cls.VARIABLES, cls)
    mv = ET.SubElement(root, "ModelVariables")
    sv = ET.SubElement(mv, "ScalarVariable", {
        "name": "fmu_status", "valueReference": "0", "causality": "local", "variability": "discrete",
        "initial": "exact", "description": "0 ok, 1 last call discarded, 2 last call failed (see the log)"})
    ET.SubElement(sv, "Integer", {"start": "0"})
    for v in cls.VARIABLES:
        attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.initial:
            attrs["initial"] = v.initial
        node = ET.SubElement(mv, "ScalarVariable", attrs)
        typed = {"start": start_text(v)} if v.kind != "output" else {}
        ET.SubElement(node, v.type, {**typed, **unit_and_range(v)})
        if v.optional:  # a master may leave it at its start value (read by orchestrator.fmu)
            tool = ET.SubElement(ET.SubElement(node, "Annotations"), "Tool", {"name": TOOL})
            ET.SubElement(tool, "Input", {"optional": "true"})
    # ModelStructure from the declarations: a variable's index is its place in ModelVariables,
    # from 1 (fmu_status comes first).
    index = {v.name: k for k, v in enumerate(cls.VARIABLES, start=2)}
    deps = lambda names: " ".join(str(i) for i in sorted(index[n] for n in names))
    outputs = [v for v in cls.VARIABLES if v.kind == "output"]
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    for v in outputs:
        ET.SubElement(outs, "Unknown", {"index": str(index[v.name]), "dependencies": deps(v.depends)})
    init = ET.SubElement(ms, "InitialUnknowns")
    for v in outputs:
        ET.SubElement(init, "Unknown", {"index": str(index[v.name]),
                                        "dependencies": deps(initial_dependencies(cls.VARIABLES, v))})
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_fmus(out_dir: str | os.PathLike = "build/fmus", adapters: dict | None = None, standalone: bool = False,
               platforms=None, fmi=(2,)) -> list[Path]:
    """Build Aerodynamics.fmu, BodyDynamics.fmu, Controller.fmu and TypicalSection.fmu into ``out_dir``:
    the Python FMUs (the default), or the standalone ones (:mod:`fmus.standalone`).

    The build runs in a fresh interpreter: pythonfmu's builder imports the
    slave scripts, which must not meet (or leave behind) modules of FMUs that
    this process has loaded.

    Parameters
    ----------
    out_dir : path
        Folder for the ``.fmu`` files (made if missing).
    adapters : dict, optional
        ``{model name: adapter file}`` to build instead of the project's models (Python FMUs only):
        each file is a module like ``fmus/controller.py`` (a :class:`fmus.glue.ModelSlave` subclass
        named after the model, importing ``from .glue`` and ``from ._lib``), vendored beside them.
    standalone : bool
        Build the standalone FMUs: the models compiled in, no Python needed on the target.
    platforms : sequence of str, optional
        The standalone FMUs' binaries: ``linux64``, ``win64`` (default both; win64 where mingw-w64
        is installed).
    fmi : sequence of int
        FMI versions: 2 (default) and/or 3 (standalone only; into ``out_dir/fmi3``).

    Returns
    -------
    list of Path
        The FMU files.

    Raises
    ------
    BuildError
        With the builder's own message.
    """
    if standalone:
        from .standalone import DEFAULT_PLATFORMS, build_standalone
        if adapters:
            raise BuildError("adapters are Python models: build them as Python FMUs (standalone=False)")
        return build_standalone(out_dir, platforms or DEFAULT_PLATFORMS, fmi=fmi)
    if tuple(fmi) != (2,):
        raise BuildError("the Python FMUs are FMI 2.0 only: FMI 3.0 FMUs are standalone (add --standalone)")
    out = Path(out_dir).resolve()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    extra = [f"{m}={Path(p).resolve()}" for m, p in (adapters or {}).items()]
    done = subprocess.run([sys.executable, "-m", "fmus.build", str(out), *extra], capture_output=True,
                          text=True, env=env, cwd=str(ROOT))
    if done.returncode != 0:
        lines = [ln for ln in (done.stderr or done.stdout).strip().splitlines() if ln.strip()]
        raise BuildError(lines[-1] if lines else f"the FMU build failed (exit status {done.returncode})")
    for line in done.stderr.splitlines():
        if line.startswith("warning: "):
            warnings.warn(line[len("warning: "):], stacklevel=2)
    return [out / f"{m}.fmu" for m in (adapters or MODELS)]


def is_current(path: str | os.PathLike) -> bool:
    """Whether the FMU at ``path`` was built from the sources as they are now (its
    modelDescription carries the content hash of the build)."""
    try:
        with zipfile.ZipFile(path) as z:
            return f'version="{source_hash()}"'.encode() in z.read("modelDescription.xml")
    except (OSError, KeyError, zipfile.BadZipFile):
        return False


def ensure_built(out_dir: str | os.PathLike = "build/fmus", say=None, standalone: bool = False,
                 fmi: int = 2) -> list[Path]:
    """The project's FMUs in ``out_dir``, (re)built when one is missing or stale.

    Parameters
    ----------
    out_dir : path
        Their folder (the FMI 3.0 ones are in its ``fmi3/`` subfolder).
    say : callable, optional
        Called with a one-line message when a build starts.
    standalone : bool
        The standalone FMUs (for the platforms whose compilers this machine has).
    fmi : {2, 3}
        Their FMI version (3: standalone only).
    """
    out = Path(out_dir)
    paths = [fmu_path(out, m, fmi) for m in MODELS]
    if not all(p.exists() and is_current(p) and is_standalone(p) == standalone and fmi_version(p) == fmi
               for p in paths):
        if say:
            say(f"building the {'standalone ' if standalone else ''}{'FMI 3.0 ' if fmi == 3 else ''}FMUs into "
                f"{paths[0].parent}")
        paths = build_fmus(out, standalone=standalone, fmi=(fmi,))
    return paths


def fmu_path(out_dir, model: str, fmi: int = 2) -> Path:
    """Where the build puts a model's FMU of FMI version ``fmi`` in ``out_dir``."""
    return Path(out_dir) / ("fmi3" if fmi == 3 else "") / f"{model}.fmu"


def fmi_version(path: str | os.PathLike) -> int | None:
    """The FMI major version of the FMU at ``path`` (None if it cannot be read)."""
    try:
        with zipfile.ZipFile(path) as z:
            head = z.read("modelDescription.xml")[:2000]
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    return 3 if b'fmiVersion="3.0"' in head else 2 if b'fmiVersion="2.0"' in head else None


def is_standalone(path: str | os.PathLike) -> bool:
    """Whether the FMU at ``path`` is a standalone one (its model compiled in)."""
    try:
        with zipfile.ZipFile(path) as z:
            return b'needsExecutionTool="false"' in z.read("modelDescription.xml")
    except (OSError, KeyError, zipfile.BadZipFile):
        return False


def _build_here(out_dir, adapters: dict | None = None) -> list[Path]:
    """The build itself (run by :func:`build_fmus` in a subprocess)."""
    import importlib

    from pythonfmu.builder import FmuBuilder

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    extra = tuple(Path(p) for p in (adapters or {}).values())
    models = {m: Path(p).stem for m, p in adapters.items()} if adapters else MODELS
    digest = source_hash(extra)
    package = f"_afc_{digest}"
    built = []
    if not python_runtime()["library"]:
        print(f"warning: {sys.executable} has no shared libpython: the FMUs run in Python hosts (fmpy, "
              "libcosimpy), but C hosts need AFC_PYTHON_LIBRARY set to a CPython "
              f"{sys.version_info.major}.{sys.version_info.minor} built with --enable-shared", file=sys.stderr)
    with tempfile.TemporaryDirectory(prefix="afc_build_") as tmpd:
        tmp = Path(tmpd)
        bridges = _bridges(tmp)
        kernels = _core_library(tmp)
        for model, module in models.items():
            work = tmp / model
            work.mkdir()
            pkg = _vendor(work, package, kernels, extra)
            script = work / f"afc_{module}_{digest}.py"
            script.write_text(SCRIPT.format(model=model, module=module, package=package, digest=digest))
            sys.path.insert(0, str(work))
            try:
                fmu = Path(FmuBuilder.build_FMU(script, dest=work / "out", project_files=[pkg]))
                cls = getattr(importlib.import_module(f"{package}.fmus.{module}"), model)
            finally:
                sys.path.remove(str(work))
            target = out / f"{model}.fmu"
            guid = guid_of(model, digest)
            binary = _front_binary(work, model, cls, guid)
            _repack(fmu, target, model, cls, (binary, *bridges), digest, script.stem, package, guid)
            built.append(target)
            for name in [m for m in sys.modules if m.startswith(package) or m == script.stem]:
                del sys.modules[name]
    return built



def _repack(src: Path, dst: Path, model: str, cls, binaries, digest: str, module: str, package: str,
            guid: str) -> None:
    """Our modelDescription.xml, FMU binary, Python bridge and embedding library in place of
    pythonfmu's, the slave's names and the Python runtime record."""
    guard, bridge, embed = binaries
    runtime = "".join(f"{k}={v}\n" for k, v in python_runtime().items())
    tmp_dst = dst.with_suffix(".fmu.part")
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(tmp_dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            name = item.filename
            if name in ("modelDescription.xml", "resources/slavemodule.txt") or name.startswith("binaries/"):
                continue
            zout.writestr(item, zin.read(name))
        zout.write(guard, f"binaries/linux64/{model}.so")
        zout.write(bridge, "binaries/linux64/afc_python.so")
        zout.write(embed, "binaries/linux64/afc_embed.so")
        zout.writestr("resources/afc_slave.txt", f"{module} {package} {model}\n")
        zout.writestr("resources/afc_runtime.txt", runtime)
        zout.writestr("modelDescription.xml", model_description(model, cls, guid, digest))
    os.replace(tmp_dst, dst)


if __name__ == "__main__":
    try:
        extra = dict(arg.split("=", 1) for arg in sys.argv[2:])  # Model=adapter.py
        for path in _build_here(sys.argv[1] if len(sys.argv) > 1 else "build/fmus", extra or None):
            print(path)
    except BuildError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(1)
