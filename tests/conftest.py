"""Shared fixtures, and a guard on the process's exit status.

Third-party native code in the test process can fail at exit (pythonfmu's
export library corrupted the heap when unloaded, shared/notes/toolchain.md;
libcosimpy's executions are kept alive, see test_fmu_libcosim.py): so that a
late abort can never replace pytest's verdict, the session ends with
os._exit carrying pytest's real exit status after all output is flushed.
"""
from __future__ import annotations

import os
import sys

import pytest

_STATUS = {}


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """The three FMUs, built once per test session: {model name: path}."""
    from fmus.build import build_fmus
    out = tmp_path_factory.mktemp("fmus")
    return {p.stem: p for p in build_fmus(out)}


def _opened(built_fmus, model):
    from tests.fmu_helpers import OpenFMU
    f = OpenFMU(built_fmus[model])
    yield f
    f.close()


@pytest.fixture
def aero(built_fmus):
    """A fresh Aerodynamics instance (closed after the test)."""
    yield from _opened(built_fmus, "Aerodynamics")


@pytest.fixture
def body(built_fmus):
    """A fresh BodyDynamics instance (closed after the test)."""
    yield from _opened(built_fmus, "BodyDynamics")


@pytest.fixture
def controller(built_fmus):
    """A fresh Controller instance (closed after the test)."""
    yield from _opened(built_fmus, "Controller")


def pytest_sessionfinish(session, exitstatus):
    _STATUS["code"] = int(exitstatus)


def pytest_unconfigure(config):
    if "code" in _STATUS and "fmpy" in sys.modules and not os.environ.get("AFC_NO_HARD_EXIT"):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_STATUS["code"])
