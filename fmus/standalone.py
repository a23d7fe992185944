"""The standalone FMUs: the FMI front end over the native backend and the model core, compiled
into each FMU for linux64 (gcc) and win64 (mingw-w64, statically linked: the DLL needs only
Windows' own libraries), with its C sources in ``sources/`` (listed in the modelDescription) so
that a tool can compile it for its own platform. Nothing is loaded at run time but the FMU's
own binary (and the airfoil file a user names); ``needsExecutionTool="false"``.

The variables are the Python FMUs' (the same Var declarations: names, value references, types,
units, ranges, ModelStructure); only the GUID differs, which names the binary.
"""
from __future__ import annotations

import importlib
import os
import shutil
import tempfile
import warnings
import zipfile
from pathlib import Path

from .build import HERE, MODELS, BuildError, fmi_headers, guid_of, model_description, source_hash

# platform: (compiler, binary suffix, flags), the flags of the core's own build (no fused
# multiply-adds, warnings as errors) plus the platform's.
COMMON = ("-shared", "-O2", "-ffp-contract=off", "-fno-math-errno", "-Wall", "-Wextra", "-Werror")
PLATFORMS = {
    "linux64": ("gcc", ".so", (*COMMON, "-fPIC", "-fvisibility=hidden"), ("-lm",)),
    "win64": ("x86_64-w64-mingw32-gcc", ".dll", (*COMMON, "-D__USE_MINGW_ANSI_STDIO=1", "-static-libgcc"),
              ("-lm",)),
}
DEFAULT_PLATFORMS = ("linux64", "win64")
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
ADAPTERS = {"Aerodynamics": "aerodynamics.c", "BodyDynamics": "body_dynamics.c", "Controller": "controller.c",
            "TypicalSection": "typical_section.c"}


def adapter_class(model: str):
    """The Python adapter class of a model: its declarations, description and log categories."""
    return getattr(importlib.import_module(f"fmus.{MODELS[model]}"), model)


def sources(model: str, guid: str) -> dict[str, bytes]:
    """The C sources of a model's standalone FMU, by file name: the model core, the FMI front
    end, the native backend, the model's adapter, its generated variable table and value
    references, and the FMI 2.0 headers."""
    from airfoil_model.kernel_build import core_files

    from .cgen import variables_c, vr_header
    cls = adapter_class(model)
    declared = f"fmus/{MODELS[model]}.py"
    files = {p.name: p.read_bytes() for p in core_files()}
    for name in ("fmi2_front.c", "backend.h"):
        files[name] = (HERE / "guard" / name).read_bytes()
    for name in ("native_backend.c", "native.h", ADAPTERS[model]):
        files[name] = (HERE / "native" / name).read_bytes()
    files["variables.c"] = variables_c(model, cls.VARIABLES, guid, declared).encode()
    files["afc_vr.h"] = vr_header(model, cls.VARIABLES, declared).encode()
    for name in FMI_HEADERS:
        files[name] = (fmi_headers() / name).read_bytes()
    return files


def compilers(platforms) -> dict[str, str]:
    """The compiler of each platform asked for that this machine has ({platform: compiler}); a
    platform without one is left out with a one-line warning saying what to install."""
    found = {}
    for platform in platforms:
        if platform not in PLATFORMS:
            raise BuildError(f"unknown platform {platform!r}: expected {', '.join(PLATFORMS)}")
        cc = os.environ.get("CC", "gcc") if platform == "linux64" else PLATFORMS[platform][0]
        if shutil.which(cc):
            found[platform] = cc
        elif platform == "win64":
            warnings.warn("no x86_64-w64-mingw32-gcc: the standalone FMUs are built for linux64 only (install the "
                          "Debian package gcc-mingw-w64-x86-64-win32 for win64)", stacklevel=3)
        else:
            raise BuildError(f"no C compiler '{cc}' for the {platform} binaries (install gcc)")
    return found


def compile_objects(sources, folder: Path, platform: str, cc: str, out: Path) -> list[Path]:
    """Compile each of ``sources`` (headers in ``folder``) into an object file in ``out``, as many
    at once as this machine has processors."""
    from concurrent.futures import ThreadPoolExecutor

    from airfoil_model.kernel_build import compile_library
    out.mkdir(parents=True, exist_ok=True)
    flags = ("-c", *(f for f in PLATFORMS[platform][2] if f != "-shared"))

    def one(source: Path) -> Path:
        return compile_library(source, out / f"{source.stem}.o", flags, f"for the {platform} binaries", [str(folder)],
                               cc=cc)
    try:
        with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            return list(pool.map(one, sources))
    except RuntimeError as exc:
        raise BuildError(str(exc)) from None


def link_binary(objects, platform: str, cc: str, out: Path) -> Path:
    """Link the object files into the ``platform`` binary ``out``."""
    from airfoil_model.kernel_build import compile_library
    _, _, flags, libs = PLATFORMS[platform]
    try:
        return compile_library(objects, out, flags, f"for the {platform} binaries", (), libs, cc=cc)
    except RuntimeError as exc:
        raise BuildError(str(exc)) from None


def build_standalone(out_dir, platforms=DEFAULT_PLATFORMS, models=None) -> list[Path]:
    """Build the standalone FMUs of ``models`` (default: all four) into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Folder for the ``.fmu`` files (made if missing).
    platforms : sequence of str
        ``linux64`` and/or ``win64``; a platform whose compiler is missing is left out with a
        warning (win64: the Debian package gcc-mingw-w64-x86-64-win32).

    Returns
    -------
    list of Path
        The FMU files.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    found = compilers(tuple(platforms))
    digest = source_hash()
    built = []
    with tempfile.TemporaryDirectory(prefix="afc_standalone_") as tmpd:
        tmp = Path(tmpd)
        shared = {}  # platform: objects every model links (the core, the front end, the native backend)
        for model in models or MODELS:
            guid = guid_of(model, digest, standalone=True)
            files = sources(model, guid)
            folder = tmp / model / "sources"
            folder.mkdir(parents=True)
            for name, data in files.items():
                (folder / name).write_bytes(data)
            own = [folder / ADAPTERS[model], folder / "variables.c"]
            binaries = {}
            for platform, cc in found.items():
                if platform not in shared:
                    common = sorted(p for p in folder.glob("*.c") if p not in own)
                    shared[platform] = compile_objects(common, folder, platform, cc, tmp / "common" / platform)
                objects = compile_objects(own, folder, platform, cc, tmp / model / platform / "obj")
                suffix = PLATFORMS[platform][1]
                binaries[f"binaries/{platform}/{model}{suffix}"] = link_binary(
                    shared[platform] + objects, platform, cc, tmp / model / platform / f"{model}{suffix}")
            listed = tuple(sorted(n for n in files if n.endswith(".c")))
            md = model_description(model, adapter_class(model), guid, digest, sources=listed)
            target = out / f"{model}.fmu"
            part = target.with_suffix(".fmu.part")
            with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
                z.writestr("modelDescription.xml", md)
                for name, path in binaries.items():
                    z.write(path, name)
                for name, data in sorted(files.items()):
                    z.writestr(f"sources/{name}", data)
                z.writestr("resources/README.txt", f"{model}: a standalone airfoil-cosim FMU (build {digest}); its "
                           "model is compiled into binaries/ (sources/ holds its C sources). No resources are "
                           "needed.\n")
            os.replace(part, target)
            built.append(target)
    return built
