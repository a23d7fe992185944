"""Install-time build of the compiled libraries; everything else is declared in pyproject.toml.

The model core (``airfoil_model/core/*.c``) and the master's fixed-step loop
(``orchestrator/fixed_steps.c``) are plain shared libraries without the Python API, loaded
with ctypes, so one build serves any Python on the platform. They are compiled by
``airfoil_model/kernel_build.py`` (the flags the FMU build uses too); where no C compiler is
found the package installs without them: the solvers run their numpy stages and the master
its Python loop, with the same results.
"""
import importlib.util
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

_spec = importlib.util.spec_from_file_location(
    "kernel_build", Path(__file__).resolve().parent / "airfoil_model" / "kernel_build.py")
kernel_build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kernel_build)


class BuildKernels(build_ext):
    """build_ext for a plain shared library: kernel_build's compiler call and file name."""

    def get_ext_filename(self, fullname):
        return str(Path(*fullname.split("."))) + ".so"

    def build_extension(self, ext):
        target = Path(self.get_ext_fullpath(ext.name))
        target.unlink(missing_ok=True)  # no stale library from an earlier build
        source = Path(__file__).resolve().parent / ext.sources[0]
        build = kernel_build.compile_core if ext.name == "airfoil_model._afc_core" else \
            (lambda out: kernel_build.compile_kernels(out, source))
        try:
            build(target)
            if self.editable_mode:  # the checkout's package is the installed one
                build(Path(__file__).resolve().parent / Path(*ext.name.split(".")).with_suffix(".so"))
        except RuntimeError as exc:
            print(f"warning: {source.name} not compiled ({exc}); its Python counterpart runs instead",
                  file=sys.stderr)

    def copy_extensions_to_source(self):  # only what was built (build_extension did the copy)
        pass


setup(ext_modules=[Extension("airfoil_model._afc_core", sources=["airfoil_model/core/solver.c"]),
                   Extension("orchestrator._fixed_steps", sources=["orchestrator/fixed_steps.c"])],
      cmdclass={"build_ext": BuildKernels})
