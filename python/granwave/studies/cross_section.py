"""Section 2.2: do the results depend on the cross-section lx = ly?

"We checked that the results do not depend on the extension in the x- and
y-directions by comparing simulations with different size lx, ly. Therefore
lx = ly = 4d was used." The sweep studies "cross_section" (the monodisperse P
wave of figure 2) and "cross_section_poly" (the polydisperse packing,
Da = 2 delta, seed 4711) run 4 x 4, 8 x 8 and 16 x 16 particles per layer;
the 4 x 4 runs of "polydisperse" at Da = 2 delta with three seeds give the
sample-to-sample noise of a 4 x 4 packing. Measured:

* monodisperse: the largest difference of sigma_zz of any layer at any time
  between the cross-sections, against the round-off scale (:func:`ulp_stress_scale`);
* polydisperse: the difference of the layer signals between 4 x 4 and 8 x 8 and
  between 8 x 8 and 16 x 16 at z/l0 = 10, 80, 150 relative to the first peak,
  the P speeds per cross-section, against the seed spread and the 1/ncell noise
  of a layer average (:func:`layer_noise_model`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import paper, speed
from .. import analysis as ana, run as grun, windows
from . import _common

STUDIES = ("cross_section", "cross_section_poly", "polydisperse")

#: The polydisperse runs of the "polydisperse" study that give the 4 x 4 seed-to-seed
#: spread: the same Da/delta as "cross_section_poly" (section 3.6: Da = 2 delta).
POLY_DA_OVER_DELTA = "2"

#: Noise level (fraction of the first peak) for the extrapolated cross-section of one run.
NOISE_TARGET = 0.01

#: Significant digits of layers.dat (examples/common/record.lmp: format " %.12g").
RECORD_DIGITS = 12

#: Contacts per particle of the ordered FCC column (section 2.2, C = 12): a layer's stress sums
#: 12 n^2 contact terms for n x n particles per layer.
CONTACTS_PER_PARTICLE = 12


# --- numerics on arrays -----------------------------------------------------------------------

@dataclass(frozen=True)
class LargestDifference:
    """max |a - b| over times and layers, relative to ``scale``; where (sample, layer)."""

    value: float
    sample: int
    layer: int


def largest_difference(a: np.ndarray, b: np.ndarray, scale: float) -> LargestDifference:
    """Largest |a - b| of two records a[t, layer], b[t, layer] of one shape, over ``scale``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"records of different shape {a.shape} and {b.shape}")
    d = np.abs(a - b)
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    return LargestDifference(value=float(d[i, j] / scale), sample=int(i), layer=int(j))


def ulp_stress_scale(sigma0: float, z_max: float, overlap: float) -> float:
    """Stress change (Pa) of one unit in the last place of the largest coordinate z_max (m).

    A contact's force is k times its overlap; the overlap is a difference of two
    positions, each stored with a rounding of up to half a unit in the last place
    (numpy.spacing(z_max), 5.6e-17 m at 0.28 m). One such unit changes a layer's
    stress by sigma0 spacing(z_max)/overlap, sigma0 being the stress of the
    overlap ``overlap`` (m). Runs that add the same numbers in a different order
    (a wider cross-section, other neighbour lists) differ by a few of these.
    """
    return float(abs(sigma0) * np.spacing(abs(z_max)) / overlap)


def print_unit(value: float, digits: int = RECORD_DIGITS) -> float:
    """The unit of the last printed digit of ``value`` written with ``digits``
    significant digits (%.{digits}g)."""
    return float(10.0 ** (np.floor(np.log10(abs(value))) - (digits - 1)))


def layer_noise_model(spread_ref: float, n_ref: int, a: int, b: int) -> float:
    """Expected difference between the layer signals of two independent packings with
    a x a and b x b particles per layer, given the difference ``spread_ref`` between two
    packings of n_ref x n_ref.

    A layer signal is the mean over its n^2 particles; with independent particle
    disorder its sample noise falls as 1/n, and the difference of two independent
    packings as sqrt(1/a^2 + 1/b^2): spread_ref sqrt(1/a^2 + 1/b^2) / sqrt(2/n_ref^2).
    """
    return float(spread_ref * np.sqrt(1.0 / a ** 2 + 1.0 / b ** 2) / np.sqrt(2.0 / n_ref ** 2))


def signal_difference(xa: np.ndarray, xb: np.ndarray, t_end: float, dt: float, peak: float) -> float:
    """max_t |xa - xb| up to t_end (s) of two signals sampled at dt from t = 0, over ``peak``."""
    n = int(np.floor(t_end / dt * (1 + 1e-12))) + 1
    return float(np.max(np.abs(np.asarray(xa[:n]) - np.asarray(xb[:n]))) / peak)


# --- verdicts (doc/reproduction.md) ---------------------------------------------------------

Verdict = _common.Verdict


def roundoff_ulps(ncell: int, contacts_per_particle: int = CONTACTS_PER_PARTICLE) -> float:
    """Round-off threshold (units in the last place) of a layer's stress with ncell x ncell
    particles: summing its N = 12 ncell^2 contact terms in another order changes the sum by
    about sqrt(N) units when the roundings are independent (the statistical estimate of a
    reordered floating-point sum); a dependence on the cross-section would show above it."""
    return float(np.sqrt(contacts_per_particle * ncell ** 2))


def verdict_roundoff(differences: Sequence[Mapping[str, object]], ulp_scale: float) -> Verdict:
    """Do the monodisperse cross-sections differ by round-off only? differences: dicts with
    ncell, value (largest difference over the first peak), at_t0 and over_time; each must start
    identical (exactly 0 at t = 0) and stay within :func:`roundoff_ulps` of the larger one."""
    if not differences:
        return Verdict(False, "not measured")
    parts, ok = [], True
    for d in differences:
        ulps, thr = d["value"] / ulp_scale, roundoff_ulps(int(d["ncell"]))
        within = d["at_t0"] == 0 and ulps <= thr
        ok &= within
        parts.append(f"{d['ncell']} x {d['ncell']}: {ulps:.2g} ulps, {'within' if within else 'beyond'} "
                     f"sqrt({CONTACTS_PER_PARTICLE} x {d['ncell']}^2) = {thr:.3g}"
                     + ("" if d["at_t0"] == 0 else f", {d['at_t0']:.2g} at t = 0"))
    growth = []
    for d in differences:
        y = np.asarray(d.get("over_time") or [], dtype=float)
        if y.size >= 4:
            growth.append(float(np.max(y[y.size // 2:])) > float(np.max(y[: y.size // 2])))
    grows = (" The difference grows with time (larger in the second half of the record), as accumulated "
             "roundings do." if growth and all(growth) else "")
    if ok:
        return Verdict(True, "; ".join(parts) + " (threshold: a reordered sum of a layer's contact terms; every run "
                                                "identical at t = 0): round-off only, no dependence on the "
                                                "cross-section." + grows)
    return Verdict(False, "; ".join(parts) + " (threshold: a reordered sum of a layer's contact terms, and identical "
                                             "at t = 0): more than round-off, the cross-section changes the signal."
                   + grows)


def verdict_noise_model(ratios: Mapping[str, Sequence[float]], seed_pairs: Mapping[str, Sequence[float]]) -> Verdict:
    """Measured over modelled difference at each z against the scatter of the 4 x 4 seed pairs at
    that z (largest over smallest pair difference, s): the model holds where every ratio lies in
    [1/s, s], the spread that three equivalent differences themselves show."""
    parts, ok = [], True
    for z, r in ratios.items():
        pairs = [p for p in seed_pairs.get(z, []) if p and p > 0]
        if not r or len(pairs) < 2:
            continue
        sc = max(pairs) / min(pairs)
        inside = min(r) >= 1 / sc and max(r) <= sc
        ok &= inside
        parts.append(f"z/l0 = {z}: {min(r):.2f} .. {max(r):.2f}, {'inside' if inside else 'outside'} 1/{sc:.2f} .. "
                     f"{sc:.2f}")
    if not parts:
        return Verdict(False, "not measured")
    return Verdict(ok, "; ".join(parts) + " (threshold: the scatter of the three 4 x 4 seed pairs at that z)")


def verdict_speed_trend(v_cells: Sequence[float], v_seeds: Sequence[float]) -> Verdict:
    """V1 over the cross-sections against its range over the 4 x 4 seeds: a trend with n counts
    only if it is monotonic and larger than the seeds' range."""
    rc = max(v_cells) / min(v_cells) - 1
    rs = max(v_seeds) / min(v_seeds) - 1
    mono = len(v_cells) > 2 and (all(b < a for a, b in zip(v_cells[:-1], v_cells[1:]))
                                 or all(b > a for a, b in zip(v_cells[:-1], v_cells[1:])))
    if mono and rc > rs:
        return Verdict(True, f"it changes monotonically with n, by {100 * rc:.2f} %, more than the seed range "
                             f"({100 * rs:.2f} %, the threshold): a dependence on the cross-section")
    return Verdict(False, ("it changes monotonically with n" if mono else "it does not change monotonically with n")
                   + f", by {100 * rc:.2f} %, " + ("less" if rc <= rs else "more") + f" than the seed range "
                   f"({100 * rs:.2f} %, the threshold): one packing per cross-section cannot tell such a change "
                   "from the noise")


# --- analysis of the runs ------------------------------------------------------------------

def _ncell(r: Mapping[str, object]) -> int:
    return int(_common.recorded(r, "ncell", 4))


def _seed(r: Mapping[str, object]) -> str:
    return _common.relax_record(r).get("seed", "None")


def _seed_run(r: Mapping[str, object]) -> bool:
    """A polydisperse run with the cross-section study's Da/delta and the 4 x 4 cross-section."""
    poly = _common.relax_record(r).get("poly")
    return poly is not None and float(poly) == float(POLY_DA_OVER_DELTA) and _ncell(r) == 4


def _signal(run: grun.RunData) -> np.ndarray:
    """(sigma_zz - sigma0_zz)/sigma0_zz of every layer, sigma0 of its own packing."""
    s = run.fields["szz"]
    return (s - s[0]) / s[0]



def _coordination(r: Mapping[str, object]) -> Optional[float]:
    """Mean coordination of the mobile particles after the relaxation (relax.txt), None without it."""
    c = _common.relax_record(r).get("coordination")
    return None if c is None else float(c)


def _speeds(run: grun.RunData) -> Tuple[Optional[float], Optional[float], List[str]]:
    res = ana.analyse_run(run)
    why = [f"{a}: {b}" for a, b in res.missing if a.startswith("peak tracking")]
    front = res.front
    if front and front[0] is None:
        why.append(f"front speed: {front[1]}")
    return (res.linear.velocity if res.linear is not None else None,
            front[0].velocity if front and front[0] is not None else None, why)


def _first_peaks(run: grun.RunData, t_end: np.ndarray) -> Dict[str, Optional[float]]:
    dt = run.params.dt
    x = _signal(run)
    out = {}
    for zl in paper.FIG2_POSITIONS:
        j = grun.layer_at(run, zl)
        try:
            out[str(zl)] = float(speed.first_peaks(x[:, j:j + 1], dt, t_end=float(t_end[j])).amplitude[0])
        except ValueError:
            out[str(zl)] = None
    return out


def analyse_mono(runs: Sequence[dict]) -> Dict[str, object]:
    """The monodisperse cross-sections against the smallest one."""
    rows = sorted(runs, key=_ncell)
    loaded = {_ncell(r): grun.load_run(r["dir"]) for r in rows}
    ref_n = min(loaded)
    ref = loaded[ref_n]
    s_ref = ref.fields["szz"]
    te = windows.usable_record(ref)
    j10 = grun.layer_at(ref, paper.FIG2_POSITIONS[0])
    peak = _first_peaks(ref, te)[str(paper.FIG2_POSITIONS[0])] * float(s_ref[0, j10])  # Pa
    sigma0 = float(s_ref[0, j10])
    l0 = ref.params.l0
    out: Dict[str, object] = {"ncell": sorted(loaded), "reference_ncell": ref_n, "peak_Pa": peak,
                              "peak_z_over_l0": paper.FIG2_POSITIONS[0], "sigma0_Pa": sigma0,
                              "ulp_scale": ulp_stress_scale(sigma0, float(np.max(np.abs(ref.z))) + 0.5 * l0,
                                                            ref.params.contact_overlap) / peak,
                              "print_scale": print_unit(sigma0) / peak, "differences": [], "V1": {}, "front": {},
                              "not_measured": []}
    for n, run in loaded.items():
        v1, front, why = _speeds(run)
        out["V1"][str(n)], out["front"][str(n)] = v1, front
        out["not_measured"] += [f"{n} x {n}: {w}" for w in why]
        if n == ref_n:
            continue
        if run.fields["szz"].shape != s_ref.shape:
            out["not_measured"].append(f"{n} x {n}: record of shape {run.fields['szz'].shape}, "
                                       f"the {ref_n} x {ref_n} one {s_ref.shape}")
            continue
        d = largest_difference(run.fields["szz"], s_ref, peak)
        growth = np.max(np.abs(run.fields["szz"] - s_ref), axis=1) / peak
        out["differences"].append({"ncell": n, "value": d.value, "t": float(ref.t[d.sample]),
                                   "z_over_l0": float((ref.z[d.layer] - ref.z[0]) / l0),
                                   "at_t0": float(growth[0]), "over_time": growth.tolist()})
    out["dt"] = ref.params.dt
    return out


def analyse_poly(runs: Sequence[dict], seed_runs: Sequence[dict]) -> Dict[str, object]:
    """The polydisperse cross-sections against each other and against the 4 x 4 seed spread."""
    loaded = {_ncell(r): grun.load_run(r["dir"]) for r in sorted(runs, key=_ncell)}
    seeds = {_seed(r): grun.load_run(r["dir"]) for r in seed_runs}
    out: Dict[str, object] = {"ncell": sorted(loaded), "expected_ncell": [4, 8, 16], "first_peak": {},
                              "coordination": {str(_ncell(r)): _coordination(r) for r in runs},
                              "seed_coordination": {_seed(r): _coordination(r)
                                                    for r in seed_runs},
                              "V1": {}, "front": {}, "differences": [], "seeds": None, "not_measured": []}
    missing = [n for n in out["expected_ncell"] if n not in loaded]
    if missing:
        out["not_measured"].append(f"no finished cross_section_poly run with ncell = {missing} in the tree")
    ends = {}
    for n, run in loaded.items():
        ends[n] = windows.usable_record(run)
        out["first_peak"][str(n)] = _first_peaks(run, ends[n])
        v1, front, why = _speeds(run)
        out["V1"][str(n)], out["front"][str(n)] = v1, front
        out["not_measured"] += [f"{n} x {n}: {w}" for w in why]
    for a, b in ((4, 8), (8, 16), (4, 16)):
        if a not in loaded or b not in loaded:
            continue
        ra, rb = loaded[a], loaded[b]
        row = {"a": a, "b": b, "by_z": {}}
        for zl in paper.FIG2_POSITIONS:
            pk = out["first_peak"][str(b)][str(zl)]
            if pk is None:
                row["by_z"][str(zl)] = None
                continue
            j = grun.layer_at(ra, zl)
            row["by_z"][str(zl)] = signal_difference(_signal(ra)[:, j], _signal(rb)[:, j],
                                                     float(min(ends[a][j], ends[b][j])), ra.params.dt, pk)
        out["differences"].append(row)
    if len(seeds) >= 2:
        names = sorted(seeds)
        sd: Dict[str, object] = {"seeds": names, "ncell": 4, "pairs": {}, "V1": {}, "front": {}}
        te = {s: windows.usable_record(run) for s, run in seeds.items()}
        peaks = {s: _first_peaks(run, te[s]) for s, run in seeds.items()}
        for zl in paper.FIG2_POSITIONS:
            vals = []
            for i, a in enumerate(names):
                for b in names[i + 1:]:
                    pk = peaks[b][str(zl)]
                    if pk is None:
                        continue
                    j = grun.layer_at(seeds[a], zl)
                    vals.append(signal_difference(_signal(seeds[a])[:, j], _signal(seeds[b])[:, j],
                                                  float(min(te[a][j], te[b][j])), seeds[a].params.dt, pk))
            sd["pairs"][str(zl)] = vals
        for s, run in seeds.items():
            v1, front, why = _speeds(run)
            sd["V1"][s], sd["front"][s] = v1, front
            out["not_measured"] += [f"seed {s}: {w}" for w in why]
        out["seeds"] = sd
        # the 1/ncell model of a layer mean, scaled by the rms seed-pair difference at 4 x 4
        out["model"] = {}
        for zl in paper.FIG2_POSITIONS:
            v = sd["pairs"][str(zl)]
            if not v:
                continue
            ref = float(np.sqrt(np.mean(np.square(v))))
            out["model"][str(zl)] = {"seed_rms": ref, "pairs": {f"{a}-{b}": layer_noise_model(ref, 4, a, b)
                                                                for a, b in ((4, 8), (8, 16), (4, 16))},
                                     "single_run_noise": {str(n): ref / np.sqrt(2.0) * 4.0 / n for n in (4, 8, 16)}}
    else:
        out["not_measured"].append(f"fewer than two 'polydisperse' runs at Da = {POLY_DA_OVER_DELTA} delta: "
                                   "no seed spread")
    return out


def analyse(runs: Mapping[str, List[dict]]) -> Dict[str, object]:
    """Both parts of section 2.2's check (see the module docstring)."""
    out: Dict[str, object] = {"mono": analyse_mono(runs["cross_section"]), "poly": None}
    if runs.get("cross_section_poly"):
        seed_runs = [r for r in runs.get("polydisperse", []) if _seed_run(r)]
        out["poly"] = analyse_poly(runs["cross_section_poly"], seed_runs)
    return out


# --- figures --------------------------------------------------------------------------------

def plot_mono_roundoff(result: Mapping[str, object], ax=None):
    """Largest difference of sigma_zz over all layers against t (ms), each cross-section
    against the smallest, relative to the first peak; the one-ulp and the print scale."""
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.subplots(figsize=(6.4, 4.2))[1]
    mono = result["mono"]
    for d in mono["differences"]:
        y = np.asarray(d["over_time"])
        t = np.arange(y.size) * mono["dt"] * 1e3
        ax.plot(t, y, lw=1, label=f"{d['ncell']} x {d['ncell']} vs {mono['reference_ncell']} x "
                                              f"{mono['reference_ncell']}")
    ax.axhline(mono["ulp_scale"], color="k", ls="--", lw=1, label="one ulp of z in the overlap")
    ax.axhline(mono["print_scale"], color="0.5", ls=":", lw=1, label="last digit of layers.dat")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("max over layers |d sigma_zz| / first peak")
    ax.set_title("Section 2.2, monodisperse: cross-sections differ by round-off")
    ax.legend(fontsize=8)
    return ax


def plot_poly_signals(loaded: Mapping[int, grun.RunData], seeds: Mapping[str, grun.RunData], axes=None):
    """Polydisperse signals (sigma_zz - sigma0)/sigma0 at z/l0 = 10, 80, 150 for each
    cross-section (figure 8's positions), the 4 x 4 seeds in grey. Returns the first Axes."""
    if axes is None:
        import matplotlib.pyplot as plt

        axes = plt.subplots(3, 1, figsize=(7.5, 8), sharex=True)[1]
    colours = {4: "tab:blue", 8: "tab:orange", 16: "tab:green"}
    for ax, zl in zip(axes, paper.FIG2_POSITIONS):
        for k, (s, run) in enumerate(sorted(seeds.items())):
            j = grun.layer_at(run, zl)
            ax.plot(run.t * 1e3, _signal(run)[:, j], color="0.7", lw=0.8,
                    label="4 x 4, other seeds" if k == 0 else None)
        for n, run in sorted(loaded.items()):
            j = grun.layer_at(run, zl)
            ax.plot(run.t * 1e3, _signal(run)[:, j], color=colours.get(n), lw=1.2, label=f"{n} x {n}")
        ax.set_ylabel(f"(sigma_zz - sigma0)/sigma0\nz = {zl:g} l0")
        ax.grid(alpha=0.3)
    axes[0].set_title("Section 2.2 / figure 8: polydisperse P wave (Da = 2 delta) per cross-section")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (ms)")
    return axes[0]


def plot_poly_differences(result: Mapping[str, object], ax=None):
    """Difference of the layer signals between cross-sections (relative to the first peak)
    against the larger ncell, per z/l0, with the 4 x 4 seed spread and the 1/ncell model."""
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.subplots(figsize=(6.4, 4.4))[1]
    poly = result["poly"]
    colours = dict(zip((str(z) for z in paper.FIG2_POSITIONS), ("tab:blue", "tab:orange", "tab:green")))
    for zl, c in colours.items():
        for half, mk, ls in ((True, "o", "-"), (False, "s", "none")):
            pts = [(d["b"], d["by_z"][zl]) for d in poly["differences"]
                   if (d["a"] * 2 == d["b"]) == half and d["by_z"][zl] is not None]
            if pts:
                x, y = zip(*pts)
                ax.plot(x, y, marker=mk, ls=ls, color=c)
        m = poly.get("model", {}).get(zl)
        if m:
            ax.plot([8, 16], [m["pairs"]["4-8"], m["pairs"]["8-16"]], "--", color=c, lw=1)
            ax.plot([16], [m["pairs"]["4-16"]], "s", mfc="none", color=c, ms=9)
            ax.plot([4] * len(poly["seeds"]["pairs"][zl]), poly["seeds"]["pairs"][zl], "x", color=c, ms=7)
        ax.plot([], [], "-", color=c, lw=4, label=f"z = {zl} l0")
    ax.plot([], [], "o-", color="0.4", label="n/2 x n/2 vs n x n")
    ax.plot([], [], "s", color="0.4", label="4 x 4 vs 16 x 16")
    ax.plot([], [], "--", color="0.4", label="1/n model from the 4 x 4 seed spread")
    ax.plot([], [], "s", mfc="none", color="0.4", label="the model for 4 x 4 vs 16 x 16")
    ax.plot([], [], "x", color="0.4", label="4 x 4 vs 4 x 4, other seed (at n = 4)")
    ax.set_xscale("log", base=2)
    ax.set_xticks([4, 8, 16])
    ax.set_xticklabels(["4", "8", "16"])
    ax.set_ylim(0, None)
    ax.set_xlabel("n (particles per side of the larger cross-section)")
    ax.set_ylabel("max_t |signal difference| / first peak")
    ax.set_title("Section 2.2, polydisperse: signal difference against cross-section")
    ax.legend(fontsize=7)
    return ax


def plot(result: Mapping[str, object], runs: Mapping[str, List[dict]], out_dir: str) -> List[str]:
    import matplotlib

    matplotlib.use("Agg")
    from .. import figures

    names = []
    if result["mono"]["differences"]:
        figures.save(plot_mono_roundoff(result), os.path.join(out_dir, "cross_section_mono.png"))
        names.append("cross_section_mono.png")
    if result.get("poly"):
        loaded = {_ncell(r): grun.load_run(r["dir"]) for r in runs.get("cross_section_poly", [])}
        seeds = {_seed(r): grun.load_run(r["dir"]) for r in runs.get("polydisperse", [])
                 if _seed_run(r) and _seed(r) != "4711"}
        figures.save(plot_poly_signals(loaded, seeds), os.path.join(out_dir, "cross_section_poly_signals.png"))
        names.append("cross_section_poly_signals.png")
        if result["poly"]["differences"]:
            figures.save(plot_poly_differences(result), os.path.join(out_dir, "cross_section_poly_differences.png"))
            names.append("cross_section_poly_differences.png")
    return names


# --- doc/reproduction.md ------------------------------------------------------------------

def _pct(x: Optional[float], ref: Optional[float]) -> str:
    return "n/a" if x is None or ref is None else f"{100 * (x / ref - 1):+.2f} %"


def _f(x: Optional[float], fmt: str = ".4g") -> str:
    return "n/a" if x is None else format(x, fmt)


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    mono = result["mono"]
    n0 = mono["reference_ncell"]
    lines = ["## Cross-section independence (section 2.2)", "",
             "The paper: \"We checked that the results do not depend on the extension in the x- and y-directions "
             "by comparing simulations with different size lx, ly. Therefore lx = ly = 4d was used.\"", "",
             f"Monodisperse P wave (sweep study `cross_section`, {', '.join(f'{n} x {n}' for n in mono['ncell'])}): "
             f"the largest difference of sigma_zz of any layer at any time from the {n0} x {n0} run, relative to "
             f"its first peak at z/l0 = {mono['peak_z_over_l0']} ({mono['peak_Pa']:.5g} Pa = "
             f"{mono['peak_Pa'] / mono['sigma0_Pa']:.4g} sigma0):", "",
             "| cross-section | largest difference / first peak | at t, z/l0 | in ulps of z | at t = 0 |",
             "| --- | --- | --- | --- | --- |"]
    for d in mono["differences"]:
        lines.append(f"| {d['ncell']} x {d['ncell']} | {d['value']:.3g} | "
                     f"{1e3 * d['t']:.3f} ms, {d['z_over_l0']:.0f} | "
                     f"{d['value'] / mono['ulp_scale']:.2g} | {d['at_t0']:.3g} |")
    lines += ["",
              f"Expected: round-off only. The ordered packing is the same in every column, so a wider cross-section "
              f"only adds the same numbers in another order (other neighbour lists, periodic images at another "
              f"box length). One unit in the last place of the largest z (the far end) in the overlap "
              f"delta = 2 a - sqrt(2) l0 changes sigma_zz by sigma0 spacing(z)/delta, {mono['ulp_scale']:.2g} of "
              f"the first peak (`ulp_stress_scale`); layers.dat prints {RECORD_DIGITS} digits, "
              f"{mono['print_scale']:.2g} of it. Measured: {verdict_roundoff(mono['differences'], mono['ulp_scale'])}"]
    v1 = [v for v in mono["V1"].values() if v is not None]
    if len(v1) > 1:
        per = ", ".join(f"{n} x {n}: {_f(v, '.8g')}" for n, v in mono["V1"].items())
        lines.append(f"V1 per cross-section: {per} m/s (paper's Vp1 {paper.VP1:g} m/s, {_pct(v1[0], paper.VP1)}).")
    poly = result.get("poly")
    if poly:
        lines += ["", f"Polydisperse P wave, Da = {POLY_DA_OVER_DELTA} delta, seed 4711 (sweep study "
                      f"`cross_section_poly`; each cross-section is a different random packing, so the noise scale "
                      f"is the spread of the three 4 x 4 seeds of `polydisperse`). Differences are max_t |signal_a - "
                      f"signal_b| of (sigma_zz - sigma0)/sigma0 up to the far-end reflection, over the first peak of "
                      f"the larger cross-section at that z:", ""]
        zs = [str(z) for z in paper.FIG2_POSITIONS]
        lines += ["| compared | " + " | ".join(f"z/l0 = {z}" for z in zs) + " |", "| --- |" + " --- |" * len(zs)]
        for d in poly["differences"]:
            model = poly.get("model", {})
            cells = []
            for z in zs:
                m = model.get(z, {}).get("pairs", {}).get(f"{d['a']}-{d['b']}")
                cells.append(_f(d["by_z"][z], ".3f") + ("" if m is None else f" (model {m:.3f})"))
            lines.append(f"| {d['a']} x {d['a']} vs {d['b']} x {d['b']} | " + " | ".join(cells) + " |")
        sd = poly.get("seeds")
        if sd:
            lines.append("| 4 x 4 vs 4 x 4, seeds " + ", ".join(sd["seeds"]) + " (three pairs) | "
                         + " | ".join(", ".join(f"{v:.3f}" for v in sd["pairs"][z]) for z in zs) + " |")
        lines += ["", "| cross-section | V1 (m/s) | front speed (m/s) | first peak z/l0 = 10, 80, 150 (sigma0) | "
                      "coordination after relaxation |", "| --- | --- | --- | --- | --- |"]
        for n in poly["ncell"]:
            fp = poly["first_peak"][str(n)]
            lines.append(f"| {n} x {n} | {_f(poly['V1'][str(n)], '.5g')} | {_f(poly['front'][str(n)], '.5g')} | "
                         + ", ".join(_f(fp[z], '.4g') for z in zs)
                         + f" | {_f(poly['coordination'].get(str(n)), '.4f')} |")
        if sd:
            v = [x for x in sd["V1"].values() if x is not None]
            f = [x for x in sd["front"].values() if x is not None]
            c = [x for x in poly["seed_coordination"].values() if x is not None]
            lines.append(f"| 4 x 4, seeds {', '.join(sd['seeds'])} | {_f(min(v), '.5g')} .. {_f(max(v), '.5g')} | "
                         f"{_f(min(f), '.5g')} .. {_f(max(f), '.5g')} | | "
                         + (f"{min(c):.4f} .. {max(c):.4f}" if c else "n/a") + " |")
        model = poly.get("model")
        if model:
            lines += ["",
                      "Model (`layer_noise_model`): a layer signal is the mean over its n x n particles; with "
                      "independent disorder its sample noise falls as 1/n, and two packings of n_a and n_b differ "
                      "by the 4 x 4 seed difference (rms of the three pairs) times sqrt(1/n_a^2 + 1/n_b^2)/sqrt(2/16). "
                      "Estimated noise of one run relative to the first peak: " + "; ".join(
                          f"z/l0 = {z}: " + ", ".join(f"{n} x {n} {m['single_run_noise'][n]:.3f}"
                                                      for n in ('4', '8', '16'))
                          for z, m in model.items()) + "."]
            ratios = {z: [d["by_z"][z] / model[z]["pairs"][f"{d['a']}-{d['b']}"] for d in poly["differences"]
                          if d["by_z"][z] is not None and model[z]["pairs"][f"{d['a']}-{d['b']}"]]
                      for z in zs if z in model}
            r = [x for v in ratios.values() for x in v]
            if r:
                vm = verdict_noise_model(ratios, sd["pairs"] if sd else {})
                n1 = {z: 4 * m["single_run_noise"]["4"] / NOISE_TARGET for z, m in model.items()}
                lines.append(f"Measured over model: {min(r):.2f} .. {max(r):.2f} over the {len(r)} differences; {vm}. "
                             + ("The cross-sections differ by what the sample noise of a layer average predicts, and "
                                "no systematic dependence on the cross-section shows above it. So the mean signal "
                                "converges as 1/n, with no cross-section at which it has converged: 16 x 16 still "
                                "carries the noise estimated above, and one run reaches "
                                f"{100 * NOISE_TARGET:g} % of the first peak at n = "
                                + ", ".join(f"{v:.0f} (z/l0 = {z})" for z, v in n1.items())
                                + " (extrapolated). The paper's 4 x 4 polydisperse signals (figure 8) carry the 4 x 4 "
                                "noise; the ordered packing has none (above)." if vm.holds else
                                "The differences are not those of the 1/n sample noise alone: a dependence on the "
                                "cross-section (or a noise the model misses) shows above the seed scatter."))
            v = [poly["V1"][str(n)] for n in poly["ncell"] if poly["V1"][str(n)] is not None]
            sv = [x for x in sd["V1"].values() if x is not None] if sd else []
            if len(v) > 1 and len(sv) > 1:
                lines.append(f"P speed V1: {min(v):.5g} .. {max(v):.5g} m/s over the cross-sections, {min(sv):.5g} .. "
                             f"{max(sv):.5g} m/s over the 4 x 4 seeds: {verdict_speed_trend(v, sv)}.")
        if poly["not_measured"]:
            lines += ["", "Not measured:", ""] + [f"- {n}" for n in poly["not_measured"]]
    if mono["not_measured"]:
        lines += ["", "Not measured (monodisperse):", ""] + [f"- {n}" for n in mono["not_measured"]]
    lines += [""] + [f"![{os.path.basename(f)}]({f})" for f in figures]
    return "\n".join(lines) + "\n"
