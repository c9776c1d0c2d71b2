"""Wave speed from per-layer signals, sections 3.3 and 3.4 of Mouraille & Luding (2006).

Signals are arrays s[t, j] sampled at dt (s) for layers j at positions z[j]
(m), e.g. sigma_zz(t) - sigma_zz(0) for a P wave. The functions assume the
pulse of interest is positive; pass ``-s`` for a negative pulse.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

__all__ = [
    "PeakTimes",
    "SpeedProfile",
    "LinearFit",
    "PulseDuration",
    "CENTRE_WEIGHTS",
    "first_peaks",
    "up_crossings",
    "passed_first_peaks",
    "crest_nearest",
    "speed_profile",
    "linear_speed",
    "pulse_duration",
    "first_arrival",
    "pulse_readings",
    "pulse_durations",
    "wavelength_from_duration",
    "wavenumber_from_speed",
    "wavelength_from_speed",
    "FrontFit",
    "front_speed",
    "dominant_frequency",
    "SignalSummary",
    "signal_summaries",
    "PulseTrack",
    "pulse_sign",
    "track_pulse",
]

#: Centre-weighted average over five layers (section 3.3, figure 4). The
#: paper gives no weights; we use the triangular kernel (1, 2, 3, 2, 1)/9,
#: i.e. two passes of a 3-point running mean.
CENTRE_WEIGHTS = np.array([1.0, 2.0, 3.0, 2.0, 1.0]) / 9.0


def _signals(s: np.ndarray) -> np.ndarray:
    a = np.asarray(s, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] < 3:
        raise ValueError(f"signals must have shape (n_t >= 3, n_layers), got {np.shape(s)}")
    return a


def _n_valid(nt: int, nl: int, dt: float, t0: float, t_end) -> np.ndarray:
    """Samples per layer with t0 + i dt <= t_end[j], shape (nl,)."""
    if t_end is None:
        return np.full(nl, nt, dtype=np.int64)
    te = np.broadcast_to(np.asarray(t_end, dtype=float), (nl,))
    n = np.floor((te - t0) / dt * (1 + 1e-12)).astype(np.int64) + 1
    return np.clip(n, 0, nt)


@dataclass(frozen=True)
class PeakTimes:
    """First maximum of each layer's signal.

    Attributes
    ----------
    time : ndarray (n_layers,), time of the first maximum (s), with
        parabolic sub-sample interpolation.
    amplitude : ndarray (n_layers,), interpolated peak value.
    index : ndarray (n_layers,), sample index of the discrete maximum.
    """

    time: np.ndarray
    amplitude: np.ndarray
    index: np.ndarray


def first_peaks(s: np.ndarray, dt: float, rel_height: float = 0.5, t0: float = 0.0,
                t_end=None) -> PeakTimes:
    """Time of the first maximum of each column of s[t, layer].

    The first maximum is the first sample i with s[i-1] <= s[i] > s[i+1] and
    s[i] >= rel_height * max(s[:, layer]); the threshold rejects ripples
    ahead of the pulse. The time is refined by a parabola through
    (i-1, i, i+1): t = t0 + (i + delta) dt with
    delta = (s[i-1] - s[i+1]) / (2 (s[i-1] - 2 s[i] + s[i+1])).

    ``t_end`` (s, scalar or one value per layer) ends each layer's record
    there, e.g. before a reflection arrives: later samples count neither
    for the maximum nor as a peak.

    Raises
    ------
    ValueError
        If a layer has no such maximum (e.g. the pulse has not arrived in
        the record, or its maximum is at the last sample); the message lists
        the layers.
    """
    a = _signals(s)
    nt, nl = a.shape
    n_valid = _n_valid(nt, nl, dt, t0, t_end)
    times = np.empty(nl)
    amps = np.empty(nl)
    idx = np.empty(nl, dtype=np.int64)
    missing = []
    for j in range(nl):
        x = a[: n_valid[j], j]
        top = np.max(x) if x.size >= 3 else 0.0
        if not top > 0:
            missing.append(j)
            continue
        inner = x[1:-1]
        cand = np.nonzero((inner >= x[:-2]) & (inner > x[2:]) & (inner >= rel_height * top))[0]
        if cand.size == 0:
            missing.append(j)
            continue
        i = int(cand[0]) + 1
        y0, y1, y2 = x[i - 1], x[i], x[i + 1]
        den = y0 - 2 * y1 + y2
        delta = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        times[j] = t0 + (i + delta) * dt
        amps[j] = y1 - 0.25 * (y0 - y2) * delta
        idx[j] = i
    if missing:
        where = "" if t_end is None else " before t_end"
        raise ValueError(f"no first maximum above {rel_height} of the layer maximum{where} in layer(s) {missing}")
    return PeakTimes(time=times, amplitude=amps, index=idx)


def up_crossings(s: np.ndarray, dt: float, level: float, t_end=None) -> np.ndarray:
    """First up-crossing (s) of ``level`` by each column of s[t, layer], linearly interpolated
    between the samples around it; NaN where the column never rises above level from below
    (never above it, or above it at t = 0) or crosses only after its ``t_end`` (s, scalar or
    one value per layer)."""
    a = _signals(s)
    out = np.full(a.shape[1], np.nan)
    te = None if t_end is None else np.broadcast_to(np.asarray(t_end, dtype=float), (a.shape[1],))
    for j in range(a.shape[1]):
        above = np.nonzero(a[:, j] > level)[0]
        if above.size == 0 or above[0] == 0:
            continue
        i = int(above[0])
        t = (i - 1 + (level - a[i - 1, j]) / (a[i, j] - a[i - 1, j])) * dt
        if te is None or t <= te[j]:
            out[j] = t
    return out


def passed_first_peaks(s: np.ndarray, dt: float, t_end: np.ndarray, t_front: np.ndarray,
                       rel_height: float = 0.5) -> tuple:
    """(time (s), height) of the first peak of each column of s[t, layer], NaN where not measured.

    The first peak is :func:`first_peaks` up to the layer's ``t_end`` (s); it counts
    only where the front has arrived (``t_front`` (s) finite), the peak is not earlier
    than the front (a ripple of the head ahead of it is no pulse) and the signal
    falls below rel_height of the peak before t_end (the pulse has passed it). No
    layer has to follow the previous one: where the carrier's crests move through
    the envelope (dispersive S waves) the first crest above rel_height jumps by a
    period from layer to layer, which ends the consecutive tracking of
    :func:`track_pulse` but only scatters a linear fit over all layers.
    """
    a = np.asarray(s, dtype=float)
    times = np.full(a.shape[1], np.nan)
    heights = np.full(a.shape[1], np.nan)
    for j in range(a.shape[1]):
        if not np.isfinite(t_front[j]):
            continue
        try:
            p = first_peaks(a[:, j:j + 1], dt, rel_height=rel_height, t_end=t_end[j])
        except ValueError:
            continue
        tp, hp, ip = float(p.time[0]), float(p.amplitude[0]), int(p.index[0])
        n = int(np.floor(t_end[j] / dt * (1 + 1e-12))) + 1
        if tp < t_front[j] or not np.any(a[ip:n, j] < rel_height * hp):
            continue
        times[j], heights[j] = tp, hp
    return times, heights


def crest_nearest(s: np.ndarray, dt: float, t_near: float, min_rel_height: float,
                  t_end: Optional[float] = None) -> tuple:
    """(time (s), height, sample index) of the crest of s[t] nearest t_near (s).

    Crests are the samples i with s[i-1] <= s[i] > s[i+1] and s[i] >= min_rel_height
    times the largest value of s up to t_end (s); the time and height are refined by
    the parabola through (i-1, i, i+1), as :func:`first_peaks`. With t_near the
    arrival of a dispersive front's Airy maximum this is the maximum of its leading
    lobe, whatever crests ride ahead of it or after it.

    Raises ValueError if the record has no such crest.
    """
    x = np.asarray(s, dtype=float)
    n = x.size if t_end is None else min(x.size, int(np.floor(t_end / dt * (1 + 1e-12))) + 1)
    x = x[:n]
    top = float(np.max(x)) if n >= 3 else 0.0
    if not top > 0:
        raise ValueError("no positive value in the record")
    inner = x[1:-1]
    cand = np.nonzero((inner >= x[:-2]) & (inner > x[2:]) & (inner >= min_rel_height * top))[0] + 1
    if cand.size == 0:
        raise ValueError(f"no crest above {min_rel_height} of the record's maximum")
    times, heights = [], []
    for i in cand:
        y0, y1, y2 = x[i - 1], x[i], x[i + 1]
        den = y0 - 2 * y1 + y2
        delta = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        times.append((i + delta) * dt)
        heights.append(y1 - 0.25 * (y0 - y2) * delta)
    k = int(np.argmin(np.abs(np.asarray(times) - t_near)))
    return float(times[k]), float(heights[k]), int(cand[k])


@dataclass(frozen=True)
class SpeedProfile:
    """Local speed V_p(z) of the first peak (figure 4).

    Attributes
    ----------
    z : ndarray (n,), positions (m) where the speed is given.
    speed : ndarray (n,), centre-weighted speed (m/s).
    raw_z, raw_speed : ndarray (n + 4,), speeds between consecutive layers
        before averaging, at the mid-points.
    """

    z: np.ndarray
    speed: np.ndarray
    raw_z: np.ndarray
    raw_speed: np.ndarray

    def plot(self, ax=None, l0: Optional[float] = None, **kwargs):
        """Speed against z (or z/l0 if l0 is given); returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        scale = 1.0 if l0 is None else 1.0 / l0
        ax.plot(self.raw_z * scale, self.raw_speed, ".", color="0.7", label="layer to layer")
        ax.plot(self.z * scale, self.speed, "-", label="5-layer weighted", **kwargs)
        ax.set_xlabel("z (m)" if l0 is None else "z / l0")
        ax.set_ylabel("V (m/s)")
        return ax


def speed_profile(z: np.ndarray, t_peak: np.ndarray, weights: np.ndarray = CENTRE_WEIGHTS) -> SpeedProfile:
    """V_p(z) from peak arrival times t_peak (s) at layer positions z (m).

    Layer-to-layer speeds v = (z[j+1] - z[j]) / (t[j+1] - t[j]) at the
    mid-points are averaged with ``weights`` (default (1,2,3,2,1)/9) over
    five consecutive values; only full windows are kept (no edge padding),
    so n_layers - 1 - (len(weights) - 1) values are returned.
    """
    z = np.asarray(z, dtype=float)
    t = np.asarray(t_peak, dtype=float)
    w = np.asarray(weights, dtype=float)
    if z.shape != t.shape or z.ndim != 1:
        raise ValueError(f"z and t_peak must be 1D of equal length, got {z.shape}, {t.shape}")
    if z.size - 1 < w.size:
        raise ValueError(f"need at least {w.size + 1} layers, got {z.size}")
    dtp = np.diff(t)
    if np.any(dtp <= 0):
        bad = np.nonzero(dtp <= 0)[0]
        raise ValueError(f"peak times do not increase between layers {bad.tolist()} and the next")
    v = np.diff(z) / dtp
    zm = 0.5 * (z[1:] + z[:-1])
    w = w / w.sum()
    vs = np.convolve(v, w[::-1], mode="valid")
    zs = np.convolve(zm, w[::-1], mode="valid")
    return SpeedProfile(z=zs, speed=vs, raw_z=zm, raw_speed=v)


@dataclass(frozen=True)
class LinearFit:
    """Linear fit z = z0 + V (t - 0) of the peak positions (section 3.3).

    velocity : V_p1 (m/s); z0 : intercept (m); rms : rms residual in z (m).
    """

    velocity: float
    z0: float
    rms: float


def linear_speed(z: np.ndarray, t_peak: np.ndarray) -> LinearFit:
    """Least-squares line through (t_peak, z): V_p1 of section 3.3."""
    z = np.asarray(z, dtype=float)
    t = np.asarray(t_peak, dtype=float)
    if z.size < 2:
        raise ValueError("need at least two layers")
    A = np.vstack([t, np.ones_like(t)]).T
    (v, z0), *_ = np.linalg.lstsq(A, z, rcond=None)
    rms = float(np.sqrt(np.mean((z - (v * t + z0)) ** 2)))
    return LinearFit(velocity=float(v), z0=float(z0), rms=rms)


@dataclass(frozen=True)
class PulseDuration:
    """First oscillation of each layer's signal at a level of the peak.

    arrival : first-arrival time (s), the up-crossing of level * peak that
        precedes the first peak; end : the next down-crossing after the
        peak (s); duration : end - arrival (s). Linear interpolation
        between samples.
    """

    arrival: np.ndarray
    end: np.ndarray
    duration: np.ndarray


def pulse_duration(s: np.ndarray, dt: float, level: float = 0.01, rel_height: float = 0.5,
                   t0: float = 0.0, t_end=None) -> PulseDuration:
    """Duration T of the first oscillation based on the 1 % first-arrival level (section 3.4).

    For each layer the first peak is found as in :func:`first_peaks`; the
    arrival is the last up-crossing of ``level`` times the peak value before
    the peak (searching backwards from the peak, so ripples far ahead of the
    pulse do not count), the end is the first down-crossing after it.
    ``t_end`` ends each layer's record as in :func:`first_peaks`.

    Raises
    ------
    ValueError
        If a layer's signal does not return below the level after its peak
        within the record, or never was below it before.
    """
    a = _signals(s)
    peaks = first_peaks(a, dt, rel_height=rel_height, t_end=t_end)
    nl = a.shape[1]
    n_valid = _n_valid(a.shape[0], nl, dt, t0, t_end)
    arr = np.empty(nl)
    end = np.empty(nl)
    for j in range(nl):
        x = a[: n_valid[j], j]
        p = int(peaks.index[j])
        lev = level * peaks.amplitude[j]
        below = np.nonzero(x[: p + 1] < lev)[0]
        if below.size == 0:
            raise ValueError(f"layer {j}: signal is above {level} of its peak from the first sample")
        i = int(below[-1])
        arr[j] = t0 + (i + (lev - x[i]) / (x[i + 1] - x[i])) * dt
        after = np.nonzero(x[p:] < lev)[0]
        if after.size == 0:
            raise ValueError(f"layer {j}: signal does not fall below {level} of its peak after it")
        i = p + int(after[0]) - 1
        end[j] = t0 + (i + (x[i] - lev) / (x[i] - x[i + 1])) * dt
    return PulseDuration(arrival=arr, end=end, duration=end - arr)


def first_arrival(s: np.ndarray, dt: float, peaks: PeakTimes, level: float = 0.01, t0: float = 0.0) -> np.ndarray:
    """First-arrival times (s), shape (n_layers,): the last up-crossing of
    ``level`` times the first peak before that peak (linear interpolation),
    as in :func:`pulse_duration`; NaN where the signal is above the level
    from the first sample on.
    """
    a = _signals(s)
    out = np.full(a.shape[1], np.nan)
    for j in range(a.shape[1]):
        x = a[:, j]
        p = int(peaks.index[j])
        lev = level * peaks.amplitude[j]
        below = np.nonzero(x[: p + 1] < lev)[0]
        if below.size:
            i = int(below[-1])
            out[j] = t0 + (i + (lev - x[i]) / (x[i + 1] - x[i])) * dt
    return out


def pulse_readings(s: np.ndarray, dt: float, level: float, t_end=None, n_valid=None) -> list:
    """Per column j of the signed pulses s (n_t, n): (arrival at ``level`` of the first peak
    (:func:`pulse_duration`), the first peak's time (s) and its amplitude (:func:`first_peaks`)),
    each before t_end[j] (s); None where a value read (the first n_valid[j] samples, every sample
    without t_end) is NaN or inf, or where the pulse has not arrived (or not passed) before t_end[j]."""
    out = []
    for j in range(s.shape[1]):
        column = s[:, j:j + 1]
        tj = None if t_end is None else t_end[j]
        if not np.all(np.isfinite(column if tj is None else column[:int(n_valid[j])])):
            out.append(None)
            continue
        try:
            dur = pulse_duration(column, dt, level=level, t_end=tj)
            peaks = first_peaks(column, dt, t_end=tj)
        except ValueError:
            out.append(None)
            continue
        out.append((float(dur.arrival[0]), float(peaks.time[0]), peaks.amplitude[0]))
    return out


def pulse_durations(s: np.ndarray, dt: float, t_end) -> list:
    """Per column j of the signed pulses s: the duration T (s) of :func:`pulse_duration` before
    t_end[j], or None where the pulse does not fall back below its level inside the record."""
    out = []
    for j in range(s.shape[1]):
        try:
            out.append(float(pulse_duration(s[:, j:j + 1], dt, t_end=t_end[j]).duration[0]))
        except ValueError:
            out.append(None)
    return out


def wavelength_from_duration(speed: np.ndarray, duration: np.ndarray) -> np.ndarray:
    """Crude wavelength lambda = V T (m) of section 3.4."""
    return np.asarray(speed, dtype=float) * np.asarray(duration, dtype=float)


def wavenumber_from_speed(speed: np.ndarray, v0: float, l0: float) -> np.ndarray:
    """k = (2/l0) arccos(V/V(k=0)) (1/m), section 3.4.

    Inverts the group velocity d omega/dk = V0 cos(k l0/2) of
    omega = omega0 sin(k l0/2). NaN where V/V0 is outside (0, 1] (no
    solution: the local speed exceeds the long-wavelength speed).
    """
    r = np.asarray(speed, dtype=float) / v0
    out = np.full(r.shape, np.nan)
    ok = (r > 0) & (r <= 1)
    out[ok] = (2.0 / l0) * np.arccos(r[ok])
    return out


def wavelength_from_speed(speed: np.ndarray, v0: float, l0: float) -> np.ndarray:
    """lambda = 2 pi / k(V) (m); inf for V = V0, NaN where k is undefined."""
    k = wavenumber_from_speed(speed, v0, l0)
    with np.errstate(divide="ignore"):
        return 2.0 * np.pi / k


@dataclass(frozen=True)
class FrontFit:
    """Front speed from first-arrival times, z = z0 + V t + b t^(1/3).

    velocity : V (m/s), the speed of the front's centre; z0 (m), b (m/s^(1/3));
    arrival : the first-arrival times (s) used, one per layer; rms : rms
    residual of the fit (m).
    """

    velocity: float
    z0: float
    b: float
    arrival: np.ndarray
    rms: float


def front_speed(z: np.ndarray, u: np.ndarray, dt: float, amplitude: float, fraction: float = 0.05) -> FrontFit:
    """Front speed of a step-like signal u[t, layer] (e.g. layer displacement).

    The arrival time of each layer is the first up-crossing of ``fraction``
    times ``amplitude`` (linear interpolation). A dispersive lattice front is
    an Airy head centred at z = V t whose width grows as t^(1/3), so a
    fixed-fraction arrival leads the centre by b t^(1/3): the fit
    z = z0 + V t + b t^(1/3) returns the long-wavelength speed V, which a
    linear fit of the arrivals overestimates (by 2.6 % at 1 % level over
    200 layers of the paper's packing).
    """
    times = up_crossings(_signals(u) / amplitude, dt, fraction)
    missing = np.nonzero(np.isnan(times))[0]
    if missing.size:
        raise ValueError(f"layer {int(missing[0])}: signal never crosses {fraction} of the amplitude from below")
    z = np.asarray(z, dtype=float)
    design = np.vstack([np.ones_like(times), times, np.cbrt(times)]).T
    coef, *_ = np.linalg.lstsq(design, z, rcond=None)
    rms = float(np.sqrt(np.mean((design @ coef - z) ** 2)))
    spacing = float(np.median(np.abs(np.diff(z)))) if z.size > 1 else 0.0
    if not coef[1] > 0 or rms > 0.5 * spacing:
        raise ValueError(f"arrivals do not follow a dispersive front z = z0 + V t + b t^(1/3) "
                         f"(V = {coef[1]:.4g} m/s, rms residual {rms:.3g} m vs layer spacing {spacing:.3g} m)")
    return FrontFit(velocity=float(coef[1]), z0=float(coef[0]), b=float(coef[2]), arrival=times, rms=rms)


@dataclass(frozen=True)
class PulseTrack:
    """First peaks of the consecutive layers along which a pulse is tracked.

    Attributes
    ----------
    layers : ndarray (n,), int, column indices of the input that were
        tracked, consecutive.
    peaks : PeakTimes of those columns (of the sign-corrected signal).
    sign : +1.0 or -1.0, the factor applied to the signal before tracking.
    sign_reason : str, how the sign was chosen.
    dropped : tuple of (column, reason) for the columns left out.
    """

    layers: np.ndarray
    peaks: PeakTimes
    sign: float
    sign_reason: str
    dropped: tuple


def pulse_sign(s: np.ndarray, dt: float, t_end=None, rel_height: float = 0.5) -> tuple:
    """(sign, reason): the polarity of the pulse's leading lobe.

    The leading lobe is the first sample where |s| reaches ``rel_height``
    times its largest value, in the first column (nearest the source) with a
    non-zero signal before its ``t_end``. Its sign is the sign of the
    pulse: a bipolar pulse (the stress of a Ricker source) is tracked by its
    first lobe, not by whichever lobe has grown largest through dispersion.
    """
    a = _signals(s)
    n_valid = _n_valid(a.shape[0], a.shape[1], dt, 0.0, t_end)
    for j in range(a.shape[1]):
        x = a[: n_valid[j], j]
        top = float(np.max(np.abs(x))) if x.size else 0.0
        if top > 0:
            i = int(np.nonzero(np.abs(x) >= rel_height * top)[0][0])
            sign = 1.0 if x[i] > 0 else -1.0
            return sign, (f"sign {sign:+.0f}: the leading lobe (first excursion beyond {rel_height} of the "
                          f"largest) of the first tracked layer is {'positive' if sign > 0 else 'negative'}")
    raise ValueError("the signal is zero in every layer")


def track_pulse(s: np.ndarray, dt: float, t_end=None, sign: Optional[float] = None,
                rel_height: float = 0.5) -> PulseTrack:
    """First peaks of s[t, layer] along the longest run of consecutive layers
    whose peak is inside its record (``t_end``, s) and later than the previous one.

    ``sign`` (+1 or -1) multiplies the signal; default :func:`pulse_sign`.
    Layers outside the run are listed in ``dropped`` with the reason.
    Raises ValueError if fewer than two consecutive layers can be tracked.
    """
    a = _signals(s)
    nt, nl = a.shape
    if sign is None:
        sign, reason = pulse_sign(a, dt, t_end=t_end, rel_height=rel_height)
    elif sign in (1, -1):
        sign, reason = float(sign), f"sign {sign:+.0f}: given"
    else:
        raise ValueError(f"sign must be +1 or -1, got {sign!r}")
    last = (_n_valid(nt, nl, dt, 0.0, t_end) - 1) * dt  # time of each layer's last usable sample
    times = np.full(nl, np.nan)
    why = {}
    for j in range(nl):
        try:
            times[j] = first_peaks(sign * a[:, j], dt, rel_height=rel_height, t_end=last[j]).time[0]
        except ValueError:
            why[j] = (f"no first maximum above {rel_height} of its maximum up to t = {last[j]:.6g} s "
                      "(pulse not arrived or not passed)")
    ok = np.isfinite(times)
    length, first, j = 0, 0, 0
    while j < nl:
        if not ok[j]:
            j += 1
            continue
        i = j
        while i + 1 < nl and ok[i + 1] and times[i + 1] > times[i]:
            i += 1
        if i - j + 1 > length:
            length, first = i - j + 1, j
        if i + 1 < nl and ok[i + 1]:
            why.setdefault(i + 1, "peak not later than the previous layer's")
        j = i + 1
    if length < 2:
        raise ValueError(f"the pulse cannot be tracked over two consecutive layers "
                         f"({len(why)} of {nl} layers have no first maximum inside their record)")
    sel = np.arange(first, first + length)
    peaks = first_peaks(sign * a[:, sel], dt, rel_height=rel_height, t_end=last[sel])
    dropped = tuple((j, why.get(j, "outside the longest run of consecutive tracked layers"))
                    for j in range(nl) if not first <= j < first + length)
    return PulseTrack(layers=sel, peaks=peaks, sign=sign, sign_reason=reason, dropped=dropped)


def dominant_frequency(dt: float, stress: np.ndarray, track: PulseTrack, t_end: np.ndarray) -> Tuple[float, int]:
    """(omega (1/s), layer) of the tracked pulse: the peak of the power spectrum of ``stress`` (shape
    (n_t, n_layers)) relative to t = 0 at the first tracked layer, up to its t_end (s), zero-padded
    16 times (frequency resolution 2 pi/(16 T))."""
    j = int(track.layers[0])
    n = int(np.floor(t_end[j] / dt * (1 + 1e-12))) + 1
    x = track.sign * (stress[:n, j] - stress[0, j])
    power = np.abs(np.fft.rfft(x, n=16 * x.size)) ** 2
    omega = 2 * np.pi * np.fft.rfftfreq(16 * x.size, dt)
    return float(omega[int(np.argmax(power))]), j


@dataclass(frozen=True)
class SignalSummary:
    """First arrival (1 % of the first peak), first-peak time and height of the
    stress signal at one layer (figure 2); height relative to sigma0 when that
    is non-zero, else in Pa."""

    z_over_l0: float
    arrival: float
    peak_time: float
    peak_height: float
    relative: bool


def signal_summaries(z_over_l0, readings, sign: float, stress0, relative) -> List[SignalSummary]:
    """The :class:`SignalSummary` of each layer at ``z_over_l0`` with a reading of :func:`pulse_readings`
    (none where it read a NaN or inf value or the pulse is not inside the record): the height is
    ``sign`` times the reading's amplitude, over the layer's stress0 where ``relative``, else in Pa."""
    out = []
    for zl, reading, s0, rel in zip(z_over_l0, readings, stress0, relative):
        if reading is None:
            continue
        arrival, peak_time, amplitude = reading
        height = sign * amplitude / (s0 if rel else 1.0)
        out.append(SignalSummary(zl, arrival, peak_time, float(height), rel))
    return out
