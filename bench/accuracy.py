#!/usr/bin/env python3
"""granwave accuracy-cost chart (doc/accuracy.md).

    bash bench/accuracy.sh [--quick]

The P-wave scene of examples/p_wave (4x4x200 particles, step source
Delta/d = 1e-4, deck examples/benchmark/in.accuracy) is run with
dt = G/n for a common output interval G (frictionless 6.4e-6 s = 0.989
dt_crit, frictional 2e-6 s = 0.977 dt_crit; both below the Nyquist limit
pi/omega_max of the P branch) and n = 1 ... 512, so that every run writes
the layer signals at the same times t = i G (no interpolation), plus runs
just past the stability limit.  Frictionless (kt = 0) and frictional (kt/k = 2,
mu = 0.5: the rotational mode lowers dt_crit 3.2x) scenes.

Measured for each dt:
 (a) signal error: ||u_z(t) - u_ref(t)||_2 / ||u_ref||_2 of layer 80
     (z/l0 = 80) over all samples (t <= 1.197 ms, before the front
     reaches the far end), u_ref = Richardson extrapolation
     (4 u_{G/2N} - u_{G/N})/3 of the two finest runs;
 (b) omega0 and V(k->0) = omega0 l0/2 of the sine fit of the dispersion
     ridge (granwave.dispersion, fft spacing, phi = 4) against the exact
     lattice values (granwave.lattice at the contact distance of the
     packing).  The ridge at the smallest k is not usable for V: in the
     1.2 ms window omega(k_1) = V k_1 is below one frequency bin;
 (c) energy error max_t |E(t) - W(t) - E(0)| / max |W|, E = ke + erot + pe,
     W = work of the source (fix wave/source; for the step it is done on the
     first step, the shift against the pre-loaded contacts), thermo every
     sample; for the Ricker source at the end only (the moving source
     layer's kinetic energy is not part of W);
 (d) wall time (LAMMPS loop time, 1 rank) and atom-steps.

Writes bench/results/accuracy.json, doc/accuracy.png and the generated
tables of doc/accuracy.md (between the ACCURACY-TABLES markers).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmprun import EXAMPLES, REPO, STOCK_LABEL, git_state, parse_timing, read_env, run_deck, write_marked_block  # noqa: E402

from granwave import dispersion as gdisp  # noqa: E402
from granwave import io as gio  # noqa: E402
from granwave import lattice  # noqa: E402

DECK = EXAMPLES / "benchmark" / "in.accuracy"
KN, RADIUS, DENSITY, OVERLAP = 1e5, 1e-3, 2000.0, 1e-3
MASS = DENSITY * 4.0 / 3.0 * math.pi * RADIUS ** 3
TC = math.pi / math.sqrt(KN / (MASS / 2))          # two-particle contact duration, 2.0333e-5 s
T_END = 1.1968e-3                                   # simulated time (s): before the front reaches the far end
NLAYERS = 200
LAYER = 80                                          # z/l0 = 80, a receiver of the paper's fig. 2
# G: common output interval (s), just below dt_crit and below the Nyquist limit
# pi/omega_max of the P branch; ns: dt = G/n, the last two make the reference;
# beyond: dt/dt_crit of the runs past the limit (1.56: between the rotational
# and the translational limit of the frictional lattice)
CASES = {
    "frictionless": {"kt": 0.0, "mus": 0.0, "G": 6.4e-6,
                     "ns": [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 256, 512], "beyond": [1.02, 1.2]},
    "frictional": {"kt": 2 * KN, "mus": 0.5, "G": 2.0e-6,
                   "ns": [1, 2, 3, 4, 5, 6, 8, 12, 16, 24, 32, 48, 96, 192], "beyond": [1.02, 1.2, 1.56]},
    # the same scenes with a smooth source (Ricker pulse, f0 = 10 kHz, well inside the
    # P band): the step source jumps between t = 0 and t = dt, an O(dt) timing error
    # that hides the second order of velocity Verlet in the signal error
    "frictionless-ricker": {"kt": 0.0, "mus": 0.0, "G": 6.4e-6, "waveform": "ricker", "wave_param": 1e4,
                                    "ns": [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 256, 512],
                                    "beyond": [], "dispersion": False},
    "frictional-ricker": {"kt": 2 * KN, "mus": 0.5, "G": 2.0e-6, "waveform": "ricker", "wave_param": 1e4,
                                  "ns": [1, 2, 3, 4, 5, 6, 8, 12, 16, 24, 48, 96], "beyond": [],
                                  "dispersion": False},
    # the stock style at equal physics beside it (smooth source): signal error against
    # the gran/hooke/stickslip reference of the same scene; no pair energy is tallied
    "frictionless-ricker-stock": {"kt": 0.0, "mus": 0.0, "G": 6.4e-6, "waveform": "ricker", "wave_param": 1e4,
                                  "style": "hooke_history", "reference": "frictionless-ricker",
                                  "ns": [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128], "beyond": [],
                                  "dispersion": False},
    "frictional-ricker-stock": {"kt": 2 * KN, "mus": 0.5, "G": 2.0e-6, "waveform": "ricker", "wave_param": 1e4,
                                "style": "hooke_history", "reference": "frictional-ricker",
                                "ns": [1, 2, 3, 4, 5, 6, 8, 12, 16, 24], "beyond": [], "dispersion": False},
}
LMP_VARS = ("kt", "mus", "waveform", "wave_param", "style")
REANALYSE = False    # --reanalyse: read the logs of an earlier sweep instead of running LAMMPS
COLS = {"uz": 11}                                    # data column of layers.dat (Row excluded)


def exact(kt):
    dc = 2 * RADIUS * (1 - OVERLAP)
    l0 = dc / math.sqrt(2)
    w0 = lattice.layer_chain_omega0(KN, MASS, "P", kt)
    return {"omega0": w0, "V": w0 * l0 / 2, "l0": l0, "dt_crit": lattice.dt_crit(KN, kt, MASS)}


def run_one(env, case, sample, n, nsamples, work):
    var = {"nlayers": NLAYERS, "sample": sample, "steps_per_sample": n, "nsamples": nsamples,
           "thermo_every": 1, **{k: CASES[case][k] for k in LMP_VARS if k in CASES[case]}}
    t0 = time.time()
    if REANALYSE and (work / "log.lammps").exists():
        out = (work / "log.lammps").read_text(errors="replace")    # the log holds the screen text
    else:
        out = run_deck(env, DECK, work, var, check=False)
    wall = time.time() - t0
    rec = {"case": case, "n": n, "sample": sample, "dt": sample / n, "nsamples": nsamples, "process_wall": wall,
           "error": next((l for l in out.splitlines() if "ERROR" in l), None)}
    try:
        t = parse_timing(out)
        rec["loop"], rec["atom_steps"] = t["loop"], t["atoms"] * t["steps"]
        rec["pair"] = t.get("Pair")
    except RuntimeError:    # no timing (the run stopped): its process time, unknown when reanalysed
        rec["loop"], rec["atom_steps"] = (None if REANALYSE else wall), None
    return rec, work


def analyse(rec, work, ex):
    """Energy error, dispersion fit; returns the uz field (n_t, n_layers) or None."""
    try:
        log = gio.read_log(work / "log.lammps")[-1]
        srcwork = log["f_source"]
        e = log["v_etotal"] - srcwork          # conserved: energy minus the source's work
        ke = log["KinEng"] + log["c_rot"]
        finite = np.all(np.isfinite(e))
        scale = np.max(np.abs(srcwork)) if np.max(np.abs(srcwork)) > 0 else np.max(ke)
        if CASES[rec["case"]].get("waveform", "step") == "step":
            # the source is at rest after the first step: E - W is conserved at every sample
            rec["energy_error"] = float(np.max(np.abs(e - e[0])) / scale) if finite else math.inf
        else:
            # a moving source layer carries kinetic energy that is not in W: compare at the end,
            # after the pulse, when the source is at rest again
            rec["energy_error"] = float(abs(e[-1] - e[0]) / scale) if finite else math.inf
        rec["ke_growth"] = float(np.max(ke) / max(ke[1], 1e-300)) if finite else math.inf
        if "style" in CASES[rec["case"]]:
            rec["energy_error"] = None    # the stock styles tally no pair energy
    except (ValueError, OSError, KeyError) as exc:
        rec["energy_error"], rec["ke_growth"] = math.inf, math.inf
        rec["log_problem"] = str(exc)
    try:
        data = gio.read_ave_time_vector(work / "layers.dat")
    except (ValueError, OSError) as exc:
        rec["layers_problem"] = str(exc)
        return None
    uz = data.data[:, :, COLS["uz"]]
    if uz.shape[0] < rec["nsamples"] + 1 or not np.all(np.isfinite(uz)):
        rec["layers_problem"] = f"{uz.shape[0]} samples, finite: {bool(np.all(np.isfinite(uz)))}"
        return None
    if not CASES[rec["case"]].get("dispersion", True):
        return uz
    try:
        spec, ridge, fit = gdisp.dispersion_pipeline(uz[1:], rec["sample"], ex["l0"])
        rec["omega0"] = fit.omega0
        rec["V"] = fit.velocity
        rec["omega0_error"] = abs(fit.omega0 / ex["omega0"] - 1)
        rec["V_error"] = abs(fit.velocity / ex["V"] - 1)
    except ValueError as exc:
        rec["dispersion_problem"] = str(exc)
    return uz


def num(x):
    return "-" if x is None else f"{x:.3g}"


def signal_errors(recs, fields, ref, ns_ref):
    """Signal error of every run at z/l0 = LAYER against the reference field."""
    uref = ref[:, LAYER]
    for rec in recs:
        u = fields.get(rec["n"]) if not rec.get("beyond") else None
        rec["ns_ref"] = ns_ref
        if u is None or u.shape != ref.shape:
            rec["signal_error"] = math.inf if not rec.get("beyond") else None
            continue
        rec["signal_error"] = float(np.linalg.norm(u[:, LAYER] - uref) / np.linalg.norm(uref))


def sweep(env, case, workroot, ns, beyond, log=print, reference=None):
    """Runs of one case; `reference` = (field, ns) of another case's converged run
    (the stock styles), else the Richardson extrapolation of the two finest runs."""
    ex = exact(CASES[case]["kt"])
    G = CASES[case]["G"]
    nsamples = int(round(T_END / G))
    recs, fields = [], {}
    for n in ns:
        rec, work = run_one(env, case, G, n, nsamples, workroot / f"{case}-n{n}")
        fields[n] = analyse(rec, work, ex)
        rec["dt_over_tc"] = rec["dt"] / TC
        rec["dt_over_crit"] = rec["dt"] / ex["dt_crit"]
        recs.append(rec)
        log(f"[accuracy] {case:12s} n={n:4d} dt={rec['dt']:.4g} s = tc/{TC / rec['dt']:.1f} = "
            f"{rec['dt_over_crit']:.3f} dt_crit  loop {num(rec['loop'])} s  E err {num(rec.get('energy_error'))}"
            f"  omega0 err {num(rec.get('omega0_error'))}  {rec['error'] or ''}")
    for f in beyond:
        dt = f * ex["dt_crit"]
        nsamp = int(round(T_END / dt))
        rec, work = run_one(env, case, dt, 1, nsamp, workroot / f"{case}-beyond{f}")
        analyse(rec, work, ex)
        rec["dt_over_tc"], rec["dt_over_crit"], rec["beyond"] = dt / TC, f, True
        recs.append(rec)
        log(f"[accuracy] {case:12s} beyond dt = {f} dt_crit: KE growth {num(rec.get('ke_growth'))} "
            f"E err {num(rec.get('energy_error'))} {rec['error'] or ''}")
    if reference is not None:
        if reference[0] is not None:
            signal_errors(recs, fields, reference[0], [math.inf, math.inf])
        return recs, ex, None
    # signal error against the Richardson-extrapolated reference of the two finest runs
    n1, n2 = ns[-2], ns[-1]
    ref = None
    if fields.get(n1) is not None and fields.get(n2) is not None:
        ref = (4 * fields[n2] - fields[n1]) / 3
        signal_errors(recs, fields, ref, [n1, n2])
        rec_fine = next(r for r in recs if r["n"] == n2 and not r.get("beyond"))
        rec_fine["signal_error_note"] = "part of the reference"
    return recs, ex, ref


def usable(recs):
    """Stable sweep runs that are not part of the reference."""
    return [r for r in recs if not r.get("beyond") and r["dt_over_crit"] < 1 and r["n"] < r.get("ns_ref", [1e9])[0]]


def cost_to_reach(recs, key, target):
    """Interpolated (log-log) wall time at which `key` first drops below target."""
    pts = sorted([(r["loop"], r[key]) for r in usable(recs) if r.get(key) not in (None, math.inf)
                  and np.isfinite(r[key]) and r[key] > 0], key=lambda p: p[0])
    for (c0, e0), (c1, e1) in zip(pts, pts[1:]):
        if e0 > target >= e1:
            s = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(c0) + s * (math.log(c1) - math.log(c0)))
    if pts and pts[0][1] <= target:
        return pts[0][0]
    return None


def order(recs, key):
    """Least-squares slope of log(error) vs log(dt) over the stable runs in the
    asymptotic range (dt <= 0.25 dt_crit, error above 1e-9 and below 0.1)."""
    pts = [(math.log(r["dt"]), math.log(r[key])) for r in usable(recs) if r.get(key)
           and np.isfinite(r[key]) and 1e-9 < r[key] < 0.1 and r["dt_over_crit"] <= 0.25]
    if len(pts) < 3:
        return None
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def markdown(results, meta):
    lines = [f"Measured {meta['date']}, LAMMPS {meta['version']}, 1 rank, plugin from {meta['git']}. "
             f"Per scene one output interval G for every run, dt = G/n, {T_END * 1e3:.4g} ms simulated; "
             f"tc = {TC:.5g} s; paper: dt = tc/50 = {TC / 50:.4g} s.", ""]
    for case, (recs, ex) in results.items():
        spec = CASES[case]
        if "reference" in spec:
            title = (f"### {case}: pair_style {STOCK_LABEL[spec['style']]} at equal physics (kt = {spec['kt']:g} N/m, "
                     f"mu = {spec['mus']:g}); G = {spec['G']:g} s; reference: that of {spec['reference']} "
                     f"(gran/hooke/stickslip)")
        else:
            title = (f"### {case} (kt = {spec['kt']:g} N/m, mu = {spec['mus']:g}): "
                     f"dt_crit = {ex['dt_crit']:.4g} s = tc/{TC / ex['dt_crit']:.3g}; exact omega0 = {ex['omega0']:.6g} 1/s, "
                     f"V = {ex['V']:.6g} m/s; G = {spec['G']:g} s; reference: Richardson extrapolation of "
                     "n = {} and {}".format(*recs[0].get("ns_ref", ["-", "-"])))
        lines += [title, "",
                  "| n | dt (s) | tc/dt | dt/dt_crit | wall (s) | signal error z/l0=80 | omega0 error | V(k->0) error | energy error | note |",
                  "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]

        def f(x, d=3):
            if x is None:
                return "-"
            if isinstance(x, float) and not np.isfinite(x):
                return "unstable"
            return f"{x:.{d}g}"
        for r in recs:
            note = "unstable: " + (r["error"][:60] if r["error"] else f"KE grew x{r.get('ke_growth', math.nan):.2g}") \
                if (r.get("beyond") or r["dt_over_crit"] > 1) else r.get("signal_error_note", "")
            if r.get("beyond") and r["dt_over_crit"] > 1 and (r.get("ke_growth") or 0) < 10 and not r["error"]:
                note = f"past dt_crit, KE growth only x{r.get('ke_growth', math.nan):.2g} in this window"
            lines.append(f"| {r['n'] if not r.get('beyond') else '-'} | {r['dt']:.4g} | {TC / r['dt']:.1f} | {r['dt_over_crit']:.3f} "
                         f"| {f(r['loop'])} | {f(r.get('signal_error'))} | {f(r.get('omega0_error'))} | {f(r.get('V_error'))} "
                         f"| {f(r.get('energy_error'))} | {note} |")
        lines.append("")
        paper = min((r for r in recs if not r.get("beyond")), key=lambda r: abs(math.log(r["dt"] / (TC / 50))))
        summary = [f"- convergence order (slope of log error vs log dt, dt <= dt_crit/4): signal "
                   f"{f(order(recs, 'signal_error'))}, energy {f(order(recs, 'energy_error'))}, omega0 {f(order(recs, 'omega0_error'))}"]
        for target in (1e-3, 1e-4):
            c = cost_to_reach(recs, "signal_error", target)
            summary.append(f"- wall time to reach a signal error of {target:g}: "
                           + (f"{c:.3g} s" if c else "not reached in the sweep"))
        summary.append(f"- nearest run to the paper's dt = tc/50: n = {paper['n']} (tc/{TC / paper['dt']:.1f}), signal error "
                       f"{f(paper.get('signal_error'))}, omega0 error {f(paper.get('omega0_error'))}, energy error "
                       f"{f(paper.get('energy_error'))}, wall {f(paper['loop'])} s")
        if "reference" in spec and spec["reference"] in results:
            ours = results[spec["reference"]][0]
            for target in (1e-3, 1e-4):
                a, b = cost_to_reach(ours, "signal_error", target), cost_to_reach(recs, "signal_error", target)
                if a and b:
                    summary.append(f"- cost of a signal error of {target:g}: {b:.3g} s against {a:.3g} s for "
                                   f"gran/hooke/stickslip ({b / a:.2f}x)")
        lines += summary + [""]
    return "\n".join(lines)


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(15, 9))
    marks = {"frictionless": "o", "frictional": "s"}
    colors = {"signal_error": "tab:red", "omega0_error": "tab:blue", "energy_error": "tab:purple"}
    labels = {"signal_error": "signal z/l0=80", "omega0_error": "omega0 = 2V/l0 (fit)", "energy_error": "energy"}
    for case, (recs, ex) in results.items():
        row = 1 if "ricker" in case else 0
        base = case.split("-")[0]
        stock = "reference" in CASES[case]
        ok = [r for r in usable(recs)]
        for key in ("signal_error", "omega0_error", "energy_error"):
            pts = [(r["loop"], r["dt"], r[key]) for r in ok if r.get(key) and np.isfinite(r[key]) and r[key] > 0]
            if not pts:
                continue
            c, dt, e = np.array(pts).T
            style = dict(color="tab:green" if stock else colors[key], ms=4,
                         alpha=1 if base == "frictionless" else 0.55,
                         ls="-" if base == "frictionless" else "--",
                         label=f"{base}: {labels[key]}" + (f" ({STOCK_LABEL[CASES[case]['style']]})" if stock else ""))
            axes[row, 0].loglog(c, e, "x" if stock else marks[base], **style)
            if not stock:
                axes[row, 1].loglog(TC / dt, e, marks[base], **style)
        if stock:
            continue
        axes[row, 1].axvline(TC / ex["dt_crit"], color="k" if base == "frictionless" else "gray", lw=1.2, ls=":",
                             label=f"{base}: dt_crit")
        pts = [(r["dt"], r["omega0"]) for r in recs if not r.get("beyond") and r.get("omega0") and r["dt_over_crit"] < 1]
        if pts and row == 0:
            dt, w = np.array(pts).T
            axes[0, 2].loglog(TC / dt, np.abs(w / ex["omega0"] - 1), marks[base], label=f"{base}: sine fit of the ridge")
            dd = np.geomspace(dt.min(), dt.max(), 100)
            x = np.clip(ex["omega0"] * dd / 2, 0, 1)
            axes[0, 2].loglog(TC / dd, 2 / dd * np.arcsin(x) / ex["omega0"] - 1, "-", lw=0.8,
                                label=f"{base}: Verlet (2/dt) asin(omega0 dt/2)")
    for row, title in ((0, "step source (the paper's scene)"), (1, "Ricker source f0 = 10 kHz (smooth)")):
        x = np.geomspace(20, 1000, 10)
        axes[row, 1].loglog(x, 3e-3 * (50 / x) ** 2, "k-", lw=0.8, label="slope 2 (dt^2)")
        axes[row, 1].loglog(x, 3e-3 * (50 / x), "k-.", lw=0.6, label="slope 1 (dt)")
        axes[row, 1].axvline(50, color="tab:orange", lw=1.5, label="paper: dt = tc/50")
        for ax in axes[row, :2]:
            ax.axhline(1e-3, color="gray", lw=0.4)
            ax.axhline(1e-4, color="gray", lw=0.4)
            ax.set_ylabel("relative error")
        axes[row, 0].set_xlabel("wall time (s, 1 rank, 3,200 particles, 1.2 ms simulated)")
        axes[row, 0].set_title(f"error against cost: {title}", fontsize=9)
        axes[row, 1].set_xlabel("tc/dt")
        axes[row, 1].set_title(f"convergence: {title}", fontsize=9)
    axes[0, 2].set_xlabel("tc/dt")
    axes[0, 2].set_ylabel("|omega0_fit/omega0_exact - 1|")
    axes[0, 2].set_title("dispersion fit against the exact lattice", fontsize=9)
    axes[1, 2].axis("off")
    for ax in axes.ravel():
        if ax.has_data():
            ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", required=True, help="NAME=path of a tools/build.sh env file")
    ap.add_argument("--quick", action="store_true", help="few dt values (smoke test), no doc")
    ap.add_argument("--ns", default=None, help="comma list of n (dt = G/n); the last two make the reference")
    ap.add_argument("--cases", default=",".join(CASES), help="comma list of " + ", ".join(CASES))
    ap.add_argument("--work", default="/tmp/granwave-accuracy")
    ap.add_argument("--reanalyse", action="store_true", help="re-read the logs and layer files of an earlier sweep")
    args = ap.parse_args(argv)
    env = read_env(*args.env.split("=", 1))
    global REANALYSE
    REANALYSE = args.reanalyse
    results, refs = {}, {}
    for case in args.cases.split(","):
        ns, beyond = CASES[case]["ns"], CASES[case]["beyond"]
        if args.quick:
            ns, beyond = [1, 4, 16, 32], [1.2]
        if args.ns:
            ns = [int(x) for x in args.ns.split(",")]
        refcase = CASES[case].get("reference")
        if refcase and refcase not in refs:
            raise SystemExit(f"bench/accuracy.py: case {case} needs case {refcase} before it")
        recs, ex, ref = sweep(env, case, Path(args.work) / case.replace(" ", "_").replace(",", ""), ns, beyond,
                              reference=refs[refcase] if refcase else None)
        results[case] = (recs, ex)
        refs[case] = (ref, ns)
    meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "version": env.version, "git": git_state()}
    tables = markdown(results, meta)
    print(tables)
    if args.quick:
        return
    out = REPO / "bench" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "accuracy.json").write_text(json.dumps({"meta": meta, "results": {c: {"runs": r, "exact": e} for c, (r, e) in results.items()}},
                                                  indent=1, default=lambda x: None))
    plot(results, REPO / "doc" / "accuracy.png")
    write_marked_block(REPO / "doc" / "accuracy.md", "ACCURACY", "bench/accuracy.sh", "Accuracy against cost", tables)
    print("wrote doc/accuracy.md, doc/accuracy.png, bench/results/accuracy.json")


if __name__ == "__main__":
    main()
