"""Disordered packings under pressure: tables, exponent fits, verdicts and figures.

python analyse.py SWEEP_OUT [--doc DIR]
reads the chains of disordered.toml (granwave sweep --out SWEEP_OUT), measures each with
granwave.disordered.measure_chain, summarises each law with granwave.disordered.summarise
(the fits, the EMT comparison and every verdict live there) and writes SWEEP_OUT/disordered.md
and its figures (with --doc also into DIR and DIR/figures). run.sh does the sweep and this.
"""
import argparse
import os
import re
import shutil

import numpy as np

from granwave import analysis, disordered, figures, sweep
from granwave.run import load_run

LAWS = ("linear", "hertz")
FIGURES = "figures"
#: what the literature reports, as read (appended to the doc)
LITERATURE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "literature.md")
#: the study's sweep spec
SPEC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "disordered.toml")


def _pct(x):
    return "-" if x is None else f"{100 * x:+.2f} %"


def _fit(f):
    return "-" if f is None else f"{f[0]:.2f} +- {f[1]:.2f} ({f[2]})"


def _census(c):
    return "-" if c is None else f"{c[0]} -> {c[1]}"


def chain_dirs(out, finished="done.json"):
    """(law, study, run name, directory) of every run of disordered.toml whose directory in the sweep
    tree ``out`` holds ``finished`` (done.json, or failed.json for the failed ones)."""
    return [(r.vars["law"], r.study, r.name, os.path.join(out, r.study, r.name))
            for r in sweep.expand(sweep.load_spec(SPEC))
            if os.path.isfile(os.path.join(out, r.study, r.name, finished))]


WALL = re.compile(r"^Total wall time: (\d+):(\d+):(\d+)", re.M)


def _lammps_wall(out, law):
    """Sum of LAMMPS' 'Total wall time' (s) over every stage's log of the finished chains of a law
    (packing, the two strain tests, the waves and their source-free runs)."""
    total = 0
    for lw, _, _, d in chain_dirs(out):
        if lw != law:
            continue
        logs = [os.path.join(d, "pk", n) for n in ("log.lammps", "modulus_zz.log", "modulus_xz.log")]
        logs += [os.path.join(d, w, "log.lammps") for w in ("wave_z", "wave_x", "wave_z0", "wave_x0")]
        for path in logs:
            if os.path.isfile(path):
                for h, m, sec in WALL.findall(open(path, errors="replace").read()):
                    total += 3600 * int(h) + 60 * int(m) + int(sec)
    return total


def failed_chains(out):
    """(study, run name, the chain's error line) of every run of disordered.toml that failed."""
    res = []
    for _, study, name, d in chain_dirs(out, "failed.json"):
        text = open(os.path.join(d, "lmp.out"), errors="replace").read()
        why = [ln for ln in text.splitlines() if "granwave disordered chain: error:" in ln]
        res.append((study, name, why[0].split("chain: error: ", 1)[1].removeprefix("error: ") if why else "see its lmp.out"))
    return res


def _version(row):
    log = open(os.path.join(row["p_dir"], "log.lammps")).read()
    m = re.search(r"^LAMMPS \((.*?)\)", log, re.M)
    return m.group(1) if m else "unknown"


def dispersion_figure(rows, law, path):
    """The (k, omega) maps of the P wave of seed 1 at the lowest and the highest pressure, with
    omega = V k at sqrt(M_zz/rho_bulk) (the packing has no lattice branch)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    mine = sorted((r for r in rows if r["law"] == law), key=lambda r: (r["seed"], r["pressure"]))
    seed = mine[0]["seed"]
    picks = [r for r in mine if r["seed"] == seed]
    picks = [picks[0], picks[-1]]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, r in zip(axs, picks):
        run = load_run(r["p_dir"])
        res = analysis.analyse_run(run)
        if res.spectrum is None:
            ax.set_title(f"{law}, p = {r['pressure']:.3g} Pa: no spectrum")
            continue
        figures.plot_dispersion(run, res, ax=ax)
        k = np.linspace(0, np.pi / float(run.meta["l0"]), 50)
        ax.plot(k, r["v_p_relaxed"] * k, "--", color="tab:green", lw=1, label="omega = sqrt(M_zz/rho) k")
        ax.set_ylim(0, 1.5 * r["v_p_affine"] * k[-1])  # the packing has no lattice branch to scale by
        ax.legend(loc="upper left", fontsize=7)
        ax.set_title(f"{law}, p = {r['pressure']:.3g} Pa, seed {r['seed']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return [(r["pressure"], r["seed"]) for r in picks]


def coherence_figure(rows, law, path):
    """Hook for the coherent wave against the coda at a low and a high pressure: drawn by
    granwave.coherence when that module offers ``figure(run_dirs, path)``; else None (the doc
    then names the figure as not drawn)."""
    try:
        from granwave import coherence
    except ImportError:
        return None
    draw = getattr(coherence, "figure", None)
    if draw is None:
        return None
    mine = sorted((r for r in rows if r["law"] == law and r["seed"] == 1), key=lambda r: r["pressure"])
    draw([mine[0]["p_dir"], mine[-1]["p_dir"]], path)
    return path


def markdown(rows, sums, out, figs):
    lines = ["# Sound in disordered packings under pressure", "",
             "Generated by `bash examples/disordered/run.sh` (sweep "
             "[disordered.toml](../examples/disordered/disordered.toml), one chain per run: "
             "[in.chain](../examples/disordered/in.chain), [chain.py](../examples/disordered/chain.py); "
             "analysis [analyse.py](../examples/disordered/analyse.py) with `granwave.disordered`). "
             f"Every number below comes from those runs (LAMMPS {', '.join(sorted({_version(r) for r in rows}))}).", ""]
    walls = {law: _lammps_wall(out, law) for law in LAWS}
    aspects = ", ".join(sorted({f"{r['aspect']:.3g}" for r in rows}))
    lines += ["## Scenes", "",
              "Each chain: `granwave pack` ([packing.md](packing.md)) of 1,200 spheres, uniform diameters "
              "d0 (1 +- 0.1), d0 = 2 mm, density 2000 kg/m^3, aspect Lz/Lx "
              f"{aspects} (columns of "
              f"{min(r['lz_over_d0'] for r in rows):.1f}-{max(r['lz_over_d0'] for r in rows):.1f} d0), prepared "
              f"with mu_prep = {', '.join(sorted({str(r['mu_prep']) for r in rows}))} and relaxed with mu = 0.4 / 0.3 "
              "to the target pressure; "
              "`granwave modulus` (M_zz, G_xz; strain step 5e-3 of the mean overlap, the unstrained state and each "
              f"step relaxed to an unbalanced force of {min(r['modulus_f_tol'] for r in rows):.3g}-"
              f"{max(r['modulus_f_tol'] for r in rows):.3g} of the mean normal force); a step source along z "
              "(P, 2 crossings recorded) and along x (S, 3.5), shift 1e-2 of the mean overlap "
              "(examples/packing/in.wave). Linear: kn = 1e5 N/m, kt = 2e4 N/m; Hertz: kn = 2e8 N/m^2, "
              "kt = 1e8 N/m^2. Seeds 1, 2, 3 at each pressure. Packings whose relaxation took a spin quench "
              "(packing.md, Stages): "
              + (", ".join(f"{r['law']} {r['pressure']:.3g} Pa seed {r['seed']} ({r['spin_quenches']})"
                           for r in rows if r["spin_quenches"]) or "none") + ".", "",
              f"LAMMPS time of the chains (the 'Total wall time' of every stage's log, summed; the chains "
              f"run two side by side unless GRANWAVE_JOBS says otherwise): linear {walls['linear'] / 60:.1f} min, "
              f"Hertz {walls['hertz'] / 60:.1f} min.", ""]
    failed = failed_chains(out)
    lines += [f"Chains that failed ({len(failed)} of {len(rows) + len(failed)}), left out of every table and fit below:", ""]
    lines += [f"- {law}, {name}: {why}" for law, name, why in failed] or ["- none"]
    lines += [""]
    lines += ["## Packings and moduli", "",
              "| law | p (Pa) | seed | phi | Z | Z (no rattlers) | rattlers | sliding | M_zz (MPa) | G_xz (MPa) | "
              "sqrt(M/rho) (m/s) | sqrt(G/rho) (m/s) | affine/relaxed M | affine/relaxed G | static motion / shift |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        am = (r["v_p_affine"] / r["v_p_relaxed"]) ** 2
        ag = (r["v_s_affine"] / r["v_s_relaxed"]) ** 2
        lines.append(f"| {r['law']} | {r['pressure']:.4g} | {r['seed']} | {r['phi']:.4f} | {r['z_all']:.3f} | "
                     f"{r['z_nr']:.3f} | {100 * r['rattler_fraction']:.1f} % | {100 * r['sliding_fraction']:.2f} % | "
                     f"{r['M_zz'] / 1e6:.4g} | {r['G_xz'] / 1e6:.4g} | {r['v_p_relaxed']:.2f} | {r['v_s_relaxed']:.2f} | "
                     f"{am:.3f} | {ag:.3f} | {r['static_over_shift']:.2g} |")
    lines += ["", "Z: 2 contacts / N; rattlers: fewer than 2 contacts, removed repeatedly (packing.md). "
              "affine/relaxed: eq. 10 over the contacts against the strain test (the ratio of the moduli). "
              "static motion / shift: the largest displacement of a particle with at least 4 contacts in granwave "
              "pack's 2,000 steps without a source, over the wave's source shift (1e-2 of the mean overlap)."]
    for law in LAWS:
        mine = [r for r in rows if r["law"] == law]
        if mine:
            am = [(r["v_p_affine"] / r["v_p_relaxed"]) ** 2 for r in mine]
            ag = [(r["v_s_affine"] / r["v_s_relaxed"]) ** 2 for r in mine]
            lin = max(max(abs(r["M_lin"]), abs(r["G_lin"])) for r in mine)
            lines.append(f"{law.capitalize()}: the affine estimate exceeds the relaxed M_zz by "
                         f"{100 * (min(am) - 1):.0f}-{100 * (max(am) - 1):.0f} % and G_xz by "
                         f"{100 * (min(ag) - 1):.0f}-{100 * (max(ag) - 1):.0f} %; the secants at 2 eps differ from "
                         f"those at eps by at most {100 * lin:.2f} % (granwave modulus' bound 1 %).")
    lines.append("")
    lines += ["## Long-wave speeds", "",
              "Every wave also runs without a source (a shift of 1e-30 d0, from the same restart; one rank, so "
              "the two runs differ only by the source) and the arrivals are measured on the difference of the two "
              "records: the column's own residual motion (the static motion / shift column above) is taken out. "
              "Raw 50 %: the same fit on the wave run's record alone.", "",
              "V (m/s) +- standard error (layers fitted). 50 %: arrivals at half the step's shift; 1/3: at a "
              "third, where an Airy front stands at z = V t whatever its width (`granwave.disordered`); "
              "5 %: the precursor, against the affine speed. Contacts: the column's contacts at the first and "
              "the last sample of each wave run (contacts.dat). S: the x step's arrivals; a coherent front is "
              f"one whose 1/3 arrivals are fitted over at least {100 * disordered.S_COHERENT_MIN_LAYERS:g} % "
              f"of the layers with a standard error below {100 * disordered.S_COHERENT_MAX_RSE:g} % of V.", "",
              "| law | p (Pa) | seed | raw 50 % vs sqrt(M/rho) | P 50 % | vs sqrt(M/rho) | P 1/3 | vs sqrt(M/rho) | P 5 % | vs affine | "
              "S 1/3 | vs sqrt(G/rho) | S 50 % | vs sqrt(G/rho) | coherent S | contacts during P, S |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['law']} | {r['pressure']:.4g} | {r['seed']} | {_pct(r['p_half_raw_dev'])} | {_fit(r['p_half'])} | {_pct(r['p_half_dev'])} | "
                     f"{_fit(r['p_third'])} | {_pct(r['p_third_dev'])} | {_fit(r['p_five'])} | "
                     f"{_pct(r['p_five_vs_affine'])} | {_fit(r['s_third'])} | {_pct(r['s_third_dev'])} | {_fit(r['s_half'])} | "
                     f"{_pct(r['s_half_dev'])} | {'yes' if r['s_coherent'] else 'no: ' + r['s_coherent_why']} | "
                     f"{_census(r['p_contacts'])}, {_census(r['s_contacts'])} |")
    lines += ["", "The speed of each arrival level against sqrt(M_zz/rho_bulk) (P) and sqrt(G_xz/rho_bulk) "
              "(S), mean over the seeds (a level not reached inside the record in a seed is left out of its mean; "
              "the count in brackets when fewer than all):", "",
              "| wave | law | p (Pa) | " + " | ".join(f"{100 * f:.3g} %" for f in disordered.LEVELS) + " |",
              "| --- | --- | --- | " + " | ".join("---" for _ in disordered.LEVELS) + " |"]
    for key, wave in (("p", "P"), ("s", "S")):
        for law in LAWS:
            for p in sorted({r["pressure_target"] for r in rows if r["law"] == law}):
                mine = [r for r in rows if r["law"] == law and r["pressure_target"] == p]
                cells = []
                for i in range(len(disordered.LEVELS)):
                    d = [r[f"{key}_level_devs"][i] for r in mine if r[f"{key}_level_devs"][i] is not None]
                    cells.append("-" if not d else f"{100 * np.mean(d):+.2f} %" + ("" if len(d) == len(mine) else f" ({len(d)})"))
                lines.append(f"| {wave} | {law} | {p:.3g} | " + " | ".join(cells) + " |")
    lines += ["", "## Exponents", "",
              "Least-squares slope n of ln y against ln p over every seed and pressure of a law (standard error "
              "from the residuals; points in brackets). EMT (Z(p), phi(p)): the exponent of V_EMT = Z^(1/2) "
              "(linear) or (Z phi)^(1/3) phi^(-1/2) p^(1/6) (Hertz) with the packings' measured Z and phi.", "",
              "| quantity | linear n | Hertz n |", "| --- | --- | --- |"]
    keys = list(sums["linear"]["fits"]) if sums["linear"]["fits"] else list(sums["hertz"]["fits"])
    for key in keys:
        cells = []
        label = key
        for law in LAWS:
            f = sums[law]["fits"].get(key)
            if f is None:
                cells.append("-")
                continue
            label, fit, npts = f
            cells.append("-" if fit is None else f"{fit.exponent:.4f} +- {fit.stderr:.2g} ({npts})")
        lines.append(f"| {label} | {cells[0]} | {cells[1]} |")
    emt = [sums[law].get("emt") for law in LAWS]
    lines.append("| EMT with the measured Z(p), phi(p) | " + " | ".join(
        "-" if e is None else f"{e.exponent:.4f} +- {e.stderr:.2g}" for e in emt) + " |")
    lines += ["", "Local exponents of the P speed at half the shift between neighbouring pressures (mean of ln V over the "
              "seeds; error from their spread):", "", "| law | p (Pa) | n | +- |", "| --- | --- | --- | --- |"]
    for law in LAWS:
        loc = sums[law].get("local")
        if loc is not None:
            for m, n, se in zip(*loc):
                lines.append(f"| {law} | {m:.3g} | {n:.4f} | {se:.2g} |")
    lines += ["", "## Verdicts", ""]
    for law in LAWS:
        lines += [f"- {v}" for v in sums[law]["verdicts"]]
    lines += ["", "## Figures", ""]
    for law in LAWS:
        if figs.get(("dispersion", law)):
            (p0, s0), (p1, s1) = figs[("dispersion", law)]
            lines += [f"![dispersion, {law}]({FIGURES}/disordered_dispersion_{law}.png)", "",
                      f"{law}: the (k, omega) map of the P wave's layer velocities at p = {p0:.3g} Pa and "
                      f"{p1:.3g} Pa (seed {s0}; `granwave.figures.plot_dispersion`), with the long-wave line "
                      "omega = sqrt(M_zz/rho_bulk) k.", ""]
        if figs.get(("coherence", law)):
            lines += [f"![coherent wave and coda, {law}]({FIGURES}/disordered_coherence_{law}.png)", "",
                      f"{law}: the coherent fraction of the layers' kinetic energy (`granwave.coherence.figure`, "
                      "the P wave run's own record) at the lowest and the highest pressure, seed 1.", ""]
        else:
            lines += [f"The coherent wave against the coda ({law}): not drawn here; `analyse.py`'s "
                      "`coherence_figure` draws it when `granwave.coherence` offers `figure(run_dirs, path)`.", ""]
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="the sweep's output tree (granwave sweep --out)")
    ap.add_argument("--doc", help="also write disordered.md there and the figures into DIR/figures")
    args = ap.parse_args()
    rows = []
    for _, _, _, d in chain_dirs(args.out):
        rows.append(disordered.measure_chain(d))
    rows.sort(key=lambda r: (LAWS.index(r["law"]), r["pressure_target"], r["seed"]))
    sums = {law: disordered.summarise(rows, law) for law in LAWS}
    fig_dir = os.path.join(args.out, FIGURES)
    os.makedirs(fig_dir, exist_ok=True)
    figs = {}
    for law in LAWS:
        if any(r["law"] == law for r in rows):
            figs[("dispersion", law)] = dispersion_figure(rows, law, os.path.join(fig_dir, f"disordered_dispersion_{law}.png"))
            figs[("coherence", law)] = coherence_figure(rows, law, os.path.join(fig_dir, f"disordered_coherence_{law}.png"))
    md = markdown(rows, sums, args.out, figs)
    md += "\n" + open(LITERATURE).read()
    path = os.path.join(args.out, "disordered.md")
    with open(path, "w") as fh:
        fh.write(md)
    if args.doc:
        shutil.copy(path, os.path.join(args.doc, "disordered.md"))
        os.makedirs(os.path.join(args.doc, FIGURES), exist_ok=True)
        for name in os.listdir(fig_dir):
            if name.startswith("disordered_"):
                shutil.copy(os.path.join(fig_dir, name), os.path.join(args.doc, FIGURES, name))
    print(md)


if __name__ == "__main__":
    main()
