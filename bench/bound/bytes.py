#!/usr/bin/env python3
"""Bytes and flops per contact of each pair style, counted from the code (doc/performance.md, "A bound to measure against").

    python3 bench/bound/bytes.py            # the itemised tables (markdown)

Paths counted, for one step of the bench scene (examples/benchmark/in.bench,
1 rank, newton on, half neighbour list, one atom type, the per-atom virial
asked for every 3rd step by compute stress/layer):

  stickslip frictionless  GW_BATCH<FRICTIONLESS> of src/pair_gran_hooke_stickslip_kernel.inc
                          with granwave::batch_normal_force (src/contact_law.h)
  stickslip frictional    GW_BATCH<SPRING_FRICTION> with granwave::batch_force<true>
  gran/hooke/history      PairGranHookeHistory::compute (LAMMPS GRANULAR), history of
                          fix neigh/history (3 doubles + touch flag); the same code
                          runs in the frictionless scene (kt = mu = 0)
  gran/hooke              PairGranHooke::compute (no history)
  granular                PairGranular::compute with hooke + linear_history: the
                          arrays of gran/hooke/history plus type[j] (its flops are
                          spread over virtual sub-model calls: not counted)

Byte convention (that of STREAM, so that bytes / STREAM bandwidth is a time): a
read counts its bytes once, a write once, a read-modify-write twice; the
read-for-ownership of a written line is not counted (STREAM does not count it
either).  Each item says how often it happens:

  per contact      once per contact of the half list
  per local atom   once per owned atom i (its list pointers)
  per atom         once per owned or ghost atom (nlocal + nghost): the atom's
                   x, v, omega, radius, f, torque are touched by the contacts
                   of up to 12 neighbours, and once the atoms are spatially
                   sorted (Atom::sort at the setup, bins of 0.525 d, thinner
                   than the layer spacing 0.706 d: the atoms are ordered by
                   layer, then y, then x: a local neighbour j lies within
                   ncell^2 + ncell + 1 indices of i, 1,057 at 409,600
                   particles, a window of 0.4 MB of per-atom data, in L2; as
                   bench/bound/kernel.cpp finds building the list) only the
                   first touch per step comes from memory; the other touches
                   are counted under "cache"
  every 3rd step   the per-atom virial (compute stress/layer): Pair::ev_setup
                   zeroes vatom over nlocal + nghost, the loop adds to it

and where it comes from:

  memory  streamed every step: must come from the memory level that holds the
          whole working set (DRAM at 409,600 particles, L3 at 51,200, L2/L3
          at 3,200)
  cache   re-touched while still in L1/L2 (the gathers and scatters of j
          beyond the atom's first touch, the per-contact reloads of i data)

Assumptions: spatially sorted atoms (LAMMPS sorts at the setup and every 1000
steps); no neighbour-list rebuild in the run (none in the wave scene: 0
builds); every neighbour is a contact (skin 0.05 d < the second-neighbour gap:
neighbour pairs = contacts = 19,136 at 3,200 particles); the batch arrays of
the batched loop (64 contacts x 25 doubles and a flag, 13 KB) stay in L1 and are not
counted; the stick/slip flag and touch flag are written every step.

Flops: + - * each 1, / and sqrt each 1 (but timed separately: the core's
divide/sqrt unit, measured by stream.c); compares, min/max, fabs, negation
and selects not counted.
"""
from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent

KERNEL = "src/pair_gran_hooke_stickslip_kernel.inc"
LAW = "src/contact_law.h"
HH = "GRANULAR/pair_gran_hooke_history.cpp"
HK = "GRANULAR/pair_gran_hooke.cpp"
GR = "GRANULAR/pair_granular.cpp"

# the bench scene: particles -> (nlocal, nghost, contacts); contacts from the
# bench runs (compute contact/atom), nghost from LAMMPS' log at 3,200 and from
# bench/bound/kernel.cpp, which builds the ghosts as CommBrick::borders does
# and gives the same 5,300 at 3,200 and the same contact counts at all sizes
SCENE = {
    3200: (3200, 5300, 19136),
    51200: (51200, 17300, 306176),
    409600: (409600, 66600, 2453504),
}


@dataclass
class Item:
    what: str
    size: int            # bytes of one access
    access: str          # R, W or RMW
    per: str             # contact | local | atom
    where: str           # memory | cache
    src: str             # where in the code
    every: float = 1.0   # fraction of steps (1/3: virial steps)

    @property
    def traffic(self) -> float:
        return self.size * (2 if self.access == "RMW" else 1) * self.every


def _atom_arrays(friction: bool, stock: bool, src: str) -> list[Item]:
    """The per-atom arrays, first touch per step (memory) of each atom."""
    items = [
        Item("x", 24, "R", "atom", "memory", src),
        Item("v", 24, "R", "atom", "memory", src),
        Item("radius", 8, "R", "atom", "memory", src),
        Item("f", 24, "RMW", "atom", "memory", src),
    ]
    if friction:
        items += [Item("omega", 24, "R", "atom", "memory", src),
                  Item("torque", 24, "RMW", "atom", "memory", src)]
    if stock:
        items += [Item("rmass", 8, "R", "atom", "memory", src),
                  Item("mask", 4, "R", "atom", "memory", src),
                  Item(f"row pointers x[j], v[j], f[j]{', omega[j], torque[j]' if friction else ''} (double **)",
                       8 * (5 if friction else 3), "R", "atom", "memory", src)]
    items += [Item("vatom zeroed (Pair::ev_setup, nlocal + nghost)", 48, "W", "atom", "memory", "pair.cpp ev_setup", 1 / 3),
              Item("vatom summed", 48, "RMW", "atom", "memory", src, 1 / 3)]
    if stock:
        items += [Item("vatom row pointer", 8, "R", "atom", "memory", "pair.cpp ev_tally_xyz", 1 / 3)]
    return items


def items_for(style: str) -> list[Item]:
    """The itemised access table of one style (see the module docstring)."""
    if style == "stickslip_frictionless":
        s = KERNEL + " GW_BATCH<FRICTIONLESS>"
        return [
            Item("neighbour index jlist[jj]", 4, "R", "contact", "memory", s + ": j = jlist[jj] & NEIGHMASK"),
            Item("ilist[ii], numneigh[i], firstneigh[i]", 4 + 4 + 8, "R", "local", "memory", s),
            *_atom_arrays(False, False, s),
            Item("x_j gather", 24, "R", "contact", "cache", s + ": delx = xi - x[j].x"),
            Item("v_j gather", 24, "R", "contact", "cache", s + ": b.vx[k] = vi.x - v[j].x"),
            Item("radius_j gather + scatter", 16, "R", "contact", "cache", s + ": radj = radius[j] (twice)"),
            Item("f_j scatter", 24, "RMW", "contact", "cache", s + ": f[j].x -= b.fx[k]"),
            Item("vatom_j scatter", 48, "RMW", "contact", "cache", s + ": tally_pair_virial", 1 / 3),
        ]
    if style == "stickslip_frictional":
        s = KERNEL + " GW_BATCH<SPRING_FRICTION>"
        return [
            Item("neighbour index jlist[jj]", 4, "R", "contact", "memory", s + ": j = jlist[jj] & NEIGHMASK"),
            Item("history read: spring xi (3) + stick/slip state", 32, "R", "contact", "memory",
                 s + ": load_history<MODEL>(h)"),
            Item("history write", 32, "W", "contact", "memory", s + ": store_history<MODEL>(bh[k], ...)"),
            Item("touch flag", 4, "W", "contact", "memory", s + ": touch[jj] = 1"),
            Item("ilist, numneigh, firstneigh, firsttouch, firsthistory", 4 + 4 + 8 + 8 + 8, "R", "local", "memory", s),
            *_atom_arrays(True, False, s),
            Item("x_j gather", 24, "R", "contact", "cache", s + ": delx = xi - x[j].x"),
            Item("v_j gather", 24, "R", "contact", "cache", s + ": b.vx[k] = vi.x - v[j].x"),
            Item("omega_j gather", 24, "R", "contact", "cache", s + ": b.wx[k] = wi.x + radj * omega[j].x"),
            Item("radius_j gather + scatter", 16, "R", "contact", "cache", s + ": radj = radius[j] (twice)"),
            Item("f_j scatter", 24, "RMW", "contact", "cache", s + ": f[j].x -= b.fx[k]"),
            Item("torque_j scatter", 24, "RMW", "contact", "cache", s + ": torque[j].x -= radj * b.tx[k]"),
            Item("vatom_j scatter", 48, "RMW", "contact", "cache", s + ": tally_pair_virial", 1 / 3),
        ]
    if style in ("hooke_history", "granular"):
        s = (GR if style == "granular" else HH) + " compute()"
        items = [
            Item("neighbour index jlist[jj]", 4, "R", "contact", "memory", s + ": j = jlist[jj]"),
            Item("history read: shear (3 doubles)", 24, "R", "contact", "memory", s + ": shear = &allshear[3 * jj]"),
            Item("history write", 24, "W", "contact", "memory", s + ": shear[0] += vtr1 * dt; shear[0] -= rsht * delx"),
            Item("touch flag", 4, "W", "contact", "memory", s + ": touch[jj] = 1"),
            Item("ilist, numneigh, firstneigh, firsttouch, firstshear", 4 + 4 + 8 + 8 + 8, "R", "local", "memory", s),
            *_atom_arrays(True, True, s),
            Item("x_j, v_j, omega_j gathers", 72, "R", "contact", "cache", s),
            Item("row pointers of x, v, omega, f, torque for j (and i)", 80, "R", "contact", "cache", s),
            Item("radius_j, rmass_j, mask_j", 20, "R", "contact", "cache", s),
            Item("v_i, omega_i, rmass_i, mask_i reloaded per contact", 60, "R", "contact", "cache", s),
            Item("f_i, torque_i summed per contact (not in registers)", 48, "RMW", "contact", "cache", s + ": f[i][0] += fx"),
            Item("f_j, torque_j scatters", 48, "RMW", "contact", "cache", s),
            Item("vatom_i, vatom_j (ev_tally_xyz)", 96, "RMW", "contact", "cache", "pair.cpp ev_tally_xyz", 1 / 3),
        ]
        if style == "granular":
            items.insert(5, Item("type (itype, jtype)", 4, "R", "atom", "memory", s + ": jtype = type[j]"))
        return items
    if style == "hooke":
        s = HK + " compute()"
        return [
            Item("neighbour index jlist[jj]", 4, "R", "contact", "memory", s + ": j = jlist[jj]"),
            Item("ilist, numneigh, firstneigh", 4 + 4 + 8, "R", "local", "memory", s),
            *_atom_arrays(True, True, s),
            Item("x_j, v_j, omega_j gathers", 72, "R", "contact", "cache", s),
            Item("row pointers of x, v, omega, f, torque for j (and i)", 80, "R", "contact", "cache", s),
            Item("radius_j, rmass_j, mask_j", 20, "R", "contact", "cache", s),
            Item("v_i, omega_i, rmass_i, mask_i reloaded per contact", 60, "R", "contact", "cache", s),
            Item("f_i, torque_i summed per contact", 48, "RMW", "contact", "cache", s),
            Item("f_j, torque_j scatters (torques of the zero friction force too)", 48, "RMW", "contact", "cache", s),
            Item("vatom_i, vatom_j (ev_tally_xyz)", 96, "RMW", "contact", "cache", "pair.cpp ev_tally_xyz", 1 / 3),
        ]
    raise KeyError(style)


# ---------------------------------------------------------------- flops
# (what, mul, add, div, sqrt, src, fraction of steps); per contact unless 'per atom' in what
@dataclass
class Flop:
    what: str
    mul: int
    add: int
    div: int = 0
    sqrt: int = 0
    src: str = ""
    every: float = 1.0
    per_atom: bool = False


def flops_for(style: str) -> list[Flop]:
    if style == "stickslip_frictionless":
        return [
            Flop("gather: del = x_i - x_j, rsq, radsum, rsq < radsum^2, v_i - v_j", 4, 9, src=KERNEL),
            Flop("batch_input: rsq = |del|^2", 3, 2, src=LAW + " batch_input"),
            Flop("kinematics: 1/rsq, sqrt, rinv = r/rsq, n = rinv del", 4, 0, 1, 1, LAW + " kinematics"),
            Flop("overlap = radsum - r, vn = n.(v_i - v_j), eq. 1 f_n = kn overlap - gamman vn", 5, 4, src=LAW + " kinematics, normal_force"),
            Flop("batch_normal_force: f = f_n n", 3, 0, src=LAW + " batch_normal_force"),
            Flop("scatter: overlap check, f_i += f, f_j -= f", 1, 6, src=KERNEL),
            Flop("f[i] += (per atom)", 0, 3, src=KERNEL, per_atom=True),
            Flop("per-atom virial: r (x) f, v_i +=, v_j += w/2", 12, 12, src="tally_pair_virial", every=1 / 3),
            Flop("vatom_i += v_i/2 (per atom)", 6, 6, src=KERNEL, every=1 / 3, per_atom=True),
        ]
    if style == "stickslip_frictional":
        return [
            Flop("gather: del, rsq, radsum, rsq < radsum^2, v_i - v_j, w = a_i omega_i + a_j omega_j", 7, 12, src=KERNEL),
            Flop("a_i omega_i (per atom)", 3, 0, src=KERNEL, per_atom=True),
            Flop("batch_input: rsq", 3, 2, src=LAW + " batch_input"),
            Flop("kinematics: 1/rsq, sqrt, rinv, n", 4, 0, 1, 1, LAW + " kinematics"),
            Flop("overlap, vn, eq. 1 f_n", 5, 4, src=LAW + " kinematics, normal_force"),
            Flop("eqs. 3-4: v_t = (v_rel - vn n) + n x w", 9, 9, src=LAW + " surface_tangential_velocity"),
            Flop("eq. 2: |xi|^2, s = n.xi, s^2, tilt test", 8, 4, src=LAW + " batch_force"),
            Flop("eq. 2: c = s^2/|xi|^2, 1 + c/2 + 3c^2/8", 3, 2, 1, 0, LAW + " small_tilt_scale"),
            Flop("eq. 2: scale (xi - s n); eq. 6: + dt v_t", 9, 6, src=LAW + " batch_force"),
            Flop("eq. 5: f_o = -(kt xi + gammat v_t)", 6, 3, src=LAW + " test_force"),
            Flop("Coulomb test: |f_o|^2 > (mu |f_n|)^2", 5, 2, src=LAW + " coulomb_limit, batch_force"),
            Flop("batch_store: f = f_n n + f_t, n x f_t", 9, 6, src=LAW + " batch_store"),
            Flop("scatter: overlap check, f_i, t_i -= a_i nxf, f_j, t_j -= a_j nxf", 7, 12, src=KERNEL),
            Flop("f[i] +=, torque[i] += (per atom)", 0, 6, src=KERNEL, per_atom=True),
            Flop("per-atom virial", 12, 12, src="tally_pair_virial", every=1 / 3),
            Flop("vatom_i += v_i/2 (per atom)", 6, 6, src=KERNEL, every=1 / 3, per_atom=True),
        ]
    if style in ("hooke_history", "hooke"):
        common = [
            Flop("del, rsq, radsum, rsq < radsum^2", 4, 6, src="compute()"),
            Flop("r = sqrt(rsq), 1/r, 1/rsq", 0, 0, 2, 1, "compute()"),
            Flop("vr, vnnr, vn = del vnnr/rsq, vt", 9, 8, src="compute()"),
            Flop("wr = (a_i omega_i + a_j omega_j)/r", 9, 3, src="compute()"),
            Flop("meff = mi mj/(mi + mj)", 1, 1, 1, 0, "compute()"),
            Flop("damp, ccel = kn (radsum - r)/r - damp", 5, 2, src="compute()"),
            Flop("vtr = vt - del x wr, vrel = |vtr|", 9, 8, 0, 1, "compute()"),
        ]
        if style == "hooke_history":
            law = [
                Flop("shear += vtr dt, shrmag = |shear|", 6, 5, 0, 1, HH),
                Flop("rotate: rsht = shear.del/rsq, shear -= rsht del", 7, 5, src=HH),
                Flop("fs = -(kt shear + meff gammat vtr), |fs|, fn = xmu |ccel r|", 12, 5, 0, 1, HH),
            ]
        else:
            law = [
                Flop("fn = xmu |ccel r|, fs = meff gammat vrel, ft = min(fn, fs)/vrel, fs = -ft vtr", 7, 0, 1, 0, HK),
            ]
        tail = [
            Flop("f = del ccel + fs, * factor_lj, f_i +=", 6, 6, src="compute()"),
            Flop("tor = rinv (del x fs) * factor_lj, t_i -= radi tor", 15, 6, src="compute()"),
            Flop("f_j -=, t_j -= radj tor", 3, 6, src="compute()"),
            Flop("ev_tally_xyz: v = del f; vatom_i, vatom_j += v/2", 18, 12, src="pair.cpp ev_tally_xyz", every=1 / 3),
        ]
        return common + law + tail
    if style == "granular":
        return []
    raise KeyError(style)


STYLES = ["stickslip_frictionless", "stickslip_frictional", "hooke_history", "hooke", "granular"]
LABEL = {
    "stickslip_frictionless": "gran/hooke/stickslip frictionless (batched)",
    "stickslip_frictional": "gran/hooke/stickslip frictional (batched, SPRING_FRICTION)",
    "hooke_history": "gran/hooke/history",
    "hooke": "gran/hooke",
    "granular": "granular hooke + linear_history",
}


def bytes_per_contact(style: str, particles: int) -> dict:
    """Traffic per contact split into memory (streamed) and cache, and the working set."""
    nlocal, nghost, contacts = SCENE[particles]
    mem = cache = 0.0
    rows = []
    arrays = {}    # the working set of a step: every streamed array once
    for it in items_for(style):
        count = {"contact": contacts, "local": nlocal, "atom": nlocal + nghost}[it.per]
        per_contact = it.traffic * count / contacts
        if it.where == "memory":
            mem += per_contact
            array = it.what.split(" read")[0].split(" write")[0].split(" zeroed")[0].split(" summed")[0]
            arrays[array] = max(arrays.get(array, 0), it.size * count)
        else:
            cache += per_contact
        rows.append((it, count, per_contact))
    return {"memory": mem, "cache": cache, "working_set": float(sum(arrays.values())), "rows": rows,
            "contacts_per_atom": contacts / nlocal, "ghosts_per_atom": nghost / nlocal}


def flops_per_contact(style: str, particles: int = 409600) -> dict | None:
    items = flops_for(style)
    if not items:
        return None
    nlocal, _, contacts = SCENE[particles]
    tot = {"mul": 0.0, "add": 0.0, "div": 0.0, "sqrt": 0.0}
    for fl in items:
        w = fl.every * (nlocal / contacts if fl.per_atom else 1.0)
        tot["mul"] += fl.mul * w
        tot["add"] += fl.add * w
        tot["div"] += fl.div * w
        tot["sqrt"] += fl.sqrt * w
    tot["flops"] = tot["mul"] + tot["add"] + tot["div"] + tot["sqrt"]
    law = [fl for fl in items if fl.src.startswith(LAW)]
    tot["law_flops"] = sum(fl.mul + fl.add + fl.div + fl.sqrt for fl in law) if law else None
    tot["law"] = {k: sum(getattr(fl, k) for fl in law) for k in ("mul", "add", "div", "sqrt")} if law else None
    return tot


def markdown(particles: int = 409600) -> str:
    out = []
    for style in STYLES:
        b = bytes_per_contact(style, particles)
        out += [f"#### {LABEL[style]} ({particles:,} particles: {b['contacts_per_atom']:.2f} contacts and "
                f"{b['ghosts_per_atom']:.3f} ghosts per atom)", "",
                "| item | bytes | access | per | every | where | B/contact |", "| --- | ---: | --- | --- | ---: | --- | ---: |"]
        for it, _, pc in b["rows"]:
            every = "1" if it.every == 1 else "1/3"
            out.append(f"| {it.what} | {it.size} | {it.access} | {it.per} | {every} | {it.where} | {pc:.1f} |")
        out.append(f"| **memory (streamed) / cache** | | | | | | **{b['memory']:.1f} / {b['cache']:.1f}** |")
        out.append("")
        fl = flops_per_contact(style, particles)
        if fl:
            out += ["| arithmetic | mul | add | div | sqrt | every |", "| --- | ---: | ---: | ---: | ---: | ---: |"]
            for f in flops_for(style):
                every = ("1" if f.every == 1 else "1/3") + (" (per atom)" if f.per_atom else "")
                out.append(f"| {f.what} | {f.mul} | {f.add} | {f.div} | {f.sqrt} | {every} |")
            law = "" if fl["law_flops"] is None else f" (the law of contact_law.h: {fl['law_flops']})"
            out.append(f"| **per contact** | {fl['mul']:.1f} | {fl['add']:.1f} | {fl['div']:.2f} | {fl['sqrt']:.2f} | "
                       f"**{fl['flops']:.1f} flops**{law} |")
            out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    size = int(sys.argv[1]) if len(sys.argv) > 1 else 409600
    print(markdown(size))
    print(json.dumps({s: {str(p): {k: v for k, v in bytes_per_contact(s, p).items() if k != "rows"} for p in SCENE}
                      for s in STYLES}, indent=1))
