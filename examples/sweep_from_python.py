"""A sweep from Python: the uncontrolled airfoil's pitch after 3 s against c.g. and speed (scenario D).

Run: ``python examples/sweep_from_python.py`` (builds the FMUs into build/fmus when needed).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmus.build import ensure_built
from orchestrator.cli import SCENARIO_DIR
from orchestrator.scenario import load
from orchestrator.sweep import Metric, grid, sweep

if __name__ == "__main__":
    ensure_built("build/fmus")
    system, _ = load(SCENARIO_DIR / "D_uncontrolled.toml", lambda name, base: f"build/fmus/{name}.fmu")
    rows = sweep(system, grid({"aero.x_cg": [0.2, 0.25, 0.3], "body.u0": [50.0, 55.67]}), workers=2,
                 metrics=[Metric("pitch_3s", "body.theta", "final")])
    print([(r["aero.x_cg"], r["body.u0"], r["pitch_3s"]) for r in rows])
