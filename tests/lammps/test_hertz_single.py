"""single() of pair_style gran/hertz/stickslip, through compute pair/local,
against the Hertz-Mindlin law written out here from the dumped atoms.

compute pair/local gives, per contact (doc/pair_gran_hertz_stickslip.rst,
single() svector as gran/hooke/stickslip): force = fforce r = f_n, eng = the
elastic energy, p1 = f_n, p2 = overlap delta, p3-p5 = f_t on atom i, p6 =
|f_t|, p7 = the stored stick/slip state.  single() evaluates the law at the
current (dumped, end-of-step) positions and velocities with the stored spring.

From the dumped x, v, omega, radius and mass of atoms i, j (branch by the
minimum image), with alpha read from the setup report ("Tsuji alpha = ..."):
  delta = a_i + a_j - r, R = a_i a_j/(a_i + a_j), a = sqrt(R delta),
  m_ij = m_i m_j/(m_i + m_j), v_n = n.(v_i - v_j), eta = alpha sqrt(m_ij kn a),
  f_n = kn a delta + eta (-v_n),
  E = (2/5) kn a delta^2 + (1/2) kt a |xi|^2.
Frictionless: f_n and E = (2/5) kn a delta^2 exactly.  Frictional, at the
setup of a run from a data file (no stored spring, every state static):
f_t = -xgammat eta v_t with v_t = (v_rel - v_n n) + n x (a_i omega_i + a_j
omega_j) (eqs. 3-5).  Frictional after a run: the stored spring is not
dumped; a static contact's f_t = -(kt a xi + xgammat eta v_t) gives xi, and
the energy single() returns must be the one of that xi; every f_t is
tangential and within its Coulomb limit.  A driven contact whose spring is
known exactly is tested in tests/lammps/test_hertz_spring_block.py.

Round-off: r from the dumped positions differs from LAMMPS' (ghost images
x_j + L instead of a minimum-image difference) by a few ulp of the box
length L; 4 eps L is the bound on delta and r.  f_n then carries
(3/2) kn a dr, and each formula's own arithmetic (some 20 flops) 16 eps of
its terms' magnitudes.
"""
from pathlib import Path

import numpy as np
import pytest

from helpers import read_dump, reported_tsuji_alpha
from lammps_run import RADIUS, run_lammps
from test_hertz_stickslip import DT, E, KN, KT, write_scene

EPS = np.finfo(float).eps
XGAMMAT = 0.05
MUS, MUD = 0.4, 0.2    # mus > mud: both limits occur
STEPS = 200


def run(tmp_path, mu, steps, nprocs=1):
    length, _ = write_scene(tmp_path)
    coeff = f"kn {KN!r} e {E!r}" + (f" kt {KT!r} xgammat {XGAMMAT!r} mus {MUS!r} mud {MUD!r}" if mu else "")
    fields = "force eng p1 p2 p3 p4 p5 p6 p7"
    script = f"""
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
comm_modify vel yes
read_data {tmp_path / 'block.data'}
pair_style gran/hertz/stickslip
pair_coeff * * {coeff}
neighbor {0.1 * RADIUS} bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere
timestep {DT}
compute contact all pair/local {fields} cutoff radius
compute ids all property/local patom1 patom2 cutoff radius
{dumps('end', max(steps, 1))}
run {steps}
"""
    if steps > 0:
        script += f"undump atoms\nundump pairs\n{dumps('current', 1)}\nrun 0\n"
    work = tmp_path / "run"
    log = run_lammps(script, work, nprocs=nprocs)
    out = {}
    for stage in ("end", "current") if steps > 0 else ("end",):
        atoms = read_dump(Path(work) / f"atoms.{stage}.dump")[-1][1]
        pairs = read_dump(Path(work) / f"pairs.{stage}.dump")[-1][1]
        names = ["force", "eng", "fn", "overlap", "ftx", "fty", "ftz", "ftnorm", "state"]
        p = {name: pairs[f"c_contact[{k + 1}]"] for k, name in enumerate(names)}
        p["i"] = pairs["c_ids[1]"].astype(int) - 1
        p["j"] = pairs["c_ids[2]"].astype(int) - 1
        out[stage] = (atoms, p)
    return out, length, reported_tsuji_alpha(log)


def dumps(stage, every):
    fields = " ".join(f"c_contact[{k}]" for k in range(1, 10))
    return f"""dump atoms all custom {every} atoms.{stage}.dump id x y z vx vy vz omegax omegay omegaz radius mass
dump_modify atoms format float %.17g sort id
dump pairs all local {every} pairs.{stage}.dump c_ids[1] c_ids[2] {fields}
dump_modify pairs format float %.17g"""


def law(atoms, p, length, alpha):
    """The Hertz-Mindlin terms of each listed contact, from the atoms alone."""
    col = lambda names: np.stack([atoms[n] for n in names], axis=1)
    x, v, w = col(["x", "y", "z"]), col(["vx", "vy", "vz"]), col(["omegax", "omegay", "omegaz"])
    rad, mass = atoms["radius"], atoms["mass"]
    i, j = p["i"], p["j"]
    d = x[i] - x[j]
    d -= length * np.round(d / length)
    r = np.linalg.norm(d, axis=1)
    n = d / r[:, None]
    delta = rad[i] + rad[j] - r
    R = rad[i] * rad[j] / (rad[i] + rad[j])
    a = np.sqrt(R * delta)
    mij = mass[i] * mass[j] / (mass[i] + mass[j])
    vrel = v[i] - v[j]
    vn = np.sum(vrel * n, axis=1)
    eta = alpha * np.sqrt(mij * KN * a)
    elastic = KN * a * delta
    vt = vrel - vn[:, None] * n + np.cross(n, rad[i, None] * w[i] + rad[j, None] * w[j])
    return dict(n=n, delta=delta, a=a, eta=eta, elastic=elastic, damping=eta * -vn, vt=vt,
                delta_tol=4 * EPS * length)


def check_normal(p, ref):
    """overlap, f_n (p1 and force) against the formula, with the bounds of the docstring."""
    assert len(p["fn"]) > 20 and np.all(ref["delta"] > 0)
    np.testing.assert_allclose(p["overlap"], ref["delta"], rtol=0, atol=ref["delta_tol"])
    fn = ref["elastic"] + ref["damping"]
    tol = 1.5 * KN * ref["a"] * ref["delta_tol"] + 16 * EPS * (np.abs(ref["elastic"]) + np.abs(ref["damping"]))
    assert np.all(np.abs(p["fn"] - fn) <= tol), np.max(np.abs(p["fn"] - fn) / tol)
    # force = fforce r = f_n: one division and one multiplication by r apart
    np.testing.assert_allclose(p["force"], p["fn"], rtol=4 * EPS, atol=0)
    assert np.any(ref["damping"] != 0.0) and np.max(np.abs(ref["damping"])) > 1e-3 * np.max(ref["elastic"])


def normal_energy(ref):
    e = 0.4 * KN * ref["a"] * ref["delta"] ** 2
    # dE/ddelta = kn a delta = F_el: delta's bound, plus the formula's own round-off
    return e, ref["elastic"] * ref["delta_tol"] + 16 * EPS * e


@pytest.mark.parametrize("nprocs", [1, 2])
def test_frictionless(tmp_path, nprocs):
    out, length, alpha = run(tmp_path, mu=False, steps=STEPS, nprocs=nprocs)
    atoms, p = out["current"]
    assert 0.0 < alpha < 1.0    # e = 0.9: Tsuji alpha 0.0749
    ref = law(atoms, p, length, alpha)
    check_normal(p, ref)
    e, tol = normal_energy(ref)
    assert np.all(np.abs(p["eng"] - e) <= tol), np.max(np.abs(p["eng"] - e) / tol)
    # no tangential fields without friction
    for k in ("ftx", "fty", "ftz", "ftnorm", "state"):
        assert np.all(p[k] == 0.0)


def test_frictional_setup_no_spring(tmp_path):
    """run 0 from a data file: no stored spring, every contact static, so
    f_t = -xgammat eta v_t and the energy is the normal one alone."""
    out, length, alpha = run(tmp_path, mu=True, steps=0)
    atoms, p = out["end"]
    ref = law(atoms, p, length, alpha)
    check_normal(p, ref)
    assert np.all(p["state"] == 0.0)
    ft = np.stack([p["ftx"], p["fty"], p["ftz"]], axis=1)
    expect = -XGAMMAT * ref["eta"][:, None] * ref["vt"]
    # the dashpot alone is below the static limit here (else single() would cap it)
    assert np.all(np.linalg.norm(expect, axis=1) < MUS * np.abs(p["fn"]))
    # v_t: a difference of velocities of 0.1 m/s and a omega of the same size, and
    # n's direction error dr/r (4 eps L/r ~ 1e-14): the bound is 16 eps |v| terms
    # plus that angle on v_rel's normal part
    vscale = np.linalg.norm(ref["vt"], axis=1) + 4 * 0.1 * np.sqrt(3)
    tol = XGAMMAT * ref["eta"] * (16 * EPS * vscale + ref["delta_tol"] / (2 * RADIUS) * vscale)
    err = np.linalg.norm(ft - expect, axis=1)
    assert np.all(err <= tol), np.max(err / tol)
    np.testing.assert_allclose(p["ftnorm"], np.linalg.norm(ft, axis=1), rtol=4 * EPS)
    e, etol = normal_energy(ref)
    assert np.all(np.abs(p["eng"] - e) <= etol)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_frictional_after_run(tmp_path, nprocs):
    out, length, alpha = run(tmp_path, mu=True, steps=STEPS, nprocs=nprocs)
    atoms, p = out["current"]
    ref = law(atoms, p, length, alpha)
    check_normal(p, ref)
    ft = np.stack([p["ftx"], p["fty"], p["ftz"]], axis=1)
    fnorm = np.linalg.norm(ft, axis=1)
    np.testing.assert_allclose(p["ftnorm"], fnorm, rtol=4 * EPS)
    assert set(np.unique(p["state"])) <= {0.0, 1.0}
    # tangential: the spring and v_t lie in the plane normal to n (eq. 2 keeps it
    # there to round-off of the rotation, 1e-15 of |f_t|); 1e-13 with margin
    assert np.all(np.abs(np.sum(ft * ref["n"], axis=1)) <= 1e-13 * fnorm + 1e-300)
    # within the limit of the stored state (mus static, mud sliding), 16 eps
    limit = np.where(p["state"] != 0.0, MUD, MUS) * np.abs(p["fn"])
    assert np.all(fnorm <= limit * (1 + 16 * EPS))
    # the scene has springs, both states and contacts at their limit
    capped = np.isclose(fnorm, MUD * np.abs(p["fn"]), rtol=1e-12, atol=0)
    static = (p["state"] == 0.0) & (fnorm < limit * (1 - 1e-9))
    assert static.sum() >= 10 and (p["state"] != 0).sum() >= 1, (static.sum(), (p["state"] != 0).sum())
    # the spring of a static contact from its f_t, and the energy of that spring
    kta = KT * ref["a"][static]
    damp = XGAMMAT * ref["eta"][static, None] * ref["vt"][static]
    xi = -(ft[static] + damp) / kta[:, None]
    spring_energy = 0.5 * kta * np.sum(xi * xi, axis=1)
    assert np.max(spring_energy) > 1e-3 * np.max(p["eng"])    # the springs matter
    e, etol = normal_energy(ref)
    # xi carries the round-off of f_t and of the dashpot term: 16 eps of their
    # sizes over kt a, twice that relative in |xi|^2
    xi_tol = 16 * EPS * (fnorm[static] + np.linalg.norm(damp, axis=1)) / kta
    tol = etol[static] + kta * np.linalg.norm(xi, axis=1) * xi_tol + 16 * EPS * spring_energy
    err = np.abs(p["eng"][static] - (e[static] + spring_energy))
    assert np.all(err <= tol), np.max(err / tol)
    print(f"{len(fnorm)} contacts, {static.sum()} static below the limit, "
          f"{(p['state'] != 0).sum()} sliding, {capped.sum()} at mud f_n")


def test_ghost_partner_velocities_at_the_end_of_a_step(tmp_path):
    """compute pair/local during a run, at the end of a step: the velocities of
    a ghost atom are those LAMMPS communicated before the force pass, v(t -
    dt/2), while the owned atoms have v(t).  So on 1 rank f_n matches the
    formula with the dumped (end-of-step) velocities for the contacts inside
    the box, and not for those across a periodic boundary (ghost partner),
    whose damping term differs by O(dt |f/m|).  After run 0 (tested above)
    every contact matches."""
    out, length, alpha = run(tmp_path, mu=False, steps=STEPS)
    atoms, p = out["end"]
    ref = law(atoms, p, length, alpha)
    x = np.stack([atoms[k] for k in "xyz"], axis=1)
    across = np.any(np.abs(x[p["i"]] - x[p["j"]]) > length / 2, axis=1)
    fn = ref["elastic"] + ref["damping"]
    tol = 1.5 * KN * ref["a"] * ref["delta_tol"] + 16 * EPS * (np.abs(ref["elastic"]) + np.abs(ref["damping"]))
    off = np.abs(p["fn"] - fn) > tol
    assert across.sum() >= 10 and (~across).sum() >= 10
    assert not off[~across].any(), "a contact inside the box differs from the formula"
    assert off[across].mean() > 0.5, f"only {off[across].sum()} of {across.sum()} ghost contacts differ"
