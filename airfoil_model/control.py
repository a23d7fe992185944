"""Discrete-time flap controllers: the paper's bang-bang, PID pitch hold, altitude hold.

Every controller samples at its own period ``sample_time`` [s]: call
:meth:`Controller.update` once per sample with the measurements, and hold the returned
flap angle until the next sample. Its memory (integrators, last output,
sample count) is explicit and round-trips through :meth:`Controller.get_state` /
:meth:`Controller.set_state`, so that an FMU can roll it back exactly.

Signs follow the conventions: positive delta rotates the flap trailing edge
up and gives a nose-up moment, so pitch errors theta_ref - theta > 0 call for
positive delta and all gains are positive.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import AirfoilError, saved_numbers


def _finite(name: str, value: float) -> float:
    if not math.isfinite(value):
        raise AirfoilError(f"controller {name} = {value!r} is not finite")
    return float(value)


def _positive(name: str, value: float) -> float:
    if not (math.isfinite(value) and value > 0):
        raise AirfoilError(f"controller {name} = {value!r} must be finite and > 0")
    return float(value)


class Controller:
    """Base of the sampled controllers: sample time, sample count, saved state."""

    sample_time: float
    samples: int

    def update(self, theta: float, q: float = 0.0, h: float = 0.0, h_dot: float = 0.0) -> float:
        """One sample: measurements pitch [rad], pitch rate [rad/s], altitude [m],
        climb rate [m/s]; returns the flap angle delta [rad]."""
        for name, value in (("theta", theta), ("q", q), ("h", h), ("h_dot", h_dot)):
            _finite(f"input {name}", value)
        delta = self._update(float(theta), float(q), float(h), float(h_dot))
        self.samples += 1
        return delta

    def _update(self, theta, q, h, h_dot) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def sample_due(self, t: float, eps: float = 1e-9) -> bool:
        """True when time t [s] has reached the next sample instant samples * sample_time."""
        return t >= self.samples * self.sample_time - eps * self.sample_time

    def get_state(self) -> np.ndarray:
        """The controller's memory as a flat float array."""
        return np.array([self.samples, *self._memory()], dtype=float)

    def set_state(self, saved) -> None:
        """Restore memory saved by :meth:`get_state`."""
        saved = saved_numbers(saved, 1 + len(self._memory()), "the controller's state")
        if saved[0] < 0 or saved[0] != math.floor(saved[0]) or saved[0] > 2.0**53:
            raise AirfoilError(f"the controller's sample count {saved[0]!r} is not a count")
        self.samples = int(saved[0])
        self._restore(np.array(saved[1:]))

    def _memory(self) -> list[float]:
        return []

    def _restore(self, values) -> None:
        pass


class BangBangController(Controller):
    """The paper's pitch controller (section II.D).

    Parameters
    ----------
    theta_ref : float
        Reference pitch angle [rad].
    tolerance : float
        Half-width of the band [rad] (>= 0); the band edges belong to the band.
    delta_pos : float
        Deflection [rad] below the band (theta < theta_ref - tolerance): nose up.
    delta_neg : float
        Deflection [rad] above the band (theta > theta_ref + tolerance): nose down.
    delta_band : float
        Deflection [rad] inside the band: the one that cancels the moment
        (see :func:`airfoil_model.trim.flap_for_zero_moment`).
    sample_time : float
        Sample period [s].
    """

    def __init__(self, theta_ref: float = 0.0, tolerance: float = 0.0, delta_pos: float = 0.0,
                 delta_neg: float = 0.0, delta_band: float = 0.0, sample_time: float = 0.01):
        self.theta_ref = _finite("theta_ref", theta_ref)
        self.tolerance = _finite("tolerance", tolerance)
        if self.tolerance < 0:
            raise AirfoilError(f"controller tolerance = {tolerance!r} must be >= 0")
        self.delta_pos = _finite("delta_pos", delta_pos)
        self.delta_neg = _finite("delta_neg", delta_neg)
        self.delta_band = _finite("delta_band", delta_band)
        self.sample_time = _positive("sample_time", sample_time)
        self.samples = 0

    def _update(self, theta, q, h, h_dot):
        if theta < self.theta_ref - self.tolerance:
            return self.delta_pos
        if theta > self.theta_ref + self.tolerance:
            return self.delta_neg
        return self.delta_band


@dataclass
class _Limits:
    delta_min: float
    delta_max: float
    rate: float  # [rad/s], inf for none


class PIDController(Controller):
    """PID pitch-attitude hold with deflection and rate limits and anti-windup.

    delta = delta_trim + kp e + ki * integral(e) - kd q,   e = theta_ref - theta,

    with the derivative taken on the measured pitch rate (no kick on reference
    steps). The integral is a forward sum ``I += sample_time * e``; it is frozen
    while the output is held at a limit by an error that pushes further into
    it (conditional integration), so it does not wind up.

    Parameters
    ----------
    theta_ref : float
        Reference pitch [rad].
    kp : float
        Proportional gain [rad/rad].
    ki : float
        Integral gain [1/s].
    kd : float
        Derivative gain on pitch rate [s].
    delta_trim : float
        Feed-forward deflection [rad].
    delta_min, delta_max : float
        Deflection limits [rad].
    rate_limit : float
        Largest deflection rate [rad/s] (inf: none).
    sample_time : float
        Sample period [s].
    anti_windup : bool
        False lets the integral wind up (for comparison).
    """

    def __init__(self, theta_ref: float = 0.0, kp: float = 1.0, ki: float = 0.0, kd: float = 0.0,
                 delta_trim: float = 0.0, delta_min: float = -math.radians(20),
                 delta_max: float = math.radians(20), rate_limit: float = math.inf,
                 sample_time: float = 0.01, anti_windup: bool = True):
        self.theta_ref = _finite("theta_ref", theta_ref)
        self.kp, self.ki, self.kd = _finite("kp", kp), _finite("ki", ki), _finite("kd", kd)
        self.delta_trim = _finite("delta_trim", delta_trim)
        if not (math.isfinite(delta_min) and math.isfinite(delta_max) and delta_min < delta_max):
            raise AirfoilError(f"controller limits delta_min = {delta_min!r}, delta_max = "
                               f"{delta_max!r} must be finite with delta_min < delta_max")
        if not (rate_limit > 0):
            raise AirfoilError(f"controller rate_limit = {rate_limit!r} must be > 0")
        self.limits = _Limits(float(delta_min), float(delta_max), float(rate_limit))
        self.sample_time = _positive("sample_time", sample_time)
        self.anti_windup = bool(anti_windup)
        self.samples = 0
        self.integral = 0.0
        self.last = float(np.clip(self.delta_trim, delta_min, delta_max))

    def command(self, error: float, q: float) -> float:
        """One PID sample on a given error [rad] and pitch rate [rad/s]."""
        lim = self.limits
        candidate = self.integral + self.sample_time * error
        raw = self.delta_trim + self.kp * error + self.ki * candidate - self.kd * q
        lo, hi = lim.delta_min, lim.delta_max
        if math.isfinite(lim.rate) and self.samples > 0:
            step = lim.rate * self.sample_time
            lo, hi = max(lo, self.last - step), min(hi, self.last + step)
        out = min(max(raw, lo), hi)
        pushing = (raw > hi and self.ki * error > 0) or (raw < lo and self.ki * error < 0)
        if not (self.anti_windup and pushing):
            self.integral = candidate
        self.last = out
        return out

    def _update(self, theta, q, h, h_dot):
        return self.command(self.theta_ref - theta, q)

    def _memory(self):
        return [self.integral, self.last]

    def _restore(self, values):
        self.integral, self.last = float(values[0]), float(values[1])


class AltitudeHoldController(Controller):
    """Altitude hold: an outer loop on altitude sets the pitch reference of a PID inner loop.

    theta_ref = theta_trim + kh (h_ref - h) - kh_dot h_dot + ki_h integral(h_ref - h),
    clipped to theta_trim +/- theta_limit, then delta from :class:`PIDController`.

    Parameters
    ----------
    h_ref : float
        Altitude to hold [m].
    kh : float
        Altitude gain [rad/m].
    kh_dot : float
        Climb-rate gain [rad s/m].
    ki_h : float
        Altitude integral gain [rad/(m s)].
    theta_trim : float
        Pitch of the trimmed flight [rad].
    theta_limit : float
        Largest pitch excursion commanded [rad].
    inner : PIDController
        The pitch loop; its sample time is the controller's. Default: kp = 3,
        kd = 20 s, limits +/-20 deg, 60 deg/s.

    The default gains suit the paper's case (m = 84.57 kg, I = 6.38e4 kg m^2,
    rho = 1, c = 1 m, V = 55.7 m/s): there the flap is a strong lift control
    and a weak moment control, so the outer loop is kept about ten times
    slower than the pitch loop (closed-loop altitude time constant ~20 s).
    """

    def __init__(self, h_ref: float = 0.0, kh: float = 5e-4, kh_dot: float = 5e-3,
                 ki_h: float = 0.0, theta_trim: float = 0.0,
                 theta_limit: float = math.radians(10), inner: PIDController | None = None):
        self.h_ref = _finite("h_ref", h_ref)
        self.kh, self.kh_dot, self.ki_h = _finite("kh", kh), _finite("kh_dot", kh_dot), _finite("ki_h", ki_h)
        self.theta_trim = _finite("theta_trim", theta_trim)
        self.theta_limit = _positive("theta_limit", theta_limit)
        self.inner = inner or PIDController(kp=3.0, kd=20.0, rate_limit=math.radians(60))
        self.sample_time = self.inner.sample_time
        self.samples = 0
        self.h_integral = 0.0
        self.theta_ref = self.theta_trim  # the last pitch reference commanded [rad]

    def _update(self, theta, q, h, h_dot):
        err_h = self.h_ref - h
        candidate = self.h_integral + self.sample_time * err_h
        raw = self.theta_trim + self.kh * err_h - self.kh_dot * h_dot + self.ki_h * candidate
        lo, hi = self.theta_trim - self.theta_limit, self.theta_trim + self.theta_limit
        theta_ref = min(max(raw, lo), hi)
        if not ((raw > hi and err_h > 0) or (raw < lo and err_h < 0)):
            self.h_integral = candidate
        self.inner.samples = self.samples
        out = self.inner.command(theta_ref - theta, q)
        self.theta_ref = theta_ref
        return out

    def _memory(self):
        return [self.h_integral, self.inner.integral, self.inner.last]

    def _restore(self, values):
        self.h_integral = float(values[0])
        self.inner.integral, self.inner.last = float(values[1]), float(values[2])
