"""Analysis of one wave-propagation run: everything measured, in one :class:`RunAnalysis`.

:func:`analyse_run` measures, on a run read by :mod:`granwave.run`, the speeds
(peak tracking, V1, V(z), the front speed of a step; section 3.3), the
signals of figure 2, the dispersion (2D FFT, sine fit, ridge vs lattice;
section 3.4) and the wavelengths, against the theory of the run's
parameters (:mod:`granwave.theory`). The writers of :mod:`granwave.report`
and :mod:`granwave.figures` format its result and measure nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, List, Optional, Tuple

import numpy as np

from . import columns as gcol
from . import dispersion as disp
from . import paper, speed
from .io import describe_nonfinite
from .run import RunData, WaveSignals, wave_signal, wave_signals, wave_stress, wave_stress_name
from .theory import Theory, group_velocity_of, lattice_at, theory_of

if TYPE_CHECKING:  # pragma: no cover
    from .coherence import CoherenceRecord, LayerCoherence, RidgeCutoff
    from .linearity import Linearity
    from .network import PackingTheory

__all__ = [
    "PulseTheory",
    "SignalSummary",
    "RunAnalysis",
    "SIGNAL_ARRIVAL_PERCENT",
    "FRONT_ARRIVAL_FRACTION",
    "BROADBAND_WAVEFORMS",
    "summarise_signals",
    "usable_record",
    "track_stress_pulse",
    "pulse_theory",
    "analyse_run",
]

@dataclass(frozen=True)
class PulseTheory:
    """The lattice group velocity at the dominant frequency of a pulse.

    omega : dominant angular frequency (1/s), the peak of the power
        spectrum of the tracked stress at the first tracked layer;
    k : wavenumber of the acoustic branch at omega (1/m);
    v_group : d omega/dk there (m/s); layer : the layer whose signal was used.
    """

    omega: float
    k: float
    v_group: float
    layer: int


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
    signals: Tuple["SignalSummary", ...] = ()    # figure 2's layers (:func:`summarise_signals`)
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


def _samples_until(run: RunData, t_end: np.ndarray) -> np.ndarray:
    """Samples of each layer up to its t_end (s), shape (n_layers,)."""
    n = np.floor(np.asarray(t_end, dtype=float) / run.params.dt * (1 + 1e-12)).astype(np.int64) + 1
    return np.clip(n, 0, run.t.size)


def _read_only(n: np.ndarray, layers) -> np.ndarray:
    """n for the given layers, 0 for the others (what a measurement reads of each layer)."""
    out = np.zeros_like(n)
    out[layers] = n[layers]
    return out


#: Arrival level of the figure-2 signals: percent of the first peak.
SIGNAL_ARRIVAL_PERCENT = 1.0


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


def summarise_signals(run: RunData, t_end: Optional[np.ndarray] = None,
                      sign: Optional[float] = None) -> List[SignalSummary]:
    """Arrival, first peak and its height at the figure-2 layers, each before
    its ``t_end`` (s); layers where the pulse is not inside the record, or with
    a NaN or inf value there, are left out."""
    sig = wave_signals(run)
    fig2 = _fig2_columns(sig, t_end, None if t_end is None else _samples_until(run, t_end))
    if fig2 is None:
        return []
    s, te, n_valid = fig2[1:]
    if sign is None:
        sign = speed.pulse_sign(s, run.params.dt, t_end=te)[0]
    readings = speed.pulse_readings(sign * s, run.params.dt, SIGNAL_ARRIVAL_PERCENT / 100, te, n_valid)
    return _summaries(run, sig, fig2, readings, sign)


def _fig2_columns(sig: WaveSignals, t_end: Optional[np.ndarray], n_until: Optional[np.ndarray]):
    """(layers, their stress relative to t = 0, their t_end, their samples read) of the figure-2
    signals; None without a figure-2 layer or when the stress is NaN everywhere."""
    layers = list(sig.fig2)
    if not layers or np.all(np.isnan(sig.stress)):
        return None
    s = sig.stress[:, layers] - sig.stress[0, layers]
    return (layers, s, None if t_end is None else np.asarray(t_end)[layers],
            None if n_until is None else n_until[layers])


def _summaries(run: RunData, sig: WaveSignals, fig2, readings, sign: float) -> List[SignalSummary]:
    """The :class:`SignalSummary` of each figure-2 layer with a reading (:func:`speed.pulse_readings`:
    none where a NaN or inf value is read, which analyse_run names, or the pulse is not inside the record)."""
    out = []
    for n, (j, reading) in enumerate(zip(fig2[0] if fig2 is not None else [], readings or [])):
        if reading is None:
            continue
        arrival, peak_time, amplitude = reading
        relative = sig.static[n]
        height = sign * amplitude / (sig.stress[0, j] if relative else 1.0)
        out.append(SignalSummary((run.z[j] - run.z[0]) / run.params.l0, arrival, peak_time, float(height), relative))
    return out


#: The reflected front's Airy head is cut where Ai has fallen to 1e-3 of its
#: peak (Ai(4) = 9.5e-4, peak 0.536 at -1.02): this many head widths.
REFLECTION_MARGIN_WIDTHS = 4.0


def usable_record(run: RunData, th: Optional[Theory] = None, t_max: Optional[float] = None) -> np.ndarray:
    """End of each layer's usable record (s), shape (n_layers,).

    The part before the wave reflected at the far end arrives, and at most
    ``t_max`` (s) and the record's end. The far end is taken at the last
    layer (the held layers lie beyond it, so this is early by their
    thickness); the fastest signal travels at the largest lattice group
    velocity v. The reflected front reaches layer j at
    t_r = (2 L - z_j)/v (z_j, L: distances of layer j and of the far end
    from the source), led by its Airy head of width
    X = (v l0^2 t_r / 8)^(1/3) (the k^3 term of omega = omega0 sin(k l0/2));
    the record ends REFLECTION_MARGIN_WIDTHS X / v before t_r.
    """
    return _record_end(run, theory_of(run.params) if th is None else th, t_max)


def _record_end(run: RunData, th: Theory, t_max: Optional[float]) -> np.ndarray:
    """:func:`usable_record` with the run's theory given."""
    l0 = run.params.l0
    v = th.v_group_max
    z_src = run.params.z_source if run.params.z_source is not None else float(run.z[0])
    dist = np.abs(run.z - z_src)
    t_r = (2.0 * dist.max() - dist) / v
    width = np.cbrt(v * l0 * l0 * t_r / 8.0)
    end = t_r - REFLECTION_MARGIN_WIDTHS * width / v
    cap = float(run.t[-1]) if t_max is None else min(float(run.t[-1]), float(t_max))
    if t_max is not None and not t_max > 0:
        raise ValueError(f"t_max must be positive, got {t_max!r}")
    return np.minimum(end, cap)


def track_stress_pulse(run: RunData, th: Optional[Theory] = None, layers: Optional[Tuple[int, int]] = None,
                       skip: int = 2, t_max: Optional[float] = None, sign: Optional[float] = None,
                       field_name: Optional[str] = None) -> Tuple[speed.PulseTrack, np.ndarray]:
    """First peaks of the stress of the polarisation (or ``field_name``) relative to t = 0.

    Candidate layers are ``layers`` (first, stop) or skip .. n_layers - skip;
    each is read up to its :func:`usable_record` end; the pulse is tracked
    along the longest run of consecutive layers whose first peak is inside
    its record (:func:`speed.track_pulse`), the sign being that of the
    leading lobe unless given. Returns (track with layer indices of the
    run, t_end of every layer). A NaN or inf value in a candidate layer's
    record is a ValueError that names it.
    """
    th = theory_of(run.params) if th is None else th
    name = field_name or wave_stress_name(run)
    _check_field(run, name, name == wave_stress_name(run))
    t_end = _record_end(run, th, t_max)
    lo, hi = _candidate_range(run, layers, skip)
    bad = describe_nonfinite(run.fields[name], name, _read_only(_samples_until(run, t_end), slice(lo, hi)))
    return _track(run, name, t_end, lo, hi, bad, sign), t_end


def _check_field(run: RunData, name: str, is_wave_stress: bool) -> None:
    """A ValueError when field ``name`` cannot be tracked: absent, or NaN everywhere."""
    if name not in run.fields:
        raise ValueError(f"no field {name!r}; fields: {sorted(run.fields)}")
    if np.all(np.isnan(run.fields[name])):
        raise ValueError(f"the layer {'stress' if is_wave_stress else name} is NaN everywhere "
                         "(recorded with compute stress/layer ... stress no?): the peak tracking needs it; "
                         "'granwave dispersion' and 'granwave speed --column uz' need only the motion")


def _candidate_range(run: RunData, layers: Optional[Tuple[int, int]], skip: int) -> Tuple[int, int]:
    """(first, stop) candidate layers of the peak tracking: ``layers`` or skip .. n_layers - skip."""
    lo, hi = layers if layers is not None else (skip, run.z.size - skip)
    if not 0 <= lo < hi <= run.z.size:
        raise ValueError(f"layers {lo}:{hi} outside 0:{run.z.size}")
    return lo, hi


def _track(run: RunData, name: str, t_end: np.ndarray, lo: int, hi: int, bad: Optional[str],
           sign: Optional[float]) -> speed.PulseTrack:
    """The peak tracking of :func:`track_stress_pulse` on the candidates lo..hi - 1, ``bad`` the
    non-finite values inside their records (refused)."""
    if bad:
        raise ValueError(f"{bad}, inside the record of the candidate layers {lo}..{hi - 1}: the peak tracking "
                         "would read it, so it is refused")
    x = run.fields[name] - run.fields[name][0]
    tr = speed.track_pulse(x[:, lo:hi], run.params.dt, t_end=t_end[lo:hi], sign=sign)
    return speed.PulseTrack(layers=tr.layers + lo, peaks=tr.peaks, sign=tr.sign, sign_reason=tr.sign_reason,
                            dropped=tuple((j + lo, why) for j, why in tr.dropped))


#: Waveforms whose stress pulse has no dominant frequency (white up to omega0).
BROADBAND_WAVEFORMS = ("step", "velocity")


def pulse_theory(run: RunData, track: speed.PulseTrack, t_end: np.ndarray, th: Theory) -> PulseTheory:
    """Dominant frequency of the tracked pulse and the lattice group velocity there.

    The power spectrum of the tracked stress at the first tracked layer (up
    to its t_end, zero-padded 16 times: frequency resolution
    2 pi/(16 T)) peaks at omega; v_group = d omega/dk of the acoustic
    branch at that frequency (:func:`group_velocity`). A peak at omega = 0
    (a low-pass pulse such as the stress of a ramp) gives v_group = the
    long-wave speed (``th.v_long``, ``th`` the run's :class:`Theory`).
    """
    dominant = _dominant_frequency(run.params.dt, wave_stress(run), track, t_end)
    return _pulse_at(dominant, None if dominant[0] == 0.0 else group_velocity_of(run.params, dominant[0]), th)


def _dominant_frequency(dt: float, stress: np.ndarray, track: speed.PulseTrack, t_end: np.ndarray):
    """(omega, layer) of :func:`pulse_theory`: the peak of the tracked stress's padded power spectrum."""
    j = int(track.layers[0])
    n = int(np.floor(t_end[j] / dt * (1 + 1e-12))) + 1
    x = track.sign * (stress[:n, j] - stress[0, j])
    power = np.abs(np.fft.rfft(x, n=16 * x.size)) ** 2
    omega = 2 * np.pi * np.fft.rfftfreq(16 * x.size, dt)
    return float(omega[int(np.argmax(power))]), j


def _pulse_at(dominant, at, th: Theory) -> PulseTheory:
    """:class:`PulseTheory` at the (omega, layer) of :func:`_dominant_frequency`, ``at`` the branch's
    (k, d omega/dk) there (None at omega = 0, where it is the long-wave speed)."""
    w, j = dominant
    if w == 0.0:
        return PulseTheory(omega=0.0, k=0.0, v_group=th.v_long, layer=j)
    return PulseTheory(omega=w, k=at[0], v_group=at[1], layer=j)


@dataclass(frozen=True)
class _Reads:
    """What :func:`analyse_run`'s measurements read of the record, with the NaN and inf values there:
    the peak tracking's candidate layers (lo, hi), or why it cannot run; the FFT window
    (t_window s, nt samples); a text naming the non-finite values read by each (None: all finite)."""

    candidates: Optional[Tuple[int, int]]
    refused: Optional[str]
    bad_track: Optional[str]
    t_window: float
    nt: int
    bad_window: Optional[str]
    bad_fig2: Optional[str]


def _reads(run: RunData, sig: WaveSignals, th: Theory, t_end: np.ndarray, layers, skip: int, field_kind: str,
           window_fraction: float, t_max) -> _Reads:
    """The :class:`_Reads` of a run: the FFT window is ``window_fraction`` of the fastest signal's
    crossing time, capped by the record and ``t_max``; the figure-2 layers are read to their t_end."""
    l0, dt = run.params.l0, run.params.dt
    cand = refused = None
    try:
        _check_field(run, sig.stress_name, True)
        cand = _candidate_range(run, layers, skip)
    except ValueError as exc:
        refused = str(exc)
    crossing = (np.ptp(run.z) + l0) / th.v_group_max
    t_cap = float(run.t[-1]) if t_max is None else min(float(run.t[-1]), float(t_max))
    t_window = min(t_cap, window_fraction * crossing)
    nt = int(np.floor(t_window / dt * (1 + 1e-12))) + 1
    n_until = _samples_until(run, t_end)
    n_track = None if cand is None else _read_only(n_until, slice(*cand))
    n_fig2 = _read_only(n_until, list(sig.fig2))
    fig2 = not np.all(np.isnan(sig.stress))
    bad_track = None if cand is None else describe_nonfinite(sig.stress, sig.stress_name, n_track)
    bad_window = describe_nonfinite(sig.motion[:nt], f"the {field_kind} field")
    bad_fig2 = describe_nonfinite(sig.stress, sig.stress_name, n_fig2) if fig2 else None
    return _Reads(cand, refused, bad_track, float(t_window), nt, bad_window, bad_fig2)


def _pulse_measures(run: RunData, sig: WaveSignals, reads: _Reads, t_end: np.ndarray, sign, th: Theory, fit,
                    packing: bool, m_track: List[Tuple[str, str]], m_wl: List[Tuple[str, str]]):
    """What :func:`analyse_run` measures on the stress pulse, each measurement's speed-module work
    done together: (track, linear fit, V(z) profile, first arrivals, whether the pulse has a dominant
    frequency to compare, the figure-2 columns and their readings with their sign, the section 3.4
    wavelengths (z/l0, V, lambda = V T (l0), lambda = 2 pi/k(V) (l0)) at paper.WAVELENGTH_POSITIONS).
    None for what is not measured, its reason appended to ``m_track`` or ``m_wl``."""
    p = run.params
    fig2 = _fig2_columns(sig, t_end, _samples_until(run, t_end))
    track = prof = lin = arrivals = readings = None
    want_pulse = False
    if reads.refused is not None:
        m_track.append(("peak tracking (Vp1, V(z), wavelengths)", reads.refused))
    else:
        try:
            track = _track(run, sig.stress_name, t_end, *reads.candidates, reads.bad_track, sign)
        except ValueError as exc:
            m_track.append(("peak tracking (Vp1, V(z), wavelengths)", str(exc)))
    if track is not None:
        z = run.z[track.layers]
        lin = speed.linear_speed(z, track.peaks.time)
        try:
            prof = speed.speed_profile(z, track.peaks.time)
        except ValueError as exc:
            m_track.append(("V(z) profile", f"{exc} (tracked layers {track.layers[0]}..{track.layers[-1]})"))
        x = track.sign * (sig.stress[:, track.layers] - sig.stress[0, track.layers])
        arrivals = speed.first_arrival(x, p.dt, track.peaks)
        if p.waveform is None:
            m_track.append(("group velocity at the dominant frequency",
                            "no 'waveform' in the metadata, so the source may be a broadband step"))
        # a step's pulse is compared with the long-wave speed (section 3.3); a packing has no branch
        want_pulse = p.waveform is not None and p.waveform not in BROADBAND_WAVEFORMS and not packing
    fig2_sign = None
    if fig2 is not None:
        fig2_sign = track.sign if track is not None else speed.pulse_sign(fig2[1], p.dt, t_end=fig2[2])[0]
        readings = speed.pulse_readings(fig2_sign * fig2[1], p.dt, SIGNAL_ARRIVAL_PERCENT / 100, fig2[2], fig2[3])
    wl = []
    if track is not None and prof is not None:
        z_source = p.z_source if p.z_source is not None else float(run.z[0])
        zs = run.z[track.layers]
        rows = []  # (z/l0, the tracked layer nearest the profile point, V there)
        for zl in paper.WAVELENGTH_POSITIONS:
            zpos = z_source + zl * p.l0
            j = int(np.argmin(np.abs(prof.z - zpos)))
            if abs(prof.z[j] - zpos) <= p.l0:
                rows.append((zl, int(track.layers[int(np.argmin(np.abs(zs - prof.z[j])))]), float(prof.speed[j])))
        cols = [row[1] for row in rows]
        durations = speed.pulse_durations(track.sign * (sig.stress[:, cols] - sig.stress[0, cols]), p.dt, t_end[cols])
        lam_k = speed.wavelength_from_speed(np.array([row[2] for row in rows]),
                                            fit.velocity if fit is not None else th.v_long, p.l0)
        wl = [(zl, v, v * T / p.l0 if T is not None else float("nan"), float(lk) / p.l0)
              for (zl, _, v), T, lk in zip(rows, durations, lam_k)]
        no_end = [row[0] for row, T in zip(rows, durations) if T is None]
        if no_end:
            m_wl.append(("lambda = V T", f"at z/l0 = {no_end} the stress does not fall back below 1 % of "
                                         "its first peak inside the record (no pulse duration T)"))
    return track, lin, prof, arrivals, want_pulse, (fig2, readings, fig2_sign), wl


def _dispersion(run: RunData, sig: WaveSignals, reads: _Reads, k_range, missing: List[Tuple[str, str]]):
    """(spectrum, ridge, excited band, sine fit, its fit with the paper's spacing, k_range)
    of :func:`analyse_run`; None for what is not measured, its reason appended to ``missing``."""
    l0, dt = run.params.l0, run.params.dt
    spec = om = band = fit = fit_p = None
    if reads.bad_window:
        missing.append(("dispersion relation", f"{reads.bad_window} inside the FFT window (choose --field)"))
    elif reads.nt < 4:
        missing.append(("dispersion relation", f"the FFT window of {reads.t_window:.3g} s holds {reads.nt} samples"))
    else:
        u = sig.motion[:reads.nt]
        spec = disp.spectrum(u, dt, l0, spacing="fft")
        om = disp.ridge(spec)
        spec_p = disp.spectrum(u, dt, l0, spacing="paper")
        try:
            if k_range is None:
                band = disp.excited_band(spec, om)
                k_range = band.k_range
            fit = disp.fit_sine_both_ridges(spec, om, l0, k_range)
            fit_p = disp.fit_sine_both_ridges(spec_p, disp.ridge(spec_p), l0, k_range)
        except ValueError as exc:
            missing.append(("sine fit of the dispersion relation", str(exc)))
    return spec, om, band, fit, fit_p, k_range


def _lattice_checks(run: RunData, sig: WaveSignals, th: Theory, track, t_end: np.ndarray, want_pulse: bool,
                    spec, fit, packing: bool, m_pulse: List[Tuple[str, str]], m_ridge: List[Tuple[str, str]]):
    """(pulse theory, ridge vs lattice) of :func:`analyse_run`: the lattice branch at what was
    measured, the pulse's dominant frequency and the sine fit's wavenumbers (one :func:`lattice_at`)."""
    p = run.params
    pulse = ridge_check = dominant = None
    if want_pulse:
        try:
            dominant = _dominant_frequency(p.dt, sig.stress, track, t_end)
        except ValueError as exc:
            m_pulse.append(("group velocity at the dominant frequency", str(exc)))
    omega = dominant[0] if dominant is not None and dominant[0] != 0.0 else None
    at, why, branch = lattice_at(p, omega, fit.k if fit is not None and not packing else None)
    if branch is not None:
        # the sine fit's ridge points against the exact branch at the same k: no fit, so
        # valid also where the branch is not a sine (along x or y, or with rotations)
        try:
            ridge_check = disp.compare_ridge(fit.k, fit.omega, branch, spec.d_omega, th.v_long)
        except ValueError as exc:
            m_ridge.append(("ridge vs lattice branch", str(exc)))
    if why is not None:
        m_pulse.append(("group velocity at the dominant frequency", why))
    elif dominant is not None:
        pulse = _pulse_at(dominant, at, th)
    return pulse, ridge_check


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
    t_end = _record_end(run, th, t_max)
    reads = _reads(run, sig, th, t_end, layers, skip, field_kind, window_fraction, t_max)
    m_track, m_pulse, m_disp, m_ridge, m_wl = [], [], [], [], []
    spec, om, band, fit, fit_p, k_range = _dispersion(run, sig, reads, k_range, m_disp)
    track, lin, prof, arrivals, want_pulse, fig2, wl = _pulse_measures(run, sig, reads, t_end, sign, th, fit,
                                                                       pk is not None, m_track, m_wl)
    pulse, ridge_check = _lattice_checks(run, sig, th, track, t_end, want_pulse, spec, fit, pk is not None,
                                         m_pulse, m_ridge)
    m_fig2 = [("figure-2 signals at the layers with such values", f"{reads.bad_fig2}: left out")] \
        if reads.bad_fig2 else []
    # the reasons in the order of the measurements: tracking, dispersion, lattice checks, wavelengths, figure 2
    missing = m_lattice + m_track + m_pulse + m_disp + m_ridge + m_wl + m_fig2
    arrival_speeds = tuple(_arrival_or_why(run, sig.displacement, t_end, f, skip) for f in PACKING_ARRIVAL_FRACTIONS) \
        if pk is not None and p.waveform == "step" else ()
    missing += [(f"arrival speed at {100 * f:g} % of the shift", why) for f, _, why in arrival_speeds if why]
    records = packing_records(run, pk, run_dir, t_end, spec, om, skip, missing) if pk is not None else {}
    signals = _summaries(run, sig, *fig2)
    return RunAnalysis(theory=th, t_end=t_end, track=track, profile=prof, linear=lin, spectrum=spec,
                       ridge=om, band=band, fit=fit, fit_paper=fit_p, t_window=reads.t_window, pulse=pulse,
                       wavelengths=wl, missing=tuple(missing), field_kind=field_kind,
                       k_range_given=band is None and k_range is not None, ridge_check=ridge_check,
                       signals=tuple(signals), front=_front_speed(run, sig, track, t_end), arrivals=arrivals,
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
    n_end = np.minimum(_samples_until(run, t_end)[:n], e.shape[0])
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



#: Arrival level of the front-speed fit: fraction of the source shift.
FRONT_ARRIVAL_FRACTION = 0.05


def _front_speed(run: RunData, sig: WaveSignals, track: Optional[speed.PulseTrack],
                 t_end: np.ndarray) -> Optional[Tuple[Optional[speed.FrontFit], Optional[str]]]:
    """(front fit, None), or (None, why it is not measured); None for a non-step source."""
    waveform, amplitude = run.params.waveform, run.params.amplitude
    if waveform is not None and waveform != "step":
        return None
    absent = [key for key, val in (("waveform", waveform), ("amplitude", amplitude)) if val is None]
    if absent:
        return None, (f"the metadata has no {' and no '.join(repr(k) for k in absent)} "
                      "(needed: waveform step and the source shift amplitude in m)")
    if not float(amplitude) > 0:
        return None, f"amplitude = {amplitude!r} is not a positive source shift (m)"
    if track is None:
        return None, "no tracked layers"
    sel = track.layers
    u = sig.displacement
    if u is None:
        raise KeyError(sig.displacement_name)  # a step run's record without its displacement
    n = int(np.floor(float(np.min(t_end[sel])) / run.params.dt * (1 + 1e-12))) + 1
    bad = describe_nonfinite(u[:n], sig.displacement_name, _read_only(np.full(u.shape[1], n), sel))
    if bad:
        return None, f"{bad}, inside the front fit's record: refused"
    try:
        return speed.front_speed(run.z[sel], u[:n, sel], run.params.dt, float(amplitude),
                                 fraction=FRONT_ARRIVAL_FRACTION), None
    except ValueError as exc:
        return None, str(exc)


