"""Shared fixtures: the FMUs built once per session, and fresh instances of each."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """The FMUs, built once per test session: {model name: path}."""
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


@pytest.fixture
def section(built_fmus):
    """A fresh TypicalSection instance (closed after the test)."""
    yield from _opened(built_fmus, "TypicalSection")


def pytest_sessionfinish(session, exitstatus):
    """Release the libcosim executions the tests kept alive (destroying one while others are
    still made crashes libcosimpy 0.0.6, see tests/test_fmu_libcosim.py) now that none follows,
    while their modules still exist: at interpreter exit their finalizers would fail noisily."""
    import gc
    import sys
    for name, attr in (("tests.test_fmu_libcosim", "_KEEP"), ("tests.fmi_hosts", "_EXECUTIONS")):
        kept = getattr(sys.modules.get(name), attr, None)
        if kept:
            while kept:
                ex_obs = kept.pop()
                del ex_obs
            gc.collect()
