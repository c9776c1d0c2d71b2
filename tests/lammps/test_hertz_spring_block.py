"""Stick-slip of one Hertz-Mindlin contact under a constant normal load
(pair_style gran/hertz/stickslip): slip starts when |f_t| reaches mus f_n,
and the contact slides at mud f_n.

The scene of tests/lammps/test_tangential_loading.py (the linear law's):
sphere 1 at the origin is held (in no integration fix); sphere 2 sits on top
(n = z exactly), pressed down by a constant force F (fix addforce), moves only
along z (fix setforce 0 0 NULL) and is not rotated by the integrator (fix nve),
so its angular velocity omega_2 = (0, +-V/a, 0) is a constant-velocity drive of
the contact: v_t = a n x omega_2 = +-V x (eqs. 3, 4), the centres do not move.

Sphere 2 starts at the static Hertz overlap of the load, F = kn sqrt(R) delta0^(3/2),
R = a/2, so the overlap and f_n = F stay constant, and with them the contact
radius a_c = sqrt(R delta0), the Mindlin stiffness kt a_c and Tsuji's damping
prefactor eta = alpha sqrt(m_ij kn a_c) (alpha from the setup report).  The
tangential law is then eqs. 2-8 with the constant stiffness kt a_c and damping
xgammat eta: the path is checked against the independent Python stepping of
those equations (tests/lammps/helpers.py: ReferenceContact) and against the
physics alone, with bounds from the drive's increment per step kt a_c V dt:
- static: |f_t| <= mus f_n; the first slip comes at the step where the test
  force kt a_c k V dt + xgammat eta V first exceeds mus f_n, so the last static
  force lies within one increment below mus f_n;
- sliding: |f_t| = mud f_n exactly, while driven; re-stick at once on reversal.
single() (compute pair/local) of the same contact, whose spring is known
exactly (k V dt from rest; eq. 7's (mud f_n - xgammat eta V)/(kt a_c) when
sliding: the spring that gives mud f_n with the dashpot along): f_t (p3-p6), state (p7) and the energy (2/5) kn a_c delta0^2 +
(1/2) kt a_c |xi|^2.
"""
import math

import numpy as np
import pytest

from helpers import ReferenceContact, read_dump, reported_tsuji_alpha
from lammps_run import DENSITY, MASS, RADIUS

KN = 2e8               # N/m^2 (as tests/lammps/test_hertz_stickslip.py)
KT = 1e8               # N/m^2
E = 0.5                # Tsuji restitution: eta > 0 for the xgammat term
LOAD = 0.1             # N
R_EFF = RADIUS / 2
DELTA0 = (LOAD / (KN * math.sqrt(R_EFF))) ** (2 / 3)    # 7.9e-6 m = 0.008 a
A_C = math.sqrt(R_EFF * DELTA0)                          # contact radius 6.3e-5 m
KTA = KT * A_C                                           # 6.3e3 N/m
MUS, MUD = 0.5, 0.3
DT = 1e-7              # s: 1.1e-3 of the normal period 2 pi sqrt(m_ij/((3/2) kn a_c)) = 9.4e-5 s
# Drive speed: the per-step increment KTA V dt = 1.57e-4 N does not divide
# mus F or mud F (317.5 and 190.5 increments; the margin to a limit is checked
# through ReferenceContact.margin), so no step lands on a limit where round-off
# would decide.
SPEED = 0.25           # m/s
# +V for 1200 steps (u = 30 um, 3.8 stick travels mus F/(kt a_c)), -V for 2400, +V for 2400
SEGMENTS = [(+1, 1200), (-1, 2400), (+1, 2400)]


def drive(lmp, xgammat, workdir):
    gap = 2 * RADIUS - DELTA0
    lmp.commands_string(f"""
log {workdir}/log.lammps
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single 0 0 {gap!r}
set atom * diameter {2 * RADIUS} density {DENSITY}
group top id 2
pair_style gran/hertz/stickslip
pair_coeff * * kn {KN!r} e {E!r} kt {KT!r} xgammat {xgammat!r} mus {MUS} mud {MUD}
neighbor {0.5 * RADIUS} bin
fix load top addforce 0 0 {-LOAD}
fix slide top setforce 0 0 NULL
fix integrate top nve
timestep {DT}
compute contact all pair/local p1 p2 p3 p4 p5 p6 p7 eng cutoff radius
compute ids all property/local patom1 patom2 cutoff radius
dump atoms all custom 1 {workdir}/atoms.dump id fx fy fz
dump_modify atoms format float %.17g sort id
dump contact all local 1 {workdir}/contact.dump c_ids[1] {' '.join(f'c_contact[{k}]' for k in range(1, 9))}
dump_modify contact format float %.17g
""")
    for sign, steps in SEGMENTS:
        lmp.command(f"set atom 2 omega 0 {sign * SPEED / RADIUS!r} 0")
        lmp.command(f"run {steps}")
    lmp.command("undump atoms")
    lmp.command("undump contact")
    lmp.command("log none")
    alpha = reported_tsuji_alpha((workdir / "log.lammps").read_text())
    atoms = read_dump(workdir / "atoms.dump")
    contact = read_dump(workdir / "contact.dump")
    step = np.array([s for s, _ in atoms])
    assert [s for s, _ in contact] == list(step)
    f1 = np.array([[d["fx"][0], d["fy"][0], d["fz"][0]] for _, d in atoms])
    names = ["fn", "overlap", "ftx", "fty", "ftz", "ftnorm", "state", "eng"]
    single = {name: np.array([d[f"c_contact[{k + 1}]"][0] for _, d in contact]) for k, name in enumerate(names)}
    # f_t on atom i of the pair: on sphere 1 if i is atom 1
    single["on_1"] = np.array([d["c_ids[1]"][0] for _, d in contact]) == 1
    return step, f1, alpha, single


def surface_velocity(step):
    """v_t of sphere 1 relative to sphere 2 at the evaluation of `step` (as the
    linear law's test): +-V x; step 0 is the setup of run 1."""
    sign, start = SEGMENTS[0][0], 0
    for s, length in SEGMENTS:
        if start < step <= start + length:
            sign = s
        start += length
    return np.array([sign * SPEED, 0.0, 0.0])


@pytest.mark.parametrize("xgammat", [0.0, 0.05])
def test_hertz_stick_slip(lmp, tmp_path, xgammat):
    step, f1, alpha, single = drive(lmp, xgammat, tmp_path)
    assert len(step) == 1 + sum(n for _, n in SEGMENTS)
    fn, ft = -f1[:, 2], f1[:, 0]
    assert np.all(f1[:, 1] == 0.0)
    # f_n = F: the overlap stays at delta0; its round-off (ulp of 2a over delta0,
    # 5e-14) enters f_n 3/2 times
    np.testing.assert_allclose(fn, LOAD, rtol=1e-11)
    mij = MASS / 2
    eta = alpha * math.sqrt(mij * KN * A_C)
    gammat = xgammat * eta
    sliding = single["state"] != 0.0    # the state this step stored (compute pair/local p7)

    # --- the independent stepping of eqs. 2-8 with kt a_c and xgammat eta ---
    ref = ReferenceContact(kt=KTA, gammat=gammat, mus=MUS, mud=MUD, dt=DT)
    n = np.array([0.0, 0.0, -1.0])
    out = [ref.step(n, surface_velocity(s), fn[k], update=(s > 0)) for k, s in enumerate(step)]
    assert ref.margin > 1e-9    # no evaluation within round-off of a limit
    np.testing.assert_array_equal(sliding, [sl for _, sl in out])
    # a spring of up to 318 increments of V dt = 2.5e-8 m: round-off ~1e-18 m
    # times KTA = 6e-15 N; kt a_c itself carries delta0's 5e-14 relative
    # (2.5e-15 N at mus F); 1e-12 N is 2e-11 of mus F
    np.testing.assert_allclose(ft, [f[0] for f, _ in out], rtol=0, atol=1e-12)

    # --- the physics alone ---
    fs, fd = MUS * LOAD, MUD * LOAD
    inc = KTA * SPEED * DT    # the drive's increment per step
    tiny = 1e-12 * fs
    assert np.all(np.abs(ft[~sliding]) <= fs + tiny), "static contact above mus f_n"
    np.testing.assert_allclose(np.abs(ft[sliding]), fd, rtol=1e-12)    # slides at mud f_n
    # from rest: |f_t| = kt a_c k V dt + gammat V at step k; the first slip is the
    # first k at which that exceeds mus F
    k_slip = math.floor((fs - gammat * SPEED) / inc) + 1
    first = int(np.argmax(sliding))
    assert step[first] == k_slip
    ramp = np.arange(0, k_slip)
    np.testing.assert_allclose(-ft[ramp], inc * ramp + gammat * SPEED, rtol=1e-9)
    # slip starts at mus f_n: the last static force is within one increment below it
    assert fs - inc < -ft[first - 1] <= fs
    ends = np.cumsum([n for _, n in SEGMENTS])
    starts = np.concatenate([[1], ends[:-1] + 1])
    for (sign, _), a, b in zip(SEGMENTS, starts, ends):
        slid = sliding[a:b + 1]
        k0 = int(np.argmax(slid))
        assert slid.any() and slid[k0:].all() and not slid[:k0].any(), f"steps {a}-{b}"
        np.testing.assert_allclose(ft[a + k0:b + 1], -sign * fd, rtol=1e-12)
        # each slip starts within one increment of the static limit (reached from
        # the opposite side after a reversal)
        assert fs - inc < -sign * ft[a + k0 - 1] <= fs + tiny
        if a > 1:
            assert not sliding[a], "no re-stick on reversal"

    # --- single() of the same contact, its spring known ---
    side = np.where(single["on_1"], 1.0, -1.0)    # f_t on atom i: sphere 1 or sphere 2
    np.testing.assert_allclose(single["fn"], LOAD, rtol=1e-11)
    np.testing.assert_allclose(single["overlap"], DELTA0, rtol=1e-12)    # 2a - z: ulp(2a)/delta0 = 5e-14
    assert np.all(single["fty"] == 0.0) and np.all(single["ftz"] == 0.0)
    np.testing.assert_allclose(single["ftnorm"], np.abs(single["ftx"]), rtol=0, atol=0)
    # loading from rest: the stored spring is k V dt along x (v_t = +V x), and
    # single() (no increment, dt = 0) gives -(kt a_c xi + gammat V) on sphere 1
    xi = ramp * SPEED * DT
    np.testing.assert_allclose(side[ramp] * single["ftx"][ramp], -(KTA * xi + gammat * SPEED), rtol=1e-9)
    normal_energy = 0.4 * KN * A_C * DELTA0**2
    # energy: delta0 carries 5e-14 (x 2.5 in the normal energy), the spring 1e-9 as above
    np.testing.assert_allclose(single["eng"][ramp], normal_energy + 0.5 * KTA * xi**2, rtol=1e-9)
    # sliding: the stored spring is eq. 7's, xi = -(mud f_n t + gammat v_t)/(kt a_c)
    # with t = -v_t/V: |xi| = (mud f_n - gammat V)/(kt a_c); single() slides at mud f_n
    xi_slide = (fd - gammat * SPEED) / KTA
    np.testing.assert_allclose(single["eng"][sliding], normal_energy + 0.5 * KTA * xi_slide**2, rtol=1e-9)
    np.testing.assert_allclose(single["ftnorm"][sliding], fd, rtol=1e-12)
    print(f"alpha {alpha:.6g}, first slip at step {k_slip}, increment {inc:.3g} N, "
          f"{int(sliding.sum())} sliding steps of {len(step)}")
