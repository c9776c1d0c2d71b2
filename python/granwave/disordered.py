"""Disordered packings under pressure: what one chain measures, the exponent fits, the
effective-medium comparison and the verdicts of the pressure study (doc/disordered.md).

One *chain* is a packing of ``granwave pack`` (directory ``pk``), its strain tests
(``granwave modulus``: ``pk/modulus.txt``) and two step waves through its column
(``examples/packing/in.wave``: ``wave_z`` for P, ``wave_x`` for S).  :func:`measure_chain`
reads them; everything else here works on the numbers (and is tested on synthetic ones).

Long-wave measures of a step of shift Delta: linear fits z = z0 + V t to the first crossings of
a level f Delta over the layers whose crossing lies inside their usable record
(:func:`granwave.analysis.arrival_speed`), at the levels of :data:`LEVELS`. A front that
broadens as it travels (dispersion: an Airy front of width ~ t^(1/3); scattering) gives each
level its own speed, faster below the front's centre and slower above it. The Airy front
u = Delta integral_x^inf Ai(s) ds, x = (z - V t)/(c t^(1/3)), stands at Delta/3 at z = V t:
the crossings of 1/3 of the shift travel at V whatever the width, those of 1/2 lag by a
distance growing as t^(1/3).

Effective-medium theory (EMT: every contact follows the mean strain, isotropic, equal
spheres, force per contact f = pi d^2 p / (Z phi)): the bulk modulus is
K ~ Z phi kn / d for linear springs and K ~ (Z phi)^(2/3) p^(1/3) for Hertz contacts
(tangent stiffness ~ delta^(1/2), delta ~ (f/kn)^(2/3)); with rho_bulk = rho_s phi,
V ~ Z^(1/2) (linear) and V ~ (Z phi)^(1/3) phi^(-1/2) p^(1/6) (Hertz).  At fixed Z and phi
the Hertz exponent is 1/6 and the linear one 0; :func:`emt_exponent` gives the exponent
with the measured Z(p), phi(p).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

__all__ = ["PowerFit", "power_fit", "local_exponents", "emt_exponent", "LEVELS", "bracket", "verdict_bracket", "s_front_coherent",
           "LONG_WAVE_RTOL", "EXPONENT_SIGMAS", "S_COHERENT_MIN_LAYERS", "S_COHERENT_MAX_RSE",
           "verdict_within", "verdict_exponent", "verdict_steepening", "measure_chain", "HERTZ_FIXED_Z",
           "LOW_PRESSURE_LIMIT"]

#: The bound of the long-wave check: |V / sqrt(M/rho_bulk) - 1| below 2 %, four times the
#: half percent in the speed that the strain test's linearity tolerance (1 % in M) allows.
LONG_WAVE_RTOL = 0.02
#: An exponent agrees with a prediction when they differ by less than this many standard errors.
EXPONENT_SIGMAS = 2.0
#: The static column's residual motion must stay below the source shift for the arrivals to be
#: the wave's (the static check's largest displacement over the shift)
STATIC_OVER_SHIFT_MAX = 1.0
#: Ideal exponents of V(p): Hertz at fixed Z (EMT), and the low-pressure value the study compares with.
HERTZ_FIXED_Z = 1.0 / 6.0
LOW_PRESSURE_LIMIT = 1.0 / 4.0
#: A coherent S front: the arrivals at 1/3 of the shift fitted over at least this fraction of the column's
#: layers, with a slope whose standard error is below this fraction of it (a quarter of the
#: 2 % the check allows, so the measure resolves the bound).
S_COHERENT_MIN_LAYERS = 0.5
S_COHERENT_MAX_RSE = LONG_WAVE_RTOL / 4


@dataclass(frozen=True)
class PowerFit:
    """y = A x^n fitted by least squares on ln y against ln x: n, its standard error, A."""

    exponent: float
    stderr: float
    prefactor: float
    points: int


def power_fit(x: Sequence[float], y: Sequence[float]) -> PowerFit:
    """Least-squares slope of ln y against ln x with its standard error from the residuals
    (all points, e.g. every seed at every pressure); at least 3 points, x and y > 0."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size != y.size or x.size < 3:
        raise ValueError(f"power_fit needs at least 3 (x, y) pairs, got {x.size} and {y.size}")
    if not (np.all(x > 0) and np.all(y > 0)):
        raise ValueError("power_fit needs x > 0 and y > 0")
    X, Y = np.log(x), np.log(y)
    coef, cov = np.polyfit(X, Y, 1, cov="unscaled")
    resid = Y - np.polyval(coef, X)
    dof = x.size - 2
    s2 = float(resid @ resid) / dof if dof > 0 else float("nan")
    return PowerFit(float(coef[0]), float(math.sqrt(cov[0, 0] * s2)), float(math.exp(coef[1])), int(x.size))


def local_exponents(x: Sequence[float], y: Sequence[float]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(geometric mid-points, d ln y / d ln x between neighbours, standard errors) of y(x) given
    as the mean and spread of several samples per x: pass x of shape (n,) and y of shape (n, s)
    (s samples at each x, s >= 2); the error of each slope combines the standard errors of the
    two means of ln y."""
    x = np.asarray(x, dtype=float)
    ly = np.log(np.asarray(y, dtype=float))
    if ly.ndim != 2 or ly.shape[0] != x.size or ly.shape[1] < 2:
        raise ValueError("local_exponents: y must have shape (len(x), samples >= 2)")
    order = np.argsort(x)
    x, ly = x[order], ly[order]
    mean = ly.mean(axis=1)
    se = ly.std(axis=1, ddof=1) / math.sqrt(ly.shape[1])
    dl = np.diff(np.log(x))
    return np.sqrt(x[1:] * x[:-1]), np.diff(mean) / dl, np.hypot(se[1:], se[:-1]) / dl


def emt_exponent(law: str, p: Sequence[float], z: Sequence[float], phi: Sequence[float]) -> PowerFit:
    """The exponent of the EMT speed with the measured Z(p) and phi(p) (module docstring):
    the power fit of V_EMT(p) / V_EMT(p_0), V_EMT = Z^(1/2) (linear) or
    (Z phi)^(1/3) phi^(-1/2) p^(1/6) (Hertz)."""
    p, z, phi = (np.asarray(a, dtype=float) for a in (p, z, phi))
    if law == "linear":
        v = np.sqrt(z)
    elif law == "hertz":
        v = np.cbrt(z * phi) / np.sqrt(phi) * p ** (1.0 / 6.0)
    else:
        raise ValueError(f"law must be linear or hertz, got {law!r}")
    return power_fit(p, v)


#: The arrival levels measured (fractions of the shift): 5 %, the precursor; 1/3, an Airy
#: front's centre; 1/2, the level the long-wave check was first made with.
LEVELS = (0.05, 0.2, 1.0 / 3.0, 0.5, 0.7, 0.9)


def bracket(levels: Sequence[float], devs: Sequence[Optional[float]]) -> Optional[Tuple[float, float]]:
    """The two neighbouring levels whose speeds bracket the reference (deviations of opposite
    sign, the lower level faster), or None when no pair does."""
    pairs = [(f, d) for f, d in zip(levels, devs) if d is not None]
    for (f0, d0), (f1, d1) in zip(pairs, pairs[1:]):
        if d0 >= 0 >= d1:
            return f0, f1
    return None


def s_front_coherent(fit: Optional[Tuple[float, float, int]], n_layers: int) -> Tuple[bool, str]:
    """Whether an S wave's arrivals (the fit at 1/3 of the shift) show a coherent front (module
    constants), and why."""
    if fit is None:
        return False, "no arrival fit"
    v, se, layers = fit
    need = S_COHERENT_MIN_LAYERS * n_layers
    if layers < need:
        return False, f"fit over {layers} of {n_layers} layers (fewer than {100 * S_COHERENT_MIN_LAYERS:g} %)"
    if se > S_COHERENT_MAX_RSE * v:
        return False, (f"standard error {100 * se / v:.2g} % of V (above {100 * S_COHERENT_MAX_RSE:g} %)")
    return True, f"fit over {layers} of {n_layers} layers, standard error {100 * se / v:.2g} % of V"


def verdict_within(devs: Sequence[float], bound: float, what: str) -> str:
    """'all N within the bound' or 'K of N outside' for relative deviations ``devs``."""
    devs = np.asarray([d for d in devs if d is not None and np.isfinite(d)], dtype=float)
    if devs.size == 0:
        return f"{what}: no run measured."
    out = int(np.sum(np.abs(devs) >= bound))
    rng = f"{100 * devs.min():+.2f} % to {100 * devs.max():+.2f} %"
    if out == 0:
        return f"{what}: all {devs.size} within {100 * bound:g} % ({rng})."
    return f"{what}: {out} of {devs.size} outside {100 * bound:g} % ({rng})."


def verdict_exponent(fit: PowerFit, target: float, label: str, sigmas: float = EXPONENT_SIGMAS) -> str:
    """Whether an exponent agrees with ``target`` within ``sigmas`` standard errors."""
    gap = fit.exponent - target
    if abs(gap) < sigmas * fit.stderr:
        return (f"{fit.exponent:.4f} +- {fit.stderr:.2g} agrees with {label} ({target:.4f}) within "
                f"{sigmas:g} standard errors")
    side = "above" if gap > 0 else "below"
    n_se = abs(gap) / fit.stderr if fit.stderr > 0 else math.inf
    return (f"{fit.exponent:.4f} +- {fit.stderr:.2g} lies {side} {label} ({target:.4f}) by "
            f"{n_se:.1f} standard errors (more than {sigmas:g})")


def verdict_steepening(mid: np.ndarray, n: np.ndarray, se: np.ndarray, sigmas: float = EXPONENT_SIGMAS) -> str:
    """Whether the local exponent at the lowest pressure exceeds the one at the highest by
    more than ``sigmas`` combined standard errors, and where the low one stands against 1/4."""
    lo, hi = int(np.argmin(mid)), int(np.argmax(mid))
    gap = n[lo] - n[hi]
    err = math.hypot(se[lo], se[hi])
    trend = ("rises towards low pressure" if gap > sigmas * err else
             "falls towards low pressure" if gap < -sigmas * err else "does not change beyond "
             f"{sigmas:g} standard errors")
    near = abs(n[lo] - LOW_PRESSURE_LIMIT) < sigmas * se[lo]
    return (f"the local exponent {trend} ({n[lo]:.3f} +- {se[lo]:.2g} at {mid[lo]:.3g} Pa, "
            f"{n[hi]:.3f} +- {se[hi]:.2g} at {mid[hi]:.3g} Pa; difference {gap:+.3f} +- {err:.2g}); at the lowest "
            f"pressure it is {'within' if near else 'not within'} {sigmas:g} standard errors of 1/4")


def _meta(path: Path) -> Dict[str, str]:
    from .pack import read_metadata

    return read_metadata(path)


def subtract_reference(run, ref):
    """The wave run with the source-free run's record subtracted from every field (the column's
    own residual motion and stress change; both runs start from one restart and differ only by
    the source), the static stress of the first sample kept."""
    import dataclasses

    if run.t.shape != ref.t.shape or run.z.shape != ref.z.shape:
        raise ValueError(f"reference record {ref.t.size} x {ref.z.size} does not match the run's "
                         f"{run.t.size} x {run.z.size}")
    fields = {k: (v - (ref.fields[k] - ref.fields[k][:1]) if k in ref.fields and k != "count" else v)
              for k, v in run.fields.items()}
    return dataclasses.replace(run, fields=fields)


def _contacts(path: Path) -> Optional[Tuple[int, int]]:
    """(contacts at the first sample, at the last) of a run's contacts.dat (record.lmp's census:
    step, sliding, contacts, ...), None without one."""
    if not path.exists():
        return None
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    return (int(float(rows[0][2])), int(float(rows[-1][2]))) if rows else None


def measure_chain(directory) -> Dict[str, object]:
    """The numbers of one chain directory (pk/, wave_z/, wave_x/): packing, moduli, the P and
    S long-wave measures against sqrt(M/rho_bulk), sqrt(G/rho_bulk) and the affine speeds."""
    from . import analysis
    from .run import load_run

    d = Path(directory)
    pk = _meta(d / "pk" / "packing.txt")
    mod = _meta(d / "pk" / "modulus.txt")
    f = lambda m, k: float(m[k])  # noqa: E731
    row: Dict[str, object] = {
        "law": pk["law"], "pressure_target": f(pk, "pressure_target") if "pressure_target" in pk else None,
        "pressure": f(pk, "pressure"), "seed": int(float(pk["seed"])), "n": int(float(pk["n"])),
        "phi": f(pk, "phi"), "z_all": f(pk, "coordination_all"), "z_nr": f(pk, "coordination_nonrattler"),
        "rattler_fraction": f(pk, "rattler_fraction"), "sliding_fraction": f(pk, "sliding_fraction"),
        "mu_prep": f(pk, "mu_prep"), "rho_bulk": f(pk, "rho_bulk"), "lz_over_d0": f(pk, "lz_over_d0"), "aspect": f(pk, "lz") / f(pk, "lx"), "overlap_mean": f(pk, "overlap_mean"),
        "M_zz": f(mod, "M_zz"), "G_xz": f(mod, "G_xz"), "M_lin": f(mod, "M_zz_linearity"),
        "G_lin": f(mod, "G_xz_linearity"), "v_p_relaxed": f(mod, "v_p"), "v_s_relaxed": f(mod, "v_s"),
        "v_p_affine": f(mod, "affine_v_p"), "v_s_affine": f(mod, "affine_v_s"),
        "modulus_f_tol": float(mod.get("f_tol", "nan")), "spin_quenches": int(float(pk.get("spin_quenches", "0"))),
    }
    relaxed = {"p": row["v_p_relaxed"], "s": row["v_s_relaxed"]}
    for pol, key in (("z", "p"), ("x", "s")):
        run = load_run(str(d / f"wave_{pol}"))
        ref_dir = d / f"wave_{pol}0"
        row[f"{key}_reference"] = ref_dir.is_dir()
        if ref_dir.is_dir():
            raw = dict((fr, ft) for fr, ft, _ in analysis.analyse_run(run).arrival_speeds).get(0.5)
            row[f"{key}_half_raw_dev"] = raw[0] / relaxed[key] - 1.0 if raw else None
            run = subtract_reference(run, load_run(str(ref_dir)))
        else:
            row[f"{key}_half_raw_dev"] = None
        res = analysis.analyse_run(run)
        row[f"{key}_layers"] = int(run.z.size)
        fits, devs = [], []
        for level in LEVELS:
            try:
                fit = analysis.arrival_speed(run, res.t_end, level)
            except ValueError:
                fit = None
            fits.append(fit)
            devs.append(fit[0] / relaxed[key] - 1.0 if fit else None)
        row[f"{key}_levels"], row[f"{key}_level_devs"] = fits, devs
        row[f"{key}_bracket"] = bracket(LEVELS, devs)
        row[f"{key}_half"], row[f"{key}_half_dev"] = fits[LEVELS.index(0.5)], devs[LEVELS.index(0.5)]
        third = LEVELS.index(1.0 / 3.0)
        row[f"{key}_third"], row[f"{key}_third_dev"] = fits[third], devs[third]
        five = fits[LEVELS.index(0.05)]
        row[f"{key}_five"] = five
        row[f"{key}_five_vs_affine"] = five[0] / row[f"v_{key}_affine"] - 1.0 if five else None
        row[f"{key}_v1"] = res.linear.velocity if res.linear is not None else None
        row[f"{key}_contacts"] = _contacts(d / f"wave_{pol}" / "contacts.dat")
        row[f"{key}_shift"] = float(run.params.amplitude)
        row[f"{key}_dir"] = str(d / f"wave_{pol}")
    # the static check of granwave pack (2,000 steps without a source): largest displacement of a
    # particle with at least 4 contacts, against the wave's source shift
    row["static_over_shift"] = f(pk, "static_max_displacement_core") / row["p_shift"]
    row["s_coherent"], row["s_coherent_why"] = s_front_coherent(row["s_third"], int(row["s_layers"]))
    return row


#: The speeds whose exponents the study fits: (row key, label); a key ending in a fit name
#: (p_half, ...) takes the fitted speed, the others are numbers of the chain.
SPEEDS = (("p_half", "V_P, 50 % arrivals"), ("p_third", "V_P, 1/3 arrivals"),
          ("v_p_relaxed", "sqrt(M_zz/rho_bulk)"), ("v_p_affine", "V_P affine (eq. 10)"),
          ("v_s_relaxed", "sqrt(G_xz/rho_bulk)"), ("v_s_affine", "V_S affine (eq. 10)"),
          ("s_third", "V_S, 1/3 arrivals (coherent fronts only)"),
          ("s_half", "V_S, 50 % arrivals (coherent fronts only)"))


def speed_of(row: Mapping[str, object], key: str) -> Optional[float]:
    """The speed ``key`` of a chain's row: a fit's V, or the number itself; None if not measured
    (an S fit counts only where the front is coherent, :func:`s_front_coherent`)."""
    value = row.get(key)
    if value is None:
        return None
    if key in ("s_half", "s_third") and not row.get("s_coherent"):
        return None
    return float(value[0]) if isinstance(value, (tuple, list)) else float(value)


def summarise(rows: Sequence[Mapping[str, object]], law: str) -> Dict[str, object]:
    """Fits, local exponents, the EMT comparison and the verdicts of one law's chains."""
    rows = [r for r in rows if r["law"] == law]
    out: Dict[str, object] = {"law": law, "runs": len(rows), "fits": {}, "verdicts": []}
    if len(rows) < 3:
        out["verdicts"].append(f"{law}: {len(rows)} chain(s) measured, no fit (3 needed).")
        return out
    p = np.array([float(r["pressure"]) for r in rows])
    for key, label in SPEEDS:
        pts = [(float(r["pressure"]), speed_of(r, key)) for r in rows]
        pts = [(x, y) for x, y in pts if y is not None and y > 0]
        out["fits"][key] = (label, power_fit(*zip(*pts)) if len(pts) >= 3 else None, len(pts))
    for key in ("M_zz", "G_xz", "z_all", "z_nr", "phi"):
        out["fits"][key] = (key, power_fit(p, [float(r[key]) for r in rows]), len(rows))
    emt = emt_exponent(law, p, [float(r["z_all"]) for r in rows], [float(r["phi"]) for r in rows])
    out["emt"] = emt
    # local exponents of the P speed at half the shift (the long-wave check's measure) between
    # neighbouring target pressures, the seeds as samples
    targets = sorted({float(r["pressure_target"]) for r in rows})
    by = [[speed_of(r, "p_half") for r in rows if float(r["pressure_target"]) == t] for t in targets]
    n_seeds = min(len(b) for b in by)
    if len(targets) >= 3 and n_seeds >= 2 and all(v is not None for b in by for v in b):
        pm = [float(np.exp(np.mean([np.log(float(r["pressure"])) for r in rows if float(r["pressure_target"]) == t])))
              for t in targets]
        out["local"] = local_exponents(pm, [b[:n_seeds] for b in by])
    fixed = (HERTZ_FIXED_Z, "EMT at fixed Z, 1/6") if law == "hertz" else (0.0, "EMT at fixed Z, 0")
    v_m = out["fits"]["v_p_relaxed"][1]
    if v_m is not None:
        out["verdicts"].append(f"{law.capitalize()}, sqrt(M_zz/rho_bulk)(p) exponent: {verdict_exponent(v_m, *fixed)}.")
    v = out["fits"]["p_half"][1]
    if v is not None:
        out["verdicts"].append(f"{law.capitalize()}, V_P(p) exponent (50 % arrivals): {verdict_exponent(v, *fixed)}.")
        emt_fit = PowerFit(emt.exponent, 0.0, emt.prefactor, emt.points)
        combined = PowerFit(v.exponent, math.hypot(v.stderr, emt.stderr), v.prefactor, v.points)
        out["verdicts"].append(f"{law.capitalize()}, V_P(p) exponent (50 % arrivals) against EMT with the measured Z(p), phi(p) "
                               f"({emt.exponent:.4f} +- {emt.stderr:.2g}; the error combines both fits): "
                               f"{verdict_exponent(combined, emt_fit.exponent, 'that EMT exponent')}.")
    m = out["fits"]["M_zz"][1]
    target = (1.0 / 3.0, "EMT at fixed Z, 1/3") if law == "hertz" else (0.0, "EMT at fixed Z, 0")
    out["verdicts"].append(f"{law.capitalize()}, M_zz(p) exponent: {verdict_exponent(m, *target)}.")
    shear = sum(1 for r in rows if (r["v_s_affine"] / r["v_s_relaxed"]) > (r["v_p_affine"] / r["v_p_relaxed"]))
    out["verdicts"].append(f"{law.capitalize()}: the affine estimate's error (affine over relaxed modulus) is larger for "
                           f"G_xz than for M_zz in {shear} of {len(rows)} packings.")
    if "local" in out:
        out["verdicts"].append(f"{law.capitalize()}, V_P (50 % arrivals): {verdict_steepening(*out['local'])}.")
    out["verdicts"].append(verdict_within([r.get("p_half_dev") for r in rows], LONG_WAVE_RTOL,
                                          f"{law.capitalize()}, 50 % P arrivals against sqrt(M_zz/rho_bulk)"))
    out["verdicts"].append(verdict_within([r.get("p_third_dev") for r in rows], LONG_WAVE_RTOL,
                                          f"{law.capitalize()}, P arrivals at 1/3 of the shift against sqrt(M_zz/rho_bulk)"))
    quiet = [r for r in rows if r["static_over_shift"] < STATIC_OVER_SHIFT_MAX]
    out["verdicts"].append(f"{law.capitalize()}: the static column's largest displacement (a particle with at least 4 "
                           f"contacts, 2,000 steps without a source) stays below {STATIC_OVER_SHIFT_MAX:g} times the "
                           f"source shift in {len(quiet)} of {len(rows)} columns (ratios "
                           f"{min(r['static_over_shift'] for r in rows):.2g}-{max(r['static_over_shift'] for r in rows):.2g}).")
    lag = [r for r in rows if r.get("p_half") and r.get("p_third")]
    slower = sum(1 for r in lag if r["p_third"][0] - r["p_half"][0] > EXPONENT_SIGMAS * math.hypot(r["p_third"][1], r["p_half"][1]))
    if lag:
        d50 = np.array([r["p_half_dev"] for r in lag])
        d33 = np.array([r["p_third_dev"] for r in lag])
        out["verdicts"].append(
            f"{law.capitalize()}, P: the 50 % arrivals are slower than the 1/3 arrivals by more than "
            f"{EXPONENT_SIGMAS:g} combined standard errors in {slower} of {len(lag)} columns; against "
            f"sqrt(M_zz/rho_bulk) the 50 % arrivals deviate by {100 * d50.mean():+.2f} % on average (spread "
            f"{100 * d50.std():.2f} %), the 1/3 arrivals by {100 * d33.mean():+.2f} % (spread {100 * d33.std():.2f} %).")
    out["verdicts"].append(verdict_bracket(rows, "p", f"{law.capitalize()}, P: sqrt(M_zz/rho_bulk)", "columns"))
    coherent = [r for r in rows if r.get("s_coherent")]
    out["verdicts"].append(f"{law.capitalize()}, S: a coherent front (fit over at least "
                           f"{100 * S_COHERENT_MIN_LAYERS:g} % of the layers, standard error below "
                           f"{100 * S_COHERENT_MAX_RSE:g} % of V) in {len(coherent)} of {len(rows)} columns.")
    for name, label in (("third", "1/3"), ("half", "50 %")):
        if coherent:
            out["verdicts"].append(verdict_within([r.get(f"s_{name}_dev") for r in coherent], LONG_WAVE_RTOL,
                                                  f"{law.capitalize()}, coherent S fronts ({label} arrivals) "
                                                  "against sqrt(G_xz/rho_bulk)"))
    if coherent:
        out["verdicts"].append(verdict_bracket(coherent, "s", f"{law.capitalize()}, S: sqrt(G_xz/rho_bulk)",
                                               "columns with a coherent front"))
    return out


def verdict_bracket(rows: Sequence[Mapping[str, object]], key: str, what: str, of: str) -> str:
    """In how many of ``rows`` the reference speed ``what`` lies between the speeds of two
    neighbouring arrival levels (each row's ``KEY_bracket``, :func:`bracket`), and which levels."""
    inside = [r for r in rows if r.get(f"{key}_bracket") is not None]
    pairs = sorted({tuple(r[f"{key}_bracket"]) for r in inside})
    return (f"{what} lies between the speeds of two neighbouring arrival levels in {len(inside)} of {len(rows)} "
            f"{of} (levels " + (", ".join(f"{100 * a:.3g}-{100 * b:.3g} %" for a, b in pairs) or "none") + ").")
