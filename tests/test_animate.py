"""`airfoil-cosim animate`: a run's own flow drawn, frame by frame, from the FMI 3.0 FMUs' arrays."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from orchestrator.animate import Drawing, run_flow, write
from orchestrator.cli import main
from tests.factories import scenario_system

pytest.importorskip("matplotlib")


@pytest.fixture(scope="module")
def flow(fmi3_fmus):
    """B1 (a sudden change of incidence) for 0.6 s, 7 frames."""
    system, _ = scenario_system("B1", fmi3_fmus, stop=0.6)
    return run_flow(system, 7)


def test_the_frames_are_the_runs_own_at_their_times(flow, fmi3_fmus):
    """The frames are evenly spaced in time, and each holds the loads and arrays of the full run
    at that time (the same steps, only recorded less often)."""
    from orchestrator.master import Master
    np.testing.assert_allclose(flow.times, np.linspace(0.0, 0.6, 7), atol=1e-12)
    system, _ = scenario_system("B1", fmi3_fmus, stop=0.6)
    system.record = [*system.record, ("aero", "cp"), ("aero", "CL")]
    full = Master(system).run()
    rows = [int(np.argmin(np.abs(np.array(full.times) - t))) for t in flow.times]
    np.testing.assert_array_equal(full.column("aero.CL")[rows], flow.loads[:, 0])
    cp = full.table()[:, [full.names.index(f"aero.cp[{i}]") for i in range(1, 101)]]
    np.testing.assert_array_equal(cp[rows], flow.cp)
    assert flow.n_wake[-1] > 20 and flow.x.shape == (7, 101)


def test_a_gif_has_the_frames_asked_for(flow, tmp_path):
    """The GIF opens with pillow, has one image per frame, of the figure's size."""
    from PIL import Image
    path = write(flow, tmp_path / "b1.gif", fps=10)
    with Image.open(path) as im:
        assert im.n_frames == 7 and im.size == (800, 512)


def test_a_png_is_the_last_frame(flow, tmp_path):
    """A .png is one still: the last frame's pixels, as the animation draws them."""
    from PIL import Image
    path = write(flow, tmp_path / "b1.png")
    with Image.open(path) as im:
        still = np.asarray(im.convert("RGB"))
    drawing = Drawing(flow)
    last = drawing.pixels(len(flow.times) - 1)
    assert still.shape == last.shape
    assert np.mean(np.any(still != last, axis=2)) < 0.01        # the same picture, up to PNG's encoder


def test_an_html_page_has_a_slider_and_every_frame(flow, tmp_path):
    """The HTML page is self-contained: every frame embedded as an image, and a slider."""
    text = write(flow, tmp_path / "b1.html", fps=10).read_text()
    assert text.count("data:image/png;base64") == 7 and 'type="range"' in text


def test_a_frame_shows_the_wake_where_the_vortices_are(flow):
    """In the last frame's pixels the free vortices are drawn at their positions (coloured, not
    background), and an empty part of the panel is background."""
    drawing = Drawing(flow)
    image = drawing.pixels(6)
    n = flow.n_wake[6]
    (x0, x1), (y0, y1) = drawing.limits
    inside = (flow.wake_x[6, :n] < x1) & (np.abs(flow.wake_y[6, :n]) < y1)
    cols, rows = drawing.to_pixel(flow.wake_x[6, :n][inside], flow.wake_y[6, :n][inside])
    marked = [image[int(r) - 1:int(r) + 2, int(c) - 1:int(c) + 2].min() < 235 for c, r in zip(cols, rows)]
    assert inside.sum() > 10 and all(marked)
    c, r = drawing.to_pixel([0.5 * (x0 + x1)], [0.8 * y1])
    assert image[int(r[0]), int(c[0])].min() > 250  # nothing drawn there
    import matplotlib.pyplot as plt
    plt.close(drawing.fig)


def test_in_the_earth_frame_the_wake_stays_where_it_was_shed(fmi3_fmus):
    """In the earth frame the airfoil flies on while its wake stays: between two frames each free
    vortex (no merging: the same vortices, in shedding order) moves under a tenth of the
    airfoil's travel, while in the chord frame it falls behind by about that travel."""
    system, _ = scenario_system("E2", fmi3_fmus, stop=1.0)
    next(c for c in system.components if c.name == "aero").parameters["wake_merge"] = False
    f = run_flow(system, 5)
    n = f.n_wake[3]
    (x3, z3), (x4, z4) = f.earth(3, f.wake_x[3, :n], f.wake_y[3, :n]), f.earth(4, f.wake_x[4, :n], f.wake_y[4, :n])
    travel = f.pose[4, 0] - f.pose[3, 0]
    assert n > 10 and travel > 10
    assert np.hypot(x4 - x3, z4 - z3).max() < 0.1 * travel  # their own induced motion
    np.testing.assert_allclose(f.wake_x[4, :n] - f.wake_x[3, :n], travel, rtol=0.1)


@pytest.fixture
def fmu_dir(fmi3_fmus, tmp_path):
    """A folder holding the session's FMI 3.0 FMUs where the CLI looks for them."""
    (tmp_path / "fmus" / "fmi3").mkdir(parents=True)
    for path in fmi3_fmus.values():
        shutil.copy(path, tmp_path / "fmus" / "fmi3")
    return str(tmp_path / "fmus")


def test_the_command_writes_the_file(fmu_dir, tmp_path, capsys):
    """`airfoil-cosim animate B1 --frames 5 --stop 0.3 --out X.gif` exits 0 and says what it wrote."""
    out = tmp_path / "a.gif"
    assert main(["animate", "B1", "--frames", "5", "--stop", "0.3", "--out", str(out), "--fmu-dir", fmu_dir]) == 0
    assert out.exists() and "5 frames" in capsys.readouterr().out


def test_without_out_the_default_is_mp4_with_ffmpeg_and_gif_without(fmu_dir, tmp_path, monkeypatch, capsys):
    """With no --out the animation goes to results/<scenario>/: MP4 where ffmpeg is found, else a
    GIF (pillow), which this run writes with ffmpeg hidden from it."""
    from orchestrator import animate
    monkeypatch.setattr(animate.shutil, "which", lambda name: None)
    assert animate.default_suffix() == ".gif"
    monkeypatch.setattr(animate, "ffmpeg_available", lambda: True)
    assert animate.default_suffix() == ".mp4"
    monkeypatch.setattr(animate, "ffmpeg_available", lambda: False)
    monkeypatch.chdir(tmp_path)
    assert main(["animate", "B1", "--frames", "3", "--stop", "0.1", "--fmu-dir", fmu_dir]) == 0
    assert (tmp_path / "results" / "B1" / "B1.gif").exists()


@pytest.mark.parametrize("args, says", [
    (["--fps", "0"], "--fps 0"),
    (["--frames", "1"], "--frames 1"),
    (["--out", "x.avi"], "write a .gif, .mp4, .html, .png file"),
    (["--stop", "-1"], "--stop -1"),
    (["--frames", "5000", "--stop", "0.3"], "the run has 61 points"),
])
def test_bad_arguments_are_one_line_errors(fmu_dir, tmp_path, capsys, args, says):
    """Bad options, and what cannot be animated, are one-line errors with a non-zero exit."""
    assert main(["animate", "B1", "--out", str(tmp_path / "a.gif"), "--fmu-dir", fmu_dir, *args]) == 1
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err


def test_a_sweep_and_mp4_without_ffmpeg_are_refused(fmu_dir, tmp_path, capsys):
    """A polar sweep has no flow in time; an MP4 needs ffmpeg (else the message says what to do)."""
    assert main(["animate", "C", "--fmu-dir", fmu_dir]) == 1
    assert "no flow in time" in capsys.readouterr().err
    if shutil.which("ffmpeg"):
        return
    code = main(["animate", "B1", "--frames", "3", "--stop", "0.1", "--out", str(tmp_path / "a.mp4"),
                 "--fmu-dir", fmu_dir])
    assert code == 1 and "no ffmpeg found" in capsys.readouterr().err
