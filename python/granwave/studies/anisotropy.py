"""Anisotropy of the frictionless FCC packing: waves along x and z (section 3.3).

Runs: the sweep study ``anisotropy`` (waves along x, the planes normal to x
d/2 apart, 280 planes, ends two planes thick; polarisation x = P, y and z =
S) with ``p_wave`` and ``s_wave`` (along z). The paper's three ratios of
eq. 10 are measured as ratios of rho V^2 (one packing, one density):

* Cxxxx/Czzzz = (V_P,x / V_P,z)^2;
* Czxzx/Cyxyx = (V_S,z pol x / V_S,x pol y)^2: Cyxyx (S along y polarised
  x) equals Cxyxy (S along x polarised y) by the square layers' 90 degree
  rotation about z; and, all along x, Cxzxz/Cxyxy, equal to it without
  friction (the central-force tensor is fully symmetric);
* Czzzz/Czxzx = (V_P,z / V_S,z)^2, and Czzzz/Cxzxz with the S wave along x.

Each speed is measured four ways: the front speed (the long-wave speed,
what C describes), V1 (the first peak, slowed by dispersion), the
long-wave slope of the 2D-FFT ridge against the exact lattice branch
(:func:`granwave.dispersion.compare_ridge`) and, where the branch is a sine,
V_omega of the sine fit. Along x a plane couples to the planes n +- 1 and
n +- 2 (the in-layer neighbour at +-d), so the P branch is
omega^2 = (4/m) (K1 sin^2(k l/2) + K2 sin^2(k l)), not a sine: the sine fit
does not apply there and the ridge is compared with the lattice branch
instead. Theory: eq. 10 (the tensor's components), the exact lattice and
the pre-loaded plane chain of :mod:`granwave.studies.waves`.
"""

from __future__ import annotations

import os
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import paper, speed, stiffness
from .. import theory as gth
from .. import figures as gfig
from . import _common, waves

STUDIES = ("anisotropy", "p_wave", "s_wave")

_AXES = {"x": 0, "y": 1, "z": 2}

#: The waves as (direction, polarisation): the three along x, then P and S along z.
WAVES: Tuple[Tuple[str, str], ...] = (("x", "x"), ("x", "y"), ("x", "z"), ("z", "z"), ("z", "x"))

#: The ratios: (name, paper value, numerator wave, denominator wave, the tensor components).
RATIOS: Tuple[Tuple[str, float, Tuple[str, str], Tuple[str, str], str], ...] = (
    ("Cxxxx/Czzzz", paper.CXXXX_OVER_CZZZZ, ("x", "x"), ("z", "z"), "Cxxxx/Czzzz"),
    ("Czxzx/Cyxyx", paper.CZXZX_OVER_CYXYX, ("z", "x"), ("x", "y"), "Czxzx/Cxyxy"),
    ("Czxzx/Cyxyx, along x: Cxzxz/Cxyxy", paper.CZXZX_OVER_CYXYX, ("x", "z"), ("x", "y"), "Cxzxz/Cxyxy"),
    ("Czzzz/Czxzx", paper.CZZZZ_OVER_CZXZX, ("z", "z"), ("z", "x"), "Czzzz/Czxzx"),
    ("Czzzz/Czxzx, S along x: Czzzz/Cxzxz", paper.CZZZZ_OVER_CZXZX, ("z", "z"), ("x", "z"), "Czzzz/Cxzxz"),
)

#: Speed estimates of a wave, in the order of the tables.
ESTIMATES: Tuple[Tuple[str, str], ...] = (
    ("front", "front speed (fit z = z0 + V t + b t^(1/3) of the 5 % arrivals)"),
    ("ridge", "long-wave slope of the FFT ridge against the exact lattice branch"),
    ("V1", "V1, linear fit of the first-peak times"),
    ("sine", "V_omega = omega0 l/2 of the sine fit"),
)


def label(wave: Tuple[str, str]) -> str:
    """'P along x' / 'S along z, pol x'."""
    d, p = wave
    return f"P along {d}" if d == p else f"S along {d}, pol {p}"


def tensor_component(C: np.ndarray, wave: Tuple[str, str]) -> float:
    """C_{e q e q} (Pa) of eq. 10 for propagation e, polarisation q: rho V^2 of that wave."""
    i, j = _AXES[wave[0]], _AXES[wave[1]]
    return float(C[i, j, i, j])


def eq10_tensor(kn: float, d: float) -> np.ndarray:
    """Eq. 10 for the ideal frictionless FCC fabric with branch length d (Pa)."""
    fab = stiffness.fcc_fabric(d)
    return stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume)


def analyse_ratios(speeds: Mapping[Tuple[str, str], Mapping[str, Optional[float]]],
                   C: np.ndarray) -> List[Dict[str, object]]:
    """The ratios of :data:`RATIOS` from speeds (m/s) per wave and estimate: (V_a/V_b)^2,
    None where either is missing; ``eq10`` from the tensor C. The density cancels: one packing."""
    out = []
    for name, paper_value, a, b, comps in RATIOS:
        row: Dict[str, object] = {"name": name, "components": comps, "paper": paper_value,
                                  "numerator": label(a), "denominator": label(b),
                                  "eq10": tensor_component(C, a) / tensor_component(C, b)}
        keys = set(speeds.get(a, {})) | set(speeds.get(b, {}))
        for key in sorted(keys):
            va, vb = speeds.get(a, {}).get(key), speeds.get(b, {}).get(key)
            row[key] = None if va is None or vb is None else (va / vb) ** 2
        # the first peak's lag behind the long-wave speed, V1/V_lattice - 1, of both waves
        for key in ("V1", "theory_V1_chain"):
            lag = []
            for w in (a, b):
                v, ref = speeds.get(w, {}).get(key), speeds.get(w, {}).get("theory_lattice")
                lag.append(None if v is None or not ref else v / ref - 1.0)
            row[f"lag_{key}"] = lag
        out.append(row)
    return out


def analyse_wave(run, res, run_dir: str = "") -> Dict[str, object]:
    """Speeds of one run (RunData and its RunAnalysis): measured (front, ridge, V1, sine
    where it applies) and theory (eq. 10 at the contact distance, lattice, pre-loaded chain,
    chain V1 on the same layers)."""
    meta = run.meta
    wave = (run.params.direction, run.params.polarisation)
    th = res.theory
    l, d, overlap = waves.contact_geometry(meta)
    kn, m = run.params.k, run.params.m
    springs = waves.plane_springs(wave[0], wave[1], kn, d, overlap)
    out: Dict[str, object] = {"run": run_dir, "wave": list(wave), "label": label(wave), "spacing": l,
                              "n_layers": int(run.z.size), "rho": th.rho, "reasons": {}}
    measured: Dict[str, Optional[float]] = {}
    front = res.front
    measured["front"] = None if front is None or front[0] is None else front[0].velocity
    if measured["front"] is None:
        out["reasons"]["front"] = "not a step source" if front is None else front[1]
    rc = res.ridge_check
    measured["ridge"] = None if rc is None else waves._f(rc.v_long_ridge)
    if measured["ridge"] is None:
        out["reasons"]["ridge"] = "no ridge comparison" if rc is None else f"{rc.n_long} long-wave ridge points"
    measured["V1"] = res.linear.velocity if res.linear is not None else None
    chain_v1 = None
    if res.track is not None:
        sel = res.track.layers
        out["tracked"] = [int(sel[0]), int(sel[-1])]
        chain_v1 = speed.linear_speed(run.z[sel], waves.chain_peak_times(run, sel, res.t_end)).velocity
    else:
        out["reasons"]["V1"] = "the pulse was not tracked"
    no_sine = gth.sine_theory_reason(th)
    if no_sine is None and res.fit is not None:
        measured["sine"] = res.fit.velocity
    else:
        measured["sine"] = None
        out["reasons"]["sine"] = (no_sine if no_sine is not None else "no sine fit") + (
            f"; along {wave[0]} a plane couples to the planes n +- 1 (K1 = {springs[0]:.6g} N/m) and n +- 2 "
            f"(K2 = {springs[1]:.6g} N/m)" if len(springs) > 1 and abs(springs[1]) > 0.01 * springs[0] else "")
    out["measured"] = measured
    out["theory"] = {
        "eq10": waves.eq10_speed(wave[0], wave[1], kn, m, d),
        "lattice": th.v_long,
        "preload": waves.long_wave_speed(springs, m, l),
        "V1_chain": chain_v1,
        "springs_preload": list(springs),
        "sine_deviation": th.sine_deviation,
    }
    if rc is not None:
        out["ridge_vs_branch"] = {"rms_percent": rc.rms_percent, "max_percent": rc.max_percent,
                                  "rms_bins": rc.rms_bins, "n_long": rc.n_long,
                                  "v_long_expected_percent": rc.v_long_expected_percent}
    return waves._clean(out)


def analyse(runs: Mapping[str, List[dict]]) -> Dict[str, object]:
    """Speeds of the five waves and the ratios of section 3.3."""
    dirs = [str(r["dir"]) for study in STUDIES for r in (runs.get(study) or [])[: 3 if study == "anisotropy" else 1]]
    by_wave: Dict[Tuple[str, str], Dict[str, object]] = {}
    for dr in dirs:
        w = analyse_wave(*waves.analysed(dr), run_dir=dr)
        by_wave.setdefault(tuple(w["wave"]), w)
    missing = [label(w) for w in WAVES if w not in by_wave]
    kn = a = None
    for w in by_wave.values():
        run, _ = waves.analysed(w["run"])
        kn, a = run.params.k, run.params.a
        d_contact = waves.contact_geometry(run.meta)[1]
        break
    if kn is None:
        return {"reason": "no run of " + ", ".join(STUDIES)}
    C = eq10_tensor(kn, d_contact)
    speeds = {}
    for wave, w in by_wave.items():
        s = dict(w["measured"])
        s.update({f"theory_{k}": w["theory"][k] for k in ("eq10", "lattice", "preload", "V1_chain")})
        speeds[wave] = s
    return waves._clean({
        "waves": [by_wave[w] for w in WAVES if w in by_wave],
        "missing": missing,
        "ratios": analyse_ratios(speeds, C),
        "moduli_eq10": {label(w): tensor_component(C, w) for w in WAVES},
        "moduli_eq10_paper_d": {label(w): tensor_component(eq10_tensor(kn, 2 * a), w) for w in WAVES},
    })


# --------------------------------------------------------------------------- figures

def plot_speed(run, res, wave_result: Mapping[str, object], ax=None):
    """V of the first peak against distance/l (x/l0 along x, l0 = d/2 there), five-layer
    weighted, with the pre-loaded chain, V1 and the long-wave speeds; y axis from the weighted
    curve and the lines, so single-plane tracking spikes near the source fall outside."""
    ax = gfig.axes(ax, (5.2, 4.0))
    l = run.params.l0
    axis = run.params.direction
    z_src = run.params.source_z(run.z[0])
    prof = res.profile
    sel = res.track.layers
    zc, vc = waves.local_speed(run.z[sel], waves.chain_peak_times(run, sel, res.t_end, True),
                               "chain")
    x = lambda zz: (np.asarray(zz) - z_src) / l  # noqa: E731
    th = wave_result["theory"]
    ax.plot(x(prof.raw_z), prof.raw_speed, ".", ms=2, color="0.65", label="plane to plane")
    ax.plot(x(prof.z), prof.speed, "-", color="tab:blue", lw=1.5, label="five-layer weighted")
    ax.plot(x(zc), vc, "--", color="k", lw=0.8, label="pre-loaded plane chain")
    v1 = wave_result["measured"]["V1"]
    ax.axhline(v1, ls="--", color="tab:blue", lw=0.8, label=f"V1 {v1:.5g} m/s")
    ax.axhline(th["lattice"], color="tab:green", lw=1.2, label=f"lattice long-wave = eq. 10: {th['lattice']:.5g} m/s")
    fr = wave_result["measured"]["front"]
    if fr is not None:
        ax.axhline(fr, color="tab:orange", lw=0.8, ls="-.", label=f"front speed {fr:.5g} m/s")
    # the weighted curve beyond the first five planes sets the lower limit: along x the first
    # planes alternate (two source planes, next-nearest coupling)
    far = x(prof.z) >= 5
    lo = float(np.min(prof.speed[far])) if np.any(far) else float(np.min(prof.speed))
    hi = max(th["lattice"], th["eq10"], v1, fr or 0.0)
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0, x(run.z[sel[-1]]) + 2)
    ax.set_xlabel(f"{axis} / l0 (l0 = {'d/2' if axis != 'z' else 'd/sqrt 2'} = {l * 1e3:.5g} mm along {axis})")
    ax.set_ylabel("V of the first peak (m/s)")
    ax.legend(fontsize=6.5, loc="lower right")
    return ax


def plot_ratios(result: Mapping[str, object], ax=None):
    """Each ratio's estimates relative to the paper's value (%), one group per ratio."""
    ax = gfig.axes(ax, (7.5, 4.2))
    rows = result["ratios"]
    marks = (("eq10", "eq. 10", "k", "o"), ("theory_lattice", "lattice", "tab:green", "s"),
             ("theory_preload", "pre-loaded chain", "tab:olive", "D"), ("front", "measured: front speed", "tab:orange", "^"),
             ("ridge", "measured: ridge slope", "tab:purple", "v"), ("V1", "measured: V1", "tab:blue", "x"),
             ("theory_V1_chain", "chain V1", "tab:cyan", "+"), ("sine", "measured: sine fit", "tab:red", "*"))
    for m_i, (key, lab, col, mk) in enumerate(marks):
        xs, ys = [], []
        for i, r in enumerate(rows):
            v = r.get(key)
            if v is not None:
                xs.append(i + (m_i - len(marks) / 2) * 0.08)
                ys.append(100 * (v / r["paper"] - 1))
        ax.plot(xs, ys, mk, color=col, ms=6, mfc="none" if mk in "os^vD" else col, label=lab)
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels([f"{r['name'].split(',')[0]} = {r['paper']:g}\nmeasured as {r['components']}" for r in rows],
                       fontsize=6.5)
    ax.set_ylabel("ratio / paper's ratio - 1 (%)")
    ax.legend(fontsize=6.5, ncol=2)
    return ax


def plot(result: Mapping[str, object], runs: Mapping[str, List[dict]], out_dir: str) -> List[str]:
    """anisotropy_speed.png (V along x), anisotropy_dispersion.png (maps along x with the
    lattice branch) and anisotropy_ratios.png (the ratios of section 3.3)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    files = []

    def save(fig, name):
        fig.savefig(os.path.join(out_dir, name), dpi=120, bbox_inches="tight")
        plt.close(fig)
        files.append(name)

    along_x = [w for w in result.get("waves", []) if w["wave"][0] == "x"]
    tracked = [w for w in along_x if waves.analysed(w["run"])[1].profile is not None]
    if tracked:
        fig, axs = plt.subplots(1, len(tracked), figsize=(5.2 * len(tracked), 4.2), squeeze=False)
        for ax, w in zip(axs[0], tracked):
            run, res = waves.analysed(w["run"])
            plot_speed(run, res, w, ax=ax)
            ax.set_title(f"Section 3.3 (no figure in the paper): {w['label']}", fontsize=9)
        save(fig, "anisotropy_speed.png")
    spec = [w for w in along_x if waves.analysed(w["run"])[1].spectrum is not None]
    if spec:
        fig, axs = plt.subplots(1, len(spec), figsize=(5.4 * len(spec), 4.6), squeeze=False)
        for ax, w in zip(axs[0], spec):
            run, res = waves.analysed(w["run"])
            how = "sine fit dashed" if w["measured"]["sine"] is not None else "not a sine: no sine fit"
            waves.plot_dispersion(run, res, ax=ax, label=f"Section 3.3: {w['label']}, exact lattice branch ({how})")
        save(fig, "anisotropy_dispersion.png")
    if result.get("ratios"):
        fig, ax = plt.subplots(figsize=(10, 4.6))
        plot_ratios(result, ax=ax)
        ax.set_title("Section 3.3: anisotropy ratios rho V^2 against the paper's 1.25, 2, 2", fontsize=9)
        save(fig, "anisotropy_ratios.png")
    return files


# --------------------------------------------------------------------------- markdown

Verdict = _common.Verdict

#: eq. 10 and the ideal lattice give the paper's ratios "exactly" when they agree to the
#: lattice speeds' own precision: each is the slope omega/k of the branch at k = 1e-4 pi/l,
#: exact to its dispersion (k l)^2/24 ~ 4e-10 and the eigen-solver's round-off ~1e-7 of
#: omega^2 there (test_study_anisotropy, 1e-6 relative): 1e-4 %.
EXACT_PERCENT = 1e-4


def verdict_preload_residuals(rows: Sequence[Tuple[str, Optional[float], Optional[float], Optional[float]]]) -> Verdict:
    """Are the front-speed ratios' residuals the pre-load's? rows: (name, paper/ideal ratio,
    pre-loaded chain ratio, front ratio). A residual is the pre-load's when the front ratio lies
    nearer the pre-loaded chain's than the ideal lattice's (the threshold: their midpoint)."""
    got = [(n, ideal, pre, f) for n, ideal, pre, f in rows if None not in (ideal, pre, f)]
    near = [n for n, ideal, pre, f in got if abs(f - pre) < abs(f - ideal)]
    basis = "threshold: nearer the pre-loaded chain's ratio than the ideal lattice's"
    if got and len(near) == len(got):
        return Verdict(True, f"the front-speed ratios lie nearer the pre-loaded chain's than the ideal lattice's in "
                             f"{len(got)} of {len(got)} ratios ({basis}): their residuals are the pre-load's")
    return Verdict(False, f"the front-speed ratios lie nearer the pre-loaded chain's than the ideal lattice's in "
                          f"{len(near)} of {len(got)} ratios ({basis}): the pre-load does not account for every "
                          "residual")


def _fmt(x, digits=6) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def _speeds_markdown(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The speeds of every wave against the theories."""
    ws = result["waves"]
    lines: List[str] = []
    lines += ["### Speeds", "", "| wave | planes, tracked | " + " | ".join(w for _, w in ESTIMATES) +
              " | eq. 10 (l = d_c) = lattice | pre-loaded chain | chain V1 |",
              "| --- | --- |" + " --- |" * (len(ESTIMATES) + 3)]
    for w in ws:
        me, th = w["measured"], w["theory"]
        cells = []
        for key, _ in ESTIMATES:
            v = me.get(key)
            ref = th["V1_chain"] if key == "V1" else th["lattice"]
            cells.append("n/a (see below)" if v is None else f"{v:.5g} ({waves._fp(waves._pct(v, ref))})")
        tr = w.get("tracked")
        lines.append(f"| {w['label']} | {w['n_layers']}, {f'{tr[0]}..{tr[1]}' if tr else 'none'} | " + " | ".join(cells) +
                     f" | {th['eq10']:.5g} | {th['preload']:.5g} | {_fmt(th['V1_chain'], 5)} |")
    lines += ["", "Speeds in m/s; in brackets: against the lattice long-wave speed, V1 against the chain's V1 on the "
                  "same layers. The front and ridge speeds are the long-wave speeds C describes; V1 is the first "
                  "peak's, slowed by dispersion. The pre-loaded chain (static contact force f0 = kn delta, transverse "
                  "stiffness -f0/d; studies.waves.plane_springs) is the lattice the simulation integrates."]
    for w in ws:
        for key, why in w.get("reasons", {}).items():
            lines.append(f"- {w['label']}, {dict(ESTIMATES)[key]}: not applicable, {why}.")
    if "anisotropy_speed.png" in fig:
        lines += ["", f"![V of the first peak along x]({fig['anisotropy_speed.png']})"]
    if "anisotropy_dispersion.png" in fig:
        lines += ["", f"![dispersion maps along x]({fig['anisotropy_dispersion.png']})"]
    rb = [w for w in ws if "ridge_vs_branch" in w]
    if rb:
        lines += ["", "Ridge against the exact branch (no fit): " + "; ".join(
            f"{w['label']}: rms {w['ridge_vs_branch']['rms_percent']:.2g} % ({w['ridge_vs_branch']['rms_bins']:.2f} "
            f"frequency bins)" for w in rb) + "."]
    return lines


def _ratios_markdown(result: Mapping[str, object], fig: Mapping[str, str]) -> List[str]:
    """The speed ratios (rho V^2) against the paper and the theories."""
    lines: List[str] = []
    lines += ["", "### Ratios (rho V^2, the density cancels)", ""]
    if "anisotropy_ratios.png" in fig:
        lines += [f"![anisotropy ratios]({fig['anisotropy_ratios.png']})", ""]
    cols = (("eq10", "eq. 10"), ("theory_lattice", "lattice"), ("theory_preload", "pre-loaded chain"),
            ("front", "front speeds"), ("ridge", "ridge slopes"), ("sine", "sine fits"), ("V1", "V1"),
            ("theory_V1_chain", "chain V1"))
    lines += ["| ratio | paper | " + " | ".join(c for _, c in cols) + " |", "| --- | --- |" + " --- |" * len(cols)]
    big = []
    for r in result["ratios"]:
        cells = []
        for key, name in cols:
            v = r.get(key)
            p = waves._pct(v, r["paper"])
            cells.append("n/a" if v is None else f"{v:.5g} ({waves._fp(p)})")
            if p is not None and abs(p) > _common.REASON_THRESHOLD_PERCENT:
                big.append((r, key, name, v, p))
        lines.append(f"| {r['name']} = ({r['numerator']} / {r['denominator']})^2 | {r['paper']:g} | " +
                     " | ".join(cells) + " |")
    lines += ["", "In brackets: against the paper's ratio. Sine fits are n/a where a wave of the ratio is the P wave "
                  "along x (not a sine)."]
    if big:
        lines += ["", f"Differences above {_common.REASON_THRESHOLD_PERCENT:g} % (the doc's rule for a written "
                      "reason, not an agreement test):", ""]
        for r, key, name, v, p in big:
            if key in ("V1", "theory_V1_chain"):
                la, lb = r[f"lag_{key}"]
                expl = (f"V1 is the first peak's speed, not a long-wave speed: it lags the lattice long-wave speed "
                        f"by {waves._fp(None if la is None else 100 * la)} ({r['numerator']}) and "
                        f"{waves._fp(None if lb is None else 100 * lb)} ({r['denominator']}), which makes the ratio "
                        f"{waves._fp(None if la is None or lb is None else 100 * (((1 + la) / (1 + lb)) ** 2 - 1))} "
                        "larger")
                if key == "V1":
                    ch = r.get("theory_V1_chain")
                    expl += (f"; the chain's V1 on the same layers gives {_fmt(ch, 5)} "
                             f"({waves._fp(waves._pct(v, ch))} from ours)")
            else:
                expl = "see the speeds table and the ridge resolution above"
            lines.append(f"- {r['name']}, {name}: {v:.5g} ({waves._fp(p)}): {expl}.")
    else:
        lines += ["", f"No estimate differs from the paper's ratio by more than {_common.REASON_THRESHOLD_PERCENT:g} %."]
    pre = [(r["name"], r.get("theory_preload"), r.get("front")) for r in result["ratios"]]
    vp = verdict_preload_residuals([(r["name"], r["paper"], r.get("theory_preload"), r.get("front"))
                                    for r in result["ratios"]])
    exact = [abs(waves._pct(r.get(k), r["paper"])) for r in result["ratios"] for k in ("eq10", "theory_lattice")
             if r.get(k) is not None]
    worst = max(exact) if exact else None
    lines += ["", "The pre-loaded chain gives " + "; ".join(f"{n} {_fmt(p, 5)} (front {_fmt(f, 5)})" for n, p, f in pre)
              + f": {vp}. The ideal lattice and eq. 10 give the paper's ratios "
              + ("n/a" if worst is None else
                 f"to {worst:.1e} %, " + ("exactly (round-off; threshold " if worst <= EXACT_PERCENT else
                                          "not exactly (threshold ") + f"{EXACT_PERCENT:g} %)") + ".", ""]
    return lines


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    """The section of doc/reproduction.md for the anisotropy of section 3.3."""
    fig = {os.path.basename(f): f for f in figures}
    lines = ["## Anisotropy: waves along x and z (section 3.3)", ""]
    if "ratios" not in result:
        return "\n".join(lines + [f"Not measured: {result.get('reason')}.", ""])
    lines += [
        "The paper: 'a set of simulations exploring the anisotropy ... with P- and S-waves in other directions "
        "... obtained similar agreement concerning the wave speeds', summarised by Cxxxx/Czzzz = 1.25, "
        "Czxzx/Cyxyx = 2 and Czzzz/Czxzx = 2 (eq. 10; rho V^2 = C_{e q e q} for propagation e, polarisation q). "
        "Runs: `anisotropy` (along x: the planes normal to x are d/2 apart, ends two planes thick), `p_wave` and "
        "`s_wave` (along z). Cyxyx (S along y, pol x) is Cxyxy (S along x, pol y) by the square layers' 90 degree "
        "rotation; without friction Czxzx = Cxzxz, so each S ratio is also measured with the S wave along x. "
        "Along x a plane couples to the planes n +- 1 and n +- 2 (the in-layer neighbour at +-d): the P branch "
        "omega^2 = (4/m) (K1 sin^2(k l/2) + K2 sin^2(k l)) is not a sine, so the layer-chain sine fit does not apply "
        "to it; its ridge is compared with the exact lattice branch along x instead (the long-wave slope of the "
        "ridge). The S waves along x are sines without friction.", ""]
    if result.get("missing"):
        lines += [f"Missing runs: {', '.join(result['missing'])}: their ratios are not measured.", ""]
    lines += _speeds_markdown(result, fig)
    lines += _ratios_markdown(result, fig)
    return "\n".join(lines).rstrip() + "\n"
