"""Analysis of one wave-propagation run: everything measured, in one :class:`RunAnalysis`.

:func:`analyse_run` measures, on a run read by :mod:`granwave.run`, the speeds
(peak tracking, V1, V(z), the front speed of a step; section 3.3), the
signals of figure 2, the dispersion (2D FFT, sine fit, ridge vs lattice;
section 3.4) and the wavelengths, against the theory of the run's
parameters (:mod:`granwave.theory`). Its stages, each a module's: the record
windows (:func:`granwave.windows.reads`), the dispersion
(:func:`granwave.dispersion.measure_dispersion`), the stress pulse
(:func:`granwave.pulse.measure_pulse`) and the lattice at what was measured
(:func:`granwave.theory.at_measured`). The writers of :mod:`granwave.report`
and :mod:`granwave.figures` format its result and measure nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, List, Optional, Tuple

import numpy as np

from . import columns as gcol
from . import dispersion as disp
from . import pulse as gpulse
from . import speed, windows
from .pulse import FRONT_ARRIVAL_FRACTION, front_speed_of
from .run import RunData, wave_signal, wave_signals
from .theory import PulseTheory, Theory, at_measured, theory_of

if TYPE_CHECKING:  # pragma: no cover
    from .coherence import CoherenceRecord, LayerCoherence, RidgeCutoff
    from .linearity import Linearity
    from .network import PackingTheory

__all__ = [
    "RunAnalysis",
    "analyse_run",
    "arrival_speed",
    "packing_of",
    "packing_window_theory",
    "packing_records",
    "PACKING_ARRIVAL_FRACTIONS",
    "NO_LATTICE",
]



@dataclass(frozen=True)
class RunAnalysis:
    """Everything measured from one run; a quantity that could not be
    measured is None and listed in ``missing`` as (quantity, reason)."""

    theory: Theory
    t_end: np.ndarray                       # (n_layers,) end of each layer's usable record (s)
    track: Optional[speed.PulseTrack]       # layers indexed in the run
    profile: Optional[speed.SpeedProfile]
    linear: Optional[speed.LinearFit]
    spectrum: Optional[disp.Spectrum]
    ridge: Optional[np.ndarray]
    band: Optional[disp.ExcitedBand]
    fit: Optional[disp.SineFit]
    fit_paper: Optional[disp.SineFit]
    t_window: float
    pulse: Optional[PulseTheory] = None
    wavelengths: List[Tuple[float, float, float, float]] = field(default_factory=list)
    missing: Tuple[Tuple[str, str], ...] = ()
    field_kind: str = "velocity"
    k_range_given: bool = False
    ridge_check: Optional[disp.RidgeComparison] = None
    signals: Tuple[speed.SignalSummary, ...] = ()    # figure 2's layers (:func:`pulse.summarise_signals`)
    # step source: (front fit, None) or (None, why not measured); None for another source
    front: Optional[Tuple[Optional[speed.FrontFit], Optional[str]]] = None
    arrivals: Optional[np.ndarray] = None      # first arrival (s) at 1 % of each tracked layer's first peak
    # a run on a packing of granwave pack: its own theory (no FCC value) and how v_max was chosen
    packing: Optional["PackingTheory"] = None
    v_max_source: Optional[str] = None
    # a step on a packing: (fraction, (speed, its standard error, layers) or None, why not or None)
    # of the arrivals at each of PACKING_ARRIVAL_FRACTIONS of the shift (:func:`arrival_speed`)
    arrival_speeds: Tuple[Tuple[float, Optional[Tuple[float, float, int]], Optional[str]], ...] = ()
    # a run on a packing, from its run directory: the linearity guard (granwave.linearity), the
    # coherent fraction of chosen layers and the coherent ridge's end (granwave.coherence)
    linearity: Optional["Linearity"] = None
    coherence: Tuple["LayerCoherence", ...] = ()
    coherence_record: Optional["CoherenceRecord"] = None
    coherence_over_time: Optional[np.ndarray] = None    # column's coherent fraction, quarters of the record
    cutoff: Optional["RidgeCutoff"] = None

    @property
    def layers(self) -> np.ndarray:
        """Indices of the tracked layers (empty if the pulse was not tracked)."""
        return self.track.layers if self.track is not None else np.zeros(0, dtype=np.int64)

    @property
    def peaks(self) -> Optional[speed.PeakTimes]:
        return self.track.peaks if self.track is not None else None

    @property
    def signal_sign(self) -> float:
        return self.track.sign if self.track is not None else float("nan")
















































def analyse_run(run: RunData, layers: Optional[Tuple[int, int]] = None, field_kind: str = "velocity",
                window_fraction: float = 0.85, skip: int = 2, t_max: Optional[float] = None,
                sign: Optional[float] = None, k_range: Optional[Tuple[float, float]] = None,
                v_max: Optional[float] = None, run_dir: Optional[str] = None) -> RunAnalysis:
    """Measure speeds and dispersion of a run.

    Parameters
    ----------
    layers : (first, stop) candidate layers (0-based, stop exclusive) for
        the peak tracking, default skip .. n_layers - skip. Each layer is
        read up to :func:`usable_record` (before the far-end reflection and
        ``t_max``); the pulse is tracked along the longest run of
        consecutive layers with a first peak there (:func:`track_stress_pulse`).
    field_kind : signal for the 2D FFT: "velocity" (default),
        "displacement" or "stress". The displacement of a step or ramp
        source stays shifted behind the front; cut by the window edges that
        static shift leaks over the low-k columns and every row, which spoils
        the row ridge of :func:`dispersion.fit_sine_both_ridges` (the
        velocity has no such shift). Layer stress averages the two
        neighbouring contact planes, which multiplies the spectrum by
        |sin(k l0)| and erases the zone boundary, so it is a poor choice.
    window_fraction : the FFT window is this fraction of the time the
        fastest lattice signal needs to cross all layers (section 3.4: no
        reflections in the window), capped by the record and ``t_max`` (s).
    skip : layers skipped at each end (source and fixed layers).
    sign : +1 or -1 for the stress pulse, default the sign of its leading
        lobe (:func:`speed.pulse_sign`).
    v_max : (m/s) the fastest signal of the record windows of a run on a packing of granwave pack
        (default :func:`packing_window_theory`'s); refused for a crystal, whose lattice gives it.
    run_dir : the run's directory; for a run on a packing its energy.dat, contacts.dat and
        coherence.dat give the linearity guard and the coherent fractions (:func:`packing_records`).
    k_range : (k_lo, k_hi) (1/m) of the sine fit; default the excited
        band of the spectrum (:func:`dispersion.excited_band`). The fit
        combines the column and the row ridge so that the slope of the
        source spectrum cancels (:func:`dispersion.fit_sine_both_ridges`).

    A quantity that cannot be measured is None in the result and listed in
    ``missing`` with the reason; the others are still measured.
    """
    p = run.params
    pk = packing_of(run)
    v_max_source = None
    m_lattice: List[Tuple[str, str]] = []
    if pk is None:
        if v_max is not None:
            raise ValueError("v_max replaces the lattice's fastest signal only for a run on a packing of "
                             "granwave pack (run.txt 'fabric packing')")
        th = theory_of(p)
    else:
        th, v_max_source = packing_window_theory(run, pk, v_max)
        m_lattice = [("group velocity at the dominant frequency", NO_LATTICE), ("ridge vs lattice branch", NO_LATTICE)]
    sig = wave_signals(run, field_kind)
    reads = windows.reads(run, sig, th, layers, skip, field_kind, window_fraction, t_max)
    t_end = reads.t_end
    m_track, m_pulse, m_disp, m_ridge, m_wl = [], [], [], [], []
    spec, om, band, fit, fit_p, k_range = disp.measure_dispersion(sig.motion, p.dt, p.l0, reads.t_window, reads.nt,
                                                       reads.bad_window, k_range, m_disp)
    track, lin, prof, arrivals, dominant, signals, wl = gpulse.measure_pulse(run, sig, reads, sign, th, fit, pk is not None,
                                                                       m_track, m_pulse, m_wl)
    pulse, ridge_check = at_measured(p, th, dominant, fit, spec, pk is not None, m_pulse, m_ridge)
    m_fig2 = [("figure-2 signals at the layers with such values", f"{reads.bad_fig2}: left out")] \
        if reads.bad_fig2 else []
    # the reasons in the order of the measurements: tracking, dispersion, lattice checks, wavelengths, figure 2
    missing = m_lattice + m_track + m_pulse + m_disp + m_ridge + m_wl + m_fig2
    arrival_speeds = tuple(_arrival_or_why(run, sig.displacement, t_end, f, skip) for f in PACKING_ARRIVAL_FRACTIONS) \
        if pk is not None and p.waveform == "step" else ()
    missing += [(f"arrival speed at {100 * f:g} % of the shift", why) for f, _, why in arrival_speeds if why]
    records = packing_records(run, pk, run_dir, t_end, spec, om, skip, missing) if pk is not None else {}
    return RunAnalysis(theory=th, t_end=t_end, track=track, profile=prof, linear=lin, spectrum=spec,
                       ridge=om, band=band, fit=fit, fit_paper=fit_p, t_window=reads.t_window, pulse=pulse,
                       wavelengths=wl, missing=tuple(missing), field_kind=field_kind,
                       k_range_given=band is None and k_range is not None, ridge_check=ridge_check,
                       signals=tuple(signals), front=front_speed_of(run, sig, track, t_end), arrivals=arrivals,
                       packing=pk, v_max_source=v_max_source, arrival_speeds=arrival_speeds, **records)


def packing_records(run: RunData, pk: "PackingTheory", run_dir: Optional[str], t_end: np.ndarray,
                    spec: Optional[disp.Spectrum], om: Optional[np.ndarray], skip: int,
                    missing: List[Tuple[str, str]]) -> dict:
    """The linearity guard, the coherent fractions of :func:`coherence.chosen_layers` (each read
    to its t_end) and the coherent ridge's cut-off of a run on a packing, as RunAnalysis fields;
    what cannot be measured goes to ``missing``."""
    import os

    from . import coherence as coh
    from . import linearity as lin
    from .pack import read_metadata

    out: dict = {}
    if spec is not None:
        try:
            out["cutoff"] = coh.ridge_cutoff(spec, om)
        except ValueError as exc:
            missing.append(("cut-off of the coherent ridge", str(exc)))
    if run_dir is None:
        why = "no run directory given (its energy.dat, contacts.dat and coherence.dat)"
        missing += [("linearity guard", why), ("coherent fraction per layer", why)]
        return out
    try:
        meta = read_metadata(os.path.join(pk.directory, "packing.txt"))
        out["linearity"] = lin.linearity_of_run(run_dir, float(run.params.amplitude), meta)
    except (ValueError, KeyError, TypeError) as exc:
        missing.append(("linearity guard", str(exc)))
    path = os.path.join(run_dir, "coherence.dat")
    if not os.path.exists(path):
        missing.append(("coherent fraction per layer", "no coherence.dat in the run directory "
                        "(examples/packing/in.wave records it)"))
        return out
    chunks = coh.read_chunks(path)
    e_coh, e = coh.energies(chunks.mass, chunks.momentum, chunks.mv2)
    n = min(e.shape[1], run.z.size)
    n_end = np.minimum(windows.samples_until(run, t_end)[:n], e.shape[0])
    rec = coh.CoherenceRecord(t=np.arange(e.shape[0]) * run.params.dt, e_coh=e_coh[:, :n], e=e[:, :n], n_end=n_end)
    rows = []
    for j in coh.chosen_layers(n, skip):
        try:
            rows.append(coh.layer_coherence(rec.e_coh[:, j], rec.e[:, j], run.params.dt, j, int(n_end[j])))
        except ValueError as exc:
            missing.append((f"coherent fraction of layer {j}", str(exc)))
    out.update(coherence=tuple(rows), coherence_record=rec,
               coherence_over_time=coh.column_fraction(rec, range(skip, max(skip + 1, n - skip))))
    return out


#: Arrival levels (fractions of a step's shift) measured on a packing: half the shift, the
#: long-wave measure; 5 %, the precursor a disordered packing's stiffer high frequencies carry.
PACKING_ARRIVAL_FRACTIONS = (0.5, 0.05)


def arrival_speed(run: RunData, t_end: np.ndarray, fraction: float, skip: int = 2) -> Tuple[float, float, int]:
    """(V, standard error of V, layers) of a linear fit z = z0 + V t to the first up-crossings of
    ``fraction`` of a step's shift (linear interpolation between samples) over the layers
    skip, skip + 1, ... up to the first whose crossing is not inside its usable record."""
    if not run.params.amplitude:
        raise ValueError("no source shift 'amplitude' in the metadata")
    return _arrival_speed(run, wave_signal(run, "displacement"), t_end, fraction, skip)


def _arrival_speed(run: RunData, u: Optional[np.ndarray], t_end: np.ndarray, fraction: float,
                   skip: int) -> Tuple[float, float, int]:
    """:func:`arrival_speed` of the displacement u (:attr:`WaveSignals.displacement`)."""
    p = run.params
    if not p.amplitude:
        raise ValueError("no source shift 'amplitude' in the metadata")
    if u is None:
        raise KeyError(gcol.displacement_name(p.polarisation))
    sel = slice(skip, run.z.size - skip)
    t = speed.up_crossings(u[:, sel] / float(p.amplitude), p.dt, fraction, t_end[sel])
    reached = int(np.argmax(np.isnan(t))) if np.any(np.isnan(t)) else t.size
    ts, zs = list(t[:reached]), [float(z) for z in run.z[sel][:reached]]
    if len(ts) < 3:
        raise ValueError(f"{len(ts)} layer(s) reached by {100 * fraction:g} % of the shift inside their record "
                         "(3 needed)")
    coef, cov = np.polyfit(np.asarray(ts), np.asarray(zs), 1, cov=True)
    if not coef[0] > 0:
        raise ValueError(f"the arrivals at {100 * fraction:g} % of the shift do not move away from the source "
                         f"(fitted V = {coef[0]:.4g} m/s over {len(ts)} layers)")
    return float(coef[0]), float(np.sqrt(cov[0, 0])), len(ts)


def _arrival_or_why(run: RunData, u: Optional[np.ndarray], t_end: np.ndarray, fraction: float, skip: int):
    try:
        return fraction, _arrival_speed(run, u, t_end, fraction, skip), None
    except ValueError as exc:
        return fraction, None, str(exc)


#: Why a run on a disordered packing has no lattice value.
NO_LATTICE = "no lattice branch: the packing is not a crystal (its theory is eq. 10 and the relaxed modulus)"


def packing_of(run: RunData) -> Optional["PackingTheory"]:
    """The packing's own theory of a run recorded by examples/packing/in.wave (run.txt
    'fabric packing', 'packing DIR'), else None."""
    if run.meta.get("fabric") != "packing":
        return None
    from .network import packing_theory

    if "packing" not in run.meta:
        raise ValueError("run.txt says 'fabric packing' but gives no 'packing' directory")
    return packing_theory(str(run.meta["packing"]), run.params.polarisation)


def packing_window_theory(run: RunData, pk: "PackingTheory", v_max: Optional[float] = None):
    """(Theory, how v_max was chosen) of a run on a packing: the packing's speeds, NaN for every
    lattice value, and the fastest signal v_max of the record windows: given, or the larger of the
    affine speed (eq. 10 of the packing's contacts, minor-symmetrised) and the linear fit of the
    arrivals at FRONT_ARRIVAL_FRACTION of a step's shift over the layers (which the precursor of a
    dispersive front makes faster than its centre)."""
    nan = float("nan")
    if v_max is not None:
        if not v_max > 0:
            raise ValueError(f"v_max must be > 0, got {v_max!r}")
        v, how = float(v_max), "given (--v-max)"
    else:
        v, how = pk.v_affine_sym, "the affine speed of eq. 10 over the packing's contacts"
        meas = _front_arrival_speed(run)
        if meas is not None and meas > v:
            v, how = meas, (f"the linear fit of the arrivals at {100 * FRONT_ARRIVAL_FRACTION:g} % of the "
                            "source shift, faster than the affine speed")
    th = Theory(mode=run.params.mode, rho=pk.rho, v_continuum=pk.v_affine, v_continuum_sym=pk.v_affine_sym,
                omega0=nan, v_omega=nan, v_long=pk.v_relaxed if pk.v_relaxed is not None else nan,
                k_axis=np.zeros(0), lattice_branches=np.zeros((0, 0)), branch_labels=(),
                v_group_max=v, sine_deviation=float("inf"))
    return th, how


def _front_arrival_speed(run: RunData, skip: int = 2) -> Optional[float]:
    """:func:`arrival_speed` at FRONT_ARRIVAL_FRACTION over the whole record (the direct front
    reaches each layer before its reflection does); None when the source is not a step or the
    arrivals give no speed."""
    if run.params.waveform != "step":
        return None
    try:
        return arrival_speed(run, np.full(run.z.size, np.inf), FRONT_ARRIVAL_FRACTION, skip)[0]
    except ValueError:
        return None







