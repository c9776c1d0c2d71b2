"""pair_style gran/hertz/stickslip against LAMMPS' own pair_style granular
with "hertz kn e damping tsuji tangential mindlin kt xgammat mu" (LAMMPS
src/GRANULAR: the same normal force kn a delta, a = sqrt(R_ij delta), the same
Tsuji damping alpha sqrt(m_ij kn a), the same tangential spring k_t a xi
rotated and incremented before the force, the same Coulomb limit mu |F_n|
with F_n the total normal force).  With mus = mud the stick/slip state has no
effect, so the two styles must agree to round-off on an agitated polydisperse
periodic block where contacts open, close and slide.  The code shares nothing
with ours.

Documented differences (doc/pair_gran_hertz_stickslip.rst, "Differences from
pair_style granular"), tested here where they apply:
- alpha(e): ours solves Tsuji's collision equation for the e it is given,
  granular takes a polynomial fit.  granular is given the e at which its
  polynomial equals our alpha (read from our setup report), so the two
  dampings are the same (tests/lammps/test_hertz_restitution.py tests ours).
- torques: ours use the lever arms a_i, a_j of eq. 4 (the same as the surface
  velocity), granular's a_i - delta/2, a_j - delta/2.  Trajectories are thus
  compared with the rotations frozen (fix nve: omega constant, non-zero, so
  the surface velocity still has its rotational part), and the torque
  difference is tested exactly at one evaluation: granular's torque equals
  -sum_c (a_i - delta_c/2) n_c x f_t,c built from our per-contact forces.
- a contact with a zero spring whose dashpot force alone exceeds the Coulomb
  limit (only at a setup, where no increment is added): granular gives no
  tangential force, ours mu_d |F_n| along the dashpot force.  The tangential
  damping here (xgammat = 0.05) stays below the limit at setup (asserted by
  the exact agreement of the first forces).

Round-off scale (as tests/lammps/test_cluster_friction.py): a twin run of our
style on the same spheres translated by a fraction of the box and stored in
shuffled order; its deviation from our run (running maximum over steps of the
largest difference over atoms and components, relative to the quantity's
largest value) is what an independent implementation of the same arithmetic
differs by.  The tolerance is 10x the twin, the factor that file derives
(twin-to-twin scatter 2.6x, 4x margin).
"""
from pathlib import Path

import numpy as np
import pytest

from helpers import (fcc_positions, granular_restitution, read_dump, reported_tsuji_alpha, thermo,
                     write_shuffled_data, write_sphere_data)
from lammps_run import DENSITY, RADIUS, run_lammps

SEED = 7
SITES = (2, 2, 2)      # 32 FCC sites, 4 left empty: 28 spheres, an irregular block
VACANCIES = 4
SQUEEZE = 0.004        # lattice contact distance 2a (1 - 0.004)
POLYDISPERSITY = 0.02  # radii a (1 +- 0.02): R_ij, m_ij and a differ per contact
JITTER = 0.002         # site displacements, of 2a rms
SPEED = 0.1            # m/s rms per component of v, and of a omega
DT = 4e-7              # s: 0.045 of the critical step the setup reports (tangent stiffnesses)
STEPS = 300
KN = 2e8               # N/m^2: kn a = 2e8 x 2.8e-5 m ~ 6e3 N/m at the median overlap
E = 0.9                # restitution (Tsuji alpha = 0.0749; granular gets the e of its polynomial for it)
KT = 1e8               # N/m^2
XGAMMAT = 0.05
ROUND_OFF_FACTOR = 10

CASES = {
    # frictionless: no tangential force, free rotations are irrelevant (omega constant)
    "frictionless": dict(mu=0.0, rotate=True),
    # frictional, mu_s = mu_d, rotations frozen (see the docstring)
    "frictional": dict(mu=0.3, rotate=False),
}


def scene():
    rng = np.random.default_rng(SEED)
    x, box = fcc_positions(SITES, 2 * RADIUS * (1 - SQUEEZE))
    x = x[np.sort(rng.permutation(len(x))[VACANCIES:])]
    x = x + rng.normal(size=x.shape) * JITTER * 2 * RADIUS
    radius = RADIUS * (1 + POLYDISPERSITY * rng.uniform(-1, 1, len(x)))
    v = rng.normal(size=(len(x), 3)) * SPEED
    omega = rng.normal(size=(len(x), 3)) * SPEED / RADIUS
    return x, v, omega, radius, box[0][1]


def pair_lines(style, mu, e_granular=None):
    if style == "granular":
        return ("pair_style granular\n"
                f"pair_coeff * * hertz {KN!r} {e_granular!r} damping tsuji tangential mindlin {KT!r} {XGAMMAT!r} {mu!r}")
    return ("pair_style gran/hertz/stickslip\n"
            f"pair_coeff * * kn {KN!r} e {E!r} kt {KT!r} xgammat {XGAMMAT!r} mu {mu!r}")


def run_block(data, style, case, workdir, nprocs=1, steps=STEPS, e_granular=None):
    ours = style != "granular"
    census = ("compute census all pair gran/hertz/stickslip\nthermo_style custom step c_census[1] c_census[2]\n"
              if ours else "")
    local = ("compute contact all pair/local dist p2 p3 p4 p5\ncompute ids all property/local patom1 patom2\n"
             "dump pairs all local 1 pairs.dump c_ids[1] c_ids[2] c_contact[1] c_contact[2] c_contact[3] "
             "c_contact[4] c_contact[5]\ndump_modify pairs format float %.17g\n" if ours and steps == 0 else "")
    script = f"""
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
comm_modify vel yes
read_data {data}
{pair_lines(style, case['mu'], e_granular)}
neighbor {0.1 * RADIUS} bin
neigh_modify delay 0 every 1 check yes
fix integrate all {'nve/sphere' if case['rotate'] else 'nve'}
timestep {DT}
{census}thermo 1
{local}dump atoms all custom 1 atoms.dump id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz radius
dump_modify atoms format float %.17g sort id
run {steps}
"""
    log = run_lammps(script, workdir, nprocs=nprocs)
    atoms = read_dump(Path(workdir) / "atoms.dump")

    def columns(names):
        return np.array([np.stack([snap[n] for n in names], axis=1) for _, snap in atoms])

    out = {"x": columns(["x", "y", "z"]), "v": columns(["vx", "vy", "vz"]),
           "omega": columns(["omegax", "omegay", "omegaz"]), "f": columns(["fx", "fy", "fz"]),
           "torque": columns(["tqx", "tqy", "tqz"]), "radius": atoms[0][1]["radius"], "log": log}
    if ours:
        table = thermo(log)
        out["census"] = np.stack([table["c_census[1]"], table["c_census[2]"]], axis=1)
    if local:
        out["pairs"] = read_dump(Path(workdir) / "pairs.dump")[0][1]
    return out


def deviation(run, base, length, quantities):
    out = {}
    for k in quantities:
        d = run[k] - base[k]
        if k == "x":
            d -= length * np.round(d / length)
        scale = np.abs(base[k]).max()
        out[k] = np.maximum.accumulate(np.abs(d).max(axis=(1, 2))) / (scale if scale > 0 else 1.0)
    return out


def write_scene(tmp_path):
    x, v, omega, radius, length = scene()
    box = [(0.0, length)] * 3
    write_sphere_data(tmp_path / "block.data", x, 2 * radius, DENSITY, box, v=v, omega=omega)
    shift = np.array([0.31, 0.57, 0.13]) * length
    write_sphere_data(tmp_path / "moved.data", np.mod(x + shift, length), 2 * radius, DENSITY, box,
                      v=v, omega=omega)
    write_shuffled_data(tmp_path / "moved.data", tmp_path / "twin.data", len(x), np.random.default_rng(1))
    return length, shift


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("name", sorted(CASES))
def test_equals_pair_granular(tmp_path, name, nprocs):
    case = CASES[name]
    length, shift = write_scene(tmp_path)
    ours = run_block(tmp_path / "block.data", "hertz", case, tmp_path / "ours", nprocs)
    twin = run_block(tmp_path / "twin.data", "hertz", case, tmp_path / "twin", nprocs)
    twin["x"] = twin["x"] - shift
    stock = run_block(tmp_path / "block.data", "granular", case, tmp_path / "stock", nprocs,
                      e_granular=granular_restitution(reported_tsuji_alpha(ours["log"])))
    assert "Hertz: tangent stiffnesses (3/2) kn a and kt a at the current overlaps" in ours["log"]

    # the scene does what it is meant to: contacts form and break, and slide (frictional)
    contacts = ours["census"][:, 1]
    assert contacts.min() < contacts.max(), "the contact count never changes"
    if case["mu"] > 0:
        assert ours["census"][:, 0].max() >= 5, f"at most {ours['census'][:, 0].max()} contacts slide"

    quantities = ("x", "v", "f") if not case["rotate"] or case["mu"] == 0 else ("x", "v", "omega", "f")
    scale = deviation(twin, ours, length, quantities)
    diff = deviation(stock, ours, length, quantities)
    for k in quantities:
        assert scale[k][-1] < 1e-8, f"{k}: chaos dominates the twin ({scale[k][-1]:.3g})"
        worst = int(np.argmax(diff[k] - ROUND_OFF_FACTOR * scale[k]))
        assert np.all(diff[k] <= ROUND_OFF_FACTOR * np.maximum(scale[k], 1e-16)), \
            f"{k} at step {worst}: {diff[k][worst]:.3g} > {ROUND_OFF_FACTOR} x {scale[k][worst]:.3g}"
    print(name, nprocs, {k: f"granular {diff[k][-1]:.2g}, twin {scale[k][-1]:.2g}" for k in quantities})


def test_torque_lever_arm_difference_exact(tmp_path):
    """One evaluation (run 0) of the frictional block with free rotations:
    forces equal to round-off, and granular's torques equal
    -sum_c (a_i - delta_c/2) n_c x f_t,c from our per-contact f_t (compute
    pair/local p3-p5 = f_t on i, dist = r), while ours are -sum_c a_i n_c x f_t,c."""
    case = dict(mu=0.3, rotate=True)
    length, shift = write_scene(tmp_path)
    ours = run_block(tmp_path / "block.data", "hertz", case, tmp_path / "ours", steps=0)
    twin = run_block(tmp_path / "twin.data", "hertz", case, tmp_path / "twin", steps=0)
    stock = run_block(tmp_path / "block.data", "granular", case, tmp_path / "stock", steps=0,
                      e_granular=granular_restitution(reported_tsuji_alpha(ours["log"])))
    pairs = ours["pairs"]
    i = pairs["c_ids[1]"].astype(int) - 1
    j = pairs["c_ids[2]"].astype(int) - 1
    r = pairs["c_contact[1]"]
    ft = np.stack([pairs[f"c_contact[{k}]"] for k in (3, 4, 5)], axis=1)
    x = ours["x"][0]
    rad = ours["radius"]
    d = x[i] - x[j]
    d -= length * np.round(d / length)
    n = d / np.linalg.norm(d, axis=1)[:, None]
    delta = rad[i] + rad[j] - r
    touching = delta > 0
    nxf = np.cross(n, ft)
    assert np.abs(ft[touching]).max() > 0, "no tangential force at setup"
    expected = np.zeros_like(x)
    mine = np.zeros_like(x)
    for c in np.flatnonzero(touching):
        expected[i[c]] -= (rad[i[c]] - 0.5 * delta[c]) * nxf[c]
        expected[j[c]] -= (rad[j[c]] - 0.5 * delta[c]) * nxf[c]
        mine[i[c]] -= rad[i[c]] * nxf[c]
        mine[j[c]] -= rad[j[c]] * nxf[c]
    torque_scale = np.abs(ours["torque"][0] - twin["torque"][0]).max()
    force_scale = np.abs(ours["f"][0] - twin["f"][0]).max()
    tmax = np.abs(ours["torque"][0]).max()
    # our own torques are the eq. 4 sum of the dumped contacts (its summation round-off: 1e-15 tmax)
    assert np.abs(mine - ours["torque"][0]).max() <= ROUND_OFF_FACTOR * max(torque_scale, 1e-15 * tmax)
    assert np.abs(stock["f"][0] - ours["f"][0]).max() <= ROUND_OFF_FACTOR * max(force_scale, 1e-16 * np.abs(ours["f"][0]).max())
    off = np.abs(stock["torque"][0] - expected).max()
    assert off <= ROUND_OFF_FACTOR * max(torque_scale, 1e-15 * tmax), (off, torque_scale)
    # and the difference is not round-off: delta/a ~ 1e-2 of the torques
    assert np.abs(stock["torque"][0] - ours["torque"][0]).max() > 1e3 * max(torque_scale, 1e-15 * tmax)
