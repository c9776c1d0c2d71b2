"""Plugin loading, setup report, history bookkeeping, single() and the virial.

- The plugin loads itself from LAMMPS_PLUGIN_PATH (LAMMPS >= 4 May 2022).
- The setup report gives the paper's tc and r (section 2.1) per type pair and
  a critical time step estimate; for the ideal compressed FCC packing
  (12 contacts, sum of n n over them = 4 I) the frictionless estimate is
  2/omega_max with omega_max^2 = 2 * 4 kn/m = 8 kn/m, and a warning is printed
  when dt exceeds it.
- Frictionless coefficients need no contact history (neighbor list without
  the 'history' attribute); any friction needs it.
- single() (compute pair/local) returns the force compute() applied.
- The virial (compute pressure) is the same with newton on and off and equals
  sum_c r_ij (x) F_ij / V computed here from the contacts.
"""
import math
import re
from pathlib import Path

import numpy as np
import pytest

from lammps_run import (DENSITY, KN, MASS, PLUGIN, RADIUS, lammps_version, run_lammps,
                      two_sphere_script)
from helpers import fcc_block_script, fcc_positions, read_dump, write_sphere_data

GAMMA0 = 0.1    # kg/s, the paper's gamma0 (section 3.2)


def test_plugin_autoloads_from_plugin_path(tmp_path, monkeypatch):
    version = lammps_version()
    if version < 20220504:
        pytest.skip(f"LAMMPS {version} predates LAMMPS_PLUGIN_PATH auto-loading (4 May 2022)")
    monkeypatch.setenv("LAMMPS_PLUGIN_PATH", str(Path(PLUGIN).parent))
    out = run_lammps(two_sphere_script(1.9 * RADIUS, coeffs="kn 1e5 kt 2e4 mu 0.5")
                     + "run 10\n", tmp_path, plugin=False)
    # LAMMPS' own report of the auto-load (the input has no `plugin load`:
    # plugin=False; test_plugin_path_control shows the style is unknown without it)
    assert f"Loaded 1 plugins from {Path(PLUGIN).parent}" in out
    assert "pair_style gran/hooke/stickslip: model friction with tangential spring" in out


def test_plugin_path_control(tmp_path, monkeypatch):
    # without the variable and without `plugin load` the style is unknown: the
    # test above is not passing because something else loaded the plugin
    monkeypatch.delenv("LAMMPS_PLUGIN_PATH", raising=False)
    out = run_lammps(two_sphere_script(1.9 * RADIUS) + "run 0\n", tmp_path, plugin=False,
                     check=False)
    assert "Unrecognized pair style 'gran/hooke/stickslip'" in out


def printed(pattern, text):
    match = re.search(pattern, text)
    assert match, f"{pattern!r} not in the output"
    return [float(g) for g in match.groups()]


@pytest.mark.parametrize("radius2", [RADIUS, 0.6 * RADIUS])
def test_setup_reports_contact_duration_and_restitution(tmp_path, radius2):
    script = two_sphere_script(RADIUS + radius2 - 1e-7, radius2=radius2,
                               coeffs=f"kn {KN} gamman {GAMMA0}")
    # type 1 (sphere 1) and type 2 (sphere 2): three type pairs
    out = run_lammps(script + "run 0\n", tmp_path)
    m2 = DENSITY * 4 / 3 * math.pi * radius2**3
    for types, (mi, mj) in {"1 1": (MASS, MASS), "1 2": (MASS, m2), "2 2": (m2, m2)}.items():
        mij = mi * mj / (mi + mj)
        eta0 = GAMMA0 / (2 * mij)
        tc = math.pi / math.sqrt(KN / mij - eta0**2)    # paper section 2.1
        r = math.exp(-eta0 * tc)
        got_mij, got_tc, got_r = printed(
            rf"types {types}: m_ij = (\S+), contact duration tc = (\S+), restitution r = (\S+),",
            out)
        # printed with 6 significant digits: half a unit of the 6th is <= 5e-6 relative
        assert got_mij == pytest.approx(mij, rel=5e-6)
        assert got_tc == pytest.approx(tc, rel=5e-6)
        assert got_r == pytest.approx(r, rel=5e-6)
    if radius2 == RADIUS:    # the paper's numbers: tc = 2.039e-5 s, r = 0.784
        assert got_tc == pytest.approx(2.039e-5, abs=0.5e-8)
        assert got_r == pytest.approx(0.784, abs=0.5e-3)


def fcc_script(dt, coeffs=f"kn {KN}"):
    return fcc_block_script(coeffs) + f"""
fix integrate all nve/sphere
timestep {dt!r}
run 0
"""

ESTIMATE = (r"critical time step estimate 2/omega_max = (\S+) \(omega_max\^2: translation (\S+), "
            r"rotation (\S+), single contact (\S+)\)")
WARNING = "exceeds the critical time step estimate"


def test_fcc_critical_time_step_estimate(tmp_path):
    # square x-y layers at distance d(1-eps)/sqrt(2): 12 touching neighbours each
    expected = 2 / math.sqrt(8 * KN / MASS)    # 6.472e-6 s
    out = run_lammps(fcc_script(0.99 * expected), tmp_path / "below")
    dtcrit, w2_translation, w2_rotation, w2_contact = printed(ESTIMATE, out)
    assert dtcrit == pytest.approx(expected, rel=5e-6)        # 6 significant digits
    assert w2_translation == pytest.approx(8 * KN / MASS, rel=5e-6)
    assert w2_rotation == 0.0                                 # frictionless: no torques
    assert w2_contact == pytest.approx(2 * KN / MASS, rel=5e-6)  # one contact: k (1/m + 1/m)
    assert "no history, no rotations" in out
    assert WARNING not in out
    out = run_lammps(fcc_script(1.01 * expected), tmp_path / "above")
    warnings = [line for line in out.splitlines() if WARNING in line]
    assert warnings and "WARNING" in warnings[0]
    assert "velocity Verlet will be unstable" in warnings[0]


def pair_list_attributes(out):
    match = re.search(r"pair gran/hooke/stickslip, perpetual\s*\n\s*attributes: ([^\n]*)", out)
    assert match, "no neighbor list of the style in the output"
    return [a.strip() for a in match.group(1).split(",")]


@pytest.mark.parametrize("coeffs,history", [
    ("kn 1e5 gamman 0.1", False),                        # no friction at all
    ("kn 1e5 kt 2e4 gammat 0.1 mu 0", False),            # mu = 0: no tangential force
    ("kn 1e5 kt 0 gammat 0 mu 0.5", False),              # neither spring nor dashpot
    ("kn 1e5 kt 0 gammat 0.1 mu 0.5", True),             # dashpot friction: stick/slip state
    ("kn 1e5 kt 2e4 gammat 0 mus 0.5 mud 0.3", True),    # spring friction: spring + state
])
def test_history_only_when_friction(tmp_path, coeffs, history):
    out = run_lammps(two_sphere_script(1.9 * RADIUS, coeffs=coeffs) + "run 0\n", tmp_path)
    attributes = pair_list_attributes(out)
    assert "size" in attributes
    assert ("history" in attributes) == history


def test_single_equals_compute_for_static_contact(lmp):
    """Two overlapping spheres at rest with a loaded spring: the force and
    torque compute() applied at run 0 equal fn n + ft and -a n x ft built from
    single()'s p1 and p3-p5."""
    kt = 2e4
    dt = 1e-7
    a2 = 0.8 * RADIUS
    lmp.commands_string(two_sphere_script(
        1.7 * RADIUS, radius2=a2, dt=dt,
        coeffs=f"kn {KN} gamman {GAMMA0} kt {kt} gammat 0.05 mus 0.5 mud 0.3"))
    lmp.command("unfix integrate")
    # load the spring: sphere 2 spins with (2, 40, -3) rad/s for 200 steps, nothing
    # integrated; n = x, so v_t = a2 n x omega = a2 (0, 3, 40) (the twist 2 does not
    # count) and xi = 200 dt a2 sqrt(1609): kt xi = 0.013 N < mus f_n = 0.5 * 10 N
    lmp.command("set atom 2 omega 2 40 -3")
    lmp.command("run 200")
    lmp.command("set atom 2 omega 0 0 0")
    lmp.command("compute contact all pair/local p1 p2 p3 p4 p5 p6 p7")
    lmp.command("compute ids all property/local patom1 patom2")
    lmp.command("run 0")
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    local = lmp.numpy.extract_compute("contact", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY).copy()
    ids = lmp.numpy.extract_compute("ids", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY).astype(int)
    f = lmp.numpy.extract_atom("f")
    torque = lmp.numpy.extract_atom("torque")
    x = lmp.numpy.extract_atom("x")
    radius = lmp.numpy.extract_atom("radius")
    tag = list(lmp.numpy.extract_atom("id"))
    assert local.shape[0] == 1
    fn, overlap, ft, ftmag, sliding = local[0, 0], local[0, 1], local[0, 2:5], local[0, 5], local[0, 6]
    i, j = tag.index(ids[0, 0]), tag.index(ids[0, 1])    # single(i, j): force on i
    n = (x[i] - x[j]) / np.linalg.norm(x[i] - x[j])
    assert sliding == 0.0
    assert overlap == pytest.approx(1.8 * RADIUS - np.linalg.norm(x[i] - x[j]), rel=1e-12)
    # at rest the normal force is kn delta (no dashpot), the spring force -kt xi
    # (gammat v_t = 0 now); 1e-12: round-off of the 200-term spring sum
    assert fn == pytest.approx(KN * overlap, rel=1e-12)
    assert ftmag == pytest.approx(kt * 200 * dt * a2 * math.sqrt(3**2 + 40**2), rel=1e-12)
    # the same force and torques as compute(): a few flops of round-off on 10 N
    np.testing.assert_allclose(f[i], fn * n + ft, rtol=0, atol=1e-14)
    np.testing.assert_allclose(f[j], -(fn * n + ft), rtol=0, atol=1e-14)
    np.testing.assert_allclose(torque[i], -radius[i] * np.cross(n, ft), rtol=0, atol=1e-18)
    np.testing.assert_allclose(torque[j], -radius[j] * np.cross(n, ft), rtol=0, atol=1e-18)
    assert abs(np.dot(ft, n)) < 1e-15 * ftmag


def virial_scene(directory):
    """The compressed FCC block of test_parallel_restart with springs loaded
    kinematically: spheres keep their positions (no integrator) while their
    velocities and spins load every contact's spring for 300 steps; low
    friction lets some of them slide."""
    rng = np.random.default_rng(11)
    x, box = fcc_positions((3, 3, 3), 2 * RADIUS * (1 - 1e-3))
    count = len(x)
    diameter = 2 * RADIUS * (1 + 2e-3 * (rng.random(count) - 0.5))
    v = rng.normal(size=(count, 3)) * 0.05
    w = rng.normal(size=(count, 3)) * 0.05 / RADIUS
    write_sphere_data(directory / "block.data", x, diameter, DENSITY, box, v, w)
    return box


VIRIAL = """
units si
atom_style sphere
atom_modify map array
boundary p p p
newton {newton}
comm_modify vel yes
read_data {data}
pair_style gran/hooke/stickslip
pair_coeff * * kn 1e5 gamman 0 kt 28571.4 gammat 0 mus 0.15 mud 0.1
neighbor 0.0002 bin
timestep 2e-7
run 300
compute virial all pressure NULL virial
compute contact all pair/local p1 p3 p4 p5 p7
compute ids all property/local patom1 patom2
thermo_style custom step c_virial[1] c_virial[2] c_virial[3] c_virial[4] c_virial[5] c_virial[6]
thermo_modify format float %.17g
dump atoms all custom 1 atoms.dump id x y z
dump_modify atoms format float %.17g sort id
dump contacts all local 1 contacts.dump c_ids[1] c_ids[2] c_contact[*]
dump_modify contacts format float %.17g
run 0
"""


def test_virial_newton_on_off_and_from_contacts(tmp_path):
    box = virial_scene(tmp_path)
    length = np.array([hi - lo for lo, hi in box])
    pressures = {}
    for newton, nprocs in [("on", 1), ("off", 1), ("off", 2)]:
        d = tmp_path / f"{newton}{nprocs}"
        out = run_lammps(VIRIAL.format(newton=newton, data=tmp_path / "block.data"), d,
                         nprocs=nprocs)
        table = re.findall(r"^\s*300((?:\s+\S+){6})\s*$", out, re.M)[-1]
        pressures[(newton, nprocs)] = np.array([float(t) for t in table.split()])
        if (newton, nprocs) == ("on", 1):
            atoms = read_dump(d / "atoms.dump")[-1][1]
            contacts = read_dump(d / "contacts.dump")[-1][1]
    p = pressures[("on", 1)]
    # The states at step 300 are bitwise the same for all three: no integration, and
    # each side of a pair computes the exact negative of the other's increments.  The
    # sums over contacts only change order: round-off of ~1500 terms, 1e-13 of |P|.
    for key, other in pressures.items():
        np.testing.assert_allclose(other, p, rtol=0, atol=1e-13 * np.abs(p).max(), err_msg=key)

    # the virial from the contacts: W_ab = sum_c (x_i - x_j)_a F_b(on i), LAMMPS order
    # xx yy zz xy xz yz, divided by the volume
    pos = dict(zip(atoms["id"].astype(int), np.stack([atoms["x"], atoms["y"], atoms["z"]], 1)))
    w = np.zeros(6)
    sliding = 0
    for k in range(len(contacts["c_ids[1]"])):
        a, b = int(contacts["c_ids[1]"][k]), int(contacts["c_ids[2]"][k])
        r = pos[a] - pos[b]
        r -= length * np.round(r / length)        # minimum image
        n = r / np.linalg.norm(r)
        force = contacts["c_contact[1]"][k] * n + np.array(
            [contacts[f"c_contact[{c}]"][k] for c in (2, 3, 4)])
        w += [r[0] * force[0], r[1] * force[1], r[2] * force[2],
              r[0] * force[1], r[0] * force[2], r[1] * force[2]]
        sliding += contacts["c_contact[5]"][k]
    assert 0 < sliding < len(contacts["c_ids[1]"])    # sticking and sliding contacts
    expected = w / np.prod(length)
    # the off-diagonal terms are carried by the tangential forces only (the normal part
    # of a lattice is symmetric): they must be there for the test to see f_t
    assert np.abs(expected[3:]).max() > 1e-6 * np.abs(expected[:3]).max()
    # same sums in another order and the dump's %.17g: 1e-12 of |P|
    np.testing.assert_allclose(p, expected, rtol=0, atol=1e-12 * np.abs(p).max())


def test_two_sphere_frictional_critical_time_step_is_exact(tmp_path):
    """One frictional contact alone: the tangential spring couples u_1, u_2, theta_1,
    theta_2 through s = u_1 - u_2 + a (theta_1 + theta_2), so omega^2 = kt (1/m + 1/m
    + a^2/I + a^2/I) = 7 kt/m for equal spheres (I = 0.4 m a^2); with kt = kn this
    exceeds the normal 2 kn/m, and the estimate must be this exact value."""
    script = two_sphere_script(2 * RADIUS * (1 - 1e-3), coeffs=f"kn {KN} kt {KN} mu 0.5") + "run 0\n"
    out = run_lammps(script, tmp_path)
    dtcrit, _, _, w2_contact = printed(ESTIMATE, out)
    assert w2_contact == pytest.approx(7 * KN / MASS, rel=5e-6)    # 6 printed digits
    assert dtcrit == pytest.approx(2 / math.sqrt(7 * KN / MASS), rel=5e-6)
