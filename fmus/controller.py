"""Controller FMU: the paper's bang-bang, a PID pitch hold, or an altitude hold."""
from __future__ import annotations

import math

from ._lib import lib
from .glue import ModelSlave, Var

R, DEG = "rad", "deg"
MAX_SAMPLES_PER_STEP = 100_000  # more in one communication step is a unit mistake (as in native/controller.c)
VARIABLES = (
    Var("mode", 1, "fixed", "String", "bangbang", description="bangbang | pid | altitude"),
    Var("sample_time", 2, "fixed", start=0.01, unit="s", description="sample period", min=1e-9),
    Var("theta_ref", 3, "fixed", start=0.0, unit=R, display_unit=DEG, description="reference pitch"),
    Var("tolerance", 4, "fixed", start=0.0, unit=R, display_unit=DEG, description="bang-bang half band", min=0.0),
    Var("delta_pos", 5, "fixed", start=math.radians(13.8), unit=R, display_unit=DEG,
        description="bang-bang deflection below the band"),
    Var("delta_neg", 6, "fixed", start=0.0, unit=R, display_unit=DEG,
        description="bang-bang deflection above the band"),
    Var("delta_band", 7, "fixed", start=math.radians(8.8), unit=R, display_unit=DEG,
        description="bang-bang deflection inside the band"),
    Var("kp", 8, "fixed", start=3.0, unit="1", description="PID proportional gain [rad/rad]"),
    Var("ki", 9, "fixed", start=0.0, unit="1/s", description="PID integral gain"),
    Var("kd", 10, "fixed", start=20.0, unit="s", description="PID derivative gain on pitch rate"),
    Var("delta_trim", 11, "fixed", start=0.0, unit=R, display_unit=DEG, description="PID feed-forward deflection"),
    Var("delta_min", 12, "fixed", start=-math.radians(20), unit=R, display_unit=DEG,
        description="lower deflection limit"),
    Var("delta_max", 13, "fixed", start=math.radians(20), unit=R, display_unit=DEG,
        description="upper deflection limit"),
    Var("rate_limit", 14, "fixed", start=math.radians(60), unit="rad/s", display_unit="deg/s",
        description="deflection rate limit", min=1e-12),
    Var("h_ref", 15, "fixed", start=1000.0, unit="m", description="altitude hold reference"),
    Var("kh", 16, "fixed", start=5e-4, unit="rad/m", description="altitude gain"),
    Var("kh_dot", 17, "fixed", start=5e-3, unit="rad.s/m", description="climb-rate gain"),
    Var("ki_h", 18, "fixed", start=0.0, unit="rad/(m.s)", description="altitude integral gain"),
    Var("theta_trim", 19, "fixed", start=0.0, unit=R, display_unit=DEG, description="pitch of trimmed flight"),
    Var("theta_limit", 20, "fixed", start=math.radians(10), unit=R, display_unit=DEG,
        description="largest commanded pitch excursion", min=1e-12),
    Var("theta", 21, "input", start=0.0, unit=R, display_unit=DEG, description="pitch angle"),
    Var("q", 22, "input", start=0.0, unit="rad/s", display_unit="deg/s", description="pitch rate"),
    Var("h", 23, "input", start=0.0, unit="m", description="altitude"),
    Var("h_dot", 24, "input", start=0.0, unit="m/s", description="climb rate"),
    Var("delta", 25, "output", unit=R, display_unit=DEG, description="flap angle command, trailing edge up"),
)


class Controller(ModelSlave):
    """Sampled flap controller (see airfoil_model.control)."""

    VARIABLES = VARIABLES
    description = "Discrete-time flap controller: bang-bang, PID pitch hold or altitude hold"

    def build(self):
        v = self.values
        ctl = lib.control
        pid = lambda ref: ctl.PIDController(
            theta_ref=ref, kp=v["kp"], ki=v["ki"], kd=v["kd"], delta_trim=v["delta_trim"],
            delta_min=v["delta_min"], delta_max=v["delta_max"], rate_limit=v["rate_limit"],
            sample_time=v["sample_time"])
        if v["mode"] == "bangbang":
            self.model = ctl.BangBangController(v["theta_ref"], v["tolerance"], v["delta_pos"],
                                                v["delta_neg"], v["delta_band"], v["sample_time"])
        elif v["mode"] == "pid":
            self.model = pid(v["theta_ref"])
        elif v["mode"] == "altitude":
            self.model = ctl.AltitudeHoldController(v["h_ref"], v["kh"], v["kh_dot"], v["ki_h"],
                                                    v["theta_trim"], v["theta_limit"], pid(0.0))
        else:
            raise ValueError(f"parameter mode = {v['mode']!r}: expected bangbang, pid or altitude")
        self._sample()  # the sample at the start time

    def _sample(self):
        v = self.values
        v["delta"] = self.model.update(v["theta"], v["q"], v["h"], v["h_dot"])

    def advance(self, t, h):
        # Every sample instant start + k Ts before t + h that has not been
        # taken yet, with the inputs held over the step (set at t).
        end = t + h - self._start
        ts = self.model.sample_time
        if (end - self.model.samples * ts) / ts > MAX_SAMPLES_PER_STEP:
            raise ValueError(f"step h = {h!r} s from t = {t!r} s spans more than {MAX_SAMPLES_PER_STEP} "
                             f"samples of sample_time = {ts!r} s")
        while self.model.samples * ts < end - 1e-9 * ts:
            self._sample()

    def setup_experiment(self, start_time, stop_time, tolerance):
        super().setup_experiment(start_time, stop_time, tolerance)
        self._start = float(start_time or 0.0)

    _start = 0.0
