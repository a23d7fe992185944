"""The standalone FMUs: the FMI front end over the native backend and the model core, compiled
into each FMU for linux64 (gcc) and win64 (mingw-w64, statically linked: the DLL needs only
Windows' own libraries), with its C sources in ``sources/`` (listed in the modelDescription) so
that a tool can compile it for its own platform. Nothing is loaded at run time but the FMU's
own binary (and the airfoil file a user names); ``needsExecutionTool="false"``.

The variables are the Python FMUs' (the same Var declarations: names, value references, types,
units, ranges, ModelStructure); only the GUID differs, which names the binary.

The same model core and native backend have two FMI front ends: FMI 2.0 (``fmi2_front.c``; the
FMUs go into the output folder) and FMI 3.0 (``fmi3_front.c``, with the adapters' arrays; into its
``fmi3/`` subfolder, since an FMU holds one modelDescription).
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
FMI_VERSIONS = (2, 3)
# Per FMI version: the front end, its headers, the binaries' folder of each platform (FMI 3.0
# names platforms by architecture and system) and the FMUs' subfolder of the output folder.
FRONTS = {
    2: ("fmi2_front.c", ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
        {"linux64": "linux64", "win64": "win64"}, ""),
    3: ("fmi3_front.c", ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"),
        {"linux64": "x86_64-linux", "win64": "x86_64-windows"}, "fmi3"),
}
ADAPTERS = {"Aerodynamics": "aerodynamics.c", "BodyDynamics": "body_dynamics.c", "Controller": "controller.c",
            "TypicalSection": "typical_section.c"}


def adapter_class(model: str):
    """The Python adapter class of a model: its declarations, description and log categories."""
    return getattr(importlib.import_module(f"fmus.{MODELS[model]}"), model)


def sources(model: str, guid: str, fmi: int = 2) -> dict[str, bytes]:
    """The C sources of a model's standalone FMU, by file name: the model core, the FMI front
    end of version ``fmi`` and what it shares with the other, the native backend, the model's
    adapter, its generated variable table and value references, and the FMI headers."""
    from airfoil_model.kernel_build import core_files

    from .cgen import variables_c, vr_header
    from .fmi3_description import TIME_VR, fmi3_variables
    cls = adapter_class(model)
    variables = fmi3_variables(cls) if fmi == 3 else cls.VARIABLES
    front, headers, _, _ = FRONTS[fmi]
    declared = f"fmus/{MODELS[model]}.py"
    files = {p.name: p.read_bytes() for p in core_files()}
    for name in (front, "front_common.c", "front.h", "backend.h"):
        files[name] = (HERE / "guard" / name).read_bytes()
    for name in ("native_backend.c", "native.h", ADAPTERS[model]):
        files[name] = (HERE / "native" / name).read_bytes()
    files["variables.c"] = variables_c(model, variables, guid, declared, TIME_VR if fmi == 3 else None).encode()
    files["afc_vr.h"] = vr_header(model, variables, declared).encode()
    for name in headers:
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


def build_standalone(out_dir, platforms=DEFAULT_PLATFORMS, models=None, fmi=(2,)) -> list[Path]:
    """Build the standalone FMUs of ``models`` (default: all four) into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Folder for the FMI 2.0 ``.fmu`` files (made if missing); the FMI 3.0 ones go into its
        ``fmi3/`` subfolder.
    platforms : sequence of str
        ``linux64`` and/or ``win64``; a platform whose compiler is missing is left out with a
        warning (win64: the Debian package gcc-mingw-w64-x86-64-win32).
    models : sequence of str, optional
        Model names (default: all).
    fmi : sequence of int
        FMI versions, 2 and/or 3.

    Returns
    -------
    list of Path
        The FMU files.
    """
    versions = tuple(dict.fromkeys(fmi))
    if not versions or any(v not in FMI_VERSIONS for v in versions):
        raise BuildError(f"FMI versions {versions}: expected 2 and/or 3")
    out = Path(out_dir)
    found = compilers(tuple(platforms))
    digest = source_hash()
    built = []
    with tempfile.TemporaryDirectory(prefix="afc_standalone_") as tmpd:
        tmp = Path(tmpd)
        shared = {}  # (platform, version): objects every model links (the core, the front end, the native backend)
        for version in versions:
            front, _, folders, sub = FRONTS[version]
            (out / sub).mkdir(parents=True, exist_ok=True)
            for model in models or MODELS:
                guid = guid_of(model, digest if version == 2 else f"{digest}/fmi3", standalone=True)
                files = sources(model, guid, version)
                folder = tmp / f"fmi{version}" / model / "sources"
                folder.mkdir(parents=True)
                for name, data in files.items():
                    (folder / name).write_bytes(data)
                own = [folder / ADAPTERS[model], folder / "variables.c"]
                binaries = {}
                for platform, cc in found.items():
                    if (platform, version) not in shared:
                        common = sorted(p for p in folder.glob("*.c") if p not in own)
                        shared[platform, version] = compile_objects(common, folder, platform, cc,
                                                                    tmp / f"common{version}" / platform)
                    objects = compile_objects(own, folder, platform, cc, tmp / f"fmi{version}" / model / platform)
                    suffix = PLATFORMS[platform][1]
                    binaries[f"binaries/{folders[platform]}/{model}{suffix}"] = link_binary(
                        shared[platform, version] + objects, platform, cc,
                        tmp / f"fmi{version}" / model / platform / f"{model}{suffix}")
                listed = tuple(sorted(n for n in files if n.endswith(".c")))
                if version == 3:
                    from .fmi3_description import build_description_3, model_description_3
                    md = model_description_3(model, adapter_class(model), guid, digest)
                    files["buildDescription.xml"] = build_description_3(model, listed)
                else:
                    md = model_description(model, adapter_class(model), guid, digest, sources=listed)
                target = out / sub / f"{model}.fmu"
                _pack(target, md, binaries, files, f"{model}: a standalone airfoil-cosim FMU, FMI {version}.0 (build "
                      f"{digest}); its model is compiled into binaries/ (sources/ holds its C sources). No "
                      "resources are needed.\n")
                built.append(target)
    return built


def _pack(target: Path, md: bytes, binaries: dict, files: dict, readme: str) -> None:
    """The .fmu file: modelDescription, binaries, sources, a resources note (written aside, then moved)."""
    part = target.with_suffix(".fmu.part")
    with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", md)
        for name, path in binaries.items():
            z.write(path, name)
        for name, data in sorted(files.items()):
            z.writestr(f"sources/{name}", data)
        z.writestr("resources/README.txt", readme)
    os.replace(part, target)
