"""The stress pulse of one run: its tracking, V(z), first arrivals, the signals of figure 2, the
wavelengths of section 3.4, the dominant frequency and the front speed of a step (section 3.3).

Functions of a run (:class:`granwave.run.RunData`) and the record windows of
:mod:`granwave.windows`; the signal processing is :mod:`granwave.speed`'s.
:func:`measure_pulse` is the stage of :func:`granwave.analysis.analyse_run`.
"""

from __future__ import annotations

from typing import List, Optional, Tuple

import numpy as np

from . import paper, speed
from .io import describe_nonfinite
from .run import RunData, WaveSignals, wave_signals, wave_stress, wave_stress_name
from .theory import PulseTheory, Theory, group_velocity_of, pulse_at, theory_of
from .windows import Reads, candidate_range, check_field, read_only, record_end, samples_until

__all__ = ["SIGNAL_ARRIVAL_PERCENT", "summarise_signals", "track_stress_pulse", "BROADBAND_WAVEFORMS",
           "pulse_theory", "measure_pulse", "FRONT_ARRIVAL_FRACTION", "front_speed_of"]


#: Arrival level of the figure-2 signals: percent of the first peak.
SIGNAL_ARRIVAL_PERCENT = 1.0


def summarise_signals(run: RunData, t_end: Optional[np.ndarray] = None,
                      sign: Optional[float] = None) -> List[speed.SignalSummary]:
    """Arrival, first peak and its height at the figure-2 layers, each before
    its ``t_end`` (s); layers where the pulse is not inside the record, or with
    a NaN or inf value there, are left out."""
    sig = wave_signals(run)
    fig2 = _fig2_columns(sig, t_end, None if t_end is None else samples_until(run, t_end))
    if fig2 is None:
        return []
    s, te, n_valid = fig2[1:]
    if sign is None:
        sign = speed.pulse_sign(s, run.params.dt, t_end=te)[0]
    readings = speed.pulse_readings(sign * s, run.params.dt, SIGNAL_ARRIVAL_PERCENT / 100, te, n_valid)
    return _summaries(run, sig, fig2, readings, sign)


def _summaries(run: RunData, sig: WaveSignals, fig2, readings, sign: float) -> List[speed.SignalSummary]:
    """:func:`speed.signal_summaries` of the figure-2 layers ``fig2`` (:func:`_fig2_columns`, or None)."""
    layers = fig2[0] if fig2 is not None else []
    return speed.signal_summaries([(run.z[j] - run.z[0]) / run.params.l0 for j in layers], readings or [], sign,
                                  [sig.stress[0, j] for j in layers], sig.static)


def _fig2_columns(sig: WaveSignals, t_end: Optional[np.ndarray], n_until: Optional[np.ndarray]):
    """(layers, their stress relative to t = 0, their t_end, their samples read) of the figure-2
    signals; None without a figure-2 layer or when the stress is NaN everywhere."""
    layers = list(sig.fig2)
    if not layers or np.all(np.isnan(sig.stress)):
        return None
    s = sig.stress[:, layers] - sig.stress[0, layers]
    return (layers, s, None if t_end is None else np.asarray(t_end)[layers],
            None if n_until is None else n_until[layers])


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
    check_field(run, name, name == wave_stress_name(run))
    t_end = record_end(run, th, t_max)
    lo, hi = candidate_range(run, layers, skip)
    bad = describe_nonfinite(run.fields[name], name, read_only(samples_until(run, t_end), slice(lo, hi)))
    return _track(run, name, t_end, lo, hi, bad, sign), t_end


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
    dominant = speed.dominant_frequency(run.params.dt, wave_stress(run), track, t_end)
    return pulse_at(dominant, None if dominant[0] == 0.0 else group_velocity_of(run.params, dominant[0]), th)


def measure_pulse(run: RunData, sig: WaveSignals, reads: Reads, sign, th: Theory, fit, packing: bool,
            m_track: List[Tuple[str, str]], m_pulse: List[Tuple[str, str]], m_wl: List[Tuple[str, str]]):
    """What :func:`granwave.analysis.analyse_run` measures on the stress pulse, its speed-module work
    done together: (track, linear fit, V(z) profile, first arrivals, the (omega, layer) of the
    dominant frequency of a band-limited pulse on a crystal (:func:`speed.dominant_frequency`), the
    :class:`speed.SignalSummary` of each figure-2 layer, the section 3.4 wavelengths (z/l0, V,
    lambda = V T (l0), lambda = 2 pi/k(V) (l0)) at paper.WAVELENGTH_POSITIONS). None for what is
    not measured, its reason appended to ``m_track``, ``m_pulse`` or ``m_wl``."""
    p = run.params
    t_end = reads.t_end
    fig2 = _fig2_columns(sig, t_end, reads.n_until)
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
    dominant = None
    if want_pulse:
        try:
            dominant = speed.dominant_frequency(p.dt, sig.stress, track, t_end)
        except ValueError as exc:
            m_pulse.append(("group velocity at the dominant frequency", str(exc)))
    signals = _summaries(run, sig, fig2, readings, fig2_sign)
    return track, lin, prof, arrivals, dominant, signals, wl


#: Arrival level of the front-speed fit: fraction of the source shift.
FRONT_ARRIVAL_FRACTION = 0.05


def front_speed_of(run: RunData, sig: WaveSignals, track: Optional[speed.PulseTrack],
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
    bad = describe_nonfinite(u[:n], sig.displacement_name, read_only(np.full(u.shape[1], n), sel))
    if bad:
        return None, f"{bad}, inside the front fit's record: refused"
    try:
        return speed.front_speed(run.z[sel], u[:n, sel], run.params.dt, float(amplitude),
                                 fraction=FRONT_ARRIVAL_FRACTION), None
    except ValueError as exc:
        return None, str(exc)
