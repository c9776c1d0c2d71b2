"""gran/hooke/stickslip as a drop-in for the stock granular styles.

LAMMPS' own granular example decks, taken from the source tree of the LAMMPS
under test, run once as shipped and once with our style in place of the stock
one at equal physics (shortened runs):

- examples/pour/in.pour: an empty box filled by fix pour, fix wall/gran floor,
  gran/hooke/history, newton off; then a chute flow.
- examples/granregion/in.granregion.box: pair_style hybrid gran/hooke, two
  atom types (one never present), fix pour of the other, fix wall/gran/region
  of a rotating box.

Equal physics: the stock Hookean styles damp with m_eff gamma (gamma in
1/time, m_eff = m_i m_j/(m_i + m_j)), ours with an absolute gamma0 (mass/
time), so gamma0 = m_eff gamma; both decks pour d = 1, density 1 (fix pour
defaults): m = pi/6, m_eff = pi/12.  kt NULL = 2/7 kn, gammat NULL = gamman/2,
dampflag 0: gammat = 0.  gran/hooke has no tangential spring (our kt = 0).

What must hold, from the physics of the decks rather than from our output:
- the same number of particles is inserted (fix pour inserts a fixed count
  per event into an emptied region: the count does not depend on the law);
- no contact overlaps by more than a head-on impact from the top of the box
  can produce: delta <= v_rel sqrt(m_eff/kn), v_rel = 2 sqrt(2 g h).  A missed
  contact (no cutoff for poured particles) gives overlaps of order d;
- the kinetic energy stays below the potential energy the particles can have
  released, N m g h (the pour stage: gravity is the only source of energy).
"""
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

from lammps_run import run_lammps
from helpers import read_dump, thermo

PREFIX = os.environ.get("GRANWAVE_LAMMPS_PREFIX")
EXAMPLES = Path(PREFIX) / "source" / "examples" if PREFIX else None
MASS = math.pi / 6.0      # d = 1, density 1 (fix pour defaults)
MEFF = MASS / 2.0


def deck(relpath):
    if EXAMPLES is None or not (EXAMPLES / relpath).exists():
        pytest.fail(f"LAMMPS example deck {relpath} not found under {EXAMPLES} "
                    "(GRANWAVE_LAMMPS_PREFIX from tools/build.sh)")
    return (EXAMPLES / relpath).read_text()


def stickslip_coeffs(args, history):
    """Our pair_coeff values for the stock Hookean arguments
    kn kt gamman gammat xmu dampflag (NULL: kt = 2/7 kn, gammat = gamman/2)."""
    kn = float(args[0])
    kt = 2.0 / 7.0 * kn if args[1] == "NULL" else float(args[1])
    gamman = float(args[2])
    gammat = 0.5 * gamman if args[3] == "NULL" else float(args[3])
    mu, dampflag = float(args[4]), int(args[5])
    return (f"kn {kn!r} gamman {MEFF * gamman!r} kt {kt if history else 0.0!r} "
            f"gammat {MEFF * gammat if dampflag else 0.0!r} mu {mu!r}")


def substitute(text, stock, hybrid):
    """The deck with `stock` replaced by gran/hooke/stickslip (same physics)."""
    history = stock.endswith("/history")
    pattern = (rf"^pair_style\s+hybrid\s+{stock}\s+(.*)$" if hybrid
               else rf"^pair_style\s+{stock}\s+(.*)$")
    match = re.search(pattern, text, flags=re.M)
    assert match, f"no 'pair_style {stock}' line in the deck"
    coeffs = stickslip_coeffs(match.group(1).split(), history)
    if hybrid:
        text = text[:match.start()] + "pair_style hybrid gran/hooke/stickslip" + text[match.end():]
        text, n = re.subn(rf"^pair_coeff\s+\*\s+\*\s+{stock}\s*$",
                          f"pair_coeff * * gran/hooke/stickslip {coeffs}", text, flags=re.M)
    else:
        text = text[:match.start()] + "pair_style gran/hooke/stickslip" + text[match.end():]
        text, n = re.subn(r"^pair_coeff\s+\*\s+\*\s*$", f"pair_coeff * * {coeffs}", text,
                          flags=re.M)
    assert n == 1, "expected one pair_coeff * * line"
    return text


def shorten(text, steps):
    """Cap the k-th run command at steps[k] steps and dump the particles after it."""
    lines, k = [], 0
    for line in text.splitlines():
        m = re.match(r"^run\s+(\d+)", line)
        if m:
            lines.append(f"run {min(int(m.group(1)), steps[k])}")
            lines.append(f"write_dump all custom end{k}.dump id type x y z radius "
                         "modify sort id format float %20.15g")
            lines.append(f'print "BOUNDS {k} $(bound(all,xmin)) $(bound(all,xmax)) '
                         '$(bound(all,ymin)) $(bound(all,ymax)) $(bound(all,zmin)) $(bound(all,zmax))"')
            k += 1
            if k == len(steps):
                break
        else:
            lines.append(line)
    return "\n".join(lines) + "\n"


def max_overlap(path, periodic):
    """Largest r_i + r_j - |x_i - x_j| over all pairs of a dump (brute force)."""
    _, snap = read_dump(path)[-1]
    x = np.column_stack([snap["x"], snap["y"], snap["z"]])
    r = snap["radius"]
    worst = 0.0
    for i in range(len(r) - 1):
        d = x[i + 1:] - x[i]
        for axis, length in periodic:
            d[:, axis] -= length * np.round(d[:, axis] / length)
        overlap = r[i] + r[i + 1:] - np.sqrt((d * d).sum(axis=1))
        worst = max(worst, float(overlap.max()))
    return worst


def run_both(tmp_path, text, stock, hybrid, steps):
    outs = {}
    for name, script in (("stock", text), ("stickslip", substitute(text, stock, hybrid))):
        work = tmp_path / name
        outs[name] = run_lammps(shorten(script, steps), work)
        outs[name + "_dir"] = work
    return outs


def test_pour_deck_runs_with_our_style_beside_the_stock_one(tmp_path):
    # run 1: 16,000 of 25,000 pour steps (five insertion events and settling);
    # run 2: the first 3,000 steps of the chute flow
    outs = run_both(tmp_path, deck("pour/in.pour"), "gran/hooke/history", False, [16000, 3000])
    ours, stock = outs["stickslip"], outs["stock"]
    assert "pair_style gran/hooke/stickslip: model friction with tangential spring" in ours
    assert "Communication cutoff is 0.0" not in ours

    pour_ours, pour_stock = thermo(ours, 0), thermo(stock, 0)
    n = pour_ours["Atoms"][-1]
    assert n == pour_stock["Atoms"][-1] and n > 0, "fix pour inserted a different number"

    # box: x, y periodic (20 x 20), z from the wall at 0 to 16: fall height h <= 16,
    # g = 1 (fix gravity 1.0); a head-on impact of two particles at 2 sqrt(2 g h)
    v_rel = 2.0 * math.sqrt(2.0 * 1.0 * 16.0)
    bound = v_rel * math.sqrt(MEFF / 2000.0)
    periodic = [(0, 20.0), (1, 20.0)]
    for k in (0, 1):
        for name in ("stock", "stickslip"):
            worst = max_overlap(outs[name + "_dir"] / f"end{k}.dump", periodic)
            assert worst < bound, f"{name}, run {k + 1}: overlap {worst:.3g} d (bound {bound:.3g} d)"

    # no energy created in the pour stage: KE <= N m g h
    for name, table in (("stock", pour_stock), ("stickslip", pour_ours)):
        ke = table["KinEng"]
        assert np.all(ke <= table["Atoms"] * MASS * 1.0 * 16.0), name
    # friction turns the particles (the deck's c_1 = rotational energy)
    assert pour_ours["c_1"][-1] > 0.0
    print(f"pour, step {int(pour_ours['Step'][-1])}: KE stock {pour_stock['KinEng'][-1]:.6g}, "
          f"stickslip {pour_ours['KinEng'][-1]:.6g}; chute KE stock {thermo(stock, 1)['KinEng'][-1]:.6g}, "
          f"stickslip {thermo(ours, 1)['KinEng'][-1]:.6g}")


def bounds(out, k):
    m = re.search(rf"^BOUNDS {k} (.*)$", out, flags=re.M)
    assert m, f"no bounds printed after run {k + 1}"
    return [float(v) for v in m.group(1).split()]


def test_granregion_box_deck_runs_with_our_style_in_pair_hybrid(tmp_path):
    # the first three of its five runs: pour and settle, one rotation about z
    # (theta = (step - 5000) 4 pi/5000: the runs keep their length so that
    # the container turns smoothly and ends where it started), rest
    steps = [5000, 5000, 5000]
    outs = run_both(tmp_path, deck("granregion/in.granregion.box"), "gran/hooke", True, steps)
    ours, stock = outs["stickslip"], outs["stock"]
    assert "pair_style gran/hooke/stickslip: model friction, tangential dashpot only" in ours

    assert thermo(ours, 0)["Atoms"][-1] == thermo(stock, 0)["Atoms"][-1] > 0
    # the container: block -6 6 in x, y, z, rotating about its centre; its
    # corners reach 6 sqrt(3) from the centre while it turns
    v_rel = 2.0 * math.sqrt(2.0 * 1.0 * 12.0)      # g = 1, fall across the 12-wide box
    bound = v_rel * math.sqrt(MEFF / 4000.0)
    for k in range(len(steps)):
        for name in ("stock", "stickslip"):
            worst = max_overlap(outs[name + "_dir"] / f"end{k}.dump", [])
            assert worst < bound, f"{name}, run {k + 1}: overlap {worst:.3g} (bound {bound:.3g})"
            lo_hi = bounds(outs[name], k)
            reach = 6.0 * math.sqrt(3.0) if k == 1 else 6.0
            assert max(abs(v) for v in lo_hi) < reach + 0.5, f"{name} left the container in run {k + 1}"
