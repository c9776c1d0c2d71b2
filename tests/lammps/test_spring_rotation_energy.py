"""The tangential spring under rotation (eq. 2) and energy conservation of stuck contacts.

1. A stuck pair in prescribed rigid rotation (fix move rotate: v = omega x r,
   both angular velocities omega): eq. 2 turns the spring with the contact
   plane keeping its length.  With an overlap delta the two material contact
   points are a distance delta apart, so eq. 4 gives them the relative
   velocity v_t = (r - a_i - a_j) omega x n = -delta omega x n, which lies
   along the spring here; hence |xi| must grow by exactly delta omega dt per
   step.  A projection that does not keep the length (as in gran/hooke/history)
   would instead shrink it by cos(omega dt) each step.

2. Zero damping, stuck friction: total energy ke + erotate/sphere + pair pe
   (pair pe = 0.5 kn delta^2 + 0.5 kt |xi|^2) of a thermalised, compressed
   periodic FCC block is conserved up to the bounded velocity-Verlet error,
   which is O(dt^2): halving dt divides it by 4.  (The tangential force is a
   velocity-Verlet force only if the spring includes the increment of the step
   that ends at the evaluation: a spring one step late pumps energy into every
   stuck contact, exponentially at a rate ~ omega^2 dt.)
"""
import math

import numpy as np
import pytest

from lammps_run import DENSITY, KN, MASS, RADIUS
from helpers import fcc_block_script, read_dump


def test_rigid_rotation_keeps_spring_length(lmp, tmp_path):
    overlap = 1e-7       # m: f_n = kn delta = 0.01 N
    kt = 1e3             # N/m: |xi| stays below 2.4e-6 m, so kt |xi| < 2.4e-3 N < mus f_n = 5e-3 N
    dt = 1e-7            # s
    steps_per_turn = 1000
    omega = 2 * math.pi / (steps_per_turn * dt)    # rad/s: n turns 2 pi/1000 per step
    turns = 2
    c = RADIUS - overlap / 2    # centre distance from the rotation axis
    lmp.commands_string(f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 1 box
create_atoms 1 single {-c!r} 0 0
create_atoms 1 single {c!r} 0 0
set atom * diameter {2 * RADIUS} density {DENSITY}
pair_style gran/hooke/stickslip
pair_coeff * * kn {KN} gamman 0 kt {kt} gammat 0 mus 0.5 mud 0.5
neighbor {0.5 * RADIUS} bin
timestep {dt}
velocity all set 0 0 0
# pre-load the spring: sphere 2 spins about z, nothing is integrated, so xi grows
# along y by a * 10 rad/s * dt per step: 1e-6 m after 1000 steps
set atom 2 omega 0 0 10
run 1000
# rigid rotation about z through the centre of the pair
set atom 1 vx 0 vy {-omega * c!r} vz 0 omega 0 0 {omega!r}
set atom 2 vx 0 vy {omega * c!r} vz 0 omega 0 0 {omega!r}
fix spin all move rotate 0 0 0 0 0 1 {steps_per_turn * dt!r}
compute contact all pair/local p2 p3 p4 p5 p6 p7
dump contact all local 1 {tmp_path}/contact.dump c_contact[*]
dump_modify contact format float %.17g
dump atoms all custom 1 {tmp_path}/atoms.dump id x y z
dump_modify atoms format float %.17g sort id
run {turns * steps_per_turn}
""")
    contact = read_dump(tmp_path / "contact.dump")
    atoms = read_dump(tmp_path / "atoms.dump")
    assert len(contact) == turns * steps_per_turn + 1
    delta = np.array([d["c_contact[1]"][0] for _, d in contact])
    ft = np.array([[d[f"c_contact[{k}]"][0] for k in (2, 3, 4)] for _, d in contact])
    size = np.array([d["c_contact[5]"][0] for _, d in contact])
    sliding = np.array([d["c_contact[6]"][0] for _, d in contact])
    x = np.array([np.stack([d["x"], d["y"], d["z"]], axis=1) for _, d in atoms])
    n = (x[:, 1] - x[:, 0]) / np.linalg.norm(x[:, 1] - x[:, 0], axis=1)[:, None]

    assert not sliding.any()    # the contact stays stuck (limits above)
    # the pair really turned twice: n has come back to x after passing -x
    assert np.min(n[:, 0]) < -0.999999 and n[-1, 0] > 0.999999
    # the overlap is constant under the rigid motion (round-off of 2a - r: 4e-19 m)
    np.testing.assert_allclose(delta, overlap, rtol=1e-10)
    # f_t stays in the tangential plane: f_t . n vanishes to round-off of |f_t|
    np.testing.assert_allclose(np.einsum("ij,ij->i", ft, n), 0.0, atol=1e-12 * size.max())

    # |f_t| = kt |xi| (gammat = 0, static) grows by kt delta omega dt per step exactly
    k = np.arange(len(size))
    growth = kt * overlap * omega * dt    # N per step, 6.3e-7 N
    expected = size[0] + growth * k
    # round-off: 2000 increments of 6e-10 m onto 1e-6 m, ~1e3 ulp of 2e-6 m, plus the
    # rotation's sqrt(len^2/proj^2) per step, a few ulp each: 1e-11 relative is ample
    np.testing.assert_allclose(size, expected, rtol=1e-11)
    assert size[-1] > 2 * size[0]    # the increments are not negligible
    # The same recursion with a projection that does not keep the length (|xi| *=
    # cos(omega dt) each step) ends 3e-2 lower: the test tells the two apart by 1e9.
    shrunk = size[0]
    for _ in range(len(size) - 1):
        shrunk = shrunk * math.cos(omega * dt) + growth
    assert abs(shrunk - expected[-1]) > 1e-3 * expected[-1]


def fcc_energy_run(dt, duration, tmp_path):
    """A compressed 2x2x2 FCC block (32 spheres, square x-y layers, layer
    spacing d(1-eps)/sqrt(2), periodic) with random velocities and spins,
    no damping, stuck friction.  Returns the energy error max |E - E0|/K0
    over the run and over its first and last quarters, K0, the number of
    sliding contacts seen, and the largest angular frequency of the block's
    linearised contact dynamics (dynamical matrix, computed here)."""
    eps = 1e-3          # contact distance d (1 - eps): overlap 2e-6 m, f_n = 0.2 N
    speed = 0.01        # m/s rms: amplitudes ~ speed/omega ~ 3e-8 m << overlap
    kt = KN * 2 / 7     # N/m
    # the error oscillates at the contact frequencies (periods of ~30-60 steps at
    # dt = 4e-7 s): sample it every 10 steps (20 at dt/2) to catch its maxima
    samples = 1000
    script = fcc_block_script(f"kn {KN} gamman 0 kt {kt!r} gammat 0 mus 0.5 mud 0.5", eps=eps) + f"""
velocity all create 1 4928459 dist gaussian mom yes rot no loop geom
fix integrate all nve/sphere
timestep {dt}
compute ke all ke
compute erot all erotate/sphere
compute pe all pe
compute contact all pair/local p1 p7
variable energy equal c_ke+c_erot+c_pe
thermo_style custom step c_ke c_erot c_pe
"""
    import lammps
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    from lammps_run import PLUGIN

    lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
    try:
        lmp.command(f"plugin load {PLUGIN}")
        lmp.commands_string(script)
        x = lmp.numpy.extract_atom("x").copy()
        box = lmp.extract_box()
        v = lmp.numpy.extract_atom("v")
        v *= speed / np.sqrt((v**2).sum(axis=1).mean())
        # spins with surface speeds ~ speed: the contacts roll, twist and shear,
        # so the tangential springs are loaded in all directions
        w = lmp.numpy.extract_atom("omega")
        w[:] = np.random.default_rng(7).normal(size=w.shape) * speed / RADIUS
        lmp.command("run 0")
        e0 = lmp.extract_variable("energy")
        k0 = lmp.extract_compute("ke", 0, 0) + lmp.extract_compute("erot", 0, 0)
        steps = int(round(duration / dt))
        errors, slid = [], 0.0
        for _ in range(samples):
            lmp.command(f"run {steps // samples} pre no post no")
            errors.append(abs(lmp.extract_variable("energy") - e0) / k0)
            # p7 of every contact (2021: no compute reduce of local data, and the
            # numpy wrapper reads local data only as arrays, hence p1 p7)
            slid += float(np.sum(lmp.numpy.extract_compute("contact", LMP_STYLE_LOCAL,
                                                           LMP_TYPE_ARRAY)[:, 1]))
    finally:
        lmp.close()
    length = np.array(box[1]) - np.array(box[0])
    errors = np.array(errors)
    q = samples // 4
    return (errors.max(), errors[:q].max(), errors[-q:].max(), k0, slid,
            max_contact_frequency(x, length, kt))


def max_contact_frequency(x, length, kt):
    """sqrt of the largest eigenvalue of M^-1/2 K M^-1/2 for the stuck contacts
    of positions x (periodic box lengths `length`): each contact adds the energy
    0.5 kn (n.u)^2 + 0.5 kt |u - n(n.u)|^2 of the relative displacement of its
    contact points u = dx_i - dx_j + a n x (dtheta_i + dtheta_j) (eqs. 1-6
    linearised; the prestress term f_n/r = 100 N/m << kn is left out)."""
    count = len(x)
    stiffness = np.zeros((6 * count, 6 * count))
    for i in range(count):
        d = x[i] - x[i + 1:]
        d -= length * np.round(d / length)
        r = np.linalg.norm(d, axis=1)
        for k in np.nonzero(r < 2 * RADIUS)[0]:
            j = i + 1 + k
            n = d[k] / r[k]
            cross = RADIUS * np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
            b = np.zeros((3, 6 * count))
            b[:, 6 * i:6 * i + 3], b[:, 6 * j:6 * j + 3] = np.eye(3), -np.eye(3)
            b[:, 6 * i + 3:6 * i + 6] = b[:, 6 * j + 3:6 * j + 6] = cross
            nn = np.outer(n, n)
            stiffness += b.T @ (KN * nn + kt * (np.eye(3) - nn)) @ b
    inertia = 0.4 * MASS * RADIUS**2
    scale = np.tile(1 / np.sqrt([MASS] * 3 + [inertia] * 3), count)
    return math.sqrt(np.linalg.eigvalsh(stiffness * scale[:, None] * scale[None, :]).max())


def test_energy_conserved_to_verlet_order(tmp_path):
    duration = 4e-3    # s: ~700 periods of the fastest contact mode (2 pi/3.7e5 s)
    dt = 4e-7          # s: omega_max dt = 0.15
    err, first, last, k0, slid, omega_max = fcc_energy_run(dt, duration, tmp_path)
    err2, first2, last2, _, slid2, _ = fcc_energy_run(dt / 2, duration, tmp_path)
    assert slid == 0 and slid2 == 0    # every contact stayed stuck: a purely elastic test
    # the block's spectrum: frictionless FCC has omega_max^2 = 8 kn/m, the tangential
    # springs (kt = 2/7 kn) with rotations raise it to 80/7 kn/m
    assert omega_max**2 == pytest.approx(80 / 7 * KN / MASS, rel=1e-9)
    # Velocity Verlet on a harmonic mode conserves 0.5 v^2 + 0.5 w^2 x^2 (1 - (w dt)^2/4),
    # so E - E0 stays within (w dt)^2/4 of the mode's energy and does not drift.
    # Starting from the lattice (all energy kinetic, K0) the error is at most
    # (omega_max dt)^2/4 K0 = 5.5e-3 K0 at dt = 4e-7 s (measured about half of it).
    bound = (omega_max * dt) ** 2 / 4
    assert err <= bound, f"energy error {err:.3g} K0 above the Verlet bound {bound:.3g} K0"
    assert err > 0.1 * bound    # not trivially small: the springs do work
    # O(dt^2): halving dt divides the error by 4; the next order, (omega_max dt)^2/12
    # ~ 2e-3, and the sampling every 10 (20) steps leave it within 4 +- 0.3
    assert 3.7 < err / err2 < 4.3
    # no secular drift: the last quarter's error stays within the first quarter's
    # (up to the scatter of a sampled oscillation, 20%)
    assert last <= 1.2 * first and last2 <= 1.2 * first2
