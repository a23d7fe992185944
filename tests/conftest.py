"""Shared fixtures: the FMUs built once per session, and fresh instances of each."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """The FMUs, built once per test session: {model name: path}."""
    from fmus.build import build_fmus
    out = tmp_path_factory.mktemp("fmus")
    return {p.stem: p for p in build_fmus(out)}


@pytest.fixture(scope="session")
def _standalone_build(tmp_path_factory):
    """The standalone build of both FMI versions (linux64 binaries), once per test session."""
    from fmus.build import build_fmus
    out = tmp_path_factory.mktemp("standalone")
    return build_fmus(out, standalone=True, platforms=("linux64",), fmi=(2, 3))


@pytest.fixture(scope="session")
def standalone_fmus(_standalone_build):
    """The standalone FMUs (the models compiled in, linux64 binaries), built once per test
    session: {model name: path}."""
    return {p.stem: p for p in _standalone_build if p.parent.name != "fmi3"}


@pytest.fixture(scope="session")
def fmi3_fmus(_standalone_build):
    """The standalone FMI 3.0 FMUs (linux64 binaries), built once per test session: {model name: path}."""
    return {p.stem: p for p in _standalone_build if p.parent.name == "fmi3"}


FLAVOURS = ("python", "standalone")


@pytest.fixture(params=FLAVOURS)
def flavour_fmus(request):
    """The FMUs of each flavour in turn, the Python ones and the standalone ones (a test of
    behaviour both must share runs once for each): {model name: path}."""
    return request.getfixturevalue("built_fmus" if request.param == "python" else "standalone_fmus")


@pytest.fixture(scope="session")
def scenario_runs(request):
    """A built-in scenario's run with our master and every output of its FMUs recorded, through
    the Python FMUs, the standalone ones or the FMI 3.0 ones ("fmi3"), made once per session (the
    scenario tests and the flavours' equality tests share them): ``run(name, flavour="python")``."""
    cache = {}

    def run(name: str, flavour: str = "python"):
        if (name, flavour) not in cache:
            from tests.factories import every_output_run
            fixture = {"python": "built_fmus", "fmi3": "fmi3_fmus"}.get(flavour, "standalone_fmus")
            fmus = request.getfixturevalue(fixture)
            cache[(name, flavour)] = every_output_run(name, fmus)
        return cache[(name, flavour)]
    return run


def _opened(fmus, model):
    from tests.fmu_helpers import OpenFMU
    f = OpenFMU(fmus[model])
    yield f
    f.close()


@pytest.fixture
def aero(flavour_fmus):
    """A fresh Aerodynamics instance of each flavour (closed after the test)."""
    yield from _opened(flavour_fmus, "Aerodynamics")


@pytest.fixture
def body(flavour_fmus):
    """A fresh BodyDynamics instance of each flavour (closed after the test)."""
    yield from _opened(flavour_fmus, "BodyDynamics")


@pytest.fixture
def controller(flavour_fmus):
    """A fresh Controller instance of each flavour (closed after the test)."""
    yield from _opened(flavour_fmus, "Controller")


@pytest.fixture
def section(flavour_fmus):
    """A fresh TypicalSection instance of each flavour (closed after the test)."""
    yield from _opened(flavour_fmus, "TypicalSection")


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
