"""The P and S waves along z: signals, speeds, dispersion and wavelengths (sections 3.1, 3.3, 3.4).

Runs: the sweep studies ``p_wave`` (step source, polarisation z) and
``s_wave`` (polarisation x), 260 layers and 1500 samples of 1e-6 s. Each run
is analysed by :func:`granwave.analysis.analyse_run` (peak tracking, V1, the
sine fit of the 2D FFT, the front speed) and set beside two theories:

* the exact lattice (:func:`granwave.theory.theory`, contact distance
  d = 2a (1 - delta/d)) and eq. 10 with the paper's l = d = 2a;
* the layer chain of the *pre-loaded* packing (:func:`plane_springs`,
  :func:`chain_signals`): without friction a plane wave along an axis moves
  whole planes, each coupled to the planes p = 1, 2 away by springs K_p per
  particle that include the transverse (geometric) stiffness -f0/d of the
  static contact force f0 = kn delta (doc/theory.md, "Overlap"). The
  chain's signals, tracked with the same code on the same layers, are the
  lattice's prediction of V1, V(z) and the pulse durations.

The wavelength estimates of section 3.4 are computed with every
peak-picking method and every pulse-duration definition that the paper's
text allows (:func:`local_speed`, :func:`first_oscillation`), so the
differences from the paper's numbers are shown, not guessed.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import chain as gchain
from .. import figures as gfig
from . import _common
from .. import dispersion as disp
from .. import lattice, paper, speed, stiffness
from .. import analysis as ana, run as grun
from ..params import RunParams, contact_distance, layer_spacing

STUDIES = ("p_wave", "s_wave")

#: s, end of the time axis of figure 2 (0 ... 1.4 ms in the paper).
FIG2_T_MAX = 1.4e-3
#: Figure 2's y axis spans 0.99 ... 1.03 sigma0 (paper): the first peak at z/l0 = 10 is below 1.03.
FIG2_SIGMA_MAX = 1.03

#: Arrival level of the pulse durations: "first-arrival time - one per cent peak level" (section 3.4).
ARRIVAL_LEVEL = 0.01

#: Last layers of the alternative V1 fits: z/l0 = 150 and the last mobile layer of the paper's 200.
V1_LAST_LAYERS = (150, 198)

#: Layers of the linear window of :func:`local_speed` ("linear_window").
LINEAR_WINDOW = 11

#: Peak-picking methods of V(z), in the order of the tables.
SPEED_METHODS: Tuple[Tuple[str, str], ...] = (
    ("five_layer", "layer-to-layer slope of the parabolic peak times, centre-weighted over five layers "
                   "(1, 2, 3, 2, 1)/9 (figure 4's recipe; ours)"),
    ("centred", "centred difference (z[j+1] - z[j-1]) / (t[j+1] - t[j-1]) of the parabolic peak times"),
    ("linear_window", f"slope of a least-squares line through {LINEAR_WINDOW} layers' parabolic peak times"),
    ("sample_max", "five-layer weighted slope of the peak times at the sample maximum (no interpolation)"),
    ("chain", "the pre-loaded layer chain (lattice theory), sampled every MD step, five-layer weighted"),
    ("mean_from_source", "mean speed since the shift, z / t_peak"),
    ("mean_from_source_shifted", "z / (t_peak - 1 sample interval)"),
)

# --- thresholds of the verdicts in doc/reproduction.md ---------------------------------------

#: Precision of the paper's lambda = 2 pi/k values (section 3.4, 8.3 ... 17.0 l0, one decimal each):
#: half a unit of the last printed digit, in l0.
WAVELENGTH_K_HALF_UNIT = _common.half_unit("8.3")
#: Precision of the paper's "V(z/l0) ~ 208 m/s at z/l0 ~ 20" (section 3.4): half a unit of its last digit, m/s.
V20_HALF_UNIT = _common.half_unit("208")
#: The paper's own sine-fit speed against its eq. 10 speed, V_omega/Vpz - 1 (section 3.4: 218.59 against
#: 218.50 m/s, 154.45 against 154.50 m/s), which it calls "perfect agreement": the threshold at which
#: our fits are judged against the paper's and against the lattice, per mode (percent).
PAPER_FIT_VS_THEORY_PERCENT = {"P": abs(100.0 * (paper.V_OMEGA_PZ / paper.VPZ - 1.0)),
                               "S": abs(100.0 * (paper.V_OMEGA_SZ / paper.VSZ - 1.0))}
#: Local-slope V(z) methods whose spread at a position is the resolution of our V there
#: (they are different finite differences of the same peak times).
LOCAL_SPEED_METHODS = ("five_layer", "centred", "linear_window")

#: Pulse-duration definitions T of lambda = V T, in the order of the tables.
DURATIONS: Tuple[Tuple[str, str], ...] = (
    ("full", "the first full oscillation: 1 % arrival, through the positive lobe and the negative one, "
             "to the next up-crossing of sigma0"),
    ("level", "the first lobe: 1 % arrival to the 1 % down-crossing after the peak (granwave report)"),
    ("to_minimum", "1 % arrival to the minimum after the first peak"),
    ("twice_rise", "twice the rise time, 2 (t_peak - t_arrival)"),
)


# --------------------------------------------------------------------------- theory

def contact_geometry(meta: Mapping[str, object]) -> Tuple[float, float, float]:
    """(spacing l, contact distance d, overlap 2a - d) (m) of a run: l = l0 of the
    record, d = sqrt(2) l0 along z and 2 l0 along x or y (section 2.2)."""
    p = RunParams.from_meta(meta)
    return p.l0, p.d, float(p.contact_overlap)


def plane_springs(direction: str, polarisation: str, kn: float, d: float, overlap: float = 0.0) -> Tuple[float, ...]:
    """Springs K_p (N/m, per particle) to the planes p = 1, 2, ... ahead, frictionless FCC.

    A plane wave along an axis moves whole planes normal to it. A contact c
    with branch vector r (|r| = d) to plane p = r.e/l couples the
    displacement along the polarisation e_pol with
    K_c = kn (n.e_pol)^2 - (f0/d) (1 - (n.e_pol)^2): the normal spring and
    the transverse stiffness of the static repulsive force f0 = kn overlap
    (the Hessian of a pre-loaded central contact). Then
    omega^2 = (4/m) sum_p K_p sin^2(k p l/2) and the long-wave speed is
    sqrt(sum_p K_p p^2 l^2 / m) (:func:`long_wave_speed`). With overlap = 0
    this is the lattice of :mod:`granwave.lattice` for kt = 0.
    """
    axes = {"x": 0, "y": 1, "z": 2}
    e = np.zeros(3)
    e[axes[direction]] = 1.0
    q = np.zeros(3)
    q[axes[polarisation]] = 1.0
    spacing = layer_spacing(d, direction)
    f0 = kn * overlap
    springs: Dict[int, float] = {}
    for r in lattice.fcc_neighbour_offsets(d):
        plane = int(round(float(r @ e) / spacing))
        if plane <= 0:
            continue
        n = r / np.linalg.norm(r)
        c2 = float(n @ q) ** 2
        springs[plane] = springs.get(plane, 0.0) + kn * c2 - f0 / np.linalg.norm(r) * (1.0 - c2)
    return tuple(springs.get(p, 0.0) for p in range(1, max(springs) + 1))


def long_wave_speed(springs: Sequence[float], m: float, spacing: float) -> float:
    """sqrt(sum_p K_p p^2 l^2 / m) (m/s), the k -> 0 slope of the plane chain."""
    return float(np.sqrt(sum(K * (p * spacing) ** 2 for p, K in enumerate(springs, start=1)) / m))


def chain_omega0(springs: Sequence[float], m: float) -> float:
    """omega(pi/l) = 2 sqrt(K_1/m) (1/s), the zone-edge frequency (the next-nearest term vanishes there)."""
    return float(2.0 * np.sqrt(springs[0] / m))


def integrated_springs(springs: Sequence[float]) -> Tuple[float, float]:
    """(K_1, K_2) (N/m) that :func:`chain_signals` integrates: a next-nearest spring
    K_2 > 0 as it is (walls two planes thick, as the decks along x); K_2 < 0 (the
    pre-load alone, -f0/d, along x for S waves) folded into K_1 + 4 K_2, the chain
    with the same long-wave speed, whose dispersion differs by K_2/K_1 = O(overlap/d) = 1e-3."""
    if len(springs) > 2:
        raise ValueError(f"{len(springs)} plane springs: the chain has two at most")
    K1 = float(springs[0])
    K2 = float(springs[1]) if len(springs) > 1 else 0.0
    return (K1 + 4.0 * K2, 0.0) if K2 < 0 else (K1, K2)


def chain_signals(springs: Sequence[float], m: float, dt_md: float, n_steps: int, sample_every: int,
                  n_mobile: int, amplitude: float) -> Tuple[np.ndarray, gchain.ChainRun]:
    """(layer stress, chain run): the plane chain's step response
    (:func:`granwave.chain.simulate_chain`), its layer stress as a force per particle (N,
    positive in compression), shape (n_samples, n_mobile).

    The stress of a layer is its virial, as compute stress/layer: half of every
    contact's branch times force on each of its two particles, so per particle
    0.5 [K_1 (u[i-1] - u[i+1]) + 2 K_2 (u[i-2] - u[i+2])] (up to the constant
    spacing/volume); with K_2 = 0 the mean force of the two planes around it.
    """
    K1, K2 = integrated_springs(springs)
    c = gchain.simulate_chain(n_mobile, K1, m, dt_md, n_steps, sample_every=sample_every,
                              amplitude=amplitude, K2=K2)
    walls = 2 if K2 > 0 else 1
    u = np.hstack([np.repeat(c.source[:, None], walls, axis=1), c.displacement,
                   np.zeros((c.source.size, walls))])
    i = np.arange(walls, walls + n_mobile)
    out = 0.5 * K1 * (u[:, i - 1] - u[:, i + 1])
    if walls == 2:
        out += K2 * (u[:, i - 2] - u[:, i + 2])
    # the chain's wall is shifted at t = 0; the record's first sample is the packing before
    # the shift (fix wave/source jumps on the first step), so the first sample is the rest state
    out[0] = 0.0
    return out, c


def eq10_speed(direction: str, polarisation: str, kn: float, m: float, d: float) -> float:
    """sqrt(C_{e q e q}/rho) of eq. 10 with branch length l = d, ideal FCC fabric (m/s)."""
    axes = {"x": 0, "y": 1, "z": 2}
    fab = stiffness.fcc_fabric(d)
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume)
    i, j = axes[direction], axes[polarisation]
    return float(np.sqrt(C[i, j, i, j] / (m / fab.volume)))


# --------------------------------------------------------------------------- speeds

def local_speed(z: np.ndarray, t: np.ndarray, method: str, z_source: float = 0.0,
                dt: Optional[float] = None) -> Tuple[np.ndarray, np.ndarray]:
    """(positions (m), V (m/s)) of the first peak from its times t (s) at layers z (m).

    method: "five_layer" (:func:`granwave.speed.speed_profile`), "centred",
    "linear_window" (:data:`LINEAR_WINDOW` layers), "mean_from_source"
    ((z - z_source)/t) or "mean_from_source_shifted" ((z - z_source)/(t - dt)).
    """
    z = np.asarray(z, dtype=float)
    t = np.asarray(t, dtype=float)
    if method in ("five_layer", "sample_max", "chain"):
        prof = speed.speed_profile(z, t)
        return prof.z, prof.speed
    if method == "centred":
        return z[1:-1], (z[2:] - z[:-2]) / (t[2:] - t[:-2])
    if method == "linear_window":
        h = LINEAR_WINDOW // 2
        if z.size < LINEAR_WINDOW:
            raise ValueError(f"need {LINEAR_WINDOW} layers, got {z.size}")
        win = np.lib.stride_tricks.sliding_window_view
        tw, zw = win(t, LINEAR_WINDOW), win(z, LINEAR_WINDOW)
        tc = tw - tw.mean(axis=1, keepdims=True)
        v = np.sum(tc * (zw - zw.mean(axis=1, keepdims=True)), axis=1) / np.sum(tc * tc, axis=1)
        return z[h:z.size - h], v
    if method == "mean_from_source":
        return z, (z - z_source) / t
    if method == "mean_from_source_shifted":
        if dt is None:
            raise ValueError("mean_from_source_shifted needs the sample interval dt")
        return z, (z - z_source) / (t - dt)
    raise ValueError(f"unknown speed method {method!r}; known: {[m for m, _ in SPEED_METHODS]}")


def values_at(positions: np.ndarray, x: np.ndarray, y: np.ndarray, tolerance: float) -> np.ndarray:
    """y interpolated at positions (linear), NaN where a position is more than
    ``tolerance`` outside the range of x."""
    positions = np.asarray(positions, dtype=float)
    out = np.interp(positions, x, y)
    out[(positions < x[0] - tolerance) | (positions > x[-1] + tolerance)] = np.nan
    return out


# --------------------------------------------------------------------------- durations

@dataclass(frozen=True)
class FirstOscillation:
    """Times (s) of the first oscillation of each column of s[t, layer].

    arrival : up-crossing of level x first peak before the peak (as
    :func:`granwave.speed.pulse_duration`); peak : parabolic first peak;
    level_end : the down-crossing of the same level after it; minimum :
    parabolic minimum after the peak; zero_up : the up-crossing of zero
    after that minimum (the end of the first negative lobe). NaN where the
    record (t_end) ends first.
    """

    arrival: np.ndarray
    peak: np.ndarray
    level_end: np.ndarray
    minimum: np.ndarray
    zero_up: np.ndarray

    def duration(self, name: str) -> np.ndarray:
        """T (s) of one of :data:`DURATIONS`."""
        if name == "full":
            return self.zero_up - self.arrival
        if name == "level":
            return self.level_end - self.arrival
        if name == "to_minimum":
            return self.minimum - self.arrival
        if name == "twice_rise":
            return 2.0 * (self.peak - self.arrival)
        raise ValueError(f"unknown duration {name!r}; known: {[n for n, _ in DURATIONS]}")


def _parabola(x: np.ndarray, i: int) -> float:
    y0, y1, y2 = x[i - 1], x[i], x[i + 1]
    den = y0 - 2 * y1 + y2
    return i + (0.5 * (y0 - y2) / den if den != 0 else 0.0)


def first_oscillation(s: np.ndarray, dt: float, level: float = ARRIVAL_LEVEL, t_end=None) -> FirstOscillation:
    """The first oscillation of each column of s[t, layer] (signal relative to its
    static value, pulse positive), linear interpolation between samples for the
    crossings, parabolic for the extrema; t_end (s, scalar or per column) ends the record."""
    a = np.asarray(s, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    peaks = speed.first_peaks(a, dt, t_end=t_end)
    dur = speed.pulse_duration(a, dt, level=level, t_end=t_end)
    n_valid = np.full(a.shape[1], a.shape[0]) if t_end is None else np.clip(
        np.floor(np.broadcast_to(np.asarray(t_end, dtype=float), (a.shape[1],)) / dt * (1 + 1e-12)).astype(int) + 1,
        0, a.shape[0])
    minimum = np.full(a.shape[1], np.nan)
    zero_up = np.full(a.shape[1], np.nan)
    for j in range(a.shape[1]):
        x = a[: n_valid[j], j]
        p = int(peaks.index[j])
        neg = np.nonzero(x[p:] < 0)[0]
        if neg.size == 0:
            continue
        i = p + int(neg[0])
        up = np.nonzero(x[i:] >= 0)[0]
        if up.size == 0:
            continue
        iu = i + int(up[0])           # first sample back at or above zero
        im = i + int(np.argmin(x[i:iu]))
        if im > 0:
            minimum[j] = _parabola(x, im) * dt
        zero_up[j] = (iu - 1 + (0.0 - x[iu - 1]) / (x[iu] - x[iu - 1])) * dt
    return FirstOscillation(arrival=dur.arrival, peak=peaks.time, level_end=dur.end, minimum=minimum,
                            zero_up=zero_up)


# --------------------------------------------------------------------------- wavelengths

def wavelength_group(v: np.ndarray, v0: float, l0: float) -> np.ndarray:
    """lambda (m) where the sine branch's group velocity V0 cos(k l0/2) equals v:
    k = (2/l0) arccos(v/V0), the paper's relation (section 3.4)."""
    return speed.wavelength_from_speed(np.asarray(v, dtype=float), v0, l0)


def wavelength_phase(v: np.ndarray, v0: float, l0: float) -> np.ndarray:
    """lambda (m) where the sine branch's phase velocity V0 sin(x)/x, x = k l0/2,
    equals v (0 < x <= pi/2; bisection to 1e-13); NaN outside (2/pi V0, V0)."""
    r = np.atleast_1d(np.asarray(v, dtype=float)) / v0
    out = np.full(r.shape, np.nan)
    for i, ri in enumerate(r):
        if not 2.0 / np.pi <= ri < 1.0:
            continue
        lo, hi = 1e-12, np.pi / 2           # sinc decreases on (0, pi/2]
        while hi - lo > 1e-13:
            mid = 0.5 * (lo + hi)
            if np.sin(mid) / mid > ri:
                lo = mid
            else:
                hi = mid
        out[i] = np.pi * l0 / (0.5 * (lo + hi))
    return out


def group_amplification(v: np.ndarray, v0: float) -> np.ndarray:
    """(V0/lambda) d lambda/dV of :func:`wavelength_group`: the relative change of
    lambda per relative change of V (in units of V0), 1/(arccos(r) sqrt(1 - r^2)), r = V/V0."""
    r = np.asarray(v, dtype=float) / v0
    with np.errstate(invalid="ignore", divide="ignore"):
        return 1.0 / (np.arccos(r) * np.sqrt(1.0 - r * r))


def analyse_wavelengths(speeds: Mapping[str, np.ndarray], durations: Mapping[str, np.ndarray],
                        l0: float, v0: Mapping[str, float]) -> Dict[str, object]:
    """lambda/l0 of section 3.4 from V(z) (m/s, per method, at the positions) and T (s, per definition).

    lambda_vt[T] = V_five_layer T / l0 (V of figure 4 times the duration);
    lambda_k[inversion][v0][method] = 2 pi / (k(V) l0) for the group and the
    phase velocity of the sine branch with each long-wave speed V0 in ``v0``;
    amplification = (V0/lambda) d lambda/dV of the group inversion at V_five_layer, V0 = v0['fit'].
    """
    v = np.asarray(speeds["five_layer"], dtype=float)
    out: Dict[str, object] = {
        "lambda_vt": {name: v * np.asarray(T, dtype=float) / l0 for name, T in durations.items()},
        "lambda_k": {inv: {vk: {m: fn(np.asarray(vm, dtype=float), v0[vk], l0) / l0 for m, vm in speeds.items()}
                           for vk in v0}
                     for inv, fn in (("group", wavelength_group), ("phase", wavelength_phase))},
        "amplification": group_amplification(v, v0[next(iter(v0))]),
    }
    return out


def paper_implied_speeds(lambda_k_over_l0: Sequence[float], v0: float) -> np.ndarray:
    """The V (m/s) that the paper's k(V) relation maps to its printed lambda/l0: V0 cos(pi/(lambda/l0))."""
    return v0 * np.cos(np.pi / np.asarray(lambda_k_over_l0, dtype=float))


# --------------------------------------------------------------------------- per run

@functools.lru_cache(maxsize=5)
def analysed(run_dir: str):
    """(RunData, RunAnalysis) of a run directory, kept for plot() after analyse()."""
    run = grun.load_run(run_dir)
    return run, ana.analyse_run(run)


@functools.lru_cache(maxsize=8)
def _chain_stress(direction: str, polarisation: str, kn: float, m: float, a: float, l0: float, dt: float,
                  per_sample: int, n_samples: int, n_mobile: int, amplitude: float, fine: bool) -> np.ndarray:
    d = contact_distance(l0, direction)
    springs = plane_springs(direction, polarisation, kn, d, 2.0 * a - d)
    return chain_signals(springs, m, dt / per_sample, (n_samples - 1) * per_sample, 1 if fine else per_sample,
                         n_mobile, amplitude)[0]


@dataclass(frozen=True)
class ChainReference:
    """The pre-loaded plane chain for a run (:func:`chain_reference`).

    stress : ndarray (n_samples, n_mobile), layer stress as a force per particle (N);
    dt : its sample interval (s); end : held planes at each end of the run (1 along z,
    2 along x); springs : K_p (N/m); first_mobile : the run's layer index of chain column 0.
    """

    stress: np.ndarray
    dt: float
    end: int
    springs: Tuple[float, ...]
    first_mobile: int

    def columns(self, layers: np.ndarray) -> np.ndarray:
        """Chain columns of the run's layer indices."""
        return np.asarray(layers) - self.first_mobile


def chain_reference(run, fine: bool = False) -> ChainReference:
    """The pre-loaded plane chain (:func:`plane_springs`, :func:`chain_signals`) for a
    run's parameters and record length, sampled as the record or, with ``fine``, every
    MD step (``steps_per_sample`` of run.txt). The run's layout is that of the decks: the
    first ``end`` layers are the source (at z_source), the last ``end`` are held, so the
    chain has n_layers - 2 end mobile planes and column i is the layer at z_source + (i + end) l0."""
    meta = run.meta
    p = run.params
    direction, l0 = p.direction, p.l0
    end = 1 if direction == "z" else 2
    z_src = p.source_z(run.z[0])
    first = int(np.argmin(np.abs(run.z - (z_src + end * l0))))
    per_sample = p.steps_per_sample or 1
    stress = _chain_stress(direction, p.polarisation, p.k, p.m, p.a, l0, p.dt, per_sample, int(run.t.size),
                           p.n_layers - 2 * end, p.amplitude, bool(fine))
    spacing, d, overlap = contact_geometry(meta)
    springs = plane_springs(direction, p.polarisation, p.k, d, overlap)
    return ChainReference(stress=stress, dt=p.dt / (per_sample if fine else 1), end=end,
                          springs=springs, first_mobile=first)


def chain_peak_times(run, layers: np.ndarray, t_end: np.ndarray, fine: bool = False) -> np.ndarray:
    """First-peak times (s) of the chain's stress at the run's layers, read to the run's t_end."""
    ref = chain_reference(run, fine)
    return speed.first_peaks(ref.stress[:, ref.columns(layers)], ref.dt, t_end=t_end[layers]).time


_f = _common.finite


def _fl(a) -> List[Optional[float]]:
    return [_f(x) for x in np.asarray(a, dtype=float).ravel()]


_pct = _common.percent


def contact_census(run_dir: str) -> Optional[Dict[str, float]]:
    """Sliding contacts, contacts and mean coordination over the record (contacts.dat), or None."""
    path = os.path.join(run_dir, "contacts.dat")
    if not os.path.isfile(path):
        return None
    c = np.atleast_2d(np.loadtxt(path, comments="#"))
    return {"sliding_max": float(c[:, 1].max()), "contacts_min": float(c[:, 2].min()),
            "contacts_max": float(c[:, 2].max()), "coordination_min": float(c[:, 3].min()),
            "coordination_max": float(c[:, 3].max()), "n_samples": int(c.shape[0])}


def analyse_mode(run, res, run_dir: str = "") -> Dict[str, object]:
    """Every number of one run (P or S along z; RunData and its RunAnalysis) for the tables
    of :func:`markdown`; ``run_dir`` names the run and holds contacts.dat if recorded."""
    meta = run.meta
    th = res.theory
    l0, d, overlap = contact_geometry(meta)
    kn, m = run.params.k, run.params.m
    direction, pol = run.params.direction, run.params.polarisation
    springs = plane_springs(direction, pol, kn, d, overlap)
    springs_free = plane_springs(direction, pol, kn, d, 0.0)
    out: Dict[str, object] = {
        "run": run_dir, "mode": th.mode, "direction": direction, "polarisation": pol,
        "n_layers": int(run.z.size), "n_samples": int(run.t.size), "dt": run.params.dt, "l0": l0,
        "theory": {
            "v_long": th.v_long, "v_eq10_contact": eq10_speed(direction, pol, kn, m, d),
            "v_eq10_paper_d": eq10_speed(direction, pol, kn, m, 2.0 * run.params.a),
            "v_long_chain": long_wave_speed(springs_free, m, l0),
            "v_long_preload": long_wave_speed(springs, m, l0), "omega0": th.omega0,
            "omega0_preload": chain_omega0(springs, m), "v_omega": th.v_omega,
            "springs_preload": list(springs), "overlap": overlap, "contact_distance": d,
            "rho": th.rho, "v_group_max": th.v_group_max,
        },
        "missing": [{"quantity": q, "reason": r} for q, r in res.missing],
    }
    if res.track is not None:
        sel = res.track.layers
        z = run.z[sel]
        t_chain = chain_peak_times(run, sel, res.t_end)
        lin_chain = speed.linear_speed(z, t_chain)
        # V1 depends on the layers fitted (the peak accelerates): also over the paper's
        # 200-layer packing (to its z/l0 = 198) and to z/l0 = 150
        ranges = {str(hi): speed.linear_speed(z[sel <= hi], res.track.peaks.time[sel <= hi]).velocity
                  for hi in V1_LAST_LAYERS if sel[0] < hi <= sel[-1]}
        out["V1"] = {"value": res.linear.velocity, "first_layer": int(sel[0]), "last_layer": int(sel[-1]),
                     "rms": res.linear.rms, "chain": lin_chain.velocity,
                     "peak_lag_vs_chain": float(np.median(res.track.peaks.time - t_chain)),
                     "to_layer": ranges}
    else:
        out["V1"] = None
    front = res.front
    out["front_speed"] = None if front is None else {
        "value": None if front[0] is None else front[0].velocity, "reason": front[1]}
    fits = {}
    for key, fit in (("fft", res.fit), ("paper_spacing", res.fit_paper)):
        fits[key] = None if fit is None else {"omega0": fit.omega0, "v_omega": fit.velocity}
    out["sine_fit"] = fits
    if res.fit is not None:
        out["sine_fit"]["band_over_zone"] = [float(res.fit.k.min() * l0 / np.pi), float(res.fit.k.max() * l0 / np.pi)]
        out["sine_fit"]["window"] = res.t_window
        out["sine_fit"]["n_window_samples"] = int(res.spectrum.omega.size)
        out["sine_fit"]["field"] = res.field_kind
    rc = res.ridge_check
    out["ridge"] = None if rc is None else {
        "rms_percent": rc.rms_percent, "max_percent": rc.max_percent, "rms_bins": rc.rms_bins,
        "max_bins": rc.max_bins, "v_long_ridge": rc.v_long_ridge, "n_long": rc.n_long}
    sig = res.signals
    out["signals"] = [{"z_over_l0": s.z_over_l0, "arrival": s.arrival, "peak_time": s.peak_time,
                       "peak_height": s.peak_height, "unit": "sigma0" if s.relative else "Pa"} for s in sig]
    out["contacts"] = contact_census(run_dir) if run_dir else None
    return _clean(out)


def analyse_mode_wavelengths(run, res, positions: Sequence[float] = paper.WAVELENGTH_POSITIONS,
                             v0_paper: float = paper.V_OMEGA_PZ) -> Dict[str, object]:
    """V(z) by every method of :data:`SPEED_METHODS`, T by every definition of
    :data:`DURATIONS` and the wavelengths of section 3.4 at z/l0 = positions (RunData and
    its RunAnalysis)."""
    if res.track is None or res.profile is None:
        return {"reason": "the pulse was not tracked: " + "; ".join(r for _, r in res.missing)}
    l0, dt = run.params.l0, run.params.dt
    z_src = run.params.source_z(run.z[0])
    sel = res.track.layers
    z = run.z[sel]
    zq = z_src + np.asarray(positions, dtype=float) * l0
    per_sample = run.params.steps_per_sample or 1
    t_fine = chain_peak_times(run, sel, res.t_end, fine=True)
    times = {"five_layer": res.track.peaks.time, "centred": res.track.peaks.time,
             "linear_window": res.track.peaks.time, "sample_max": res.track.peaks.index * dt, "chain": t_fine,
             "mean_from_source": res.track.peaks.time, "mean_from_source_shifted": res.track.peaks.time}
    speeds = {}
    for name, _ in SPEED_METHODS:
        zz, vv = local_speed(z, times[name], name, z_source=z_src, dt=dt)
        speeds[name] = values_at(zq, zz, vv, 0.5 * l0)
    # the durations at the layers nearest the positions, on the stress relative to t = 0
    cols = np.array([int(np.argmin(np.abs(run.z - q))) for q in zq])
    ref = chain_reference(run)
    # a position is measured where its layer is a tracked one (mobile, its peak inside the record)
    inside = (np.abs(run.z[cols] - zq) <= 0.5 * l0) & np.isin(cols, sel)
    x = res.track.sign * (grun.wave_stress(run) - grun.wave_stress(run)[0])
    durations = {name: np.full(zq.size, np.nan) for name, _ in DURATIONS}
    durations_chain = {name: np.full(zq.size, np.nan) for name, _ in DURATIONS}
    no_duration = []
    for i in np.nonzero(inside)[0]:
        j = cols[i]
        for target, signal, step in ((durations, x[:, j], dt), (durations_chain, ref.stress[:, ref.columns(j)], ref.dt)):
            try:
                osc = first_oscillation(signal, step, t_end=res.t_end[j])
            except ValueError as exc:
                no_duration.append(f"z/l0 = {positions[i]:g}: {exc}")
                continue
            for name, _ in DURATIONS:
                target[name][i] = osc.duration(name)[0]
    v0 = {"fit": res.fit.velocity if res.fit is not None else res.theory.v_long, "lattice": res.theory.v_long,
          "paper": v0_paper}
    wl = analyse_wavelengths(speeds, durations, l0, v0)
    wl_chain = {name: speeds["chain"] * T / l0 for name, T in durations_chain.items()}
    not_measured = [f"z/l0 = {positions[i]:g}: outside the tracked layers" for i in np.nonzero(~inside)[0]]
    return _clean({
        "z_over_l0": list(positions), "v0": v0, "speeds": speeds, "durations": durations,
        "durations_chain": durations_chain, "lambda_vt": wl["lambda_vt"], "lambda_vt_chain": wl_chain,
        "lambda_k": wl["lambda_k"], "amplification": wl["amplification"],
        "paper_vt": list(paper.WAVELENGTH_VT_L0), "paper_vt_margin": paper.WAVELENGTH_VT_MARGIN_L0,
        "paper_k": list(paper.WAVELENGTH_K_L0),
        "paper_v_implied": paper_implied_speeds(paper.WAVELENGTH_K_L0, v0_paper),
        "dt_md": dt / per_sample, "dt": dt, "l0": l0, "not_measured": not_measured + no_duration,
    })


def _clean(obj):
    """JSON-able copy: numpy arrays and scalars to lists and floats, NaN to None."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_clean(v) for v in obj.tolist()]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return _f(obj)
    return obj


def analyse(runs: Mapping[str, List[dict]]) -> Dict[str, object]:
    """Results of the p_wave and s_wave studies (the first run of each)."""
    out: Dict[str, object] = {}
    for study, mode in (("p_wave", "P"), ("s_wave", "S")):
        lst = runs.get(study) or []
        if not lst:
            out[mode] = {"reason": f"no finished run of the study {study!r} in the tree"}
            continue
        out[mode] = analyse_mode(*analysed(str(lst[0]["dir"])), run_dir=str(lst[0]["dir"]))
    p = runs.get("p_wave") or []
    out["wavelengths"] = (analyse_mode_wavelengths(*analysed(str(p[0]["dir"]))) if p else
                          {"reason": "no finished run of the study 'p_wave' in the tree"})
    return out


# --------------------------------------------------------------------------- figures


def plot_signals(run, ax=None, positions: Sequence[float] = paper.FIG2_POSITIONS):
    """sigma/sigma0 (P) or sigma - sigma(0) (S, Pa) against t (ms) at z/l0 = positions (figure 2)."""
    ax = gfig.axes(ax, (6.4, 4.2))
    l0 = run.params.l0
    raw = grun.wave_stress(run)
    comp = grun.wave_stress_name(run)[1:]
    scaled = run.mode == "P"
    for zl in positions:
        j = grun.layer_at(run, zl)
        y = raw[:, j] / raw[0, j] if scaled else raw[:, j] - raw[0, j]
        ax.plot(run.t * 1e3, y, lw=1, label=f"z = {(run.z[j] - run.z[0]) / l0:.0f} l0")
    ax.set_xlim(0, FIG2_T_MAX * 1e3)
    ax.set_xlabel("t (ms)")
    ax.set_ylabel(f"sigma_{comp} / sigma0_{comp}" if scaled else f"sigma_{comp} - sigma_{comp}(t = 0) (Pa)")
    ax.legend(fontsize=8)
    return ax


def plot_speed(run, res, result_mode: Mapping[str, object], wavelengths: Optional[Mapping[str, object]] = None,
               ax=None, paper_v1: Optional[float] = None, paper_v: Optional[float] = None):
    """V(z) of the first peak against distance/l0 (figure 4): layer-to-layer (dots), five-layer
    weighted, the pre-loaded chain (lattice), V1 and the long-wave theories; the y axis is
    set by the weighted curve and the theory lines, so single-layer tracking spikes fall outside."""
    ax = gfig.axes(ax, (6.4, 4.2))
    l0 = run.params.l0
    z_src = run.params.source_z(run.z[0])
    axis = run.params.direction
    prof = res.profile
    th = result_mode["theory"]
    sel = res.track.layers
    t_chain = chain_peak_times(run, sel, res.t_end, fine=True)
    zc, vc = local_speed(run.z[sel], t_chain, "chain")
    dt = run.params.dt
    zm, vm = local_speed(run.z[sel], res.track.peaks.time, "mean_from_source_shifted", z_source=z_src, dt=dt)
    x = lambda zz: (np.asarray(zz) - z_src) / l0  # noqa: E731
    ax.plot(x(prof.raw_z), prof.raw_speed, ".", ms=2, color="0.65", label="layer to layer")
    ax.plot(x(prof.z), prof.speed, "-", color="tab:blue", lw=1.5, label="ours, five-layer weighted")
    ax.plot(x(zc), vc, "--", color="k", lw=0.8, label="pre-loaded layer chain (lattice)")
    near = x(zm) >= 5   # t - dt -> 0 at the source
    ax.plot(x(zm)[near], vm[near], "-.", color="tab:brown", lw=0.8,
            label=f"z / (t - {dt * 1e6:g} us): mean from the source, time origin moved after the fact")
    ax.axhline(result_mode["V1"]["value"], ls="--", color="tab:blue", lw=0.8,
               label=f"V1 linear fit {result_mode['V1']['value']:.5g} m/s")
    ax.axhline(th["v_long"], color="tab:green", lw=1.2, label=f"lattice long-wave {th['v_long']:.5g} m/s")
    ax.axhline(th["v_eq10_paper_d"], color="tab:red", lw=0.8, ls=":",
               label=f"eq. 10, l = 2a: {th['v_eq10_paper_d']:.5g} m/s (paper's V{run.mode.lower()}z)")
    tops = [th["v_long"], th["v_eq10_paper_d"], result_mode["V1"]["value"]]
    if paper_v1 is not None:
        ax.axhline(paper_v1, color="tab:red", lw=0.8, ls="--", label=f"paper V{run.mode.lower()}1 = {paper_v1:g} m/s")
        tops.append(paper_v1)
    lows = [float(np.min(prof.speed))]
    if wavelengths is not None and "paper_v_implied" in wavelengths:
        pv = np.asarray(wavelengths["paper_v_implied"], dtype=float)
        ax.plot(wavelengths["z_over_l0"], pv, "x", color="tab:red", ms=7,
                label="paper: V behind its lambda(k) values")
        lows.append(float(np.nanmin(pv)))
    if paper_v is not None:
        ax.plot([20], [paper_v], "s", mfc="none", color="tab:red", ms=7, label=f"paper: {paper_v:g} m/s at z/l0 ~ 20")
    lo, hi = min(lows), max(tops)
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0, x(run.z[sel[-1]]) + 2)
    ax.set_xlabel(f"{axis} / l0 (distance from the source)")
    ax.set_ylabel("V of the first peak (m/s)")
    ax.legend(fontsize=6.5, loc="lower right")
    return ax


def plot_dispersion(run, res, ax=None, label: str = ""):
    """|F(omega, k)| of the 2D FFT with the exact lattice branch at +-k, the ridge over the
    sine fit's band and the sine fit (figure 5); omega range 1.3 x the branch maximum."""
    ax = gfig.axes(ax, (6.4, 4.6))
    th = res.theory
    l0 = run.params.l0
    kk = np.concatenate([-th.k_axis[::-1], th.k_axis])
    curves = [(kk, np.concatenate([th.lattice_branches[::-1, i], th.lattice_branches[:, i]]), f"{lab} (exact)")
              for i, lab in enumerate(th.branch_labels)]
    k = res.spectrum.k
    shown = k > 0
    fit = res.fit if th.is_sine else None
    if res.fit is not None:
        shown &= (k >= res.fit.k.min()) & (k <= res.fit.k.max())
    top = 1.3 * float(np.max(th.lattice_branches))
    disp.plot_map(res.spectrum, ax=ax, theory=curves, ridge_omega=np.where(shown, res.ridge, np.nan), fit=fit,
                  omega_range=(0, min(top, float(res.spectrum.omega[-1]))))
    ax.set_xlim(-np.pi / l0, np.pi / l0)
    ax.set_xlabel(f"k (1/m), along {run.params.direction}; zone edge pi/l0 = {np.pi / l0:.4g} 1/m")
    ax.set_ylabel("omega (1/s)")
    if label:
        ax.set_title(label, fontsize=9)
    return ax


def plot_wavelengths(wl: Mapping[str, object], ax=None):
    """lambda/l0 against z/l0 (section 3.4): the paper's V T (error bars +-1) and k(V)
    values, ours with T = the first full oscillation and the first lobe, and k(V)
    (group velocity, V0 of the sine fit) from the local and the mean speed."""
    ax = gfig.axes(ax, (6.4, 4.2))
    z = np.asarray(wl["z_over_l0"], dtype=float)
    f = lambda a: np.asarray([np.nan if v is None else v for v in a], dtype=float)  # noqa: E731
    ax.errorbar(z, wl["paper_vt"], yerr=wl["paper_vt_margin"], fmt="s", color="k", mfc="none", capsize=3,
                label="paper, V T (+-1)")
    ax.plot(z, wl["paper_k"], "o", color="k", mfc="none", label="paper, 2 pi / k(V)")
    ax.plot(z, f(wl["lambda_vt"]["full"]), "s-", color="tab:blue", ms=4, label="ours, V T, T = first full oscillation")
    ax.plot(z, f(wl["lambda_vt"]["level"]), "s--", color="tab:blue", mfc="none", ms=4,
            label="ours, V T, T = first lobe (1 % to 1 %)")
    g = wl["lambda_k"]["group"]["fit"]
    ax.plot(z, f(g["five_layer"]), "o-", color="tab:red", ms=4,
            label="ours, 2 pi / k(V), V local (five-layer), V0 of our fit")
    ax.plot(z, f(g["mean_from_source_shifted"]), "o--", color="tab:red", mfc="none", ms=4,
            label=f"ours, 2 pi / k(V), V = z / (t - {wl['dt'] * 1e6:g} us) (origin moved after the fact)")
    ax.set_xlabel("z / l0")
    ax.set_ylabel("lambda / l0")
    ax.set_ylim(0, None)
    ax.legend(fontsize=7)
    return ax


def plot(result: Mapping[str, object], runs: Mapping[str, List[dict]], out_dir: str) -> List[str]:
    """waves_signals.png (figure 2), waves_speed.png (figure 4), waves_dispersion.png
    (figure 5) and waves_wavelengths.png (section 3.4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    have = {mode: (runs.get(study) or [None])[0] for study, mode in (("p_wave", "P"), ("s_wave", "S"))}
    have = {mode: analysed(str(r["dir"])) for mode, r in have.items() if r is not None and "theory" in result[mode]}
    files = []

    def save(fig, name):
        fig.savefig(os.path.join(out_dir, name), dpi=120, bbox_inches="tight")
        plt.close(fig)
        files.append(name)

    if have:
        fig, axs = plt.subplots(1, len(have), figsize=(6.2 * len(have), 4.0), squeeze=False)
        for ax, (mode, (run, res)) in zip(axs[0], have.items()):
            plot_signals(run, ax=ax)
            ax.set_title(("Figure 2: P wave, normal stress" if mode == "P" else
                          "S wave (no figure in the paper), shear stress") + " at z/l0 = 10, 80, 150", fontsize=9)
        save(fig, "waves_signals.png")

        tracked = {m: v for m, v in have.items() if v[1].profile is not None}
        if tracked:
            fig, axs = plt.subplots(1, len(tracked), figsize=(6.4 * len(tracked), 4.6), squeeze=False)
            for ax, (mode, (run, res)) in zip(axs[0], tracked.items()):
                plot_speed(run, res, result[mode], result.get("wavelengths") if mode == "P" else None, ax=ax,
                           paper_v1=paper.VP1 if mode == "P" else paper.VS1,
                           paper_v=paper.V_OMEGA_PZ_AT_20 if mode == "P" else None)
                ax.set_title(f"Figure 4: speed of the first peak, {mode} wave along z", fontsize=9)
            save(fig, "waves_speed.png")

        spec = {m: v for m, v in have.items() if v[1].spectrum is not None}
        if spec:
            fig, axs = plt.subplots(1, len(spec), figsize=(6.4 * len(spec), 4.8), squeeze=False)
            for ax, (mode, (run, res)) in zip(axs[0], spec.items()):
                plot_dispersion(run, res, ax=ax, label=f"Figure 5 ({'left' if mode == 'P' else 'right'}): "
                                                        f"{mode} wave along z, |F(omega, k)| of the {res.field_kind}")
            save(fig, "waves_dispersion.png")
    wl = result.get("wavelengths") or {}
    if "lambda_vt" in wl:
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        plot_wavelengths(wl, ax=ax)
        ax.set_title("Section 3.4: wavelength of the P pulse (no figure in the paper)", fontsize=9)
        save(fig, "waves_wavelengths.png")
    return files


# --------------------------------------------------------------------------- markdown

# --------------------------------------------------------------------------- verdicts

Verdict = _common.Verdict


def verdict_signal_trend(signals: Sequence[Mapping[str, float]], dt: float) -> Verdict:
    """Section 3.1's description of figure 2 against the signals at increasing z: "an increase in
    stress with a time delay and also with smaller amplitude and a slower rate of change".

    signals: dicts with z_over_l0, arrival, peak_time (s) and peak_height, by increasing z.
    A delay or a longer rise counts when it exceeds the sample interval dt (the arrival is a
    linear and the peak a parabolic interpolation between samples, each better than dt); a
    smaller peak when the drop exceeds the parabola's height error, (dt/sigma)^2/8 of the
    height for a lobe of width sigma (test_study_damping's Gaussian), sigma taken as a third
    of the rise time (a Gaussian rises from 1 % to its top in 3 sigma).
    """
    s = list(signals)
    if len(s) < 2:
        return Verdict(False, "not measured: fewer than two positions")
    fails = []
    for a, b in zip(s[:-1], s[1:]):
        pair = f"z/l0 = {a['z_over_l0']:g} to {b['z_over_l0']:g}"
        ra, rb = a["peak_time"] - a["arrival"], b["peak_time"] - b["arrival"]
        err = sum(abs(x["peak_height"]) * (3 * dt / max(r, dt)) ** 2 / 8 for x, r in ((a, ra), (b, rb)))
        if not b["arrival"] - a["arrival"] > dt:
            fails.append(f"no delay beyond dt from {pair}")
        if not abs(a["peak_height"]) - abs(b["peak_height"]) > err:
            fails.append(f"no smaller peak beyond its interpolation error from {pair}")
        if not rb - ra > dt:
            fails.append(f"no slower rise beyond dt from {pair}")
    basis = (f"thresholds: a delay and a longer rise beyond the sample interval {dt * 1e6:g} us, a drop beyond "
             "the peak's interpolation error")
    if not fails:
        return Verdict(True, f"later, smaller and slower at every step in z, as the paper describes ({basis})")
    return Verdict(False, "not as the paper describes: " + "; ".join(fails) + f" ({basis})")


def verdict_structure(census: Mapping[str, float]) -> Verdict:
    """Does the contact structure change during the wave (contacts.dat)? Counts are exact, so
    the threshold is none: one contact opened, closed or sliding is a change."""
    changed = census["contacts_max"] - census["contacts_min"]
    if changed == 0 and census["sliding_max"] == 0:
        return Verdict(True, "no contact opens, closes or slides (threshold: none, the counts are exact): the "
                             "structure does not change (section 2.2), the response is that of the linear contact law")
    return Verdict(False, f"the contact count varies by {changed:.0f} and up to {census['sliding_max']:.0f} contacts "
                          "slide (threshold: none, the counts are exact): the structure changes during the wave")


def verdict_largest(diffs: Sequence[Tuple[str, Optional[float]]], threshold_percent: float, against: str,
                    basis: str) -> Verdict:
    """The largest |difference| (percent) of labelled rows against a threshold."""
    d = [(lab, x) for lab, x in diffs if x is not None]
    if not d:
        return Verdict(False, f"against {against}: not measured")
    lab, x = max(d, key=lambda r: abs(r[1]))
    v = _common.agreement(x, threshold_percent, basis=basis)
    word = "every row " + v.text if v.holds else f"the largest ({lab}) {v.text}"
    return Verdict(v.holds, f"against {against}, {word}")


def verdict_positions(ours: Sequence[Optional[float]], ref: Sequence[float], tol: Sequence[float],
                      z: Sequence[float]) -> Verdict:
    """At how many positions |ours - ref| <= tol (None: not measured there); ``holds`` when
    it does at every measured position and at least one is measured."""
    measured = [i for i, o in enumerate(ours) if o is not None]
    ok = [i for i in measured if abs(ours[i] - ref[i]) <= tol[i]]
    missing = [f"{z[i]:g}" for i in range(len(ours)) if ours[i] is None]
    tail = f", not measured at z/l0 = {_common.listing(missing)}" if missing else ""
    n = len(measured)
    if n and len(ok) == n:
        return Verdict(True, f"reproduced at {n} of {n} positions measured{tail}")
    if not ok:
        return Verdict(False, f"reproduced at none of the {n} positions measured{tail}")
    where = _common.listing(f"{z[i]:g}" for i in ok)
    return Verdict(False, f"reproduced at {len(ok)} of {n} positions measured (z/l0 = {where}){tail}")


def paper_speed_precision(lambda_k_over_l0: Sequence[float], v0: float,
                          half_unit: float = WAVELENGTH_K_HALF_UNIT) -> np.ndarray:
    """How precisely the paper's printed lambda = 2 pi/k (l0) fix the V behind them (m/s):
    |dV/dlambda| half_unit of V = V0 cos(pi/lambda), i.e. V0 sin(pi/lambda) pi/lambda^2 half_unit."""
    lam = np.asarray(lambda_k_over_l0, dtype=float)
    return v0 * np.sin(np.pi / lam) * np.pi / lam ** 2 * half_unit


def _fmt(x, digits: int = 6) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def _fp(p) -> str:
    return "n/a" if p is None else f"{p:+.2f} %"


def _row(label, paper_value, ours, theory_value, note, digits=6):
    return (f"| {label} | {_fmt(paper_value, digits)} | {_fmt(ours, digits)} | {_fp(_pct(ours, paper_value))} | "
            f"{_fmt(theory_value, digits)} | {_fp(_pct(ours, theory_value))} | {note} |")


def _signals_markdown(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """Signals (section 3.1, figure 2)."""
    P = result.get("P", {})
    S = result.get("S", {})
    lines: List[str] = []
    lines += ["### Signals (section 3.1, figure 2)", ""]
    if "waves_signals.png" in fig:
        lines += [f"![figure 2: stress at z/l0 = 10, 80, 150]({fig['waves_signals.png']})", ""]
    lines += ["The paper prints no number for figure 2 (axis 0.99 ... 1.03 sigma0, 0 ... 1.4 ms); it describes the "
              "signals: with distance the stress rises later, to a smaller peak, more slowly. Ours:", "",
              "| wave | z/l0 | first arrival, 1 % (ms) | first peak (ms) | rise time (us) | first-peak height |",
              "| --- | --- | --- | --- | --- | --- |"]
    for mode, R in (("P", P), ("S", S)):
        for s in R.get("signals", []):
            h = f"{1 + s['peak_height']:.5f} sigma0" if s["unit"] == "sigma0" else f"{s['peak_height']:.4g} Pa"
            lines.append(f"| {mode} | {s['z_over_l0']:.0f} | {s['arrival'] * 1e3:.4f} | {s['peak_time'] * 1e3:.4f} | "
                         f"{(s['peak_time'] - s['arrival']) * 1e6:.1f} | {h} |")
    sP = P.get("signals", [])
    if sP:
        top = 1 + sP[0]["peak_height"]
        axis = ("lies inside the paper's axis (below" if top < FIG2_SIGMA_MAX else "lies above the top of the paper's axis (")
        lines += ["", f"The P peak goes from {1 + sP[0]['peak_height']:.4f} to {1 + sP[-1]['peak_height']:.4f} "
                      f"sigma0 and its rise time from {(sP[0]['peak_time'] - sP[0]['arrival']) * 1e6:.0f} to "
                      f"{(sP[-1]['peak_time'] - sP[-1]['arrival']) * 1e6:.0f} us: {verdict_signal_trend(sP, P['dt'])}; "
                      f"the z/l0 = {sP[0]['z_over_l0']:g} peak {axis} {FIG2_SIGMA_MAX} sigma0)."]
    cc = P.get("contacts")
    if cc:
        lines.append(f"Contacts during the P wave (contacts.dat, {cc['n_samples']} samples): "
                     f"{cc['contacts_min']:.0f} ... {cc['contacts_max']:.0f} contacts, at most "
                     f"{cc['sliding_max']:.0f} sliding, coordination of the mobile particles "
                     f"{cc['coordination_min']:.4f} ... {cc['coordination_max']:.4f}: {verdict_structure(cc)}.")
    lines.append("")
    return lines


def _speeds_markdown(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """Wave speeds (section 3.3, figure 4)."""
    P = result.get("P", {})
    S = result.get("S", {})
    lines: List[str] = []
    lines += ["### Wave speeds (section 3.3, figure 4)", ""]
    if "waves_speed.png" in fig:
        lines += [f"![figure 4: V(z) of the first peak]({fig['waves_speed.png']})", ""]
    lines += ["| quantity | paper | ours | ours vs paper | theory | ours vs theory | theory used, explanation |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for mode, R, p_v1, p_v in (("P", P, paper.VP1, paper.VPZ), ("S", S, paper.VS1, paper.VSZ)):
        if "theory" not in R:
            continue
        th = R["theory"]
        v1 = R["V1"]
        if v1 is not None:
            lines.append(_row(f"V{mode.lower()}1, linear fit of the first-peak z(t), layers "
                              f"{v1['first_layer']}..{v1['last_layer']} (m/s)", p_v1, v1["value"], v1["chain"],
                              f"chain V1 on the same layers; the peak is slower than the long-wave speed "
                              f"{th['v_long']:.5g} m/s by {_fp(_pct(v1['value'], th['v_long']))} because it "
                              "accelerates (figure 4); fitted to layer " + ", ".join(
                                  f"{hi}: {v:.5g}" for hi, v in v1["to_layer"].items()), 5))
        fr = R["front_speed"]
        if fr is not None and fr["value"] is not None:
            lines.append(_row(f"V{mode.lower()}z: front speed, fit z = z0 + V t + b t^(1/3) of 5 % arrivals (m/s)",
                              p_v, fr["value"], th["v_long"],
                              f"lattice long-wave speed at the contact distance (= eq. 10 with l = d_c); the paper's "
                              f"{p_v:g} is eq. 10 with l = 2a ({th['v_eq10_paper_d']:.5g} m/s), ours l = 2a (1 - 1e-3): "
                              f"{_fp(_pct(th['v_long'], th['v_eq10_paper_d']))}; the pre-load f0/d lowers it by "
                              f"{_fp(_pct(th['v_long_preload'], th['v_long']))} more (chain {th['v_long_preload']:.5g} "
                              f"m/s, ours {_fp(_pct(fr['value'], th['v_long_preload']))} from it)", 5))
        elif fr is not None:
            lines.append(f"| V{mode.lower()}z front speed | {p_v:g} | not measured: {fr['reason']} | | | | |")
    wl = result.get("wavelengths", {})
    if "speeds" in wl:
        i20 = list(wl["z_over_l0"]).index(20) if 20 in wl["z_over_l0"] else None
        if i20 is not None:
            v20 = wl["speeds"]["five_layer"][i20]
            mean20 = wl["speeds"]["mean_from_source"][i20]
            spread = _method_spread(wl)[i20]
            tol = V20_HALF_UNIT + (0.0 if spread is None or v20 is None else spread / 100 * v20)
            v = _common.absolute_agreement(None if v20 is None else v20 - paper.V_OMEGA_PZ_AT_20, tol, "m/s", 3,
                                           "half a unit of the paper's '208' plus the spread of our local-slope "
                                           "methods")
            lines.append(_row("V(z/l0 = 20) of the P peak, five-layer weighted (figure 4's recipe, m/s)",
                              paper.V_OMEGA_PZ_AT_20, v20, wl["speeds"]["chain"][i20],
                              f"{v}; the theory column is the pre-loaded chain sampled every MD step (lattice "
                              f"theory); the mean speed from the source "
                              f"z/t_peak is {_fmt(mean20, 5)} m/s ({_fp(_pct(mean20, paper.V_OMEGA_PZ_AT_20))}); "
                              "see 'Wavelengths' below", 5))
    lines.append("")
    return lines


def _dispersion_markdown(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The dispersion relation (section 3.4, figure 5)."""
    P = result.get("P", {})
    S = result.get("S", {})
    lines: List[str] = []
    lines += ["### Dispersion relation (section 3.4, figure 5)", ""]
    if "waves_dispersion.png" in fig:
        lines += [f"![figure 5: dispersion maps of the P and S waves]({fig['waves_dispersion.png']})", ""]
    band = P.get("sine_fit", {}).get("band_over_zone")
    if band:
        lines.append(f"2D FFT of the {P['sine_fit']['field']} of all {P['n_layers']} layers over "
                     f"{P['sine_fit']['window'] * 1e3:.4g} ms ({P['sine_fit']['n_window_samples']} samples, before the "
                     "far-end reflection; the paper: 200 layers x 1200 samples); ridge omega_max(k) with phi = 4 as "
                     "the paper, sine fit combining the column and the row ridge over the excited band "
                     f"k = {band[0]:.3f} ... {band[1]:.3f} pi/l0 (granwave.report). The minimal wavelength is 2 l0: "
                     "the branch ends at k = pi/l0, where the ridge meets it.")
        lines.append("")
    lines += ["| quantity | paper | ours | ours vs paper | theory | ours vs theory | theory used, explanation |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for mode, R, p_w, p_vw in (("P", P, paper.OMEGA0_PZ, paper.V_OMEGA_PZ), ("S", S, paper.OMEGA0_SZ, paper.V_OMEGA_SZ)):
        if "theory" not in R:
            continue
        th = R["theory"]
        for key, what in (("fft", "d omega = 2 pi/(N dt)"), ("paper_spacing", "paper's d omega = 2 pi/t_max")):
            f = R["sine_fit"].get(key)
            if f is None:
                continue
            lines.append(_row(f"omega0 {mode} of the sine fit, {what} (1/s)", p_w, f["omega0"], th["omega0"],
                              f"lattice omega(pi/l0) = layer_chain_omega0 (independent of d); with the pre-load "
                              f"2 sqrt(K/m) = {th['omega0_preload']:.6g} ({_fp(_pct(f['omega0'], th['omega0_preload']))})"))
        for key, what in (("fft", "d omega = 2 pi/(N dt)"), ("paper_spacing", "paper's spacing")):
            f = R["sine_fit"].get(key)
            if f is None:
                continue
            lines.append(_row(f"V_omega {mode} = omega0 l0/2, {what} (m/s)", p_vw, f["v_omega"], th["v_omega"],
                              f"lattice omega0 l0/2; the paper's l0 is d/sqrt 2 with d = 2a ({p_w:g} x "
                              f"{paper.RADIUS * np.sqrt(2):.6g}/2 = {p_w * paper.RADIUS * np.sqrt(2) / 2:.5g}), our l0 "
                              f"{_fp(_pct(P['l0'], paper.RADIUS * np.sqrt(2)))} from it; pre-loaded chain "
                              f"{th['v_long_preload']:.5g} ({_fp(_pct(f['v_omega'], th['v_long_preload']))})", 5))
        r = R.get("ridge")
        if r is not None:
            lines.append(f"| ridge vs the exact {mode} branch, no fit | | rms {r['rms_percent']:.2g} %, max "
                         f"{r['max_percent']:.2g} % | | | | {r['rms_bins']:.2f} and {r['max_bins']:.2f} frequency bins; "
                         f"long-wave slope of the ridge {r['v_long_ridge']:.5g} m/s |")
    lines += ["", dispersion_summary(P, S), ""]
    return lines


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    """The section of doc/reproduction.md for sections 3.1, 3.3 and 3.4 along z."""
    fig = {os.path.basename(f): f for f in figures}
    P, S = result.get("P", {}), result.get("S", {})
    lines = ["## P and S waves along z: signals, speeds, dispersion, wavelengths (sections 3.1, 3.3, 3.4)", ""]
    if "theory" not in P:
        lines.append(f"Not measured: {P.get('reason', 'no P-wave run')}.")
        return "\n".join(lines) + "\n"
    lines += [
        f"Runs: `p_wave` (step shift of the source layer along z, Delta/d = 1e-4, held) and `s_wave` (along x), "
        f"{P['n_layers']} layers (layer 0 the source, the last one held), {P['n_samples']} samples of "
        f"{P['dt'] * 1e6:g} us; l0 = {P['l0']:.6g} m (contact distance d = {P['theory']['contact_distance']:.6g} m = "
        f"2a (1 - 1e-3)). Theory: the exact lattice at that contact distance; eq. 10 with the paper's l = d = 2a; "
        "and the layer chain of the pre-loaded packing: a plane wave along z moves whole layers, coupled by "
        "K = sum_c [kn (n.e)^2 - (f0/d) (1 - (n.e)^2)] per particle, the static contact force "
        f"f0 = kn delta = {float(P['theory']['overlap']) * 1e5:.3g} N lowering the transverse stiffness "
        f"(K = {P['theory']['springs_preload'][0]:.6g} N/m for P, "
        + (f"{S['theory']['springs_preload'][0]:.6g} N/m for S" if "theory" in S else "S not run")
        + "). The chain's step response, tracked by the same code on the same layers, is the lattice's "
        "prediction for V1, V(z) and the durations.", ""]
    lines += _signals_markdown(result, fig)
    lines += _speeds_markdown(result, fig)
    lines += _dispersion_markdown(result, fig)
    lines += _wavelength_markdown(result.get("wavelengths", {}), fig)
    return "\n".join(lines).rstrip() + "\n"


def dispersion_summary(P: Mapping[str, object], S: Mapping[str, object]) -> str:
    """The verdicts under the dispersion table: our sine fits (omega0 and V_omega, both
    spacings) against the paper's values, the lattice and the pre-loaded chain, and our front
    speed against our sine fit, each at the paper's own fit-vs-theory difference of the mode."""
    out = []
    for mode, R, p_w, p_vw, p_v in (("P", P, paper.OMEGA0_PZ, paper.V_OMEGA_PZ, paper.VPZ),
                                     ("S", S, paper.OMEGA0_SZ, paper.V_OMEGA_SZ, paper.VSZ)):
        if "theory" not in R:
            continue
        th = R["theory"]
        thr = PAPER_FIT_VS_THEORY_PERCENT[mode]
        basis = (f"the paper's own V_omega = {p_vw:g} against its Vpz = {p_v:g} m/s, which it calls perfect "
                 "agreement" if mode == "P" else
                 f"the paper's own V_omega = {p_vw:g} against its Vsz = {p_v:g} m/s")
        fits = [(key, what, (R.get("sine_fit") or {}).get(key)) for key, what in
                (("fft", "exact spacing"), ("paper_spacing", "paper's spacing"))]
        fits = [(k, w, f) for k, w, f in fits if f]
        if not fits:
            continue
        vs_paper = [(f"omega0, {w}", _pct(f["omega0"], p_w)) for _, w, f in fits] + \
                   [(f"V_omega, {w}", _pct(f["v_omega"], p_vw)) for _, w, f in fits]
        vs_lattice = [(f"omega0, {w}", _pct(f["omega0"], th["omega0"])) for _, w, f in fits] + \
                     [(f"V_omega, {w}", _pct(f["v_omega"], th["v_omega"])) for _, w, f in fits]
        vs_chain = [(f"omega0, {w}", _pct(f["omega0"], th["omega0_preload"])) for _, w, f in fits] + \
                   [(f"V_omega, {w}", _pct(f["v_omega"], th["v_long_preload"])) for _, w, f in fits]
        parts = [str(verdict_largest(vs_paper, thr, "the paper", basis)),
                 str(verdict_largest(vs_lattice, thr, "the lattice at our contact distance", "")),
                 str(verdict_largest(vs_chain, thr, "the pre-loaded chain", ""))]
        nw = (R.get("sine_fit") or {}).get("n_window_samples")
        if nw and any(k == "paper_spacing" for k, _, _ in fits):
            parts[-1] += (f" (the paper's spacing 2 pi/t_max = 2 pi/((N - 1) dt) raises omega0 by 1/(N - 1) = "
                          f"{100 / (nw - 1):.3f} % by construction, N = {nw})")
        text = f"{mode}: our sine fits, " + "; ".join(parts) + "."
        fr = R.get("front_speed") or {}
        fft = (R.get("sine_fit") or {}).get("fft")
        if fr.get("value") is not None and fft:
            paper_gap = _pct(p_v, p_vw)
            v = _common.agreement(_pct(fr["value"], fft["v_omega"]), thr)
            text += (f" Our front speed against our sine fit's V_omega: {v}; the paper's Vpz against its V_omega: "
                     f"{paper_gap:+.3f} %.")
        out.append(text)
    return " ".join(out)


def _method_spread(wl: Mapping[str, object]) -> List[Optional[float]]:
    """Per position, the largest |difference| (percent) of the local-slope V(z) methods from the
    finely sampled chain: the resolution of our local V there."""
    out = []
    for i in range(len(wl["z_over_l0"])):
        d = [_pct(wl["speeds"][m][i], wl["speeds"]["chain"][i]) for m in LOCAL_SPEED_METHODS]
        d = [abs(x) for x in d if x is not None]
        out.append(max(d) if d else None)
    return out


def _pct_range(values, refs) -> str:
    """'+0.91 % ... +2.77 %': the smallest and largest difference (percent) over the positions measured."""
    d = [_pct(v, r) for v, r in zip(values, refs)]
    d = [x for x in d if x is not None]
    return "n/a" if not d else f"{_fp(min(d))} ... {_fp(max(d))}"


def _cells(values, digits=3, paper_values=None) -> List[str]:
    out = []
    for i, v in enumerate(values):
        c = _fmt(v, digits)
        if paper_values is not None and v is not None:
            c += f" ({_fp(_pct(v, paper_values[i]))})"
        out.append(c)
    return out


def _md_explained(wl: Mapping[str, object], spread: Sequence[Optional[float]]) -> Tuple[List[str], Optional[float]]:
    """What of the paper's V and lambda the lattice explains; and the largest spread (%) of our V's methods."""
    z = wl["z_over_l0"]
    n = len(z)
    five = wl["speeds"]["five_layer"]
    lk = wl["lambda_k"]["group"]["fit"]["five_layer"]
    pv = wl["paper_v_implied"]
    amp = wl["amplification"]
    lines: List[str] = []
    ch_spread = max((x for x in spread if x is not None), default=None)
    off = [_pct(pv[i], five[i]) for i in range(n)]
    both = [i for i in range(n) if spread[i] is not None and off[i] is not None]
    lattice_not_paper = bool(both) and all(spread[i] < abs(off[i]) for i in both)
    lines += ["", "What is explained, and what is not. The local-slope methods (the table below) agree with the "
                  "pre-loaded layer chain (lattice theory, sampled every MD step) to "
              + ("n/a" if ch_spread is None else f"{ch_spread:.2f} %") + "; the paper's V is "
              f"{_pct_range(pv, five)} from our five-layer V, "
              + ("farther than that spread at every position: our local V is the lattice's, the paper's is not, "
                 "and its difference from the lattice is not explained here. " if lattice_not_paper else
                 "within that spread at some position: there the paper's V cannot be told from the lattice's. ")
              + 
              "Its lambda = 2 pi/k follows from its V: the inversion amplifies V by (V0/lambda) d lambda/dV = "
              + ", ".join(_fmt(a, 3) for a in amp)
              + " at the five positions (1 % of V0 moves lambda by that many %, the paper's 'too large error margin' "
              f"far from the source), so our {_pct_range(five, pv)} in V become {_pct_range(lk, wl['paper_k'])} "
              "in lambda. lambda = V T depends on V only linearly (for T see 'Which T' below).", ""]
    return lines, ch_spread


def _md_which_t(wl: Mapping[str, object], ch_spread: Optional[float]) -> List[str]:
    """lambda = V T for each reading of the first pulse's duration, ours and the chain's."""
    z = wl["z_over_l0"]
    n = len(z)
    lines = ["**Which T.** lambda = V T (five-layer V) for each reading of the first pulse's duration; "
              "the chain column is the lattice (pre-loaded chain, same definition, its own V):", "",
              "| T | " + " | ".join(f"z/l0 = {x:g}" for x in z) + " |", "| --- |" + " --- |" * n,
              "| paper V T | " + " | ".join(f"{x:g} +- 1" for x in wl["paper_vt"]) + " |"]
    for name, what in DURATIONS:
        ours = wl["lambda_vt"][name]
        ch = wl["lambda_vt_chain"][name]
        T = wl["durations"][name]
        lines.append(f"| {what} | " + " | ".join(
            f"{_fmt(ours[i], 3)} (T {_fmt(None if T[i] is None else T[i] * 1e6, 3)} us; chain {_fmt(ch[i], 3)})"
            for i in range(n)) + " |")
    devs = [abs(_pct(wl["lambda_vt"][nm][i], wl["lambda_vt_chain"][nm][i]) or 0.0)
            for nm, _ in DURATIONS for i in range(n)]
    same = ch_spread is not None and max(devs) <= ch_spread
    lines += ["", f"The chain's V T differ from ours by at most {max(devs):.2f} % over every reading, "
              + (f"within the {ch_spread:.2g} % spread of our V (the threshold): the durations are the lattice's."
                 if same else f"more than the {_fmt(ch_spread, 2)} % spread of our V (the threshold): the durations "
                              "are not the lattice's alone."), ""]
    return lines


def _md_which_v(wl: Mapping[str, object], pv_tol: Sequence[float], lk_tol: Sequence[float]) -> List[str]:
    """V(z) by each peak-picking method, lambda = 2 pi/k from each, and the inversion with other V0."""
    z = wl["z_over_l0"]
    n = len(z)
    g = wl["lambda_k"]["group"]
    v0 = wl["v0"]
    pv = wl["paper_v_implied"]
    lines = ["**Which V(z).** Our V(z) by each peak-picking method (against the V behind the paper's lambda), "
              "and lambda = 2 pi/k(V) (group velocity, V0 of our fit) from each:", "",
              "| V(z) method | " + " | ".join(f"z/l0 = {x:g}" for x in z) + " | verdict |",
              "| --- |" + " --- |" * (n + 1),
              "| paper (behind its lambda) | " + " | ".join(
                  f"{pv[i]:.4g} m/s -> {wl['paper_k'][i]:g}" for i in range(n)) + " | |"]
    for name, what in SPEED_METHODS:
        v = wl["speeds"][name]
        lam = g["fit"][name]
        label = what + (" (a time origin moved by one sample after seeing the numbers; no method the paper states)"
                        if name == "mean_from_source_shifted" else "")
        verdict = verdict_positions(v, pv, [float(x) for x in pv_tol], z)
        lines.append(f"| {label} | " + " | ".join(
            f"{_fmt(v[i], 5)} m/s ({_fp(_pct(v[i], pv[i]))}) -> {_fmt(lam[i], 3)}" for i in range(n))
            + f" | {verdict} |")
    mean = wl["speeds"]["mean_from_source"]
    sh = wl["speeds"]["mean_from_source_shifted"]
    lines += ["", "Verdicts at the paper's precision alone (its lambda's digit carried to V). The sample maximum "
                  "without interpolation steps between "
              f"l0/(6 dt) = {wl['l0'] / (6 * wl['dt']):.4g} and l0/(7 dt) = {wl['l0'] / (7 * wl['dt']):.4g} m/s "
              "from layer to layer (the paper: 'a higher output frequency was needed'). A distance-over-time mean "
              "from the source, z/t_peak, is not the paper's stated method either; it is "
              + ", ".join(_fp(_pct(mean[i], pv[i])) for i in range(n))
              + " from the paper's V, and moving its time origin by one sample interval "
              f"({wl['dt'] * 1e6:g} us) brings it to " + ", ".join(_fp(_pct(sh[i], pv[i])) for i in range(n))
              + ": a shift chosen to fit the paper's numbers, which its text does not state, so it is no "
              "reproduction of its method.", "",
              "The inversion with other long-wave speeds V0, or with the phase velocity V0 sin(x)/x of the same "
              "branch instead of the group velocity (the paper's formula is the group one):", "",
              "| 2 pi/k(V) of the five-layer V | " + " | ".join(f"z/l0 = {x:g}" for x in z) + " |",
              "| --- |" + " --- |" * n]
    for inv in ("group", "phase"):
        for vk, what in (("fit", f"V0 = {v0['fit']:.5g} (our fit)"), ("lattice", f"V0 = {v0['lattice']:.5g} (lattice)"),
                         ("paper", f"V0 = {v0['paper']:.5g} (paper)")):
            lam = wl["lambda_k"][inv][vk]["five_layer"]
            lines.append(f"| {inv} velocity, {what} | " + " | ".join(_fmt(lam[i], 3) for i in range(n)) + " |")
    lam_p = wl["lambda_k"]["group"]["paper"]["five_layer"]
    pk_verdict = verdict_positions(lam_p, wl["paper_k"], lk_tol, z)
    lines += ["", f"With the paper's own V0 the group inversion of our V is {pk_verdict.text} of its lambda "
                  "(the thresholds above): "
              + ("with its V0 our V gives its lambda, so the V0 separates them." if pk_verdict.holds else
                 "the V0 does not close the gap."), ""]
    return lines


def _wavelength_markdown(wl: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    lines = ["### Wavelengths and V(z) (section 3.4)", ""]
    if "lambda_vt" not in wl:
        return lines + [f"Not measured: {wl.get('reason', 'no P-wave run')}.", ""]
    if "waves_wavelengths.png" in fig:
        lines += [f"![section 3.4: wavelengths]({fig['waves_wavelengths.png']})", ""]
    z = wl["z_over_l0"]
    n = len(z)
    g = wl["lambda_k"]["group"]
    v0 = wl["v0"]
    five = wl["speeds"]["five_layer"]
    lk = g["fit"]["five_layer"]
    pv = wl["paper_v_implied"]
    amp = wl["amplification"]
    spread = _method_spread(wl)
    # the thresholds, per position: the paper's printed precision plus our V's method spread
    pv_tol = paper_speed_precision(wl["paper_k"], paper.V_OMEGA_PZ)
    sp_rel = [0.0 if x is None else x / 100 for x in spread]
    v_tol = [float(pv_tol[i]) + sp_rel[i] * (five[i] or 0.0) for i in range(n)]
    lk_tol = [WAVELENGTH_K_HALF_UNIT + sp_rel[i] * (amp[i] or 0.0) * (lk[i] or 0.0) for i in range(n)]
    vt_tol = [wl["paper_vt_margin"] + sp_rel[i] * (wl["lambda_vt"]["full"][i] or 0.0) for i in range(n)]
    zs = ", ".join(f"{x:g}" for x in z)
    lines += [
        f"The paper estimates the wavelength of the P pulse at z/l0 = {zs} two ways, both from V(z), the speed of "
        "the first peak of figure 4 (\"a centre-weighted average over five layers\" of the layer-to-layer speed; it "
        f"prints V ~ {paper.V_OMEGA_PZ_AT_20:g} m/s at z/l0 ~ 20, and its lambda = 2 pi/k values give V = V0 cos(pi l0/lambda) "
        f"at every position, V0 = {paper.V_OMEGA_PZ:g} m/s): lambda = 2 pi/k with k = (2/l0) arccos(V/V(k = 0)), the "
        "inverse of the sine branch's group velocity V0 cos(k l0/2); and lambda = V T, T \"the duration of the first "
        "oscillation of a signal (based on first-arrival time - one per cent peak level)\", error margin +-1. Each "
        f"method redone on our run, V0 = {v0['fit']:.5g} m/s of our sine fit:", "",
        "| method | " + " | ".join(f"z/l0 = {x:g}" for x in z) + " | verdict |", "| --- |" + " --- |" * (n + 1),
        "| paper: V behind its lambda = 2 pi/k (m/s) | " + " | ".join(
            f"{pv[i]:.4g} +- {pv_tol[i]:.2g}" for i in range(n)) + " | |"]
    v_verdict = verdict_positions(five, pv, v_tol, z)
    lines.append("| ours: V, five-layer centre-weighted slope of the parabolic peak times (m/s) | "
                 + " | ".join(_cells(five, 5, pv)) + f" | {v_verdict} |")
    lines.append("| paper: lambda = 2 pi/k(V) (l0) | " + " | ".join(f"{x:g}" for x in wl["paper_k"]) + " | |")
    k_verdict = verdict_positions(lk, wl["paper_k"], lk_tol, z)
    lines.append("| ours: lambda = 2 pi/k(V), V as above | " + " | ".join(_cells(lk, 3, wl["paper_k"]))
                 + f" | {k_verdict} |")
    lines.append("| paper: lambda = V T (l0) | " + " | ".join(f"{x:g} +- {wl['paper_vt_margin']:g}"
                                                          for x in wl["paper_vt"]) + " | |")
    vt_verdicts = {}
    for name, what in DURATIONS:
        lam = wl["lambda_vt"][name]
        vt_verdicts[name] = verdict_positions(lam, wl["paper_vt"], vt_tol, z)
        lines.append(f"| ours: lambda = V T, T = {what} | " + " | ".join(_cells(lam, 3, wl["paper_vt"]))
                     + f" | {vt_verdicts[name]} |")
    lines += ["", "Thresholds, per position: for V, the precision with which the paper's printed lambda (one "
                  f"decimal, +-{WAVELENGTH_K_HALF_UNIT:g} l0) fixes the V behind it ("
              + ", ".join(f"{x:.2g}" for x in pv_tol) + " m/s); for lambda = 2 pi/k, half a unit of its printed "
              f"digit ({WAVELENGTH_K_HALF_UNIT:g} l0); for lambda = V T, its error margin +-{wl['paper_vt_margin']:g}; "
              "each plus our own resolution, the spread of the local-slope methods (" + ", ".join(
                  "n/a" if x is None else f"{x:.2g} %" for x in spread) + " of V, carried through the inversion "
              "for lambda = 2 pi/k).", ""]
    good_T = [what for name, what in DURATIONS if vt_verdicts[name].holds]
    lines.append(
        "Which of the paper's methods reproduce: its V(z) " + ("does" if v_verdict.holds else "does not")
        + f" ({v_verdict.text}; ours {_pct_range(five, pv)}), its "
        "lambda = 2 pi/k " + ("does" if k_verdict.holds else "does not")
        + f" ({k_verdict.text}; ours {_pct_range(lk, wl['paper_k'])}), and its lambda = V T "
        + (f"does with T = {_common.listing(good_T)}" if good_T else "does with none of the durations")
        + ". The paper's text does not say which duration its 'first oscillation' is (a lobe, or up, down and back "
        "to sigma0); the table gives each reading, and which one agrees is a finding about that reading, not a "
        "definition of the paper's.")
    explained, ch_spread = _md_explained(wl, spread)
    return lines + explained + _md_which_t(wl, ch_spread) + _md_which_v(wl, pv_tol, lk_tol)
