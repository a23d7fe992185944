"""`airfoil-cosim run --plot`: the paper's figure set and the flap and cp figure of the run."""
from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from orchestrator.animate import run_flow
from orchestrator.cli import main
from orchestrator.plots import flow_instants
from tests.factories import scenario_system

pytest.importorskip("matplotlib")


@pytest.fixture
def fmu_dir(standalone_fmus, fmi3_fmus, tmp_path):
    """The session's standalone FMUs, both versions, where `--standalone --fmu-dir` looks."""
    (tmp_path / "fmus" / "fmi3").mkdir(parents=True)
    for path in standalone_fmus.values():
        shutil.copy(path, tmp_path / "fmus")
    for path in fmi3_fmus.values():
        shutil.copy(path, tmp_path / "fmus" / "fmi3")
    return str(tmp_path / "fmus")


def test_plot_writes_the_figures_and_the_flow_figure(fmu_dir, tmp_path, capsys):
    """`run E2 --plot` writes the four figures of the paper's set and E2_flow.png, and lists them."""
    from PIL import Image
    out = tmp_path / "e2"
    assert main(["run", "E2", "--standalone", "--fmu-dir", fmu_dir, "--out", str(out), "--plot"]) == 0
    said = capsys.readouterr().out
    for key in ("coefficients", "states", "trajectory", "control", "flow"):
        path = out / f"E2_{key}.png"
        assert str(path) in said
        with Image.open(path) as im:
            assert im.size[0] > 400 and im.size[1] > 150


def test_the_contours_are_the_extreme_deflections(fmi3_fmus):
    """The flap is drawn at the smallest and the largest δ of the frames, which are E2's bang-bang
    settings, 0 and 13.770°; cp is drawn at the start and at those two instants."""
    system, _ = scenario_system("E2", fmi3_fmus, stop=2.0)
    flow = run_flow(system, 101)
    contours, instants = flow_instants(flow)
    delta = np.degrees(flow.loads[:, 2])
    np.testing.assert_allclose(sorted(delta[contours]), [0.0, 13.770], atol=1e-3)
    assert instants[0] == 0 and set(contours) <= set(instants) and len(instants) == 3
    # the contours differ aft of the hinge only, by the flap's rotation
    a, b = contours
    moved = np.hypot(flow.x[a] - flow.x[b], flow.y[a] - flow.y[b]) > 1e-9
    assert np.all(flow.x[a][moved] > 0.7 * flow.chord)
    hinge_to_te = flow.chord * (1 - 0.75)
    assert np.hypot(flow.x[a][0] - flow.x[b][0], flow.y[a][0] - flow.y[b][0]) == pytest.approx(
        2 * hinge_to_te * math.sin(math.radians(13.770) / 2), rel=0.05)


def test_a_fixed_flap_draws_one_contour_and_the_start_middle_and_end(fmi3_fmus):
    """With the flap never moving (B1: a pitch step), one contour and cp at the start, the middle
    and the end of the run."""
    system, _ = scenario_system("B1", fmi3_fmus, stop=0.5)
    flow = run_flow(system, 11)
    contours, instants = flow_instants(flow)
    assert contours == [0] and instants == [0, 5, 10]
