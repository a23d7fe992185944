"""Sweep designs, names, metrics and files, without running anything (orchestrator.sweep*)."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from orchestrator.results import Result
from orchestrator.scenario import load
from orchestrator.sweep import (
    Metric,
    SweepError,
    check_value,
    columns,
    grid,
    metrics_of,
    parse_range,
    resolve,
    sample,
    statistic,
)
from orchestrator.sweep_files import SweepTable, done_rows
from orchestrator.sweep_spec import load_sweep_file, parse_vary
from tests.factories import write


def test_ranges_include_their_stop_and_refuse_empty_ones():
    """START:STOP:STEP includes STOP (without round-off drift); empty or zero-step ranges are refused."""
    assert parse_range("10:16:2", "x") == [10.0, 12.0, 14.0, 16.0]
    assert parse_range("0:0.3:0.1", "x") == [0.0, 0.1, 0.2, 0.3]
    assert parse_range("3:1:-1", "x") == [3.0, 2.0, 1.0]
    assert parse_range("1, 2.5,4", "x") == [1.0, 2.5, 4.0]
    for text, needle in (("3:1:1", "empty range"), ("1:2:0", "non-zero"), ("1:2", "START:STOP:STEP"),
                         ("a,b", "START:STOP:STEP"), ("1,nan", "finite"), ("", "no values")):
        with pytest.raises(SweepError, match=needle):
            parse_range(text, "--vary ctrl.kp")


def test_grid_is_the_full_product_with_the_first_name_slowest():
    """A grid of lists of sizes 3 and 2 has the 6 combinations, the first name varying slowest."""
    g = grid({"a.x": [1, 2, 3], "b.y": [10, 20]})
    assert [(v["a.x"], v["b.y"]) for v in g] == [(1, 10), (1, 20), (2, 10), (2, 20), (3, 10), (3, 20)]


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_designs_fill_the_ranges_reproducibly(method):
    """A seeded design lies in each list's [min, max], repeats with its seed and changes with another."""
    vary = {"ctrl.kp": [1.0, 5.0], "ctrl.kd": [10.0, 30.0, 20.0]}
    a, b = sample(vary, 16, 3, method), sample(vary, 16, 3, method)
    assert a == b and a != sample(vary, 16, 4, method)
    kp, kd = np.array([v["ctrl.kp"] for v in a]), np.array([v["ctrl.kd"] for v in a])
    assert kp.min() >= 1.0 and kp.max() <= 5.0 and kd.min() >= 10.0 and kd.max() <= 30.0
    # Both designs are stratified: each of 16 equal bins of each range holds exactly one point.
    for x, lo, hi in ((kp, 1.0, 5.0), (kd, 10.0, 30.0)):
        bins = np.floor((x - lo) / (hi - lo) * 16).astype(int)
        assert sorted(bins) == list(range(16))


def test_integer_names_get_whole_numbers_and_text_is_not_sampled():
    """Sampled values of an Integer parameter are whole numbers; text values can only be a grid."""
    pts = sample({"aero.n_panels": [40, 200]}, 8, 0, "lhs", integers={"aero.n_panels"})
    assert all(v["aero.n_panels"] == int(v["aero.n_panels"]) and 40 <= v["aero.n_panels"] <= 200 for v in pts)
    with pytest.raises(SweepError, match="text values cannot be sampled"):
        sample({"aero.airfoil": ["NACA0012", "NACA4415"]}, 4)


def test_time_weighted_statistics_of_a_sine():
    """Over whole periods on an uneven time grid, a sine's mean is 0, its rms A/sqrt(2), its std the same."""
    t = np.sort(np.concatenate([np.linspace(0, 2, 1500), np.random.default_rng(1).uniform(0, 2, 700)]))
    x = 3.0 * np.sin(2 * np.pi * t) + 0.5
    assert_allclose(statistic(t, x, "mean"), 0.5, atol=1e-5)
    assert_allclose(statistic(t, x, "rms"), math.sqrt(4.5 + 0.25), rtol=1e-5)
    assert_allclose(statistic(t, x, "std"), 3.0 / math.sqrt(2), rtol=1e-5)
    assert statistic(t, x, "change") == x[-1] - x[0] and statistic(t, x, "absmax") == np.abs(x).max()


def test_metrics_cover_every_recorded_variable_and_windows():
    """Each recorded X gets final/min/max/rms; a windowed metric sees only its window's points."""
    r = Result(names=["body.h", "aero.CL"])
    for k in range(11):
        t = 0.1 * k
        r.add(t, [1000.0 - 10 * t, 0.5 + t])
    m = metrics_of(r, [Metric("lost", "body.h", "change", (0.5, 1.0)), Metric("cl0", "aero.CL", "initial")])
    assert m["body.h.final"] == pytest.approx(990.0) and m["body.h.min"] == pytest.approx(990.0)
    assert m["aero.CL.max"] == pytest.approx(1.5) and m["lost"] == pytest.approx(-5.0) and m["cl0"] == 0.5
    assert columns(["ctrl.kp"], r.names, [Metric("lost", "body.h")])[:7] == \
        ["variant", "ctrl.kp", "status", "message", "worker", "wall_s", "body.h.final"]
    with pytest.raises(SweepError, match="stat 'median'"):
        Metric("x", "body.h", "median")
    with pytest.raises(SweepError, match="window"):
        Metric("x", "body.h", "min", (2.0, 1.0))


@pytest.fixture
def e2(built_fmus):
    from orchestrator.cli import SCENARIO_DIR
    return load(SCENARIO_DIR / "E2_bang_bang.toml", lambda name, base: built_fmus[name])[0]


def test_names_fixed_by_the_system_are_refused(e2):
    """Outputs, connected inputs, unknown names and degree suffixes on non-angles are refused by name."""
    v = resolve(e2, ["ctrl.delta_pos_deg", "aero.n_panels", "body.I"])
    assert v["ctrl.delta_pos_deg"].si(10.0) == pytest.approx(math.radians(10.0))
    assert v["aero.n_panels"].kind == "Integer" and v["body.I"].factor == 1.0
    for name, needle in (("body.nope", "no variable 'nope'"), ("nope.x", "unknown component"),
                         ("body.u", "output, fixed by the model"), ("aero.delta", "driven by a connection"),
                         ("aero.x_cg_deg", "not rad"), ("aero", "not 'component.parameter'")):
        with pytest.raises(SweepError, match=needle):
            resolve(e2, [name])
    with pytest.raises(SweepError, match=r"outside the FMU's range \[8, 2000\]"):
        check_value(v["aero.n_panels"], 4)
    with pytest.raises(SweepError, match="not a whole number"):
        check_value(v["aero.n_panels"], 100.5)


def test_sweep_files_read_quoted_and_dotted_names(tmp_path):
    """A sweep file's [vary] takes quoted or dotted names, ranges, lists and text; bad keys name the file."""
    path = write(tmp_path, "s.toml", 'scenario = "E2"\nstop = 5.0\nsamples = 8\nseed = 2\n'
                 '[vary]\n"ctrl.kp" = "1:3:1"\nbody.I = [6e4, 7e4]\naero.airfoil = "NACA0012,NACA4415"\n'
                 '[metrics.lost]\nof = "body.h"\nstat = "change"\nwindow = [0.0, 5.0]\n')
    spec = load_sweep_file(path)
    assert spec.vary == {"ctrl.kp": [1.0, 2.0, 3.0], "body.I": [6e4, 7e4], "aero.airfoil": ["NACA0012", "NACA4415"]}
    assert (spec.samples, spec.seed, spec.stop, spec.metrics[0].window) == (8, 2, 5.0, (0.0, 5.0))
    bad = write(tmp_path, "b.toml", 'scenario = "E2"\nworkers = 3\n[vary]\n"ctrl.kp" = "1:3:1"\n')
    with pytest.raises(SweepError, match=r"b\.toml: unknown key\(s\) workers"):
        load_sweep_file(bad)
    assert parse_vary(["ctrl.kp=1,2", "body.x_cg = 0.2:0.3:0.05"]) == {"ctrl.kp": [1.0, 2.0],
                                                                      "body.x_cg": [0.2, 0.25, 0.3]}
    with pytest.raises(SweepError, match="NAME=VALUES"):
        parse_vary(["ctrl.kp"])


def test_resume_keeps_ok_rows_and_refuses_another_sweeps_table(tmp_path):
    """--resume keeps only the ok rows of the same sweep and refuses a table written by another."""
    cols = ["variant", "ctrl.kp", "status", "message", "worker", "wall_s", "body.h.final"]
    variants = [{"ctrl.kp": 1.0}, {"ctrl.kp": 2.0}]
    table = SweepTable(tmp_path, cols)
    table.add({"variant": 1, "ctrl.kp": 2.0, "status": "ok", "message": "", "worker": "w", "wall_s": 0.1,
               "body.h.final": 990.5})
    table.add({"variant": 0, "ctrl.kp": 1.0, "status": "failed", "message": "FMU aero: x, y", "worker": "w",
               "wall_s": 0.1, "body.h.final": math.nan})
    table.close()
    kept = done_rows(tmp_path, cols, variants)
    assert list(kept) == [1] and kept[1]["body.h.final"] == 990.5
    with pytest.raises(SweepError, match="ctrl.kp = 2.0 there, 3.0 here"):
        done_rows(tmp_path, cols, [{"ctrl.kp": 1.0}, {"ctrl.kp": 3.0}])
    with pytest.raises(SweepError, match="other columns"):
        done_rows(tmp_path, cols + ["x"], variants)


@pytest.mark.parametrize("name", ["bang_bang", "pid_gains", "stability_map"])
def test_the_example_studies_are_valid_sweeps(name, built_fmus):
    """Each built-in study names parameters its scenario can vary, values in range, and recorded metrics."""
    from pathlib import Path

    from orchestrator.cli import scenario_path
    from orchestrator.sweep import recorded_names
    spec = load_sweep_file(Path(__file__).resolve().parents[1] / "examples" / "sweeps" / f"{name}.toml")
    system = load(scenario_path(spec.scenario), lambda n, base: built_fmus[n])[0]
    varied = resolve(system, list(spec.vary))
    variants = spec.variants()
    assert len(variants) >= 9
    for v in variants:
        for key, value in v.items():
            check_value(varied[key], value)
    recorded = recorded_names(system)
    assert spec.metrics and all(m.of in recorded for m in spec.metrics)
