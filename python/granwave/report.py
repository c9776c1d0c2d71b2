"""The report of one analysed run: report.json's layout, report.md, the CSV tables and the figures.

The writers format a :class:`granwave.analysis.RunAnalysis` (measured by
:func:`granwave.analysis.analyse_run`) and the run it came from; they measure
nothing. The numbers are set against the theory of the run's parameters
(:mod:`granwave.theory`) and against the numbers printed in the paper
(:mod:`granwave.paper`). Figures are drawn by :mod:`granwave.figures`.
"""

from __future__ import annotations

import json
import os
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from . import dispersion as disp
from . import paper, speed
from .analysis import NO_LATTICE, RunAnalysis
from .pulse import FRONT_ARRIVAL_FRACTION, SIGNAL_ARRIVAL_PERCENT
from .run import RunData, signal_layers, wave_stress, wave_stress_name
from .theory import Theory, sine_theory_reason

__all__ = [
    "REPORT_SCHEMA",
    "report_quantities",
    "report_data",
    "report_markdown",
    "write_report",
    "write_speed_csv",
]

def _same_as_paper(params) -> bool:
    """True when a, k, m, kt of the run are the paper's (:data:`granwave.paper.RUN_PARAMETERS`) to 1e-4."""
    return all(abs(getattr(params, key) - val) <= 1e-4 * max(abs(val), 1e-30)
               for key, val in paper.RUN_PARAMETERS.items())


def _paper_numbers(run: RunData, th: Theory, res: Optional[RunAnalysis] = None) -> Optional[Mapping[str, float]]:
    if res is not None and res.packing is not None:
        return None  # the paper's numbers are those of its FCC crystal
    """The paper's numbers for the run's mode, when its parameters and direction are the paper's."""
    return paper.BY_MODE[th.mode] if _same_as_paper(run.params) and run.params.direction == "z" else None


#: The report's figures and the paper's figures they correspond to.
_PAPER_FIGURES = (("signals.png", "fig. 2"), ("speed.png", "fig. 4"), ("dispersion.png", "figs. 5, 7"),
                  ("coherence.png", "coherent wave against the coda"))


def _finite(x: Optional[float]) -> Optional[float]:
    """float(x), or None for a missing or non-finite number (JSON has no NaN)."""
    return None if x is None or not np.isfinite(float(x)) else float(x)


def _q(value: Optional[float], unit: str) -> Dict[str, object]:
    """A number with its unit, as report.json stores it."""
    return {"value": _finite(value), "unit": unit}


def _percent(x: Optional[float], ref: Optional[float]) -> Optional[float]:
    """100 (x/ref - 1) (%), None when either is missing or ref is 0."""
    x, ref = _finite(x), _finite(ref)
    return None if x is None or ref is None or ref == 0 else 100.0 * (x / ref - 1.0)


def _fmt(x: Optional[float], digits: int = 6) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _fmt_pct(p: Optional[float]) -> str:
    return "n/a" if p is None else f"{p:+.3f} %"


def _reason(res: RunAnalysis, prefixes: Sequence[str]) -> Optional[str]:
    """The first 'not measured' reason whose quantity starts with one of prefixes."""
    for what, why in res.missing:
        if any(what.startswith(p) for p in prefixes):
            return f"{what}: {why}"
    return None


_TRACKING_MISSING = ("peak tracking",)
_FIT_MISSING = ("dispersion relation", "sine fit")
_RIDGE_MISSING = ("dispersion relation", "sine fit", "ridge vs lattice")


def report_quantities(run: RunData, res: RunAnalysis) -> List[Dict[str, object]]:
    """The rows of the report table, as stored in report.json.

    Each row: ``name`` (stable key), ``label`` (the table's text), ``unit``,
    ``measured``, ``theory``, ``paper`` (numbers in ``unit`` or None),
    ``measured_vs_theory_percent``, ``measured_vs_paper_percent`` (100 (measured/reference - 1), or None),
    ``reason`` (why ``measured`` is None, else None) and ``theory_reason``
    (why ``theory`` is None, else None: the sine-fit rows when the lattice
    branch is not a sine, :func:`sine_theory_reason`).
    """
    th = res.theory
    paper = _paper_numbers(run, th, res)
    mode = th.mode
    pick = (lambda key: paper[key]) if paper else (lambda key: None)  # noqa: E731
    v1 = res.linear.velocity if res.linear is not None else None
    specs = [("V1_vs_long_wave", f"V{mode.lower()}1 linear fit of peak z(t) vs long-wave speed (m/s)", "m/s",
              v1, th.v_long, pick("V_1"), _TRACKING_MISSING)]
    if res.pulse is not None:
        specs.append(("V1_vs_group_velocity", f"V{mode.lower()}1 vs group velocity at the dominant frequency "
                      f"{res.pulse.omega:.6g} 1/s (m/s)", "m/s", v1, res.pulse.v_group, None, _TRACKING_MISSING))
    no_sine = sine_theory_reason(th) if res.packing is None else NO_LATTICE
    w0_th, vw_th = (th.omega0, th.v_omega) if no_sine is None else (None, None)
    for spacing, fit in (("fft", res.fit), ("paper", res.fit_paper)):
        specs.append((f"omega0_{spacing}", f"omega0 {mode} sine fit, spacing {spacing} (1/s)", "1/s",
                      fit.omega0 if fit is not None else None, w0_th, pick("omega0"), _FIT_MISSING, no_sine))
    for spacing, fit in (("fft", res.fit), ("paper", res.fit_paper)):
        specs.append((f"V_omega_{spacing}", f"V_omega {mode} = omega0 l0/2, spacing {spacing} (m/s)", "m/s",
                      fit.velocity if fit is not None else None, vw_th, pick("V_omega"), _FIT_MISSING, no_sine))
    rc = res.ridge_check
    long_part = (f"k <= {rc.k_long * run.params.l0 / np.pi:.3f} pi/l0, {rc.n_long} points"
                 if rc is not None and rc.n_long else "long-wave part")
    specs.append(("V_long_ridge", f"V long-wave slope of the ridge ({long_part}) vs long-wave speed (m/s)", "m/s",
                  rc.v_long_ridge if rc is not None else None, th.v_long, None, _RIDGE_MISSING, None))
    for fraction, fit, _ in res.arrival_speeds:
        ref, ref_name = ((th.v_long, "the relaxed sqrt(M/rho_bulk)") if fraction >= 0.5 else
                         (th.v_continuum_sym, "affine eq. 10"))
        label = (f"V arrivals at {100 * fraction:g} % of the shift, linear fit"
                 + (f" over {fit[2]} layers (+- {fit[1]:.3g} standard error)" if fit else "") + f" vs {ref_name} (m/s)")
        specs.append((f"V_arrival_{100 * fraction:g}", label, "m/s", fit[0] if fit else None, ref, None,
                      (f"arrival speed at {100 * fraction:g} % of the shift",)))
    rows = []
    for name, label, unit, meas, thv, pap, why, *th_why in specs:
        meas = _finite(meas)
        if meas is None and name == "V_long_ridge" and rc is not None:
            why_text = (f"{rc.n_long} point(s) of the band within {100 * disp.LONG_WAVE_DISPERSION:g} % of "
                        "v_long k (3 needed)")
        else:
            why_text = _reason(res, why) or "no value"
        rows.append({"name": name, "label": label, "unit": unit, "measured": meas, "theory": _finite(thv),
                     "paper": _finite(pap), "measured_vs_theory_percent": _percent(meas, thv),
                     "measured_vs_paper_percent": _percent(meas, pap),
                     "reason": None if meas is not None else why_text,
                     "theory_reason": th_why[0] if th_why and thv is None else None})
    return rows


def _figures(run: RunData, res: RunAnalysis) -> List[str]:
    """Names of the figures that have data."""
    have = {"signals.png": not np.all(np.isnan(wave_stress(run))) and bool(signal_layers(run)),
            "speed.png": res.profile is not None, "dispersion.png": res.spectrum is not None,
            "coherence.png": res.coherence_record is not None}
    return [name for name, _ in _PAPER_FIGURES if have[name]]


#: Identifies the layout of report.json (doc/python.md, "report.json"); changed
#: only when a key is renamed or removed.
REPORT_SCHEMA = "granwave-report/1"

def report_data(run: RunData, res: RunAnalysis) -> Dict[str, object]:
    """Every number of report.md, with units, as the JSON-ready dict of report.json.

    report.md is formatted from this dict (:func:`write_report`), so the two
    hold the same values. Numbers are in SI units unless ``unit`` says
    otherwise ("%", "l0", "sigma0"); a number that could not be measured is
    None (JSON null) with the reason beside it. The layout is documented in
    doc/python.md ("report.json").
    """
    th = res.theory
    p = run.params
    l0 = p.l0
    paper = _paper_numbers(run, th, res)
    waveform = p.waveform
    data: Dict[str, object] = {
        "schema": REPORT_SCHEMA,
        "run": {
            "mode": th.mode, "direction": p.direction, "polarisation": p.polarisation,
            "waveform": waveform,
            "n_layers": int(run.z.size), "n_samples": int(run.t.size),
            "a": _q(p.a, p.unit("a")), "k": _q(p.k, p.unit("k")), "kt": _q(p.kt, p.unit("kt")),
            "m": _q(p.m, p.unit("m")), "l0": _q(l0, p.unit("l0")), "dt": _q(p.dt, p.unit("dt")),
            "mus": p.mus, "mud": p.mud, "friction": p.friction, "rotations": p.rotations, "law": p.law,
        },
        "theory": {
            "v_long": _q(th.v_long, "m/s"), "v_continuum": _q(th.v_continuum, "m/s"),
            "v_continuum_sym": _q(th.v_continuum_sym, "m/s"), "omega0": _q(th.omega0, "1/s"),
            "v_omega": _q(th.v_omega, "m/s"), "v_group_max": _q(th.v_group_max, "m/s"), "rho": _q(th.rho, "kg/m^3"),
        },
        "tracking": None,
        "spectrum": None,
        "pulse": None,
        "quantities": report_quantities(run, res),
        "paper": None if paper is None else {"V_theory": _q(paper["V_theory"], "m/s")},
        "packing": None if res.packing is None else {
            "directory": res.packing.directory, "contacts": res.packing.contacts,
            "v_affine": _q(res.packing.v_affine, "m/s"), "v_affine_sym": _q(res.packing.v_affine_sym, "m/s"),
            "v_relaxed": _q(res.packing.v_relaxed, "m/s"), "relaxed_reason": res.packing.relaxed_reason,
            "rho_bulk": _q(res.packing.rho, "kg/m^3"), "v_max_source": res.v_max_source},
        "signals": None,
        "front_speed": None,
        "wavelengths": [{"z_over_l0": float(zl), "v": _q(v, "m/s"), "lambda_vt": _q(lt, "l0"),
                         "lambda_k": _q(lk, "l0")} for zl, v, lt, lk in res.wavelengths],
        "not_measured": [{"quantity": what, "reason": why} for what, why in res.missing],
        "record_notes": [{"kind": n.kind, "file": n.path, "line": n.line, "byte": n.byte,
                          "n_samples": n.n_samples, "text": n.text} for n in run.notes],
        "files": {"figures": _figures(run, res),
                  "tables": ["arrivals.csv", "speed.csv"][: 0 if res.track is None else
                                                           (2 if res.profile is not None else 1)]},
    }
    if res.track is not None:
        tr = res.track
        data["tracking"] = {"field": wave_stress_name(run), "first_layer": int(tr.layers[0]),
                            "last_layer": int(tr.layers[-1]), "sign": float(tr.sign), "sign_reason": tr.sign_reason,
                            "dropped": [{"layer": int(j), "reason": why} for j, why in tr.dropped]}
        summary = res.signals
        if summary:
            speeds = []
            for a, b in zip(summary[:-1], summary[1:]):
                dz = (b.z_over_l0 - a.z_over_l0) * l0
                speeds.append({"from_z_over_l0": a.z_over_l0, "to_z_over_l0": b.z_over_l0,
                               "peak_speed": _q(dz / (b.peak_time - a.peak_time), "m/s"),
                               "arrival_speed": _q(dz / (b.arrival - a.arrival), "m/s")})
            data["signals"] = {
                "field": wave_stress_name(run),
                "arrival_level": _q(SIGNAL_ARRIVAL_PERCENT, "% of the first peak"),
                "layers": [{"z_over_l0": row.z_over_l0, "first_arrival": _q(row.arrival, "s"),
                            "first_peak": _q(row.peak_time, "s"),
                            "peak_height": _q(row.peak_height, "sigma0" if row.relative else "Pa")}
                           for row in summary],
                "speeds": speeds,
            }
    if res.spectrum is not None:
        band = None
        if res.fit is not None:
            lo, hi = float(res.fit.k.min()), float(res.fit.k.max())
            band = {"k_lo": _q(lo, "1/m"), "k_hi": _q(hi, "1/m"), "k_lo_over_zone": lo * l0 / np.pi,
                    "k_hi_over_zone": hi * l0 / np.pi, "n_k": int(res.fit.k.size),
                    "chosen_by": "k range given" if res.k_range_given else "excited band",
                    "threshold": None if res.k_range_given else float(res.band.threshold)}
        data["spectrum"] = {"field": res.field_kind, "t_window": _q(res.t_window, "s"),
                            "n_samples": int(res.spectrum.omega.size), "fit_band": band}
    if res.pulse is not None:
        p = res.pulse
        data["pulse"] = {"layer": int(p.layer), "omega": _q(p.omega, "1/s"), "omega_over_omega0": p.omega / th.omega0,
                         "k": _q(p.k, "1/m"), "v_group": _q(p.v_group, "m/s")}
    data["front_speed"] = _front_data(run, res)
    data["ridge_vs_lattice"] = _ridge_data(run, res)
    if res.packing is not None:
        data.update(_packing_records_data(run, res))
    return data


def _ridge_data(run: RunData, res: RunAnalysis) -> Optional[Dict[str, object]]:
    """The ridge_vs_lattice entry of report.json: null without a spectrum or a lattice."""
    if res.spectrum is None or res.packing is not None:
        return None
    rc = res.ridge_check
    l0 = run.params.l0
    out: Dict[str, object] = {"branch": res.theory.branch_labels[0], "reason": None}
    if rc is None:
        out["reason"] = _reason(res, _RIDGE_MISSING) or "no value"
        return out
    out.update({
        "k_lo": _q(float(rc.k[0]), "1/m"), "k_hi": _q(float(rc.k[-1]), "1/m"),
        "k_lo_over_zone": float(rc.k[0]) * l0 / np.pi, "k_hi_over_zone": float(rc.k[-1]) * l0 / np.pi,
        "n_k": int(rc.k.size), "d_omega": _q(rc.d_omega, "1/s"),
        "rms": _q(rc.rms_percent, "%"), "max": _q(rc.max_percent, "%"),
        "rms_bins": _q(rc.rms_bins, "d_omega"), "max_bins": _q(rc.max_bins, "d_omega"),
        "expected_rms": _q(rc.expected_rms_percent, "%"), "expected_max": _q(rc.expected_max_percent, "%"),
        "expected_rms_bins": _q(disp.RIDGE_TONE_BIAS_RMS_BINS, "d_omega"),
        "expected_max_bins": _q(disp.RIDGE_TONE_BIAS_MAX_BINS, "d_omega"),
        "v_long_ridge": _q(rc.v_long_ridge, "m/s"), "v_long": _q(rc.v_long, "m/s"),
        "v_long_error": _q(rc.v_long_percent, "%"), "v_long_expected": _q(rc.v_long_expected_percent, "%"),
        "k_long": _q(rc.k_long, "1/m"), "n_long": int(rc.n_long),
    })
    return out


def _ridge_text(rv: Mapping[str, object]) -> str:
    if rv["reason"] is not None:
        return f"Ridge vs {rv['branch']} branch: not measured, {rv['reason']}."
    return (f"Ridge vs {rv['branch']} branch (no fit, each ridge point of the sine fit's band "
            f"{rv['k_lo_over_zone']:.3f} .. {rv['k_hi_over_zone']:.3f} pi/l0 against the exact branch at its k): "
            f"rms {_v(rv['rms']):.3g} %, max {_v(rv['max']):.3g} % ({_v(rv['rms_bins']):.3g} and "
            f"{_v(rv['max_bins']):.3g} d_omega, d_omega = {_v(rv['d_omega']):.6g} 1/s); the ridge of one wave "
            f"resolves {_v(rv['expected_rms_bins']):g} d_omega rms, at most {_v(rv['expected_max_bins']):g} "
            f"d_omega (here rms {_v(rv['expected_rms']):.3g} %, max {_v(rv['expected_max']):.3g} %), band edges "
            f"up to about one d_omega. Long-wave slope of the ridge over {rv['n_long']} points: "
            f"{_fmt(_v(rv['v_long_ridge']), 6)} m/s, {_fmt_pct(_v(rv['v_long_error']))} vs "
            f"{_v(rv['v_long']):.6g} m/s (resolution {_fmt(_v(rv['v_long_expected']), 2)} %).")


def _v(q: Mapping[str, object]) -> Optional[float]:
    return q["value"]  # type: ignore[return-value]


def _md_head(data: Mapping[str, object]) -> List[str]:
    """Title, parameters, the peak tracking's layers and the FFT window of report.md."""
    r, th = data["run"], data["theory"]
    lines = [
        f"# granwave report: {r['mode']} wave along {r['direction']}, polarisation {r['polarisation']}",
        "",
        f"Parameters: a = {_v(r['a'])} m, k = {_v(r['k'])} N/m, kt = {_v(r['kt'])} N/m, "
        f"m = {_v(r['m'])} kg, l0 = {_v(r['l0'])} m, {r['n_layers']} layers, sample interval {_v(r['dt'])} s, "
        f"{r['n_samples']} samples, source waveform {r['waveform'] or 'not given'}.",
    ]
    tr = data["tracking"]
    if tr is not None:
        lines.append(f"Peak tracking on layers {tr['first_layer']}..{tr['last_layer']} of the stress signal, each "
                     f"read until the far-end reflection could reach it (fastest "
                     + ("lattice signal " if data.get("packing") is None else
                        f"signal v_max, {data['packing']['v_max_source']}, ")
                     + f"{_v(th['v_group_max']):.6g} m/s); {tr['sign_reason']}.")
        if tr["dropped"]:
            first = tr["dropped"][0]
            lines.append(f"Layers not tracked: {_layer_ranges([d['layer'] for d in tr['dropped']])} "
                         f"(first: layer {first['layer']}, {first['reason']}).")
    sp = data["spectrum"]
    if sp is not None:
        text = f"FFT of the {sp['field']} field over {_v(sp['t_window']):.6g} s ({sp['n_samples']} samples)."
        band = sp["fit_band"]
        if band is not None:
            how = ("the k range given" if band["chosen_by"] == "k range given" else
                   f"the excited band: ridge amplitude >= {band['threshold']} of the strongest at its frequency")
            text += (f" Sine fit over k = {_v(band['k_lo']):.6g} .. {_v(band['k_hi']):.6g} 1/m "
                     f"({band['k_lo_over_zone']:.3f} .. {band['k_hi_over_zone']:.3f} pi/l0, "
                     f"{band['n_k']} wavenumbers), {how}; omega0 combines the fits of the column ridge "
                     f"omega_max(k) and of the row ridge k_max(omega) over that band, weighted so that "
                     f"the slope of the source spectrum cancels.")
        lines.append(text)
    return lines


def _md_quantities(data: Mapping[str, object]) -> List[str]:
    """The table of measured quantities against theory and paper."""
    lines = ["", "| quantity | measured | theory | measured vs theory | paper | measured vs paper |",
             "| --- | --- | --- | --- | --- | --- |"]
    for q in data["quantities"]:
        shown = "not measured" if q["measured"] is None else _fmt(q["measured"])
        lines.append(f"| {q['label']} | {shown} | {_fmt(q['theory'])} | {_fmt_pct(q['measured_vs_theory_percent'])} | "
                     f"{_fmt(q['paper'])} | {_fmt_pct(q['measured_vs_paper_percent'])} |")
    return lines


def _md_theory(data: Mapping[str, object]) -> List[str]:
    """What the theory column is (the packing's or the lattice's), the pulse's group velocity,
    the paper column, the sine fit's and the ridge's comparisons."""
    th, pk = data["theory"], data.get("packing")
    lines: List[str] = []
    if pk is not None:
        relaxed = (f"sqrt(M/rho_bulk) = {_v(pk['v_relaxed']):.6g} m/s from the relaxed modulus of granwave modulus"
                   if _v(pk["v_relaxed"]) is not None else f"no relaxed modulus ({pk['relaxed_reason']})")
        lines += ["", f"Theory from the packing itself ({pk['directory']}; no FCC value): V1 is compared with "
                  f"{relaxed}; eq. 10 over its {pk['contacts']} contacts with each contact's stiffness (affine, "
                  f"an upper bound) gives {_v(pk['v_affine']):.6g} m/s as written and "
                  f"{_v(pk['v_affine_sym']):.6g} m/s minor-symmetrised; bulk density "
                  f"{_v(pk['rho_bulk']):.6g} kg/m^3 (the packing's mass over its box volume). {NO_LATTICE}."]
    else:
        lines += [
            "",
            "Theory: V1 is compared with the long-wavelength speed of the exact lattice branch "
            f"({_v(th['v_long']):.6g} m/s); eq. 10 with the ideal FCC fabric gives {_v(th['v_continuum']):.6g} m/s "
            f"as written and {_v(th['v_continuum_sym']):.6g} m/s with the minor-symmetrised tensor (equal without "
            "tangential springs; with them the S wave needs the rotations, section 3.5); omega0 = frequency of the "
            f"lattice branch at k = pi/l0; bulk density {_v(th['rho']):.6g} kg/m^3.",
        ]
    p = data["pulse"]
    if p is not None:
        lines.append(f"A band-limited pulse travels near the group velocity of its dominant frequency: the power "
                     f"spectrum of the tracked stress at layer {p['layer']} peaks at "
                     f"omega = {_v(p['omega']):.6g} 1/s ({p['omega_over_omega0']:.3f} omega0), where the "
                     f"lattice branch has k = {_v(p['k']):.6g} 1/m and d omega/dk = {_v(p['v_group']):.6g} m/s.")
    if data["paper"] is not None:
        lines.append(f"Paper (sections 3.3, 3.4): V{data['run']['mode'].lower()}z = "
                     f"{_v(data['paper']['V_theory'])} m/s from eq. 10.")
    elif pk is not None:
        lines.append("Paper column: n/a, the paper's numbers are those of its FCC crystal.")
    else:
        lines.append("Paper column: n/a, the run's parameters or direction differ from the paper's (a, k, m, kt, z).")
    no_sine = next((q["theory_reason"] for q in data["quantities"] if q.get("theory_reason")), None)
    if no_sine is not None:
        lines.append(f"Sine-fit rows without theory: {no_sine}.")
    if data.get("ridge_vs_lattice") is not None:
        lines.append(_ridge_text(data["ridge_vs_lattice"]))
    return lines


def _md_signals(data: Mapping[str, object]) -> List[str]:
    """Figure 2's table and its speeds, the front speed and a packing's records."""
    lines: List[str] = []
    sig = data["signals"]
    if sig is not None:
        lines += ["", f"Signals of figure 2 (stress of the polarisation; arrival at "
                      f"{_v(sig['arrival_level']):g} % of the first peak):", "",
                  "| z/l0 | first arrival (ms) | first peak (ms) | first-peak height |", "| --- | --- | --- | --- |"]
        for row in sig["layers"]:
            h = row["peak_height"]
            height = f"{_v(h):+.4g} sigma0" if h["unit"] == "sigma0" else f"{_v(h):.4g} Pa"
            lines.append(f"| {row['z_over_l0']:.0f} | {_v(row['first_arrival']) * 1e3:.4f} | "
                         f"{_v(row['first_peak']) * 1e3:.4f} | {height} |")
        for s in sig["speeds"]:
            lines.append(f"Between z/l0 = {s['from_z_over_l0']:.0f} and {s['to_z_over_l0']:.0f}: peak speed "
                         f"{_fmt(_v(s['peak_speed']), 5)} m/s, arrival speed {_fmt(_v(s['arrival_speed']), 5)} m/s.")
    front = data["front_speed"]
    if front is not None:
        lines.append(_front_text(front))
    if data.get("packing") is not None:
        lines += _packing_records_text(data)
    return lines


def _md_tail(data: Mapping[str, object]) -> List[str]:
    """The wavelengths' table, the record's notes, what was not measured and the files written."""
    lines: List[str] = []
    if data["wavelengths"]:
        lines += ["", "Wavelengths (section 3.4):", "",
                  "| z/l0 | V(z) (m/s) | lambda = V T (l0) | lambda from k(V) (l0) |", "| --- | --- | --- | --- |"]
        for w in data["wavelengths"]:
            lines.append(f"| {w['z_over_l0']:g} | {_fmt(_v(w['v']), 5)} | {_fmt(_v(w['lambda_vt']), 3)} | "
                         f"{_fmt(_v(w['lambda_k']), 3)} |")
    if data.get("record_notes"):
        lines += ["", "Record:", ""] + [f"- {n['text']}" for n in data["record_notes"]]
    if data["not_measured"]:
        lines += ["", "Not measured:", ""] + [f"- {m['quantity']}: {m['reason']}" for m in data["not_measured"]]
    papers = dict(_PAPER_FIGURES)
    figs = [f"{name} ({papers[name]})" for name in data["files"]["figures"]]
    tables = {"arrivals.csv": "arrivals.csv (per tracked layer)", "speed.csv": "speed.csv (V(z))"}
    tabs = [tables[name] for name in data["files"]["tables"]]
    lines += ["", "Figures: " + (", ".join(figs) if figs else "none (no data to draw)") + "."
              + (" Tables: " + ", ".join(tabs) + "." if tabs else "") + " Numbers: report.json.", ""]
    return lines


#: The parts of report.md in their order, each a list of lines from :func:`report_data`.
_MARKDOWN_PARTS = (_md_head, _md_quantities, _md_theory, _md_signals, _md_tail)


def report_markdown(data: Mapping[str, object]) -> str:
    """The text of report.md, formatted from :func:`report_data`: the parts of _MARKDOWN_PARTS."""
    return "\n".join(line for part in _MARKDOWN_PARTS for line in part(data))


def write_report(run: RunData, res: RunAnalysis, out_dir: str) -> List[str]:
    """Write ``report.md``, ``report.json`` (the same numbers, :func:`report_data`),
    the PNG figures that have data and, when the pulse was tracked,
    ``arrivals.csv`` and ``speed.csv`` (:func:`write_speed_csv`) into out_dir;
    returns the file paths."""
    import matplotlib

    matplotlib.use("Agg")
    from . import figures

    os.makedirs(out_dir, exist_ok=True)
    data = report_data(run, res)
    files = []
    plots = {"signals.png": lambda: figures.plot_signals(run), "speed.png": lambda: figures.plot_speed(run, res),
             "dispersion.png": lambda: figures.plot_dispersion(run, res),
             "coherence.png": lambda: _plot_coherence(run, res)}
    for name in data["files"]["figures"]:
        files.append(figures.save(plots[name](), os.path.join(out_dir, name)))
    if res.track is not None:
        sel = res.track.layers
        files += write_speed_csv(out_dir, sel, run.z[sel], res.track.peaks.time, res.arrivals, res.profile)
    files.append(os.path.join(out_dir, "report.md"))
    with open(files[-1], "w", encoding="utf-8") as fh:
        fh.write(report_markdown(data))
    files.append(os.path.join(out_dir, "report.json"))
    with open(files[-1], "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2, allow_nan=False)
        fh.write("\n")
    return files


def write_speed_csv(out_dir: str, layers: np.ndarray, z: np.ndarray, t_peak: np.ndarray, t_arrival: np.ndarray,
                    profile: Optional[speed.SpeedProfile]) -> List[str]:
    """Write ``arrivals.csv`` (layer, z (m), first peak (s), first arrival at 1 % (s))
    and, with a profile, ``speed.csv`` (z (m), V (m/s)) into out_dir; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    files = [os.path.join(out_dir, "arrivals.csv")]
    with open(files[-1], "w", encoding="utf-8") as fh:
        fh.write("layer,z_m,t_first_peak_s,t_first_arrival_s\n")
        for j, zz, tp, ta in zip(layers, z, t_peak, t_arrival):
            fh.write(f"{int(j)},{zz!r},{float(tp)!r},{float(ta)!r}\n")
    if profile is not None:
        files.append(os.path.join(out_dir, "speed.csv"))
        with open(files[-1], "w", encoding="utf-8") as fh:
            fh.write("z_m,v_m_per_s\n")
            for zz, vv in zip(profile.z, profile.speed):
                fh.write(f"{float(zz)!r},{float(vv)!r}\n")
    return files


def _layer_ranges(idx: Sequence[int]) -> str:
    """'2..5, 9, 11..13' for sorted indices."""
    out, start = [], None
    for n, j in enumerate(idx):
        if start is None:
            start = j
        if n + 1 == len(idx) or idx[n + 1] != j + 1:
            out.append(f"{start}" if start == j else f"{start}..{j}")
            start = None
    return ", ".join(out)


def _front_data(run: RunData, res: RunAnalysis) -> Optional[Dict[str, object]]:
    """The front_speed entry of report.json (None for a non-step source)."""
    front = res.front
    if front is None:
        return None
    fit, why = front
    v = fit.velocity if fit is not None else None
    return {"velocity": _q(v, "m/s"), "vs_long_wave": _q(_percent(v, res.theory.v_long), "%"),
            "arrival_level": _q(100 * FRONT_ARRIVAL_FRACTION, "% of the source shift"),
            "fit": "z = z0 + V t + b t^(1/3)", "reason": why,
            "long_wave": "the lattice long-wave speed" if res.packing is None else "sqrt(M/rho_bulk) of the packing"}


def _front_text(front: Mapping[str, object]) -> str:
    if front["reason"] is not None:
        return f"Front speed: not measured, {front['reason']}."
    return (f"Front speed (arrivals at {_v(front['arrival_level']):g} % of the source shift, fit "
            f"{front['fit']}, the Airy head of a dispersive front): {_v(front['velocity']):.5g} m/s "
            f"({_fmt_pct(_v(front['vs_long_wave']))} vs {front.get('long_wave', 'the lattice long-wave speed')}).")


def _packing_records_data(run: RunData, res: RunAnalysis) -> Dict[str, object]:
    """report.json's linearity, coherence and ridge_cutoff entries of a run on a packing (null
    when not measured; the reason is in not_measured)."""
    from . import coherence as coh
    from . import linearity as lin

    out: Dict[str, object] = {"linearity": None, "coherence": None, "ridge_cutoff": None}
    g = res.linearity
    if g is not None:
        out["linearity"] = {
            "amplitude": _q(g.amplitude, "m"), "overlap": _q(g.overlap, "m"), "xi_slide": _q(g.xi_slide, "m"),
            "amplitude_over_overlap": g.amplitude / g.overlap, "amplitude_over_xi_slide": g.amplitude / g.xi_slide,
            "work": _q(g.work, "J"), "released_ratio": g.released_ratio, "released_step": g.released_step,
            "release_tolerance": lin.RELEASE_TOLERANCE, "sliding_start": g.sliding_start,
            "sliding_max": g.sliding_max, "contacts_start": g.contacts_start, "sliding_jump": g.sliding_jump,
            "sliding_jump_percent": None if g.sliding_jump is None else 100 * g.sliding_jump,
            "sliding_jump_threshold": lin.SLIDING_JUMP, "sliding_jump_threshold_percent": 100 * lin.SLIDING_JUMP,
            "flagged": g.flagged, "reasons": list(g.reasons), "amplitude_to": _q(g.amplitude_to, "m")}
    if res.coherence:
        over_time = res.coherence_over_time
        out["coherence"] = {"front_level": coh.FRONT_LEVEL,
                            "column_over_time": None if over_time is None else [_finite(x) for x in over_time],
                            "column_parts": None if over_time is None else len(over_time),
                            "layers": [
            {"layer": c.layer, "z_over_l0": float((run.z[c.layer] - run.z[0]) / run.params.l0), "total": c.total,
             "front": c.front, "coda": c.coda, "coda_share": c.coda_share, "t_front": _q(c.t_front, "s"),
             "t_front_end": _q(c.t_front_end, "s")} for c in res.coherence]}
    c = res.cutoff
    if c is not None:
        l0 = run.params.l0
        out["ridge_cutoff"] = {"k_cut": _q(c.k_cut, "1/m"), "k_cut_over_zone": c.k_cut * l0 / np.pi,
                               "omega_cut": _q(c.omega_cut, "1/s"), "f_cut": _q(c.omega_cut / (2 * np.pi), "Hz"),
                               "n_k": c.n_k, "threshold": c.threshold, "reaches_edge": c.reaches_edge,
                               "window_sidelobe": coh.WINDOW_SIDELOBE}
    return out


def _packing_records_text(data: Mapping[str, object]) -> List[str]:
    """report.md's lines of the linearity guard, the coherent wave against the coda and the ridge's
    cut-off (from :func:`_packing_records_data`)."""
    lines: List[str] = []
    g = data.get("linearity")
    if g is not None:
        census = ("" if g["sliding_start"] is None else
                  f", sliding contacts {g['sliding_start']} -> at most {g['sliding_max']} of {g['contacts_start']} "
                  f"({g['sliding_jump_percent']:.3g} % newly sliding; threshold {g['sliding_jump_threshold_percent']:g} %)")
        scale = ("no sliding scale (frictionless)" if _v(g["xi_slide"]) is None else
                 f"{g['amplitude_over_xi_slide']:.3g} of the sliding scale mus (kn/kt) delta = "
                 f"{_v(g['xi_slide']):.4g} m")
        head = (f"Linearity guard (doc/packing.md, \"Linear amplitude\"): shift {_v(g['amplitude']):.4g} m = "
                f"{g['amplitude_over_overlap']:.3g} of the mean overlap and {scale}; energy released beyond the "
                f"source's work {g['released_ratio']:.3g} x its largest work {_v(g['work']):.4g} J (threshold "
                f"{g['release_tolerance']:g})" + census + ".")
        if g["flagged"]:
            head += (" NOT LINEAR: the wave rearranged the packing (" + "; ".join(g["reasons"]) + "). Its speeds "
                     f"are not those of the packing at rest: lower the shift to at most "
                     f"{_v(g['amplitude_to']):.3g} m and run again.")
        else:
            head += (" Linear: neither threshold is passed." if g["sliding_start"] is not None else
                     " Linear: the energy threshold is not passed (no contact census recorded).")
        lines += ["", head]
    c = data.get("coherence")
    if c is not None:
        lines += ["", f"Coherent wave against the coda (translational kinetic energy of each layer: the layer-averaged "
                      f"motion |sum m v|^2/(2 sum m) over the total; the front: the samples around the peak of the "
                      f"coherent energy with at least {c['front_level']:g} of it; the coda: after the front, to the "
                      "layer's record end):", "",
                  "| z/l0 | coherent fraction, record | front | coda | coda's share of the energy |",
                  "| --- | --- | --- | --- | --- |"]
        for row in c["layers"]:
            coda = "no coda in the record" if row["coda"] is None else f"{row['coda']:.3g}"
            lines.append(f"| {row['z_over_l0']:.0f} | {row['total']:.3g} | {row['front']:.3g} | {coda} | "
                         f"{row['coda_share']:.3g} |")
        if c.get("column_over_time"):
            parts = ", ".join("n/a" if x is None else f"{x:.3g}" for x in c["column_over_time"])
            lines.append(f"Over time: the coherent fraction of the kinetic energy of the column's layers (each "
                         f"to its record end) in {c['column_parts']} equal parts of the record: {parts} "
                         "(coherence.png: per layer and sample).")
    r = data.get("ridge_cutoff")
    if r is not None:
        where = ("the ridge holds to the map's largest k (no cut-off inside it)" if r["reaches_edge"] else
                 f"cut-off at k = {_v(r['k_cut']):.5g} 1/m ({r['k_cut_over_zone']:.3f} pi/l0), "
                 f"omega = {_v(r['omega_cut']):.5g} 1/s (f = {_v(r['f_cut']):.5g} Hz)")
        lines += ["", f"Coherent ridge of the dispersion map: from the lowest k over {r['n_k']} wavenumbers whose "
                      f"ridge frequency rises with k and holds at least {r['threshold']:g} of the largest amplitude "
                      f"at its frequency (a coherent wave sits at one k, a window's leakage is at most "
                      f"{r['window_sidelobe']:g} of it; "
                      f"a scattered field spreads over k): {where}."]
    return lines


def _plot_coherence(run: RunData, res: RunAnalysis):
    from .coherence import plot_coherence

    rec = res.coherence_record
    return plot_coherence(rec, (run.z[: rec.e.shape[1]] - run.z[0]) / run.params.l0)
