"""Section 3.5: the influence of friction (figures 6 and 7), from the sweep studies
"friction", "sliding" and "rotational".

Runs: mu = 0.5 and kt/k in {0, 0.2, 0.5, 1, 1.5, 2}, P (pol z) and S (pol x) waves
along z with the step source ("friction"); kt = 2 k with five (mus, mud) pairs
("sliding"); the S wave at kt = 2 k driven by a Ricker pulse of f0 = 120 kHz
("rotational"). Measured:

* figure 6: the P and S speeds against kt/k, as the linear fit V1 of the first-peak
  arrivals (all layers whose peak lies in the usable record, so that a peak that
  jumps by one crest of the carrier does not end the fit) and the front (Airy-head)
  speed, beside the exact lattice with rotations and eq. 10 with its kt term
  (:func:`long_wave_speeds`); V1 against the lag of the Airy peak
  (:func:`airy_peak_speed`);
* figure 7: the (k, omega) map of the S wave at kt = 2 k (step and Ricker) with the
  lattice's shear and rotational branches and the frictionless P-wave sine fit; the
  rotational branch measured in the map (:func:`branch_contrast`,
  :func:`branch_offset`), a boundary mode in the gap between the branches
  (:func:`gap_mode`) against the exact {u_x, theta_y} layer chain
  (:func:`granwave.chain.simulate_rotational_chain`);
* sliding contacts per output step (:func:`sliding_census`) and where the two
  friction coefficients change the signal (:func:`signal_difference`);
* first-peak amplitude and coda against kt (:func:`pulse_amplitude_and_coda`, the
  crest at the Airy maximum of the lattice branch, :func:`speed.crest_nearest`), and the exact
  time scaling of the P wave with kt (:func:`scaling_check`);
* the records against the exact layer chains of the lattice with the pre-load's
  geometric stiffness and the source timing of fix wave/source (:func:`granwave.chain.record_chain`,
  :func:`granwave.chain.rotational_chain_stress`): what the P rescaling leaves, why the S first peak
  grows with kt, and the source layer's velocity in the Ricker map.

The numerics are small functions over arrays; :func:`analyse` only loads the runs
and calls them.
"""

from __future__ import annotations

import os
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import chain as gchain
from .. import figures as gfig
from . import _common, waves
from .. import dispersion as disp
from .. import lattice, paper, speed, stiffness
from .. import analysis as ana, pulse, run as grun, theory as gth
from ..params import RunParams, layer_spacing

STUDIES = ("friction", "sliding", "rotational")

#: z/l0 of the two signals of figure 3 (left), "as in figure 2" (section 3.2): the
#: positions of the first-peak amplitude and the coda against kt.
AMPLITUDE_POSITIONS: Tuple[float, ...] = (10.0, 80.0)

#: z/l0 at which the sliding runs are compared (the middle signal of figure 2).
SLIDING_SIGNAL_POSITION = 80.0

#: Coda: RMS of the signal over this window (s) after the first oscillation has fallen
#: back to PULSE_END_LEVEL of its peak, relative to the peak. 0.2 ms fits inside the
#: 1.2 ms record after the slowest first peak at z/l0 = 80 (the S wave at kt = 0, 0.75 ms).
CODA_WINDOW = 2e-4
#: The first oscillation ends at the down-crossing of this fraction of its peak (the
#: paper's 1 % first-arrival level, section 3.4).
PULSE_END_LEVEL = 0.01
#: A first peak is the first maximum above this fraction of the layer's largest value
#: in its usable record (speed.first_peaks' default, as the report's tracking).
FIRST_PEAK_REL_HEIGHT = 0.5
#: The amplitude figure's first peak is the crest nearest the time at which the Airy
#: maximum of the lattice branch reaches the layer (:func:`airy_peak_time`), among the
#: crests of at least this fraction of the record's largest value (Ai's main lobe is
#: its largest; smaller ripples of the head or the precursor are not it). The first
#: crest above FIRST_PEAK_REL_HEIGHT jumps between crests where the S front carries
#: several (kt/k >= 1.5: at z/l0 = 10 a 5.3 kPa crest ahead of the Airy maximum is
#: just above half the maximum at kt = 1.5 k and just below it at 2 k).
HEAD_PEAK_MIN_REL_HEIGHT = 0.25

#: Spectral band of a branch: the frequency bins within this many bins of it. The
#: column of a wave between two wavenumber bins spreads over d omega/dk d_k, 0.8 bin
#: on the rotational branch at kt = 2 k; +-2 bins hold the main lobe of the time window.
BRANCH_HALF_WIDTH_BINS = 2
#: Background: bins farther than this from every lattice branch (its +-k copies), below
#: BACKGROUND_TOP times the highest branch; its median is the background amplitude.
BACKGROUND_DISTANCE_BINS = 10
BACKGROUND_TOP = 1.15
#: Local maximum of a branch: searched within this many bins of it (the gap mode of the
#: held source layer, 3.7 bins below the rotational branch at the zone edge, stays out
#: over BRANCH_OFFSET_K = 0.4 .. 0.85 pi/l0).
BRANCH_OFFSET_BINS = 4
BRANCH_OFFSET_K: Tuple[float, float] = (0.4, 0.85)
#: The gap mode is read after this time (s): the first pulse has left the first 15
#: layers (0.1 ms at 218 m/s) and the far-end reflection is 2 ms away.
GAP_MODE_T_START = 6e-4
GAP_MODE_LAYERS = 12
#: Zero padding of the gap mode's FFT (interpolated frequency bins).
GAP_MODE_PAD = 8

#: The ridge of the shear branch is set against the sine with the same long-wave slope
#: at these k l0/pi ("the original branch deviates from the sine shape", section 3.5).
SINE_DEVIATION_K: Tuple[float, ...] = (0.3, 0.6)

#: Maximum of Ai: the first zero of Ai' (-1.01879...), where a step's strain pulse
#: peaks in the Airy head of a dispersive front.
AIRY_PEAK_ARGUMENT = -1.0187929716474710


_f = _common.finite


_pct = _common.percent


# --- theory: long-wave speeds and the Airy head ------------------------------------------------

def long_wave_speeds(kt: Sequence[float], kn: float, m: float, a: float, d: float) -> Dict[str, np.ndarray]:
    """Long-wave speeds (m/s) along z at tangential stiffnesses ``kt`` (N/m), arrays of len(kt).

    * ``P_lattice``, ``S_lattice``: slopes omega/k at k = 1e-4 pi/l0 of the exact
      lattice branches with rotations (u_z; the lower branch of {u_x, theta_y},
      :func:`lattice.frictional_s_branches`);
    * ``S_frozen``: the u_x branch with the rotations held (the u_x u_x element of the
      dynamical matrix);
    * ``P_eq10``, ``S_eq10``: eq. 10 with its kt term, sqrt(C_zzzz/rho) and
      sqrt(C_zxzx/rho) of :func:`stiffness.stiffness_tensor` for the ideal fabric
      (t t -> 1 - n n; the paper's single spring direction per contact gives the
      same two elements, since a u_z or u_x shear moves each contact along
      e - n (n.e)).

    For the FCC fabric: C_zzzz = 2 (kn + kt) w, C_zxzx = (kn + 3 kt) w as written,
    and (kn + kt) w for the minor-symmetrised tensor (w = d^2/(2 V)), the long-wave
    limit with free rotations, so S_eq10 / S_lattice = sqrt((kn + 3 kt)/(kn + kt)).
    """
    l0 = layer_spacing(d, "z")
    k_small = 1e-4 * np.pi / l0
    fab = stiffness.fcc_fabric(d)
    rho = m / fab.volume
    out = {key: np.empty(len(kt)) for key in ("P_lattice", "S_lattice", "S_frozen", "P_eq10", "S_eq10")}
    for i, kti in enumerate(kt):
        D = lattice.dynamical_matrix((0.0, 0.0, k_small), kn, float(kti), m, a, d)
        out["P_lattice"][i] = np.sqrt(D[2, 2].real) / k_small  # u_z decouples along z
        out["S_frozen"][i] = np.sqrt(D[0, 0].real) / k_small
        out["S_lattice"][i] = lattice.frictional_s_branches(np.array([k_small]), kn, float(kti), m, a, d=d)[0, 0] / k_small
        C = stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume, kt=float(kti))
        G = stiffness.christoffel(C, rho, (0.0, 0.0, 1.0))
        out["P_eq10"][i] = np.sqrt(G[2, 2])
        out["S_eq10"][i] = np.sqrt(G[0, 0])
    return out


def dispersion_c3(branch: Callable[[np.ndarray], np.ndarray], v: float, l0: float) -> float:
    """c3 (m^3/s) of omega = v k - c3 k^3 + O(k^5) for the branch omega(k) (1/s, k in 1/m).

    (v k - omega)/k^3 = c3 + c5 k^2 at k1 = 0.02 pi/l0 and 2 k1, combined by Richardson
    extrapolation (the k^2 term cancels). A sine omega0 sin(k l0/2) has c3 = v l0^2/24.
    """
    k1 = 0.02 * np.pi / l0
    k = np.array([k1, 2 * k1])
    c = (v * k - np.asarray(branch(k), dtype=float)) / k**3
    return float((4 * c[0] - c[1]) / 3)


def airy_peak_ratio(v: float, c3: float, v_ref: float, c3_ref: float) -> float:
    """First-peak stress of a step's Airy pulse at a fixed distance, over a reference medium.

    The strain pulse Ai((z - v t)/X)/X (:func:`airy_peak_speed`) peaks at
    max(Ai)/X times the source shift, X = (3 c3 z/v)^(1/3) at the distance z; the
    stress is rho v^2 times the strain, so the peak goes as v^(7/3) c3^(-1/3):
    returns (v/v_ref)^(7/3) (c3_ref/c3)^(1/3). For a sine branch (c3 = v l0^2/24)
    this is (v/v_ref)^2, i.e. 1 + kt/kn for the P wave.
    """
    return float((v / v_ref) ** (7.0 / 3.0) * (c3_ref / c3) ** (1.0 / 3.0))


def airy_peak_speed(t_peak: np.ndarray, v: float, c3: float) -> float:
    """V1 the first-peak fit should give if the peak rides the Airy head (m/s).

    A step in a medium with omega = v k - c3 k^3 has the strain (stress) pulse
    Ai((z - v t)/X)/X, X = (3 c3 t)^(1/3), whose maximum lags the front's centre:
    z_peak = v t + AIRY_PEAK_ARGUMENT X(t). The straight line through
    (t_peak, z_peak(t_peak)) over the measured peak times has this slope.
    """
    t = np.asarray(t_peak, dtype=float)
    z = v * t + AIRY_PEAK_ARGUMENT * np.cbrt(3.0 * c3 * t)
    return speed.linear_speed(z, t).velocity


def airy_peak_time(z: float, v: float, c3: float) -> float:
    """Time (s) at which the Airy maximum of a step's pulse reaches the distance z (m).

    The root of z = v t + AIRY_PEAK_ARGUMENT (3 c3 t)^(1/3) (:func:`airy_peak_speed`),
    by the fixed point t = (z - AIRY_PEAK_ARGUMENT X(t))/v from t = z/v: its
    derivative is |AIRY_PEAK_ARGUMENT| X/(3 v t) ~ X/(3 z), 0.03 at z = 10 l0 and below
    0.2 from z = l0 on, so 60 iterations reach the round-off. c3 <= 0 (no head lag)
    gives z/v.
    """
    t = float(z) / v
    if not c3 > 0:
        return t
    for _ in range(60):
        t_new = (z - AIRY_PEAK_ARGUMENT * np.cbrt(3.0 * c3 * t)) / v
        if abs(t_new - t) <= 1e-15 * t_new:
            return float(t_new)
        t = t_new
    return float(t)


# --- speeds from per-layer signals -----------------------------------------------------------------

def front_arrivals(u: np.ndarray, dt: float, amplitude: float, t_end: np.ndarray,
                   fraction: float = pulse.FRONT_ARRIVAL_FRACTION) -> np.ndarray:
    """Arrival (s) of fraction * amplitude at each column of u[t, layer] inside its record
    (:func:`speed.up_crossings`, the crossing of speed.front_speed); NaN where not measured."""
    return speed.up_crossings(np.asarray(u, dtype=float) / amplitude, dt, fraction, t_end)


def analyse_speeds(z: np.ndarray, s: np.ndarray, u: np.ndarray, dt: float, t_end: np.ndarray,
                   amplitude: float, v_long: float, c3: float, l0: float, skip: int = 2) -> Dict[str, object]:
    """V1 and the front speed of a step source's wave.

    z : (n_layers,) layer positions (m); s : (n_t, n_layers) stress of the
    polarisation minus its value at t = 0 (Pa, the pulse positive); u : the
    displacement along the polarisation minus t = 0 (m); dt : sample interval (s);
    t_end : (n_layers,) end of each layer's usable record (s); amplitude : source
    shift (m); v_long : the lattice long-wave speed (m/s) and c3 its k^3 term
    (:func:`dispersion_c3`) for the Airy prediction of V1; skip : layers left out at
    each end (source and held layers).

    Returns V1 (linear fit of the first-peak times of every layer with a measured
    peak, :func:`speed.passed_first_peaks`) with its rms residual in l0 and its layers,
    V1_airy (:func:`airy_peak_speed` at the same peak times), the front speed
    (:func:`speed.front_speed` over the layers the front reaches within their
    record) with its rms in l0; None with a reason where not measured.
    """
    z = np.asarray(z, dtype=float)
    sel = np.arange(skip, z.size - skip)
    tf = front_arrivals(u[:, sel], dt, amplitude, t_end[sel])
    tp, _ = speed.passed_first_peaks(s[:, sel], dt, t_end[sel], tf, FIRST_PEAK_REL_HEIGHT)
    out: Dict[str, object] = {"V1": None, "V1_rms_l0": None, "V1_layers": None, "V1_airy": None,
                              "front": None, "front_rms_l0": None, "front_layers": None, "reason": None}
    ok = np.isfinite(tp)
    if np.count_nonzero(ok) >= 3:
        lin = speed.linear_speed(z[sel][ok], tp[ok])
        out.update(V1=lin.velocity, V1_rms_l0=lin.rms / l0,
                   V1_layers=[int(sel[ok][0]), int(sel[ok][-1]), int(np.count_nonzero(ok))],
                   V1_airy=airy_peak_speed(tp[ok], v_long, c3))
    else:
        out["reason"] = f"first peaks in {int(np.count_nonzero(ok))} layers only"
    okf = np.isfinite(tf)
    if np.count_nonzero(okf) >= 4:
        try:
            fit = speed.front_speed(z[sel][okf], u[:, sel][:, okf], dt, amplitude)
            out.update(front=fit.velocity, front_rms_l0=fit.rms / l0,
                       front_layers=[int(sel[okf][0]), int(sel[okf][-1]), int(np.count_nonzero(okf))])
        except ValueError as exc:
            out["reason"] = str(exc)
    return out


# --- amplitude, coda, the P wave's time scaling ----------------------------------------------------

def pulse_amplitude_and_coda(s: np.ndarray, dt: float, t_end: float, window: float = CODA_WINDOW,
                             windows: Sequence[float] = (), t_head: Optional[float] = None) -> Dict[str, object]:
    """First peak and coda of one layer's signal s[t] (pulse positive), up to t_end (s).

    peak, t_peak : with ``t_head`` (s, the arrival of the Airy maximum) the crest of
    :func:`speed.crest_nearest`, without it the first maximum above FIRST_PEAK_REL_HEIGHT of the
    record's largest value; ``peak_half_rule`` is the latter in either case (for
    comparison); t_pulse_end : the first down-crossing of PULSE_END_LEVEL of the peak
    after it; coda : RMS of s over [t_pulse_end, t_pulse_end + window] over the peak
    (``coda_rms``: the RMS itself, Pa), and ``coda_windows`` the same for each of
    ``windows`` (s); None where the window runs past t_end.
    """
    x = np.asarray(s, dtype=float)
    out: Dict[str, object] = {"peak": None, "t_peak": None, "t_head": t_head, "peak_half_rule": None,
                              "t_pulse_end": None, "coda": None, "coda_rms": None,
                              "coda_windows": [None] * len(windows), "reason": None}
    try:
        p = speed.first_peaks(x[:, None], dt, rel_height=FIRST_PEAK_REL_HEIGHT, t_end=t_end)
        out["peak_half_rule"] = float(p.amplitude[0])
        tp, peak, ip = ((float(p.time[0]), float(p.amplitude[0]), int(p.index[0])) if t_head is None
                        else speed.crest_nearest(x, dt, t_head, HEAD_PEAK_MIN_REL_HEIGHT, t_end))
    except ValueError as exc:
        out["reason"] = str(exc)
        return out
    n = min(x.size, int(np.floor(t_end / dt * (1 + 1e-12))) + 1)
    lev = PULSE_END_LEVEL * peak
    after = np.nonzero(x[ip:n] < lev)[0]
    if after.size == 0:
        out.update(peak=peak, t_peak=tp, reason=f"the signal does not fall below {PULSE_END_LEVEL} of its "
                                                "peak after it in the usable record")
        return out
    i = ip + int(after[0]) - 1
    end = (i + (x[i] - lev) / (x[i] - x[i + 1])) * dt
    out.update(peak=peak, t_peak=tp, t_pulse_end=float(end))

    def rms(w: float, relative: bool = True) -> Optional[float]:
        if end + w > t_end:
            return None
        i0, i1 = int(np.ceil(end / dt)), int(np.floor((end + w) / dt)) + 1
        r = float(np.sqrt(np.mean(x[i0:i1] ** 2)))
        return r / peak if relative else r

    out["coda"] = rms(window)
    out["coda_rms"] = rms(window, relative=False)
    out["coda_windows"] = [rms(w) for w in windows]
    if out["coda"] is None:
        out["reason"] = f"the coda window ends after the usable record ({t_end:.4g} s)"
    return out


def low_pass(s: np.ndarray, dt: float, omega_cut: float) -> np.ndarray:
    """s[t] with the frequencies above omega_cut (1/s) removed (FFT of the record zero-padded to
    twice its length, so the cut does not wrap the end onto the start). With omega_cut in the
    gap between the S wave's shear and rotational branches, where nothing propagates, it
    keeps the shear branch's part of the signal."""
    x = np.asarray(s, dtype=float)
    n = x.size
    F = np.fft.rfft(x, n=2 * n)
    F[2 * np.pi * np.fft.rfftfreq(2 * n, dt) > omega_cut] = 0.0
    return np.fft.irfft(F, n=2 * n)[:n]


def coda_share_above(s: np.ndarray, dt: float, t_start: float, window: float, omega: float) -> Optional[float]:
    """Share of the power of s over [t_start, t_start + window] (s), Hann-windowed, at
    frequencies above omega (1/s): for the S wave with omega the shear branch's top, the
    part of the coda only the rotational branch can carry. None if the window is empty."""
    x = np.asarray(s, dtype=float)
    i0, i1 = int(np.ceil(t_start / dt)), min(x.size, int(np.floor((t_start + window) / dt)) + 1)
    seg = x[i0:i1]
    if seg.size < 8:
        return None
    F = np.abs(np.fft.rfft(seg * np.hanning(seg.size))) ** 2
    w = 2 * np.pi * np.fft.rfftfreq(seg.size, dt)
    tot = float(F.sum())
    return float(F[w > omega].sum() / tot) if tot > 0 else None


def scaling_check(t: np.ndarray, s_ref: np.ndarray, s: np.ndarray, factor: float) -> Dict[str, float]:
    """How far s(t) is from factor * s_ref(t sqrt(factor)), one layer's signals (pulse positive).

    A P wave along z moves u_z only, which couples to no rotation, through 4 + 4
    contacts of stiffness kn n_z^2 + kt (1 - n_z^2) = (kn + kt)/2 each: the chain of
    kt = 0 with kn -> kn + kt. Its signal at a layer is the frictionless one with the
    stress times factor = 1 + kt/kn and the time over sqrt(factor). Returns the ratio
    of the first peaks (speed.first_peaks, parabolic interpolation) and the largest
    |s - factor s_ref(t sqrt(factor))| over the peak of s (linear interpolation of
    s_ref), over the times where t sqrt(factor) is inside the record.
    """
    t = np.asarray(t, dtype=float)
    ts = t * np.sqrt(factor)
    ok = ts <= t[-1]
    pred = factor * np.interp(ts[ok], t, s_ref)
    dt = float(t[1] - t[0])
    p = speed.first_peaks(np.asarray(s, dtype=float)[:, None], dt).amplitude[0]
    p0 = speed.first_peaks(np.asarray(s_ref, dtype=float)[:, None], dt).amplitude[0]
    return {"peak_ratio": float(p / p0), "factor": float(factor),
            "shape_max": float(np.max(np.abs(np.asarray(s)[ok] - pred)) / p)}


def chain_scaling_check(kn: float, kt_over_k: float, m: float, a: float, positions: Sequence[float],
                        n: int = 200, dt: float = 1e-6 / 3, n_steps: int = 3600, every: int = 3,
                        faithful: bool = False, d: Optional[float] = None) -> Dict[str, object]:
    """:func:`scaling_check` on the layer chain of :mod:`granwave.chain` (springs 2 kn and
    2 (kn + kt) between layers, the records' dt, samples and length) at layers z/l0 = ``positions``:
    the part of the LAMMPS difference that the integration at a fixed dt explains. ``faithful``
    adds what LAMMPS does beyond the ideal chain (:func:`granwave.chain.p_chain_stress`): the pre-load's geometric
    stiffness, which does not scale with 1 + kt/k, and the source placed in the first MD step, a
    time offset that does not scale with 1/sqrt(1 + kt/k). d: contact distance (m), default
    2 a (1 - delta/d) of the decks."""
    amp = paper.SOURCE_SHIFT_OVER_DIAMETER * 2 * a
    d = 2 * a * (1 - paper.OVERLAP_OVER_DIAMETER) if d is None else d
    f = 1.0 + kt_over_k
    ns = n_steps // every + 1
    t0, s0 = gchain.p_chain_stress(kn, 0.0, m, a, d, ns, amp, dt, every, geometric=faithful, lammps_start=faithful, n_layers=n)
    _, s1 = gchain.p_chain_stress(kn, kt_over_k * kn, m, a, d, ns, amp, dt, every, geometric=faithful,
                           lammps_start=faithful, n_layers=n)
    out = {"peak_ratio": {}, "shape_max": {}}
    for zl in positions:
        j = int(round(zl))
        c = scaling_check(t0, s0[:, j], s1[:, j], f)
        out["peak_ratio"][f"{zl:g}"] = c["peak_ratio"]
        out["shape_max"][f"{zl:g}"] = c["shape_max"]
    return out


# --- the (k, omega) map ------------------------------------------------------------------------------

def _branch_on_columns(spec: disp.Spectrum, branch: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """omega of an even branch at every column |k| of the spectrum, (n_k,)."""
    return np.asarray(branch(np.abs(spec.k)), dtype=float)


def branch_contrast(spec: disp.Spectrum, branch: Callable[[np.ndarray], np.ndarray],
                    others: Sequence[Callable[[np.ndarray], np.ndarray]] = (), l0: Optional[float] = None,
                    half_width: int = BRANCH_HALF_WIDTH_BINS, distance: int = BACKGROUND_DISTANCE_BINS,
                    top: float = BACKGROUND_TOP) -> Dict[str, object]:
    """How strongly a lattice branch stands out of the (k, omega) map, at omega > 0.

    spec : spectrum of a field u[t, z] (:func:`dispersion.spectrum`, exp(-i(kz - omega t))
    convention: a wave cos(k z - omega t) is at (k, omega)); branch, others :
    omega(|k|) (1/s) of the branch and of the other branches, even in k; l0 : layer
    spacing (m) for the quarters of the zone (default: pi/max|k|).

    band : bins within ``half_width`` frequency bins of the branch; background : the
    median amplitude of the bins farther than ``distance`` bins from every branch,
    up to ``top`` times the highest branch. The forward half of the band carries
    energy towards +z, away from the source: k > 0 for a branch that rises with |k|
    (the shear branch), k < 0 for one that falls (the rotational branch, whose group
    velocity d omega/dk is positive at k < 0). Returns the background, the contrast
    (mean amplitude of the band over the background) of the forward and of the
    backward half, the forward contrast in the four quarters of the zone (|k| from
    0 to pi/l0), and the share of the map's power sum |F|^2 (omega > 0) in the
    forward band.
    """
    A = spec.amplitude
    W = spec.omega[:, None]
    dw = spec.d_omega
    wb = _branch_on_columns(spec, branch)[None, :]
    pos = W > 0
    far = pos & (np.abs(W - wb) > distance * dw)
    highest = float(np.max(wb))
    for other in others:
        wo = _branch_on_columns(spec, other)[None, :]
        far &= np.abs(W - wo) > distance * dw
        highest = max(highest, float(np.max(wo)))
    far &= W <= top * highest
    if not np.any(far):
        raise ValueError("no background bin: the map is covered by the branches")
    bg = float(np.median(A[far]))
    band = pos & (np.abs(W - wb) <= half_width * dw)
    kmax = np.pi / l0 if l0 is not None else float(np.max(np.abs(spec.k)))
    ends = np.asarray(branch(np.array([0.0, kmax])), dtype=float)
    kk = spec.k[None, :] * (1.0 if ends[1] >= ends[0] else -1.0)  # > 0 on the forward half

    def contrast(mask: np.ndarray) -> Optional[float]:
        return float(np.mean(A[mask]) / bg) if np.any(mask) and bg > 0 else None

    quarters = []
    for q in range(4):
        lo, hi = q * kmax / 4, (q + 1) * kmax / 4
        quarters.append(contrast(band & (kk > lo) & (kk <= hi * (1 + 1e-12))))
    power = A**2
    total = float(np.sum(power[pos.repeat(A.shape[1], axis=1)]))
    fwd = band & (kk > 0)
    return {"background": bg, "forward": contrast(fwd), "backward": contrast(band & (kk < 0)),
            "forward_quarters": quarters, "power_share": float(np.sum(power[fwd]) / total) if total > 0 else None}


def branch_offset(spec: disp.Spectrum, branch: Callable[[np.ndarray], np.ndarray], l0: float,
                  window: int = BRANCH_OFFSET_BINS, k_range: Tuple[float, float] = BRANCH_OFFSET_K) -> Dict[str, object]:
    """Where the map's maximum near a branch lies, at k < 0 (the branch's forward half).

    For each column with -k l0/pi in ``k_range``, the frequency of the largest
    amplitude within ``window`` bins of the branch, minus the branch (in bins of
    d_omega). Returns rms and largest |offset| and the number of columns; a branch
    that is in the map has offsets of a bin or less, noise spreads them over the window.
    """
    wb = _branch_on_columns(spec, branch)
    cols = np.nonzero((spec.k < 0) & (-spec.k * l0 / np.pi >= k_range[0]) & (-spec.k * l0 / np.pi <= k_range[1]))[0]
    dw = spec.d_omega
    off = []
    for c in cols:
        rows = np.nonzero(np.abs(spec.omega - wb[c]) <= window * dw)[0]
        if rows.size:
            i = rows[int(np.argmax(spec.amplitude[rows, c]))]
            off.append((spec.omega[i] - wb[c]) / dw)
    off = np.array(off)
    if off.size == 0:
        return {"rms_bins": None, "max_bins": None, "n_k": 0}
    return {"rms_bins": float(np.sqrt(np.mean(off**2))), "max_bins": float(np.max(np.abs(off))), "n_k": int(off.size)}


def gap_mode(v: np.ndarray, dt: float, t_start: float = GAP_MODE_T_START, n_layers: int = GAP_MODE_LAYERS,
             pad: int = GAP_MODE_PAD) -> Dict[str, object]:
    """The oscillation that stays at the source: frequency and decay away from it.

    v : (n_t, n) velocity of the layers 0 .. n-1 (layer 0 the source); the samples
    after t_start (s), Hann-windowed and zero-padded ``pad`` times, give the
    spectrum of layer 1, whose peak is omega (1/s); its amplitude at omega in the
    layers 1 .. n_layers over that of layer 1 is ``profile``, and ``decay`` the
    geometric-mean ratio per layer (log-linear fit). Resolution: the window's bin
    2 pi/T (``bin``), interpolated to bin/pad.
    """
    x = np.asarray(v, dtype=float)
    i0 = int(np.ceil(t_start / dt))
    seg = x[i0:, 1:n_layers + 1]
    nt = seg.shape[0]
    F = np.abs(np.fft.rfft(seg * np.hanning(nt)[:, None], n=pad * nt, axis=0))
    w = 2 * np.pi * np.fft.rfftfreq(pad * nt, dt)
    i = int(np.argmax(F[1:, 0])) + 1
    prof = F[i] / F[i, 0]
    slope = np.polyfit(np.arange(prof.size), np.log(prof), 1)[0]
    return {"omega": float(w[i]), "bin": float(2 * np.pi / (nt * dt)), "profile": [float(p) for p in prof],
            "decay": float(np.exp(slope))}


def chain_map_contrast(ch: Mapping[str, np.ndarray], shear: Callable, rot: Callable, l0: float,
                       d_omega: float) -> Dict[str, object]:
    """:func:`branch_contrast` of the rotational branch in the map of a
    :func:`granwave.chain.simulate_rotational_chain` record (v_x), over the window of d_omega (1/s)."""
    dt = float(ch["t"][1] - ch["t"][0])
    nt = int(round(2 * np.pi / (d_omega * dt)))
    spec = disp.spectrum(ch["vx"][:nt], dt, l0)
    return branch_contrast(spec, rot, others=(shear,), l0=l0)


def shear_sine_deviation(spec: disp.Spectrum, ridge_omega: np.ndarray, branch: Callable[[np.ndarray], np.ndarray],
                         v_long: float, l0: float, k_points: Sequence[float] = SINE_DEVIATION_K,
                         band: Optional[Tuple[float, float]] = None) -> List[Dict[str, object]]:
    """The shear branch against the sine with its long-wave slope, (2 v_long/l0) sin(k l0/2).

    At each k l0/pi of ``k_points`` (the nearest forward column): the lattice branch
    and the measured column ridge over that sine, minus 1 (None where the column is
    outside ``band``, (k_lo, k_hi) in 1/m, the excited band of the sine fit).
    """
    out = []
    for kp in k_points:
        c = int(np.argmin(np.abs(spec.k - kp * np.pi / l0)))
        k = float(spec.k[c])
        sine = 2 * v_long / l0 * np.sin(k * l0 / 2)
        lat = float(branch(np.array([k]))[0])
        inside = band is None or band[0] <= k <= band[1] * (1 + 1e-12)
        r = float(ridge_omega[c]) if inside and np.isfinite(ridge_omega[c]) else None
        out.append({"k_over_zone": k * l0 / np.pi, "lattice_vs_sine": _pct(lat, sine),
                    "ridge_vs_sine": _pct(r, sine), "ridge_vs_lattice": _pct(r, lat)})
    return out


def mode_ux_weight(kn: float, kt: float, m: float, a: float, d: float, k: np.ndarray) -> np.ndarray:
    """|u_x|^2 share (mass-weighted eigenvector) of the rotational (upper) branch of
    {u_x, theta_y} at wavenumbers k (1/m), (n_k,): what a layer's mean velocity sees of it."""
    out = np.empty(np.size(k))
    for i, kz in enumerate(np.atleast_1d(k)):
        D = lattice.dynamical_matrix((0.0, 0.0, float(kz)), kn, kt, m, a, d)[np.ix_([0, 4], [0, 4])]
        _, vec = np.linalg.eigh(D)
        out[i] = float(np.abs(vec[0, 1]) ** 2)
    return out


# --- sliding ------------------------------------------------------------------------------------------

def sliding_census(contacts: np.ndarray, dt_md: float) -> Dict[str, object]:
    """Sliding contacts of contacts.dat rows (TimeStep, sliding, contacts, coordination).

    dt_md : MD time step (s). Returns the largest count, its time (s) and its share of
    the contacts then, the first time a contact slides (None if none does), the range
    of the contact count and of the coordination.
    """
    c = np.atleast_2d(np.asarray(contacts, dtype=float))
    n = c[:, 1]
    i = int(np.argmax(n))
    sliding = np.nonzero(n > 0)[0]
    return {"max": int(n[i]), "t_max": float(c[i, 0] * dt_md), "share_max": float(n[i] / c[i, 2]),
            "t_first": float(c[sliding[0], 0] * dt_md) if sliding.size else None,
            "contacts": [int(c[:, 2].min()), int(c[:, 2].max())],
            "coordination": [float(c[:, 3].min()), float(c[:, 3].max())]}


def signal_difference(t: np.ndarray, s_ref: np.ndarray, s: np.ndarray, peak: float, t_split: float) -> Dict[str, object]:
    """Largest |s - s_ref| (one layer's signals) over the peak ``peak``: over the whole
    record, before and after t_split (s), and the time (s) of the largest one."""
    d = np.abs(np.asarray(s, dtype=float) - np.asarray(s_ref, dtype=float))
    t = np.asarray(t, dtype=float)
    before, after = t < t_split, t >= t_split
    return {"max": float(d.max() / peak), "t_max": float(t[int(np.argmax(d))]),
            "before": float(d[before].max() / peak) if np.any(before) else None,
            "after": float(d[after].max() / peak) if np.any(after) else None}


def precursor_level(t: np.ndarray, s: np.ndarray, t_from: float, t_to: float) -> Optional[float]:
    """Median of s (Pa) over [t_from + 0.1 (t_to - t_from), t_from + 0.4 (t_to - t_from)] (s):
    the early plateau of the wave that runs ahead at the speed of the stuck contacts
    (t_from: its front, t_to: the front at the kt = 0 speed)."""
    t = np.asarray(t, dtype=float)
    lo, hi = t_from + 0.1 * (t_to - t_from), t_from + 0.4 * (t_to - t_from)
    sel = (t >= lo) & (t <= hi)
    return float(np.median(np.asarray(s)[sel])) if np.any(sel) else None


# --- loading and the per-run analysis ----------------------------------------------------------------

def _kt(r: Mapping[str, object]) -> float:
    return _common.run_params(r).kt



def _stress(run: grun.RunData) -> np.ndarray:
    s = grun.wave_stress(run)
    return s - s[0]


def _branches(meta: Mapping[str, object]) -> Tuple[Callable, Callable]:
    p = RunParams.from_meta(meta)
    kn, kt, m, a, d = p.k, p.kt, p.m, p.a, p.d
    return (lambda k: lattice.frictional_s_branches(np.asarray(k), kn, kt, m, a, d=d)[:, 0],
            lambda k: lattice.frictional_s_branches(np.asarray(k), kn, kt, m, a, d=d)[:, 1])


def _rotational_map(run: grun.RunData, res: ana.RunAnalysis) -> Dict[str, object]:
    """The rotational branch in the run's map (S wave, kt > 0)."""
    shear, rot = _branches(run.meta)
    l0 = run.params.l0
    out = branch_contrast(res.spectrum, rot, others=(shear,), l0=l0)
    out["shear"] = branch_contrast(res.spectrum, shear, others=(rot,), l0=l0)
    out["offset"] = branch_offset(res.spectrum, rot, l0)
    out["omega_k0"] = float(rot(np.array([0.0]))[0])
    out["omega_edge"] = float(rot(np.array([np.pi / l0]))[0])
    kk = np.linspace(0, np.pi / l0, 401)
    out["shear_top"] = float(np.max(shear(kk)))
    out["v_group_max"] = float(np.max(np.abs(np.diff(rot(kk)) / np.diff(kk))))
    out["d_omega"] = res.spectrum.d_omega
    p = run.params
    q = (np.arange(4) + 0.5) / 4 * np.pi / l0
    out["ux_weight_quarters"] = [float(x) for x in mode_ux_weight(p.k, p.kt, p.m, p.a, p.d, q)]
    return out


def _analyse_friction_run(run: grun.RunData) -> Tuple[Dict[str, object], ana.RunAnalysis]:
    meta = run.meta
    res = ana.analyse_run(run)
    th = res.theory
    p = run.params
    l0, dt = p.l0, p.dt
    c3 = dispersion_c3(lambda k: gth.acoustic_branch(meta, k), th.v_long, l0)
    s = _stress(run)
    u = grun.wave_signal(run, "displacement")
    out: Dict[str, object] = {"kt": p.kt, "kt_over_k": p.kt / p.k,
                              "v_long": th.v_long, "c3": c3, "c3_over_sine": c3 / (th.v_long * l0**2 / 24)}
    out["speeds"] = analyse_speeds(run.z, s, u, dt, res.t_end, p.amplitude, th.v_long, c3, l0)
    f = 1.0 + out["kt_over_k"]
    kn, kt, m, a, d = p.k, p.kt, p.m, p.a, p.d
    pol = p.polarisation
    # the exact layer chain of this run (pre-load's geometric stiffness, fix wave/source's start)
    t_ch, s_ch = gchain.record_chain(meta, run.t.size)
    shear_top = gap_cut = None
    if run.mode != "P":
        kk = np.linspace(0.0, np.pi / l0, 801)
        br = lattice.frictional_s_branches(kk, kn, kt, m, a, d=d)
        shear_top = float(np.max(br[:, 0]))
        if kt > 0 and float(np.min(br[:, 1])) > shear_top:
            gap_cut = 0.5 * (shear_top + float(np.min(br[:, 1])))
    out["shear_top"], out["gap_cut"] = shear_top, gap_cut
    out["chain_difference"] = {}
    for zl in paper.FIG2_POSITIONS:
        j = grun.layer_at(run, zl)
        peak = float(np.max(s[:, j]))
        out["chain_difference"][f"{zl:g}"] = float(np.max(np.abs(s[:, j] - s_ch[:, j])) / peak) if peak > 0 else None
    # stress scales of this kt: the long-wave rho V^2, the static sigma0_zz, and the source's
    # stress at t = 0+ (layer 1 at rest and not rotated: the 4 contacts' stiffness along the
    # polarisation with the geometric term, times the shift, over d^2)
    axis = {"x": 0, "y": 1, "z": 2}[pol]
    up = lattice.fcc_neighbour_offsets(d)
    up = up[up[:, 2] > 0] / d
    g = gchain.prestress_stiffness(kn, a, d)
    k_src = float(np.sum(kn * up[:, axis] ** 2 + (kt - g) * (1.0 - up[:, axis] ** 2)))
    out["stress_scales"] = {"rho_v2": float(th.rho * th.v_long**2), "source": k_src * p.amplitude / d**2}
    out["pulse"] = {}
    out["chain_pulse"] = {}
    for zl in AMPLITUDE_POSITIONS:
        j = grun.layer_at(run, zl)
        t_head = airy_peak_time(float(run.z[j] - run.z[0]), th.v_long, c3)
        pu = pulse_amplitude_and_coda(s[:, j], dt, float(res.t_end[j]), windows=(CODA_WINDOW / np.sqrt(f),),
                                      t_head=t_head)
        pu["sigma0_zz"] = float(run.fields["szz"][0, j])
        # the shear branch's part: the record low-passed in the gap (kt = 0: no rotational branch, all of it)
        if run.mode != "P":
            xs = s[:, j] if gap_cut is None else low_pass(s[:, j], dt, gap_cut)
            try:
                pu["peak_shear_part"] = speed.crest_nearest(xs, dt, t_head, HEAD_PEAK_MIN_REL_HEIGHT,
                                                              float(res.t_end[j]))[1]
            except ValueError:
                pu["peak_shear_part"] = None
        pu["coda_above_shear_top"] = (None if shear_top is None or pu["t_pulse_end"] is None else
                                      coda_share_above(s[:, j], dt, pu["t_pulse_end"], CODA_WINDOW, shear_top))
        out["pulse"][f"{zl:g}"] = pu
        cp = pulse_amplitude_and_coda(s_ch[:, j], dt, float(res.t_end[j]), windows=(CODA_WINDOW / np.sqrt(f),),
                                      t_head=t_head)
        out["chain_pulse"][f"{zl:g}"] = {"peak": cp["peak"], "t_peak": cp["t_peak"], "coda": cp["coda"]}
    if res.fit is not None:
        out["omega0_fit"] = res.fit.omega0
        out["omega0_fit_paper_spacing"] = res.fit_paper.omega0 if res.fit_paper is not None else None
    out["omega0_lattice"] = th.omega0
    out["sine_branch"] = th.is_sine
    if res.ridge_check is not None:
        rc = res.ridge_check
        out["ridge"] = {"rms_percent": rc.rms_percent, "max_bins": rc.max_bins, "rms_bins": rc.rms_bins,
                        "k_hi_over_zone": float(rc.k[-1]) * l0 / np.pi}
    return out, res


def _contacts(run_dir: str) -> Optional[np.ndarray]:
    path = os.path.join(run_dir, "contacts.dat")
    return np.loadtxt(path, comments="#", ndmin=2) if os.path.isfile(path) else None


def _dt_md(meta: Mapping[str, object]) -> float:
    p = RunParams.from_meta(meta)
    return p.dt / (p.steps_per_sample or 1)


def _ratios_to_frictionless(out: Dict[str, object]) -> None:
    """Each run's Airy, pulse and chain peaks as ratios to the kt = 0 run of its mode."""
    for mode in ("P", "S"):
        ref = next((row for row in out[mode] if row["kt"] == 0.0), None)
        for row in out[mode]:
            row["airy_peak_ratio"] = None if ref is None else airy_peak_ratio(row["v_long"], row["c3"], ref["v_long"],
                                                                               ref["c3"])
            for zl, pu in row["pulse"].items():
                r0 = None if ref is None else ref["pulse"][zl]["peak"]
                pu["peak_ratio"] = None if r0 is None or pu["peak"] is None else pu["peak"] / r0
                # the same ratio with the peak over each stress scale of its kt
                for key, scale in (("rho_v2", row["stress_scales"]["rho_v2"]), ("source", row["stress_scales"]["source"]),
                                   ("sigma0", pu["sigma0_zz"])):
                    ref_scale = None if ref is None else (ref["stress_scales"][key] if key != "sigma0"
                                                          else ref["pulse"][zl]["sigma0_zz"])
                    pu[f"peak_over_{key}_ratio"] = (None if pu["peak_ratio"] is None or not ref_scale or not scale
                                                    else pu["peak_ratio"] * ref_scale / scale)
                sp0 = None if ref is None else ref["pulse"][zl].get("peak_shear_part")
                pu["shear_part_ratio"] = (None if not sp0 or pu.get("peak_shear_part") is None
                                          else pu["peak_shear_part"] / sp0)
                c0 = None if ref is None else ref["chain_pulse"][zl]["peak"]
                cp = row["chain_pulse"][zl]["peak"]
                pu["chain_peak_ratio"] = None if c0 is None or cp is None else cp / c0


def _lattice_theory(out: Dict[str, object], kn: float, m: float, a: float, d: float, l0: float) -> None:
    """The lattice's long-wave speeds against kt/k (curves, and at each run's kt), and for
    figure 7's step run the gap mode and map contrast of its exact {u_x, theta_y} chain."""
    grid = np.linspace(0.0, max(out["kt_over_k"] + [paper.FIG7_KT_OVER_K]), 41)
    th = long_wave_speeds(grid * kn, kn, m, a, d)
    out["theory_curves"] = {"kt_over_k": [float(x) for x in grid], **{k: [float(x) for x in v] for k, v in th.items()}}
    at = long_wave_speeds([row["kt"] for row in out["P"]], kn, m, a, d)
    for i, row in enumerate(out["P"]):
        row["lattice"], row["eq10"] = float(at["P_lattice"][i]), float(at["P_eq10"][i])
    at = long_wave_speeds([row["kt"] for row in out["S"]], kn, m, a, d)
    for i, row in enumerate(out["S"]):
        row["lattice"], row["eq10"], row["frozen"] = (float(at["S_lattice"][i]), float(at["S_eq10"][i]),
                                                      float(at["S_frozen"][i]))
    if "gap_mode" in out:
        kt = paper.FIG7_KT_OVER_K * kn
        ch = gchain.simulate_rotational_chain(200, kn, kt, m, a, d, 1e-6 / 3, 3600, 3, paper.SOURCE_SHIFT_OVER_DIAMETER * 2 * a)
        out["gap_mode"]["chain"] = gap_mode(ch["vx"], 1e-6)
        shear, rot = (lambda k: lattice.frictional_s_branches(np.asarray(k), kn, kt, m, a, d=d)[:, 0],
                      lambda k: lattice.frictional_s_branches(np.asarray(k), kn, kt, m, a, d=d)[:, 1])
        kk = np.linspace(0, np.pi / l0, 401)
        out["gap_mode"]["gap"] = [float(np.max(shear(kk))), float(np.min(rot(kk)))]
        if out.get("fig7_step"):
            out["fig7_step"]["chain"] = chain_map_contrast(ch, shear, rot, l0, out["fig7_step"]["map"]["d_omega"])


def _analyse_ricker(r: Mapping[str, object]) -> Dict[str, object]:
    """Figure 7's Ricker run: its rotational map, gap mode, the exact chain with and without
    the source's prescribed velocity, and the map without the source layer."""
    run = grun.load_run(r["dir"])
    res = ana.analyse_run(run)
    mp = _rotational_map(run, res)
    mp["f0"] = float(_common.recorded(r, "wave_param", float("nan")))
    mp["kt_over_k"] = run.params.kt / run.params.k
    out = {"run": r["name"], "map": mp, "gap_mode": gap_mode(run.fields["vx"], run.params.dt)}
    meta = run.meta
    p = run.params
    kn_, kt_, m_, a_, l0_ = p.k, p.kt, p.m, p.a, p.l0
    shear, rot = _branches(meta)
    chains = {}
    for key, with_source in (("chain", True), ("chain_no_source", False)):
        ch = gchain.simulate_rotational_chain(p.n_layers, kn_, kt_, m_, a_, p.d, p.dt / p.steps_per_sample,
                                              (run.t.size - 1) * p.steps_per_sample, p.steps_per_sample,
                                              p.amplitude, waveform=p.waveform, param=mp["f0"],
                                              geometric=gchain.prestress_stiffness(kn_, a_, p.d),
                                              record_source_velocity=with_source)
        out[key] = chain_map_contrast(ch, shear, rot, l0_, mp["d_omega"])
        chains[key] = ch
    # the record's layer 0 is the source with its prescribed velocity: one column of the
    # spatial FFT, spread evenly over all k; the map without it
    vx = np.array(run.fields["vx"], dtype=float)
    nt = res.spectrum.amplitude.shape[0]
    out["source_velocity"] = {
        "max": float(np.max(np.abs(vx[:, 0]))), "max_free": float(np.max(np.abs(vx[:, 1:]))),
        "vs_prescribed": float(np.max(np.abs(vx[:, 0] - gchain.source_velocity(run.t, p.waveform, p.amplitude,
                                                                         mp["f0"])))
                               / np.max(np.abs(vx[:, 0]))),
        "chain_difference": float(np.max(np.abs(vx[:, 1:] - chains["chain"]["vx"][:vx.shape[0], 1:]))
                                  / np.max(np.abs(vx[:, 1:])))}
    vx[:, 0] = 0.0
    out["map_no_source"] = branch_contrast(disp.spectrum(vx[:nt], float(run.t[1] - run.t[0]), l0_),
                                           rot, others=(shear,), l0=l0_)
    return out


def analyse(runs: Mapping[str, List[dict]]) -> Dict[str, object]:
    out: Dict[str, object] = {"kt_over_k": [], "P": [], "S": [], "sliding_friction_study": []}
    kn = m = a = d = l0 = None
    p_ref: Optional[np.ndarray] = None
    p_scaling: List[Dict[str, object]] = []
    s_maps: List[Dict[str, object]] = []
    for r in sorted(runs.get("friction", []), key=_kt):
        run = grun.load_run(r["dir"])
        meta = run.meta
        p = run.params
        kn, m, a, l0, d = p.k, p.m, p.a, p.l0, p.d
        row, res = _analyse_friction_run(run)
        row["run"] = r["name"]
        c = _contacts(r["dir"])
        if c is not None:
            cen = sliding_census(c, _dt_md(meta))
            out["sliding_friction_study"].append({"run": r["name"], "max": cen["max"], "contacts": cen["contacts"]})
        if run.mode == "P":
            layers = [grun.layer_at(run, zl) for zl in paper.FIG2_POSITIONS]
            s = _stress(run)
            if row["kt"] == 0.0:
                p_ref = s[:, layers].copy()
                out["frictionless_P_fit"] = {"omega0": row.get("omega0_fit"),
                                             "omega0_paper_spacing": row.get("omega0_fit_paper_spacing"),
                                             "omega0_lattice": row["omega0_lattice"]}
            elif p_ref is not None:
                f = 1.0 + row["kt_over_k"]
                chk = [scaling_check(run.t, p_ref[:, n], s[:, j], f) for n, j in enumerate(layers)]
                p_scaling.append({"kt_over_k": row["kt_over_k"], "factor": f,
                                  "peak_ratio": {f"{zl:g}": c_["peak_ratio"] for zl, c_ in zip(paper.FIG2_POSITIONS, chk)},
                                  "shape_max": {f"{zl:g}": c_["shape_max"] for zl, c_ in zip(paper.FIG2_POSITIONS, chk)}})
            out["P"].append(row)
        else:
            if row["kt"] > 0:
                mp = _rotational_map(run, res)
                mp["kt_over_k"] = row["kt_over_k"]
                s_maps.append(mp)
                shear, _ = _branches(meta)
                band = (float(res.fit.k.min()), float(res.fit.k.max())) if res.fit is not None else None
                row["sine_deviation"] = shear_sine_deviation(res.spectrum, res.ridge, shear, res.theory.v_long, l0,
                                                             band=band)
                if row["kt_over_k"] == paper.FIG7_KT_OVER_K:
                    out["gap_mode"] = {"step": gap_mode(run.fields["vx"], run.params.dt)}
                    out["fig7_step"] = {"run": r["name"], "map": mp}
            out["S"].append(row)
        del run, res
    out["kt_over_k"] = sorted({row["kt_over_k"] for row in out["P"] + out["S"]})
    _ratios_to_frictionless(out)
    if p_scaling and kn is not None:
        last = p_scaling[-1]
        last["chain"] = chain_scaling_check(kn, last["factor"] - 1.0, m, a, paper.FIG2_POSITIONS, d=d)
        last["chain_faithful"] = chain_scaling_check(kn, last["factor"] - 1.0, m, a, paper.FIG2_POSITIONS,
                                                     faithful=True, d=d)
    out["p_scaling"] = p_scaling
    if kn is not None:
        out["prestress_over_k"] = gchain.prestress_stiffness(kn, a, d) / kn
    out["rotational_by_kt"] = s_maps
    if kn is not None:
        _lattice_theory(out, kn, m, a, d, l0)
    ricker = runs.get("rotational", [])
    if ricker:
        out["fig7_ricker"] = _analyse_ricker(ricker[0])
    out["sliding"] = _analyse_sliding(runs.get("sliding", []))
    return out


def _mu_pair(r: Mapping[str, object]) -> Tuple[float, float]:
    """(mus, mud) of the run's record. A record written before mud was recorded
    gets the sweep's requested mud, else mus (examples/common/fcc_packing.lmp's default)."""
    p = _common.run_params(r)
    mus = paper.FRICTION_MU if p.mus is None else p.mus
    return mus, float(_common.recorded(r, "mud", mus))


def _analyse_sliding(rs: Sequence[Mapping[str, object]]) -> Dict[str, object]:
    """Census of every sliding run and the differences of the signals at z/l0 = 80."""
    out: Dict[str, object] = {"runs": [], "pairs": [], "position": SLIDING_SIGNAL_POSITION}
    signals: Dict[Tuple[str, float, float], np.ndarray] = {}
    times: Dict[str, np.ndarray] = {}
    speeds: Dict[str, Tuple[float, float]] = {}
    for r in rs:
        run = grun.load_run(r["dir"])
        mus, mud = _mu_pair(r)
        pol = run.params.polarisation
        j = grun.layer_at(run, SLIDING_SIGNAL_POSITION)
        s = _stress(run)[:, j]
        signals[(pol, mus, mud)] = s
        times[pol] = run.t
        if pol not in speeds:
            p = run.params
            th = long_wave_speeds([p.kt, 0.0], p.k, p.m, p.a, p.d)
            key = "P" if run.mode == "P" else "S"
            z = float(run.z[j] - run.z[0])
            speeds[pol] = (z / float(th[f"{key}_lattice"][0]), z / float(th[f"{key}_lattice"][1]))
        row = {"run": r["name"], "pol": pol, "mus": mus, "mud": mud}
        c = _contacts(r["dir"])
        row.update(sliding_census(c, _dt_md(run.meta)) if c is not None else {"max": None})
        out["runs"].append(row)
        del run
    # references: mus = mud = mu (0.5) for the runs that do not slide, and the smallest
    # mus = mud for those that do; each other run against the reference of its group,
    # and the sliding reference against the non-sliding one
    keys = {(mus, mud) for _, mus, mud in signals}
    high = (paper.FRICTION_MU, paper.FRICTION_MU)
    low_equal = sorted(k for k in keys if k[0] == k[1] and k[0] < paper.FRICTION_MU)
    pairs = [(high, k) for k in sorted(keys) if k[0] >= paper.FRICTION_MU and k != high]
    if low_equal:
        low = low_equal[0]
        pairs.append((high, low))
        pairs += [(low, k) for k in sorted(keys) if k[0] < paper.FRICTION_MU and k != low]
    for pol in sorted(times):
        t = times[pol]
        t_stuck, t_free = speeds[pol]
        for ref, other in pairs:
            a_, b_ = signals.get((pol, *ref)), signals.get((pol, *other))
            if a_ is None or b_ is None:
                continue
            peak = float(speed.first_peaks(a_[:, None], float(t[1] - t[0])).amplitude[0])
            row = {"pol": pol, "ref": list(ref), "other": list(other), "peak_ref": peak,
                   "t_stuck_front": t_stuck, "t_free_front": t_free}
            row.update(signal_difference(t, a_, b_, peak, t_free))
            out["pairs"].append(row)
        for (p, mus, mud), s in signals.items():
            if p == pol and mus < paper.FRICTION_MU:
                lvl = precursor_level(t, s, t_stuck, t_free)
                out.setdefault("precursor", []).append({"pol": pol, "mus": mus, "mud": mud, "level": lvl,
                                                       "t_stuck_front": t_stuck, "t_free_front": t_free})
    return out


# --- figures -----------------------------------------------------------------------------------------


_MODE_COLOURS = {"P": "tab:blue", "S": "tab:red"}


def _col(rows: Sequence[Mapping[str, object]], *keys) -> np.ndarray:
    out = []
    for row in rows:
        x = row
        for k in keys:
            x = None if x is None else x[k]
        out.append(np.nan if x is None else float(x))
    return np.array(out)


def plot_speeds(result: Mapping[str, object], ax=None):
    """Figure 6: V1 and the front speed of the P and S waves against kt/k, with the lattice
    with rotations (solid) and eq. 10 with its kt term (dashed). Returns the Axes."""
    ax = gfig.axes(ax, (7, 5))
    tc = result["theory_curves"]
    g = np.asarray(tc["kt_over_k"])
    for mode in ("P", "S"):
        c = _MODE_COLOURS[mode]
        ax.plot(g, tc[f"{mode}_lattice"], "-", color=c, lw=1.4, label=f"{mode}: exact lattice with rotations")
        ax.plot(g, tc[f"{mode}_eq10"], "--", color=c, lw=1.2,
                label=f"{mode}: eq. 10 with its kt term" + (" (= lattice for P)" if mode == "P" else ""))
        rows = result[mode]
        x = _col(rows, "kt_over_k")
        ax.plot(x, _col(rows, "speeds", "V1"), "o", color=c, ms=6, mfc="none", label=f"{mode}: V1, fit of the first peaks")
        ax.plot(x, _col(rows, "speeds", "front"), "s", color=c, ms=3.5, label=f"{mode}: front speed (Airy-head fit)")
    ax.set_xlabel("kt / k")
    ax.set_ylabel("V (m/s)")
    ax.set_title("Figure 6: wave speeds along z against kt/k (mu = 0.5)")
    ax.legend(fontsize=7.5, loc="upper left")
    return ax


def plot_speed_errors(result: Mapping[str, object], ax=None):
    """The measured speeds over the lattice long-wave speed minus 1 (%), with the
    V1 the Airy peak predicts (lines). Returns the Axes."""
    ax = gfig.axes(ax, (6, 5))
    for mode in ("P", "S"):
        c = _MODE_COLOURS[mode]
        rows = result[mode]
        x = _col(rows, "kt_over_k")
        lat = _col(rows, "lattice")
        ax.plot(x, 100 * (_col(rows, "speeds", "V1") / lat - 1), "o", color=c, mfc="none", ms=6, label=f"{mode}: V1")
        ax.plot(x, 100 * (_col(rows, "speeds", "V1_airy") / lat - 1), ":", color=c, lw=1.2,
                label=f"{mode}: V1 of the Airy peak (theory)")
        ax.plot(x, 100 * (_col(rows, "speeds", "front") / lat - 1), "s-", color=c, ms=3.5, lw=0.8,
                label=f"{mode}: front speed")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("kt / k")
    ax.set_ylabel("measured / lattice long-wave speed - 1 (%)")
    ax.set_title("Figure 6, measured vs the lattice with rotations")
    ax.legend(fontsize=7.5)
    return ax


def plot_map(spec: disp.Spectrum, meta: Mapping[str, object], p_omega0: Optional[float], title: str, ax=None,
             gap_omega: Optional[float] = None):
    """Figure 7: |F(k, omega)| of the S wave with the lattice's shear and rotational
    branches (+-k, dashed so that the measured ridge under them stays visible), the
    frictionless P-wave sine fit omega0 sin(|k| l0/2) and, if given, the frequency of the
    source layer's gap mode (1/s). Returns the Axes."""
    ax = gfig.axes(ax, (6.4, 5))
    l0 = RunParams.from_meta(meta).l0
    shear, rot = _branches(meta)
    kk = np.linspace(-np.pi / l0, np.pi / l0, 401)
    curves = [(shear(np.abs(kk)), "lattice shear branch", "tab:blue"),
              (rot(np.abs(kk)), "lattice rotational branch", "tab:orange")]
    if p_omega0 is not None:
        curves.append((p_omega0 * np.abs(np.sin(kk * l0 / 2)),
                       f"frictionless P sine fit, omega0 = {p_omega0:.6g} 1/s", "tab:green"))
    top = 1.12 * max(float(np.max(c[0])) for c in curves)
    spec.plot(ax=ax, omega_range=(0.0, min(top, float(spec.omega[-1]))))
    for w, label, colour in curves:
        ax.plot(kk, w, "--", lw=0.9, color=colour, label=label)
    if gap_omega is not None:
        ax.annotate(f"gap mode of the held source layer, {gap_omega:.4g} 1/s", (0.0, gap_omega),
                    xytext=(0, 4), textcoords="offset points", ha="center", fontsize=7, color="tab:purple")
    ax.set_xlim(-np.pi / l0, np.pi / l0)
    ax.set_xlabel("k (1/m)  (k < 0: forward half of the rotational branch)")
    ax.set_ylabel("omega (1/s)")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper right", fontsize=7)
    return ax


def plot_sliding_counts(series: Sequence[Tuple[str, np.ndarray, np.ndarray]], ax=None):
    """Sliding contacts against t (ms), one (label, t (s), count) per run. Returns the Axes."""
    ax = gfig.axes(ax, (6.4, 4.4))
    for label, t, n in series:
        ax.plot(t * 1e3, n, lw=0.8, label=label)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("sliding contacts")
    ax.legend(fontsize=7.5)
    return ax


def plot_sliding_signals(series: Sequence[Tuple[str, np.ndarray, np.ndarray]], marks: Sequence[Tuple[float, str]] = (),
                         ax=None, ylabel: str = "stress - stress(t=0) (Pa)"):
    """Signals (label, t (s), s (Pa)) of one layer, with vertical marks (t (s), label). Returns the Axes."""
    ax = gfig.axes(ax, (6.4, 4.4))
    for label, t, s in series:
        ax.plot(t * 1e3, s, lw=0.8, label=label)
    for t, label in marks:
        ax.axvline(t * 1e3, color="k", ls=":", lw=0.8)
        ax.annotate(label, (t * 1e3, 1.0), xycoords=("data", "axes fraction"), fontsize=7, rotation=90,
                    ha="right", va="top")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7)
    return ax


def plot_amplitude(result: Mapping[str, object], ax=None):
    """First-peak stress (kPa, the crest at the Airy maximum, :func:`speed.crest_nearest`) at z/l0 = 10 and
    80 against kt/k for P and S, with the exact layer chain's (x) and the Airy scaling
    v^(7/3) c3^(-1/3) from kt = 0 (dashed; 1 + kt/k for P). Returns the Axes."""
    ax = gfig.axes(ax, (6.4, 4.6))
    for mode in ("P", "S"):
        c = _MODE_COLOURS[mode]
        rows = result[mode]
        x = _col(rows, "kt_over_k")
        for zl, mk in zip((f"{z:g}" for z in AMPLITUDE_POSITIONS), ("o", "^")):
            a = _col(rows, "pulse", zl, "peak") / 1e3
            ax.plot(x, a, mk + "-", color=c, ms=5, lw=1.0, label=f"{mode}, z = {zl} l0")
            ax.plot(x, _col(rows, "chain_pulse", zl, "peak") / 1e3, "x", color="k", ms=5, lw=0)
            if np.isfinite(a[0]):
                ax.plot(x, a[0] * _col(rows, "airy_peak_ratio"), "--", color=c, lw=0.8)
    ax.plot([], [], "x", color="k", label="exact layer chain")
    ax.plot([], [], "--", color="0.4", lw=0.8, label="Airy-pulse scaling from kt = 0")
    ax.set_xlabel("kt / k")
    ax.set_ylabel("first peak (crest at the Airy maximum) of the stress (kPa)")
    ax.set_title("Section 3.5: first-peak amplitude against kt")
    ax.legend(fontsize=7.5)
    return ax


def plot_coda(result: Mapping[str, object], ax=None):
    """Coda RMS over the first peak at z/l0 = 10 and 80 against kt/k, in the fixed window
    (solid) and in the window scaled by 1/sqrt(1 + kt/k) (dotted). Returns the Axes."""
    ax = gfig.axes(ax, (6.4, 4.6))
    for mode in ("P", "S"):
        c = _MODE_COLOURS[mode]
        rows = result[mode]
        x = _col(rows, "kt_over_k")
        for zl, mk in zip((f"{z:g}" for z in AMPLITUDE_POSITIONS), ("o", "^")):
            ax.plot(x, _col(rows, "pulse", zl, "coda"), mk + "-", color=c, ms=5, lw=1.0, label=f"{mode}, z = {zl} l0")
            scaled = [np.nan if row["pulse"][zl]["coda_windows"][0] is None else row["pulse"][zl]["coda_windows"][0]
                      for row in rows]
            ax.plot(x, scaled, mk + ":", color=c, ms=3, lw=1.0, mfc="none")
    ax.plot([], [], ":", color="0.4", label=f"window {1e3 * CODA_WINDOW:g} ms / sqrt(1 + kt/k)")
    ax.set_xlabel("kt / k")
    ax.set_ylabel(f"coda RMS ({1e3 * CODA_WINDOW:g} ms after the first pulse) / first peak")
    ax.set_title("Section 3.5: the coda against kt")
    ax.legend(fontsize=7.5)
    return ax


def _save(fig, out_dir: str, name: str) -> str:
    from .. import figures

    figures.save(fig, os.path.join(out_dir, name))
    return name


def plot(result: Mapping[str, object], runs: Mapping[str, List[dict]], out_dir: str) -> List[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = []
    if result.get("P") or result.get("S"):
        fig, axs = plt.subplots(1, 2, figsize=(13, 5))
        plot_speeds(result, axs[0])
        plot_speed_errors(result, axs[1])
        names.append(_save(fig, out_dir, "friction_fig6_speeds.png"))

    maps = []
    p_fit = (result.get("frictionless_P_fit") or {}).get("omega0")
    step = result.get("fig7_step")
    if step:
        d = next(r["dir"] for r in runs.get("friction", []) if r["name"] == step["run"])
        gm = (result.get("gap_mode") or {}).get("step", {}).get("omega")
        maps.append((d, "Figure 7: S wave, kt/k = 2, step source", gm))
    if result.get("fig7_ricker"):
        ri = result["fig7_ricker"]
        r = next(r for r in runs.get("rotational", []) if r["name"] == ri["run"])
        maps.append((r["dir"], f"S wave, kt/k = 2, Ricker source f0 = {ri['map']['f0'] / 1e3:g} kHz "
                               "(our addition)", ri["gap_mode"]["omega"]))
    if maps:
        fig, axs = plt.subplots(1, len(maps), figsize=(6.6 * len(maps), 5.2), squeeze=False)
        for ax, (d, title, gm) in zip(axs[0], maps):
            run = grun.load_run(d)
            res = ana.analyse_run(run)
            plot_map(res.spectrum, run.meta, p_fit, title, ax, gap_omega=gm)
            del run, res
        names.append(_save(fig, out_dir, "friction_fig7_map.png"))

    sl = runs.get("sliding", [])
    if sl:
        fig, axs = plt.subplots(3, 2, figsize=(13, 12))
        info = result["sliding"]
        for col, pol in enumerate(("z", "x")):
            counts, signals = [], []
            marks: List[Tuple[float, str]] = []
            for r in sl:
                if _common.run_params(r).polarisation != pol:
                    continue
                mus, mud = _mu_pair(r)
                label = f"mus = {mus:g}, mud = {mud:g}"
                c = _contacts(r["dir"])
                run = grun.load_run(r["dir"])
                if c is not None and c[:, 1].max() > 0:
                    counts.append((label, c[:, 0] * _dt_md(run.meta), c[:, 1]))
                signals.append((label, mus, run.t, _stress(run)[:, grun.layer_at(run, info["position"])]))
                del run
            pair = next((p for p in info["pairs"] if p["pol"] == pol), None)
            if pair is not None:
                marks = [(pair["t_stuck_front"], "front at the stuck speed"),
                         (pair["t_free_front"], "front at the kt = 0 speed")]
            mode = "P" if pol == "z" else "S"
            comp = "zz" if pol == "z" else "xz"
            plot_sliding_counts(counts, axs[0, col])
            axs[0, col].set_title(f"{mode} wave, kt = 2 k: sliding contacts per output step")
            plot_sliding_signals([(lab, t, x) for lab, _, t, x in signals], marks, axs[1, col],
                                 ylabel=f"sigma_{comp} - sigma_{comp}(t=0) (Pa)")
            axs[1, col].set_title(f"{mode} wave at z = {info['position']:g} l0 (the two mus = 0.5 runs coincide)")
            plot_sliding_signals([(lab, t, x) for lab, mus, t, x in signals if mus < paper.FRICTION_MU], marks,
                                 axs[2, col], ylabel=f"sigma_{comp} - sigma_{comp}(t=0) (Pa)")
            axs[2, col].set_title(f"{mode} wave at z = {info['position']:g} l0, the runs that slide")
        fig.suptitle("Section 3.5 (data not shown in the paper): sliding contacts and the two friction coefficients")
        fig.tight_layout()
        names.append(_save(fig, out_dir, "friction_sliding.png"))

    if result.get("P") or result.get("S"):
        fig, axs = plt.subplots(1, 2, figsize=(13, 4.8))
        plot_amplitude(result, axs[0])
        plot_coda(result, axs[1])
        names.append(_save(fig, out_dir, "friction_amplitude_coda.png"))
    return names


# --- doc/reproduction.md ------------------------------------------------------------------------------

def _p(x: Optional[float], digits: int = 2) -> str:
    return "n/a" if x is None else f"{x:+.{digits}f} %"


def _g(x: Optional[float], fmt: str = ".5g") -> str:
    return "n/a" if x is None else format(x, fmt)


#: The rotational branch counts as visible in a map when its forward contrast is at least
#: this and its local maximum lies within a bin of the lattice branch (branch_offset): white
#: noise gives 1.06 and offsets spread over the +-BRANCH_OFFSET_BINS window (rms ~2.3 bins).
VISIBLE_CONTRAST = 5.0


# --- verdicts (doc/reproduction.md) ---------------------------------------------------------------

Verdict = _common.Verdict

#: "The same agreement as in section 3.4" for the P-wave sine fits with friction: the paper's own
#: fit against its theory there, V_omega/Vpz - 1 = 0.041 % (studies.waves).
SECTION_34_AGREEMENT_PERCENT = waves.PAPER_FIT_VS_THEORY_PERCENT["P"]
PRELOAD_BASIS = "the pre-load's largest shift of a frictionless long-wave speed"


def preload_speed_percent(prestress_over_k: float) -> float:
    """The largest shift of a frictionless long-wave speed by the pre-load, the threshold of
    "the front matches the lattice (or eq. 10)": the S plane spring kn - 3 f/l per particle
    (studies.waves.plane_springs) lowers the speed by 1 - sqrt(1 - 3 f/(l kn)); with kt the
    relative shift is smaller. Percent."""
    return 100.0 * (1.0 - np.sqrt(1.0 - 3.0 * prestress_over_k))


def verdict_identical(max_differences: Sequence[float], max_sliding: Optional[float]) -> Verdict:
    """mus != mud at mus = 0.5: the runs are identical when no contact slides and the signals
    differ by exactly nothing (the threshold: zero, the same arithmetic gives the same bits)."""
    if max_sliding == 0 and all(d == 0 for d in max_differences):
        return Verdict(True, "no contact slides, so mud never acts: the runs are identical to the last bit "
                             "(threshold: zero difference)")
    return Verdict(False, f"the runs differ (largest {max(max_differences):.3g} of the first peak, threshold: zero; "
                          f"sliding contacts at most {max_sliding})")


def verdict_matches(diffs_percent: Sequence[Optional[float]], threshold_percent: float, what: str,
                    basis: str = "") -> Verdict:
    """Largest |difference| (percent) of a set of speeds against ``what``, at a threshold."""
    d = [x for x in diffs_percent if x is not None]
    if not d:
        return Verdict(False, f"{what}: not measured")
    v = _common.agreement(max(d, key=abs), threshold_percent, basis=basis)
    return Verdict(v.holds, f"{what}: the largest {v.text}")


def _within_twice_the_residual(dev: float, residual: float, holds: str, fails: str) -> Verdict:
    """dev against twice the records' largest residual from their exact chains: the
    error that a quantity built from two such records can carry."""
    thr = 2 * residual
    basis = "twice the records' largest residual from their chains"
    if dev <= thr:
        return Verdict(True, holds.format(dev=dev, thr=thr, basis=basis))
    return Verdict(False, fails.format(dev=dev, thr=thr, basis=basis))


def verdict_ratio_to_chain(ratios: Sequence[Tuple[float, float]], residual: float) -> Verdict:
    """First-peak ratios (LAMMPS, exact chain): equal when within twice the largest record-vs-chain
    residual (relative to the first peak), the error a ratio of two such peaks can carry."""
    dev = max(abs(c / r - 1) for r, c in ratios)
    return _within_twice_the_residual(
        100 * dev, 100 * residual,
        "all ratios of both waves within {dev:.2g} % of LAMMPS (threshold {thr:.2g} %, {basis}): "
        "the rise is the linear lattice's",
        "the ratios differ from LAMMPS by up to {dev:.2g} %, beyond {thr:.2g} % ({basis})")


def verdict_coda_to_chain(pairs: Sequence[Tuple[float, float]], residual: float) -> Verdict:
    """Coda ratios (LAMMPS, exact chain), both over their first peak: the lattice's when they differ
    by at most twice the records' largest residual from their chains over the first peak (it bounds
    the signal's difference, and the peak's)."""
    dev = max(abs(a - b) for a, b in pairs)
    return _within_twice_the_residual(
        dev, residual,
        "every kt within {dev:.2g} of the peak (threshold {thr:.2g}, {basis}): the lattice's too",
        "up to {dev:.2g} of the peak apart, beyond {thr:.2g} ({basis})")


def verdict_same_coda(c0: Optional[float], c1: Optional[float], shape: Optional[float]) -> Verdict:
    """The P coda at kt against kt = 0 in the rescaled window: the same when it differs by less
    than the rescaled wave's own largest shape difference at that z (relative to the peak)."""
    if c0 is None or c1 is None or shape is None:
        return Verdict(False, "not measured")
    d = abs(c1 - c0)
    if d <= shape:
        return Verdict(True, f"the P coda is the same in the time of the wave ({c0:.3f} -> {c1:.3f} in the scaled window, "
                             f"within the rescaled wave's shape difference {shape:.2g} of the peak, the threshold): the "
                             "fixed window covers more of its decay")
    return Verdict(False, f"the P coda changes in the time of the wave too ({c0:.3f} -> {c1:.3f} in the scaled window, "
                          f"beyond the rescaled wave's shape difference {shape:.2g} of the peak, the threshold)")


def verdict_precursor(levels: Mapping[Tuple[float, float], float]) -> Verdict:
    """Which coefficient sets the precursor's height: the change from (0.001, 0.001) when mus
    doubles (0.002, 0.001) against the change when mud halves (0.001, 0.0005); a plain
    comparison of the two measured changes (threshold: the larger of the two)."""
    ref = levels.get((0.001, 0.001))
    a, b = levels.get((0.002, 0.001)), levels.get((0.001, 0.0005))
    if not ref or a is None or b is None:
        return Verdict(False, "not measured")
    da, db = a / ref - 1, b / ref - 1
    holds = abs(da) > abs(db)
    return Verdict(holds, f"doubling mus moves its height by {100 * da:+.0f} %, halving mud by {100 * db:+.0f} %: "
                          + ("mus sets its height, mud moves it less" if holds else "mud moves it as much as mus or more"))


def _visible(m: Mapping[str, object]) -> bool:
    off = m["offset"]["rms_bins"]
    return m["forward"] is not None and m["forward"] >= VISIBLE_CONTRAST and off is not None and off <= 1.0


def _trend(a: Mapping[str, object], b: Mapping[str, object]) -> str:
    """'rises'/'falls' of the coda from pulse a to pulse b, in the fixed and the scaled window."""
    words = []
    for x, y, name in ((a["coda"], b["coda"], "fixed"), (a["coda_windows"][0], b["coda_windows"][0], "scaled")):
        if x is not None and y is not None:
            words.append(f"{'rises' if y > x else 'falls'} ({name} window)")
    return " and ".join(words) or "n/a"


def _shape_at(result: Mapping[str, object], kt_over_k: float, zl: str) -> Optional[float]:
    """The P-scaling table's largest shape difference (over the peak) at kt_over_k and z/l0 = zl."""
    c = next((c for c in result.get("p_scaling", []) if c["kt_over_k"] == kt_over_k), None)
    if c is None:
        return None
    return c["shape_max"].get(zl, c["shape_max"].get(f"{float(zl):g}"))


def _shape_growth_text(ps: Sequence[Mapping[str, object]]) -> str:
    """Whether the rescaled P wave's shape difference grows with z (at every kt) and with kt (at every z)."""
    by_z = all(all(np.diff(list(c["shape_max"].values())) > 0) for c in ps)
    zs = list(ps[0]["shape_max"]) if ps else []
    by_kt = all(all(np.diff([c["shape_max"][z] for c in ps]) > 0) for z in zs)
    return ("the shape difference grows with the distance travelled " + ("" if by_z else "not everywhere ")
            + "and with kt" + ("" if by_kt else " not everywhere") + ".")


def _rows_at(rows: Sequence[Mapping[str, object]], kt_over_k: float) -> Optional[Mapping[str, object]]:
    return next((r for r in rows if r["kt_over_k"] == kt_over_k), None)


def _range(vals: Sequence[Optional[float]], fmt: str = "+.2f") -> str:
    v = [x for x in vals if x is not None]
    return "n/a" if not v else f"{format(min(v), fmt)} .. {format(max(v), fmt)}"


def _rot_vg(result: Mapping[str, object], kt_over_k: float) -> Optional[float]:
    """The rotational branch's largest group velocity (m/s) at kt_over_k, from the maps."""
    return next((m["v_group_max"] for m in result.get("rotational_by_kt", []) if m["kt_over_k"] == kt_over_k), None)


def _first_split(S: Sequence[Mapping[str, object]], zl: str, tol: float = 0.01) -> Optional[float]:
    """The first kt/k at which the S first peak and its shear-branch part differ by more than tol."""
    for r in S:
        pu = r["pulse"][zl]
        if pu.get("shear_part_ratio") and pu.get("peak_ratio") and abs(pu["peak_ratio"] / pu["shear_part_ratio"] - 1) > tol:
            return r["kt_over_k"]
    return None


def _chain_residual_verdict(result: Mapping[str, object], vals_all: Sequence[float]) -> str:
    """The records' largest residual from their chains against the smallest difference the section
    explains by them (the P-scaling table's shape differences)."""
    shapes = [v for c in result.get("p_scaling", []) for v in c["shape_max"].values() if v is not None]
    if not vals_all or not shapes:
        return "The residual is not compared with the differences this section explains."
    top, low = max(vals_all), min(shapes)
    if top < low:
        return (f"The largest residual, {top:.1e} of the first peak, is below the smallest difference this section "
                f"explains with the chains ({low:.2g}, the P-scaling table; the threshold): the LAMMPS columns are "
                "these linear chains to that resolution (the residual itself is not analysed further).")
    return (f"The largest residual, {top:.1e} of the first peak, is not below the smallest difference this section "
            f"explains with the chains ({low:.2g}, the P-scaling table; the threshold): there the chains do not "
            "explain the records.")


def _chain_record_text(result: Mapping[str, object]) -> str:
    """How close every friction record is to its exact layer chain (record_chain)."""
    parts = []
    for mode in ("P", "S"):
        vals = [v for r in result.get(mode, []) for v in r.get("chain_difference", {}).values() if v is not None]
        if vals:
            parts.append(f"{mode} {min(vals):.1e} .. {max(vals):.1e}")
    if not parts:
        return ""
    return ("Every record of the study against its exact chain (P: the u_z chain with springs 2 (k + kt - f/l); S: the "
            "{u_x, theta_y} chain of the lattice with the geometric term on u_x, -3 f/l per gap; both with fix "
            "wave/source's start and LAMMPS' virial): largest |sigma - sigma_chain| over the first peak at z/l0 = "
            + ", ".join(f"{z:g}" for z in paper.FIG2_POSITIONS) + ": " + "; ".join(parts)
            + ". " + _chain_residual_verdict(result, vals_all=[v for mode in ("P", "S") for r in result.get(mode, [])
                                                           for v in r.get("chain_difference", {}).values()
                                                           if v is not None]))


def _md_sliding(result: Mapping[str, object]) -> List[str]:
    """The summary rows on sliding contacts: none at mu = 0.5, mus != mud, mu = 0.001."""
    sl = result.get("sliding", {})
    lines: List[str] = []
    fr = result.get("sliding_friction_study", [])
    high = [r for r in sl.get("runs", []) if r["mus"] >= paper.FRICTION_MU]
    n_high = len(fr) + len(high)
    mx_high = max([r["max"] for r in fr + high if r["max"] is not None], default=None)
    n_contacts = (fr + high)[0]["contacts"][0] if fr + high else None
    lines.append(f"| sliding contacts at mu = {paper.FRICTION_MU:g} (every friction run, sliding runs with mus = "
                 f"{paper.FRICTION_MU:g}) | none | at most {mx_high} of {n_contacts} contacts in any output step of "
                 f"{n_high} runs | | |")
    pairs = sl.get("pairs", [])
    same = [p for p in pairs if p["ref"][0] == p["other"][0] == paper.FRICTION_MU]
    if same:
        lines.append(f"| mus != mud at mus = {paper.FRICTION_MU:g}: largest difference of the signal at z/l0 = "
                     f"{sl['position']:g}, ({same[0]['other'][0]:g}, {same[0]['other'][1]:g}) vs "
                     f"({paper.FRICTION_MU:g}, {paper.FRICTION_MU:g}) | not relevant (data not shown) | "
                     + ", ".join(f"{'P' if p['pol'] == 'z' else 'S'}: {p['max']:.3g} of the first peak" for p in same)
                     + f" | {verdict_identical([p['max'] for p in same], mx_high)} | |")
    low = [r for r in sl.get("runs", []) if r["mus"] == paper.FRICTION_MU_SLIDING and r["mud"] == paper.FRICTION_MU_SLIDING]
    to_low = [p for p in pairs if p["ref"][0] == paper.FRICTION_MU and p["other"][0] == paper.FRICTION_MU_SLIDING]
    if low:
        lines.append(f"| mu = {paper.FRICTION_MU_SLIDING:g}: sliding contacts | occur and influence the results | "
                     + "; ".join(f"{'P' if r['pol'] == 'z' else 'S'}: at most {r['max']} ({100 * r['share_max']:.1f} % "
                                 f"of the contacts, t = {1e3 * r['t_max']:.3g} ms)" for r in low)
                     + "; the signal at z/l0 = " + f"{sl['position']:g} moves by "
                     + ", ".join(f"{100 * p['max']:.0f} % ({'P' if p['pol'] == 'z' else 'S'})" for p in to_low)
                     + f" of the mu = {paper.FRICTION_MU:g} first peak | | |")
    return lines


def _md_fig6(result: Mapping[str, object]) -> List[str]:
    """The summary rows of figure 6: P and S speeds against eq. 10 and the lattice."""
    P, S = result.get("P", []), result.get("S", [])
    kts = result.get("kt_over_k", [])
    lines: List[str] = []
    pre_thr = preload_speed_percent(result.get("prestress_over_k", 0.0))
    if P:
        d_front = [_pct(r["speeds"]["front"], r["eq10"]) for r in P]
        d_v1 = [_pct(r["speeds"]["V1"], r["eq10"]) for r in P]
        d_airy = [_pct(r["speeds"]["V1"], r["speeds"]["V1_airy"]) for r in P]
        lines.append(f"| figure 6, P wave against eq. 10 with its kt term | \"pretty well predicted\" | front speed "
                     f"{_range(d_front, '+.3f')} %, V1 {_range(d_v1)} % over kt/k = 0 .. {max(kts):g} | "
                     f"{_range(d_v1)} % (V1) | V1 is the first peak, which lags the front's centre by "
                     f"{-AIRY_PEAK_ARGUMENT:.4f} X(t) in the Airy head: V1 against the Airy-peak slope at the same "
                     f"peak times {_range(d_airy, '+.3f')} %; u_z couples to no rotation, so eq. 10 is the exact "
                     f"long-wave limit ({verdict_matches(d_front, pre_thr, 'front against it', PRELOAD_BASIS)}) |")
    if S:
        d_eq = [(r["kt_over_k"], _pct(r["eq10"], r["speeds"]["front"])) for r in S if r["kt"] > 0]
        d_lat = [_pct(r["speeds"]["front"], r["lattice"]) for r in S]
        d_frozen = max(abs(_pct(r["eq10"], r["frozen"])) for r in S)
        lines.append("| figure 6, S wave against eq. 10 with its kt term | fails (rotations) | eq. 10 over the "
                     "measured front speed: " + ", ".join(f"{p:+.1f} % at {k:g}" for k, p in d_eq)
                     + f" | up to {max(p for _, p in d_eq):+.1f} % | eq. 10 as written is the lattice with the "
                     f"rotations held (S_frozen, the same to {d_frozen:.1e} %): rho V^2 = (k + 3 kt) d^2/(2 V); free "
                     f"rotations relax it to (k + kt) d^2/(2 V) (the minor-symmetrised tensor), the lattice with "
                     f"rotations; {verdict_matches(d_lat, pre_thr, 'the front speed against it', PRELOAD_BASIS)} |")
        fp, fs = _col(P, "speeds", "front"), _col(S, "speeds", "front")
        rising = bool(np.all(np.diff(fp) > 0) and np.all(np.diff(fs) > 0))
        lines.append(f"| velocity against kt | increases | P front {_g(fp[0], '.4g')} -> {_g(fp[-1], '.4g')} m/s, "
                     f"S front {_g(fs[0], '.4g')} -> {_g(fs[-1], '.4g')} m/s, "
                     f"{'rising at every step' if rising else 'not monotonic'} | "
                     + str(verdict_matches([_pct(r['speeds']['front'], r['lattice']) for r in P + S], pre_thr,
                                           "against the lattice speeds, which go as sqrt(1 + kt/k)", PRELOAD_BASIS))
                     + " | |")
    return lines


def _md_dispersion(result: Mapping[str, object]) -> List[str]:
    """The summary rows on the dispersion: the P sine fit and figure 7's branches."""
    P, S = result.get("P", []), result.get("S", [])
    kts = result.get("kt_over_k", [])
    lines: List[str] = []
    if P:
        dp = [_pct(r.get("omega0_fit"), r["omega0_lattice"]) for r in P]
        lines.append(f"| P-wave dispersion with friction: sine fit omega0 against the lattice's zone-edge frequency "
                     f"2 sqrt(2 (k + kt)/m) | \"the same agreement as in section 3.4\" | {_range(dp, '+.3f')} % over "
                     f"kt/k = 0 .. {max(kts):g} | "
                     + str(verdict_matches(dp, SECTION_34_AGREEMENT_PERCENT, "over kt",
                                           "the paper's own fit against its theory in section 3.4")) + " | |")
    pf = result.get("frictionless_P_fit")
    if pf and pf.get("omega0_paper_spacing") is not None:
        lines.append(f"| solid line of figure 7: the frictionless P-wave sine fit omega0 | {paper.OMEGA0_PZ:g} 1/s | "
                     f"{pf['omega0_paper_spacing']:.6g} 1/s (the paper's d_omega = 2 pi/t_max), "
                     f"{pf['omega0']:.6g} 1/s (exact d_omega) | {_p(_pct(pf['omega0_paper_spacing'], paper.OMEGA0_PZ), 3)}, "
                     f"{_p(_pct(pf['omega0'], paper.OMEGA0_PZ), 3)} | |")
    st, ri = result.get("fig7_step"), result.get("fig7_ricker")
    if st:
        m = st["map"]
        text = (f"step: {m['forward']:.3g} x the background at k < 0, {m['backward']:.3g} x at k > 0, "
                f"{100 * m['power_share']:.1f} % of the map's power")
        if ri:
            mr = ri["map"]
            text += (f"; Ricker: {mr['forward']:.3g} x, {mr['backward']:.3g} x, {100 * mr['power_share']:.1f} % of "
                     "the power")
        lines.append(f"| figure 7: a new branch of the S wave at negative wavenumbers, positive trend, same direction "
                     f"as the S wave | seen | the lattice's rotational branch: {text}; its largest amplitude within "
                     f"{BRANCH_OFFSET_BINS} bins lies {m['offset']['rms_bins']:.2f} bins rms from it | | |")
    s2 = _rows_at(S, paper.FIG7_KT_OVER_K)
    if s2 and s2.get("sine_deviation"):
        sd = s2["sine_deviation"]
        lines.append("| figure 7: the original branch deviates from the sine towards higher frequencies | seen | "
                     "ridge over the sine with the same long-wave slope, (2 V/l0) sin(k l0/2): "
                     + ", ".join(f"{_p(x['ridge_vs_sine'], 1)} at {x['k_over_zone']:.2f} pi/l0" for x in sd)
                     + " (lattice " + ", ".join(_p(x["lattice_vs_sine"], 1) for x in sd) + ") | | |")
    rk = result.get("rotational_by_kt", [])
    if rk:
        seen = [m["kt_over_k"] for m in rk if _visible(m)]
        unseen = [m for m in rk if not _visible(m)]
        why = ("" if not unseen else
               f"; at kt/k = {unseen[0]['kt_over_k']:g} its group velocity is at most {unseen[0]['v_group_max']:.3g} m/s "
               f"(against {rk[-1]['v_group_max']:.3g} m/s at {rk[-1]['kt_over_k']:g}): its energy stays within "
               f"{unseen[0]['v_group_max'] * 2 * np.pi / unseen[0]['d_omega'] * 1e3:.0f} mm of the source in the "
               f"{2 * np.pi / unseen[0]['d_omega'] * 1e3:.2f} ms window, too little of the 200 layers to form a line in k")
        lines.append("| the new branch's frequency range is tunable: smaller kt, smaller frequencies | seen | "
                     + "; ".join(f"kt/k = {m['kt_over_k']:g}: lattice branch {m['omega_edge']:.3g} .. "
                                 f"{m['omega_k0']:.3g} 1/s (theory), measured contrast {m['forward']:.3g}" for m in rk)
                     + f" | | visible (contrast >= {VISIBLE_CONTRAST:g}, maximum within a bin of the lattice branch) at "
                     f"kt/k = {', '.join(f'{x:g}' for x in seen) or 'none'}{why} |")
    return lines


def _md_amplitude(result: Mapping[str, object]) -> List[str]:
    """The summary rows on the first-peak amplitude and the coda against kt."""
    P, S = result.get("P", []), result.get("S", [])
    kts = result.get("kt_over_k", [])
    lines: List[str] = []
    p2 = _rows_at(P, max(kts)) if kts else None
    if P and S and p2:
        pz = f"{AMPLITUDE_POSITIONS[-1]:g}"
        s_max = _rows_at(S, max(kts))
        pp, sp_ = p2["pulse"][pz], s_max["pulse"][pz]
        s_rest = [r for r in S if r["kt"] > 0]
        src_lo = min(r["pulse"][pz]["peak_over_source_ratio"] for r in s_rest)
        src_hi = max(r["pulse"][pz]["peak_over_source_ratio"] for r in s_rest)
        pairs_all = [(r["pulse"][zl]["peak_ratio"], r["pulse"][zl]["chain_peak_ratio"])
                     for r in P + S for zl in r["pulse"] if r["pulse"][zl]["chain_peak_ratio"] and r["kt"] > 0]
        residual = max([v for r in P + S for v in r.get("chain_difference", {}).values() if v is not None],
                       default=0.0)
        trend = ("increases" if pp["peak_ratio"] > 1 and sp_["peak_ratio"] > 1 else
                 "decreases" if pp["peak_ratio"] < 1 and sp_["peak_ratio"] < 1 else "moves both ways")
        falls = [(name, w) for name, key in (("rho V^2", "peak_over_rho_v2_ratio"), ("source stress", "peak_over_source_ratio"))
                 for w, q in (("P", pp), ("S", sp_)) if q.get(key) is not None and q[key] < 1]
        lines.append(f"| first-peak amplitude against kt | decreases (P and S) | {trend}: at z/l0 = {pz} "
                     f"x{pp['peak_ratio']:.3f} (P) and x{sp_['peak_ratio']:.3f} (S) at kt/k = {max(kts):g} over "
                     f"kt = 0 (the crest at the Airy maximum, below) | | measured: the exact layer chains of the "
                     f"lattice (below) give x{pp['chain_peak_ratio']:.3f} (P) and x{sp_['chain_peak_ratio']:.3f} (S), "
                     f"{verdict_ratio_to_chain(pairs_all, residual) if pairs_all else 'no chain ratios'}. "
                     f"P: the kt = 0 wave with k -> k + kt, stress x(1 + kt/k) (below). S: the stress scale "
                     f"rho V^2 = (k + kt) d^2/(2 V) gives x{s_max['stress_scales']['rho_v2'] / S[0]['stress_scales']['rho_v2']:.3g}; "
                     f"the shear branch's part of the record (low-passed in the gap between the two branches) "
                     f"x{_g(sp_.get('shear_part_ratio'), '.3f')}: that branch is less dispersive with rotations (c3 "
                     f"{s_max['c3_over_sine']:.2g} of the sine's at kt/k = {max(kts):g}), a narrower, higher head (Airy "
                     f"far field, the leading term, x{s_max['airy_peak_ratio']:.3f}); the rest is the rotational branch, whose packet "
                     f"travels with the front (group velocity up to {_g(_rot_vg(result, max(kts)), '.3g')} m/s against "
                     f"{s_max['lattice']:.4g}) and lifts its crest: the two ratios part from kt/k = "
                     f"{_g(_first_split(S, pz), 'g')} on (" + ", ".join(
                         f"{_g(r['pulse'][pz].get('shear_part_ratio'), '.3f')} against {r['pulse'][pz]['peak_ratio']:.3f}"
                         for r in S if r["kt"] > 0) + "). "
                     f"Normalised: by sigma0_zz of its run ({pp['sigma0_zz'] / 1e3:.4g} kPa at every kt: frictionless "
                     f"preparation) the same ratios; by rho V^2 of its kt P x{pp['peak_over_rho_v2_ratio']:.3f}, S "
                     f"x{sp_['peak_over_rho_v2_ratio']:.3f}; by the source's stress at t = 0+ (shift times the 4 "
                     f"contacts' stiffness along the polarisation with layer 1 at rest and unrotated: 2 (k + kt - f/l) "
                     f"for P, k + 3 kt - 3 f/l for S, over d^2) P x{pp['peak_over_source_ratio']:.3f}, S "
                     f"x{sp_['peak_over_source_ratio']:.3f} ({src_lo:.3g} .. {src_hi:.3g} over kt/k = "
                     f"{s_rest[0]['kt_over_k']:g} .. {max(kts):g}"
                     + (", not monotonic" if not (all(np.diff([r["pulse"][pz]["peak_over_source_ratio"] for r in s_rest]) > 0)
                                                  or all(np.diff([r["pulse"][pz]["peak_over_source_ratio"] for r in s_rest]) < 0))
                        else "") + "): "
                     + ("under none of the three normalisations does a first peak decrease at kt/k = "
                        f"{max(kts):g} |" if not falls else
                        "a first peak decreases at kt/k = " f"{max(kts):g} only " + _common.listing(
                            f"over the {n} ({w})" for n, w in falls) + " |"))
        c0, c1 = P[0]["pulse"][pz], p2["pulse"][pz]
        s0, s1 = S[0]["pulse"][pz], s_max["pulse"][pz]
        shares = [(r["kt_over_k"], r["pulse"][pz]["coda_above_shear_top"]) for r in S]
        top_share = max(shares, key=lambda x: x[1] or 0.0)
        lines.append(f"| coda against kt | decays stronger, vanishes | P at z/l0 = {pz}: {_g(c0['coda'], '.3f')} -> "
                     f"{_g(c1['coda'], '.3f')} in the fixed {1e3 * CODA_WINDOW:g} ms window, "
                     f"{_g(c0['coda_windows'][0], '.3f')} -> {_g(c1['coda_windows'][0], '.3f')} in the window "
                     f"scaled by 1/sqrt(1 + kt/k); S: " + ", ".join(_g(r["pulse"][pz]["coda"], ".3f") for r in S)
                     + " at kt/k = " + ", ".join(f"{r['kt_over_k']:g}" for r in S) + " "
                     f"(scaled {_g(s0['coda_windows'][0], '.3f')} -> {_g(s1['coda_windows'][0], '.3f')}) | | "
                     + str(verdict_same_coda(c0["coda_windows"][0], c1["coda_windows"][0], _shape_at(result, max(kts), pz)))
                     + f". The S coda against its exact chain ({_g(S[0]['chain_pulse'][pz]['coda'], '.3f')} -> "
                     f"{_g(s_max['chain_pulse'][pz]['coda'], '.3f')}): "
                     + str(verdict_coda_to_chain([(r["pulse"][pz]["coda"], r["chain_pulse"][pz]["coda"]) for r in S
                                                  if r["pulse"][pz]["coda"] is not None
                                                  and r["chain_pulse"][pz]["coda"] is not None], residual)) + ". "
                     "Its largest values come with coda power above the shear branch's top frequency, which only "
                     "the rotational branch carries (share " + ", ".join(f"{_g(x, '.2f')}" for _, x in shares)
                     + f", largest at kt/k = {top_share[0]:g}); at kt/k = {max(kts):g} it falls because the first peak "
                     f"grows faster (x{sp_['peak_ratio']:.2f}) than the coda's RMS "
                     f"(x{s1['coda_rms'] / s0['coda_rms']:.2f}, {s0['coda_rms']:.0f} -> {s1['coda_rms']:.0f} Pa): "
                     "the S ratio is below its kt = 0 value at kt/k = "
                     + (", ".join(f"{r['kt_over_k']:g}" for r in S if r["pulse"][pz]["coda"] is not None
                                  and s0["coda"] is not None and r["pulse"][pz]["coda"] < s0["coda"]) or "none")
                     + " |")
    return lines


def _md_speed_details(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The speeds' details (figure 6)."""
    P, S = result.get("P", []), result.get("S", [])
    lines: List[str] = []
    if "friction_fig6_speeds.png" in fig:
        lines += ["### Figure 6: speeds against kt", "", f"![figure 6]({fig['friction_fig6_speeds.png']})", ""]
    if P or S:
        lines += ["| wave | kt/k | V1 (m/s) | front (m/s) | lattice (m/s) | eq. 10 (m/s) | front vs lattice | "
                  "V1 vs lattice | V1 vs Airy peak | eq. 10 vs lattice | V1 layers (rms, l0) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for mode, rows in (("P", P), ("S", S)):
            for r in rows:
                sp = r["speeds"]
                lay = sp["V1_layers"]
                lines.append(f"| {mode} | {r['kt_over_k']:g} | {_g(sp['V1'], '.5g')} | {_g(sp['front'], '.5g')} | "
                             f"{r['lattice']:.5g} | {r['eq10']:.5g} | {_p(_pct(sp['front'], r['lattice']), 3)} | "
                             f"{_p(_pct(sp['V1'], r['lattice']))} | {_p(_pct(sp['V1'], sp['V1_airy']))} | "
                             f"{_p(_pct(r['eq10'], r['lattice']), 1)} | "
                             + ("n/a" if lay is None else f"{lay[0]}..{lay[1]} ({lay[2]}; {sp['V1_rms_l0']:.2f})") + " |")
        lines += ["", "Both lattice speeds go as sqrt(1 + kt/k) (C_zzzz = 2 (k + kt) w and, with free rotations, "
                  "C_zxzx = (k + kt) w for the FCC fabric, w = d^2/(2 V)), so Vp/Vs = sqrt(2) at every kt, while eq. 10 as "
                  "written keeps C_zxzx = (k + 3 kt) w. The Airy-peak V1 uses c3 of omega = V k - c3 k^3 from the "
                  "lattice branch (c3 over the sine's V l0^2/24: "
                  + ", ".join(f"{r['c3_over_sine']:.3g}" for r in S) + " for the S wave, 1 for P). "
                  "Where the S wave's first crest above half the maximum jumps between crests of the carrier "
                  f"(kt/k >= 1.5, rms residual of the V1 fit up to {max(r['speeds']['V1_rms_l0'] or 0 for r in S):.2f} l0) "
                  "that crest is not the Airy maximum, and V1 departs from the Airy slope; the front speed "
                  "does not depend on it.", ""]
    return lines


def _md_p_scaling(result: Mapping[str, object]) -> List[str]:
    """The P wave's scaling with 1 + kt/k and the layer chains."""
    lines: List[str] = []
    ps = result.get("p_scaling", [])
    if ps:
        last = ps[-1]
        lines += ["### The P wave with friction is the frictionless one, rescaled", "",
                  "u_z couples to no rotation along z and each of the 8 inter-layer contacts gives kn n_z^2 + kt "
                  "(1 - n_z^2) = (k + kt)/2, so the P wave at kt is the kt = 0 wave with stress x(1 + kt/k) and time "
                  "/sqrt(1 + kt/k). Measured (sigma_zz at z/l0 = 10, 80, 150 against the kt = 0 run):", "",
                  "| kt/k | 1 + kt/k | first-peak ratio (10, 80, 150) | largest shape difference / peak (10, 80, 150) |",
                  "| --- | --- | --- | --- |"]
        for c in ps:
            lines.append(f"| {c['kt_over_k']:g} | {c['factor']:g} | "
                         + ", ".join(f"{v:.4f}" for v in c["peak_ratio"].values()) + " | "
                         + ", ".join(f"{100 * v:.2f} %" for v in c["shape_max"].values()) + " |")
        ch = last.get("chain")
        lines += ["", f"The peak ratio is 1 + kt/k to {max(abs(v / c['factor'] - 1) for c in ps for v in c['peak_ratio'].values()) * 100:.2f} %; "
                  + _shape_growth_text(ps)
                  + ("" if ch is None else
                     f" The layer chain of granwave.chain (springs 2 k and 2 (k + kt), the same dt = 1/3 us and "
                     f"1 us samples), rescaled the same way at kt/k = {last['kt_over_k']:g}, differs by "
                     + ", ".join(f"{100 * v:.2f} %" for v in ch["shape_max"].values()) + " (peak ratio "
                     + ", ".join(f"{v:.4f}" for v in ch["peak_ratio"].values())
                     + "): that share is the integrator's (omega dt grows as sqrt(1 + kt/k)).")
                  + ("" if last.get("chain_faithful") is None else
                     " The rest is what LAMMPS does beyond the ideal chain, and neither part rescales: the pre-loaded "
                     "contacts (static force f = k delta, f/l = k delta/d = "
                     f"{result.get('prestress_over_k', 0.0):.4g} k) turn with a lateral relative displacement, which "
                     "adds the geometric stiffness -(f/l)(1 - n n^T), -2 f/l per layer gap for u_z, the same at every "
                     "kt; and fix wave/source places the step in the first MD step (its displacement is 0 at t = 0), a "
                     "time offset that does not shrink with 1/sqrt(1 + kt/k). The chain with both (and LAMMPS' virial: "
                     "the static force on the changing branch vectors, the kinetic term) rescaled the same way differs "
                     "by " + ", ".join(f"{100 * v:.2f} %" for v in last["chain_faithful"]["shape_max"].values())
                     + " (peak ratio " + ", ".join(f"{v:.4f}" for v in last["chain_faithful"]["peak_ratio"].values())
                     + "), LAMMPS by " + ", ".join(f"{100 * v:.2f} %" for v in last["shape_max"].values())
                     + " (" + ", ".join(f"{v:.4f}" for v in last["peak_ratio"].values()) + "). "
                     + _chain_record_text(result)), ""]
    return lines


def _md_fig7_details(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """Figure 7's details: the rotational branch in the maps and the exact chains."""
    S = result.get("S", [])
    st = result.get("fig7_step")
    ri = result.get("fig7_ricker")
    rk = result.get("rotational_by_kt", [])
    lines: List[str] = []
    if "friction_fig7_map.png" in fig:
        lines += ["### Figure 7: the S wave's (k, omega) map at kt = 2 k", "", f"![figure 7]({fig['friction_fig7_map.png']})", ""]
    if st:
        m = st["map"]
        lines += [f"Grey scale: |F| of the layers' mean velocity v_x over 3 decades (exact d_omega = {m['d_omega']:.5g} 1/s). "
                  f"The rotational branch runs from {m['omega_k0']:.4g} 1/s at k = 0 to {m['omega_edge']:.4g} 1/s at "
                  f"the zone edge, above the shear branch (at most {m['shear_top']:.4g} 1/s); d omega/dk < 0 at k > 0, "
                  f"so its forward half (group velocity up to {m['v_group_max']:.3g} m/s towards +z) lies at k < 0, "
                  "as in the paper. Contrast = mean |F| within "
                  f"+-{BRANCH_HALF_WIDTH_BINS} frequency bins of the branch over the median |F| of the bins more than "
                  f"{BACKGROUND_DISTANCE_BINS} bins from every branch:", "",
                  "| source | background | rotational, k < 0 (forward) | rotational, k > 0 | forward, by quarter of the zone (0 .. pi/l0) | share of the map's power | shear branch, forward |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for name, mm in (("step", m), ("Ricker", ri["map"] if ri else None)):
            if mm is None:
                continue
            lines.append(f"| {name} | {mm['background']:.3g} | {mm['forward']:.3g} | {mm['backward']:.3g} | "
                         + ", ".join(_g(q, ".3g") for q in mm["forward_quarters"])
                         + f" | {100 * mm['power_share']:.1f} % | {mm['shear']['forward']:.3g} |")
        w = m.get("ux_weight_quarters")
        lines += ["", "The branch fades towards k = 0 because a layer's mean velocity sees only its u_x part: the "
                  "u_x share of its eigenvector is " + ", ".join(f"{x:.3f}" for x in w)
                  + " in the four quarters (pure rotation at k = 0, u_x-like at the zone edge, where the two branches "
                  "exchange character)."]
        if ri:
            mr = ri["map"]
            lines += [f"Which source excites it: the step is broadband, so the branch gets {100 * m['power_share']:.1f} % of "
                      f"the map's power; the Ricker pulse (f0 = {mr['f0'] / 1e3:g} kHz, omega = "
                      f"{2 * np.pi * mr['f0']:.4g} 1/s) is centred inside the branch's band "
                      f"{mr['omega_edge']:.4g} .. {mr['omega_k0']:.4g} 1/s, above every shear frequency "
                      f"({mr['shear_top']:.4g} 1/s), so {100 * mr['power_share']:.1f} % of its power is on the rotational "
                      f"branch. Its contrast over the median is lower ({mr['forward']:.3g} against {m['forward']:.3g}) as "
                      f"its background is higher ({mr['background']:.3g} against {m['background']:.3g})"
                      + ("" if not (ri.get("chain") and st.get("chain")) else
                         f"; the exact {{u_x, theta_y}} layer chain (below) driven by the same sources gives "
                         f"backgrounds {st['chain']['background']:.3g} (step) and {ri['chain']['background']:.3g} "
                         f"(Ricker) and contrasts {st['chain']['forward']:.3g} and {ri['chain']['forward']:.3g}, "
                         f"power shares {100 * st['chain']['power_share']:.1f} % and "
                         f"{100 * ri['chain']['power_share']:.1f} %: both maps are the lattice's. The Ricker's higher "
                         "background is its source layer: layer 0 is in the map, and fix wave/source gives it the "
                         "pulse's prescribed velocity (the record's layer-0 v_x equals it to "
                         f"{ri['source_velocity']['vs_prescribed']:.1e}), up to {ri['source_velocity']['max']:.3g} m/s, "
                         f"{ri['source_velocity']['max'] / ri['source_velocity']['max_free']:.2g} times the largest "
                         "velocity of any free layer; one layer is one column of the spatial FFT, spread evenly over "
                         "all k at the pulse's frequencies. The step's source is at rest after the shift (velocity 0). "
                         "Measured: without the source layer's velocity the Ricker map's background is "
                         f"{ri['map_no_source']['background']:.3g} and its contrast {ri['map_no_source']['forward']:.3g} "
                         f"(the chain without it: {ri['chain_no_source']['background']:.3g}, "
                         f"{ri['chain_no_source']['forward']:.3g}); the chain's free layers match the record's v_x to "
                         f"{ri['source_velocity']['chain_difference']:.1e} of their largest value")
                      + ". Its offset from the lattice branch: "
                      f"{mr['offset']['rms_bins']:.2f} bins rms, {mr['offset']['max_bins']:.2f} at most over "
                      f"{mr['offset']['n_k']} columns."]
        gm = result.get("gap_mode")
        if gm:
            ch = gm.get("chain")
            lines += ["", f"The horizontal line at omega = {gm['step']['omega']:.4g} 1/s is a mode of the held source layer, "
                      f"inside the lattice's gap {gm['gap'][0]:.4g} .. {gm['gap'][1]:.4g} 1/s between the two branches, "
                      "so it cannot propagate: after 0.6 ms the velocity of layers 1..12 oscillates at that frequency "
                      f"with amplitude ratio {gm['step']['decay']:.3f} per layer (profile "
                      + ", ".join(f"{x:.3f}" for x in gm["step"]["profile"][:6]) + ", ...)."
                      + ("" if ch is None else
                         f" The exact {{u_x, theta_y}} layer chain of the lattice with the same held, non-rotating "
                         f"source layer gives {ch['omega']:.4g} 1/s (bin {ch['bin']:.3g} 1/s, zero-padded x{GAP_MODE_PAD}) and "
                         f"{ch['decay']:.3f} per layer (profile " + ", ".join(f"{x:.3f}" for x in ch["profile"][:6])
                         + ", ...)") + ". The Ricker run has it at "
                      + (f"{ri['gap_mode']['omega']:.4g} 1/s." if ri else "n/a.")]
        lines.append("")
    if rk:
        lines += ["The rotational branch against kt (step source, S wave):", "",
                  "| kt/k | branch (1/s) | largest group velocity (m/s) | contrast k < 0 | contrast k > 0 | offset rms (bins) | power share |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for mm in rk:
            lines.append(f"| {mm['kt_over_k']:g} | {mm['omega_edge']:.4g} .. {mm['omega_k0']:.4g} | {mm['v_group_max']:.3g} | "
                         f"{mm['forward']:.3g} | {mm['backward']:.3g} | {_g(mm['offset']['rms_bins'], '.2f')} | "
                         f"{100 * mm['power_share']:.2f} % |")
        lines += ["", "The sine fit of section 3.4 is not applied to these S waves: with rotations the shear branch is "
                  "not omega0 sin(k l0/2) (lattice over the sine with the same long-wave slope at 0.3 and 0.6 pi/l0: "
                  + "; ".join(f"kt/k = {r['kt_over_k']:g}: " + ", ".join(_p(x['lattice_vs_sine'], 1) for x in r["sine_deviation"])
                              for r in S if r.get("sine_deviation"))
                  + "). The measured ridge against the lattice shear branch over the excited band: "
                  + "; ".join(f"kt/k = {r['kt_over_k']:g}: rms {r['ridge']['rms_bins']:.2f} bins, max {r['ridge']['max_bins']:.2f}"
                              for r in S if r.get("ridge")) + ".", ""]
    return lines


def _md_sliding_details(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The sliding runs' details."""
    sl = result.get("sliding", {})
    pairs = sl.get("pairs", [])
    same = [p for p in pairs if p["ref"][0] == p["other"][0] == paper.FRICTION_MU]
    lines: List[str] = []
    if "friction_sliding.png" in fig:
        lines += ["### Sliding contacts and the two friction coefficients", "", f"![sliding]({fig['friction_sliding.png']})", ""]
    if sl.get("runs"):
        lines += ["| wave | mus | mud | largest sliding count | share of contacts | at t (ms) | first slide (ms) |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for r in sl["runs"]:
            lines.append(f"| {'P' if r['pol'] == 'z' else 'S'} | {r['mus']:g} | {r['mud']:g} | {r['max']} | "
                         f"{100 * r['share_max']:.2f} % | {1e3 * r['t_max']:.3g} | "
                         + ("none" if r["t_first"] is None else f"{1e3 * r['t_first']:.3g}") + " |")
        lines += ["", f"Signal at z/l0 = {sl['position']:g}, largest |difference| over the reference's first peak, "
                  "over the record and before/after the time a wave at the kt = 0 speed arrives:", "",
                  "| wave | reference (mus, mud) | other | reference first peak (Pa) | largest | before | after |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for p in pairs:
            lines.append(f"| {'P' if p['pol'] == 'z' else 'S'} | ({p['ref'][0]:g}, {p['ref'][1]:g}) | "
                         f"({p['other'][0]:g}, {p['other'][1]:g}) | {p['peak_ref']:.4g} | {100 * p['max']:.3g} % | "
                         f"{_g(None if p['before'] is None else 100 * p['before'], '.3g')} % | "
                         f"{_g(None if p['after'] is None else 100 * p['after'], '.3g')} % |")
        pre = sl.get("precursor", [])
        if pre:
            lines += ["", "With mus = 0.001 the contacts stick only up to mus f_n: a small wave runs ahead at the speed of "
                      "the stuck contacts (its front at z/V(kt = 2 k)) and the main wave follows later, slower (P: near "
                      "the kt = 0 speed, where the contacts slide). The plateau of the precursor (median of the signal "
                      "over the middle 60 % between the two fronts) is "
                      + "; ".join(f"{'P' if q['pol'] == 'z' else 'S'} ({q['mus']:g}, {q['mud']:g}): {_g(q['level'], '.3g')} Pa"
                                  for q in pre)
                      + ". " + " ".join(f"{'P' if pol == 'z' else 'S'}: " + str(verdict_precursor(
                          {(q['mus'], q['mud']): q['level'] for q in pre if q['pol'] == pol and q['level'] is not None}))
                          + "." for pol in sorted({q["pol"] for q in pre}, reverse=True))
                      + " Once contacts slide the coefficients change the whole signal (table above)"
                      + (", and while none slides nothing (the mus = 0.5 pairs differ by exactly 0)."
                         if same and all(p["max"] == 0 for p in same) else ".")]
        lines.append("")
    return lines


def _md_amplitude_details(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The amplitude and coda details."""
    P, S = result.get("P", []), result.get("S", [])
    lines: List[str] = []
    if "friction_amplitude_coda.png" in fig:
        lines += ["### First peak and coda against kt", "", f"![amplitude and coda]({fig['friction_amplitude_coda.png']})", ""]
    if P and S:
        lines += ["| wave | kt/k | first peak z/l0 = 10 (Pa) | z/l0 = 80 (Pa) | ratio to kt = 0 at 80 | exact chain | "
                  "Airy scaling | shear-branch part at 80 (ratio) | at 80 over rho V^2, over the source stress (ratio to "
                  "kt = 0) | coda at 10 | coda at 80 | coda at 80, scaled window | coda RMS at 80 (Pa) | coda power above "
                  "the shear branch, at 80 |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for mode, rows in (("P", P), ("S", S)):
            for r in rows:
                a, b = r["pulse"]["10"], r["pulse"]["80"]
                lines.append(f"| {mode} | {r['kt_over_k']:g} | {_g(a['peak'], '.4g')} | {_g(b['peak'], '.4g')} | "
                             f"{_g(b.get('peak_ratio'), '.3f')} | {_g(b.get('chain_peak_ratio'), '.3f')} | "
                             f"{_g(r['airy_peak_ratio'], '.3f')} | {_g(b.get('shear_part_ratio'), '.3f') if mode == 'S' else '-'} | "
                             f"{_g(b.get('peak_over_rho_v2_ratio'), '.3f')}, "
                             f"{_g(b.get('peak_over_source_ratio'), '.3f')} | {_g(a['coda'], '.3f')} | "
                             f"{_g(b['coda'], '.3f')} | {_g(b['coda_windows'][0], '.3f')} | {_g(b.get('coda_rms'), '.4g')} | "
                             + ("-" if b.get("coda_above_shear_top") is None else f"{b['coda_above_shear_top']:.3f}")
                             + " |")
        heads = [(mode, r, zl, pu) for mode, rows in (("P", P), ("S", S)) for r in rows for zl, pu in r["pulse"].items()
                 if pu.get("t_head") is not None and pu.get("t_peak") is not None]
        off = max(heads, key=lambda x: abs(x[3]["t_peak"] - x[3]["t_head"])) if heads else None
        moved = [(mode, r["kt_over_k"], zl, pu["peak_half_rule"], pu["peak"]) for mode, r, zl, pu in heads
                 if pu.get("peak_half_rule") is not None and abs(pu["peak_half_rule"] / pu["peak"] - 1) > 1e-6]
        lines += ["", "First peak: the crest nearest the time at which the Airy maximum of the lattice branch reaches "
                  "the layer (z = V t - 1.0188 (3 c3 t)^(1/3), V and c3 of the branch with rotations), among the crests "
                  f"above {HEAD_PEAK_MIN_REL_HEIGHT:g} of the layer's largest value in its usable record: the maximum of "
                  "the front's leading lobe, whatever crests ride ahead of it or after it"
                  + ("" if off is None else
                     f" (the picked crest lies within {1e6 * abs(off[3]['t_peak'] - off[3]['t_head']):.1f} us of that "
                     f"time, the farthest being {off[0]} at kt/k = {off[1]['kt_over_k']:g}, z/l0 = {off[2]})")
                  + ". The first crest above half the largest value (section 3.3's rule, which the speeds above use) "
                  "is the same crest everywhere except "
                  + ("nowhere" if not moved else "; ".join(f"{mo} at kt/k = {k:g}, z/l0 = {zl}: {h:.4g} Pa instead of "
                                                          f"{pk:.4g} Pa" for mo, k, zl, h, pk in moved))
                  + ": where the S front carries several crests that rule takes whichever first exceeds half the "
                  "maximum, so its pick jumps from crest to crest as kt changes (its S first peak at z/l0 = 10: "
                  + ", ".join(f"{_g(r['pulse']['10']['peak_half_rule'] / 1e3, '.3g')} kPa at kt/k = {r['kt_over_k']:g}"
                              for r in S if r["kt_over_k"] >= 1 and r["pulse"]["10"].get("peak_half_rule") is not None)
                  + "; the crest at the Airy maximum: "
                  + ", ".join(f"{_g(r['pulse']['10']['peak'] / 1e3, '.3g')} kPa"
                              for r in S if r["kt_over_k"] >= 1 and r["pulse"]["10"].get("peak") is not None)
                  + "), not with the wave. "
                  f"Coda: RMS of the signal over {1e3 * CODA_WINDOW:g} ms after the first pulse "
                  f"has fallen to {100 * PULSE_END_LEVEL:g} % of its peak, over the peak (scaled window: "
                  f"{1e3 * CODA_WINDOW:g} ms/sqrt(1 + kt/k)). The Airy scaling (v/v0)^(7/3) (c3_0/c3)^(1/3) is the "
                  "far-field height of a step's first peak; the exact chain is the record's own layer chain "
                  "(above), picked the same way; the shear-branch part is the record without the frequencies above "
                  "the middle of the gap between the shear and the rotational branch (kt = 0: the whole record). Over the source stress: the peak over the stress of the source at "
                  "t = 0+ (the shift times the stiffness of its 4 contacts along the polarisation, layer 1 at rest "
                  "and not rotated), which for the S wave carries the rotations' frozen k + 3 kt; over rho V^2: the "
                  "long-wave stress scale, (k + kt) for both waves. The coda's power above the shear branch's top "
                  "frequency (Hann window over the coda window) is the part only the rotational branch can carry "
                  "(kt = 0: the window's leakage).", ""]
    return lines


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    P, S = result.get("P", []), result.get("S", [])
    sl = result.get("sliding", {})
    fig = {os.path.basename(f): f for f in figures}
    kts = result.get("kt_over_k", [])
    lines = ["## The influence of friction (section 3.5)", "",
             f"Step source, mu = {paper.FRICTION_MU:g}, kt/k = {', '.join(f'{x:g}' for x in kts)}: "
             f"{len(P)} P waves (pol z) and {len(S)} S waves (pol x) along z (sweep study `friction`); "
             f"kt = {paper.FIG7_KT_OVER_K:g} k with five (mus, mud) pairs (`sliding`, "
             f"{len(sl.get('runs', []))} runs); the S wave at kt = {paper.FIG7_KT_OVER_K:g} k from a Ricker "
             "pulse (`rotational`). Speeds are the linear fit V1 of the first-peak times of every layer whose "
             "peak lies in its usable record (no consecutive tracking: where the carrier's crests pass through "
             "the envelope the first crest above half the maximum jumps by a period, which only scatters the "
             "fit) and the front speed (arrivals at 5 % of the source shift, fit z = z0 + V t + b t^(1/3)).",
             "", "| quantity | paper | ours | difference | why |", "| --- | --- | --- | --- | --- |"]
    paper_kts = list(paper.FRICTION_KT_OVER_K)
    lines.append(f"| kt/k of the study (figure 6) | {', '.join(f'{x:g}' for x in paper_kts)} | "
                 f"{', '.join(f'{x:g}' for x in kts)} | {'equal' if kts == paper_kts else 'differ'} | |")
    for part in (_md_sliding(result), _md_fig6(result), _md_dispersion(result), _md_amplitude(result)):
        lines += part
    lines.append("")
    for part in (_md_speed_details(result, fig), _md_p_scaling(result), _md_fig7_details(result, fig), _md_sliding_details(result, fig), _md_amplitude_details(result, fig)):
        lines += part
    return "\n".join(lines)
