"""Stick-slip hysteresis of one contact under constant normal load (paper section 2.1, eqs. 5-8).

Sphere 1 (at the origin) is held: it is in no integration fix, so it keeps
v = omega = 0.  Sphere 2 sits on top of it (n = z exactly), is pressed down by
a constant force F (fix addforce), may move only along z (fix setforce 0 0
NULL) and is not rotated by the integrator (fix nve, translation only), so its
angular velocity is whatever we set.  The tangential displacement of the
contact is driven through that angular velocity: omega_2 = (0, +-V/a, 0) gives
the surface velocity v_t = a n x omega_2 = -+V x (eqs. 3, 4) without moving
either centre, so the overlap and f_n = F stay constant while the drive
u(t) = a phi_2(t) follows a triangle wave.

We record every step the contact force on sphere 1 (its dumped force, the
force of this step's evaluation) and the stick/slip state the step chose
(compute pair/local p7, the state stored by this step), and check
- the whole path against an independent Python stepping of eqs. 2-8
  (tests/lammps/helpers.py: ReferenceContact) fed with the same v_t and f_n;
- the physics without the reference: stick until |f_t| reaches mus f_n, slide
  at exactly mud f_n while the drive continues, re-stick as soon as the drive
  turns back, a static contact never above mus f_n, a sliding one never above
  mud f_n; the torque on sphere 1 is a f_t (lever arm a, eq. 4).
"""
import math

import numpy as np
import pytest

from lammps_run import DENSITY, KN, RADIUS
from helpers import ReferenceContact, read_dump

LOAD = 0.1             # N, normal load F: overlap F/kn = 1e-6 m = 1e-3 a
KT = 2e4               # N/m, tangential stiffness: the stick travel mus F/kt = 2.5 um
MUS, MUD = 0.5, 0.3    # the brief's friction coefficients
GAMMAN = 0.05          # kg/s; nothing excites the normal mode here (f_t is along x, n = z)
DT = 1e-7              # s, 0.003 of the normal period 2 pi sqrt(m/kn) = 5.8e-5 s
# Drive speed: the per-step spring force increment kt V dt = 1.74e-4 N does not
# divide mus F or mud F (287.4 and 172.4 increments), so no step lands on a
# Coulomb limit where round-off would decide (checked by ReferenceContact.margin).
SPEED = 0.087          # m/s
# Triangle wave of u = a phi_2: +V for 1000 steps (u = 8.7 um, 3.5 stick
# travels), -V for 2000, +V for 2000: two full slides in each direction.
SEGMENTS = [(+1, 1000), (-1, 2000), (+1, 2000)]


def drive(lmp, gammat, workdir):
    """Run the triangle drive; returns per-step arrays (step, f on sphere 1,
    torque on sphere 1, stored sliding state, single() fn)."""
    gap = 2 * RADIUS - LOAD / KN    # z of sphere 2 at the equilibrium overlap F/kn
    lmp.commands_string(f"""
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
pair_style gran/hooke/stickslip
pair_coeff * * kn {KN} gamman {GAMMAN} kt {KT} gammat {gammat} mus {MUS} mud {MUD}
neighbor {0.5 * RADIUS} bin
fix load top addforce 0 0 {-LOAD}
fix slide top setforce 0 0 NULL
fix integrate top nve
timestep {DT}
compute contact all pair/local p1 p7
dump atoms all custom 1 {workdir}/atoms.dump id fx fy fz tqx tqy tqz
dump_modify atoms format float %.17g sort id
dump contact all local 1 {workdir}/contact.dump c_contact[1] c_contact[2]
dump_modify contact format float %.17g
""")
    for sign, steps in SEGMENTS:
        lmp.command(f"set atom 2 omega 0 {sign * SPEED / RADIUS!r} 0")
        lmp.command(f"run {steps}")
    lmp.command("undump atoms")
    lmp.command("undump contact")
    atoms = read_dump(workdir / "atoms.dump")
    contact = read_dump(workdir / "contact.dump")
    step = np.array([s for s, _ in atoms])
    assert [s for s, _ in contact] == list(step)
    f1 = np.array([[d["fx"][0], d["fy"][0], d["fz"][0]] for _, d in atoms])
    t1 = np.array([[d["tqx"][0], d["tqy"][0], d["tqz"][0]] for _, d in atoms])
    sliding = np.array([d["c_contact[2]"][0] for _, d in contact]) != 0.0
    fn_single = np.array([d["c_contact[1]"][0] for _, d in contact])
    return step, f1, t1, sliding, fn_single


def surface_velocity(step):
    """v_t of sphere 1 relative to sphere 2 at the evaluation of `step`
    (n = -z from 2 to 1): a n x omega_2 = +V x for omega_2 = +V/a y.  Step k
    of a run uses the omega set before that run; step 0 is the setup of run 1."""
    sign, start = SEGMENTS[0][0], 0
    for s, length in SEGMENTS:
        if start < step <= start + length:
            sign = s
        start += length
    return np.array([sign * SPEED, 0.0, 0.0])


@pytest.mark.parametrize("gammat", [0.0, 0.05])
def test_stick_slip_hysteresis(lmp, tmp_path, gammat):
    step, f1, t1, sliding, fn_single = drive(lmp, gammat, tmp_path)
    assert len(step) == 1 + sum(n for _, n in SEGMENTS)
    fn = -f1[:, 2]        # force on sphere 1 is f_n n + f_t with n = -z
    ft = f1[:, 0]         # f_t is along x only: v_t and the spring are along x
    assert np.all(f1[:, 1] == 0.0)
    # f_n = F: the overlap does not move (nothing acts along z but F and f_n);
    # the overlap 2a - r carries the round-off of r (4e-19 m of 1e-6 m, 4e-13),
    # and the residual force only shifts the sphere by residual/kn of the same size
    np.testing.assert_allclose(fn, LOAD, rtol=1e-11)
    # single() returns the normal force of compute() for this static contact;
    # single sees the end-of-step velocity, compute the half-step one, both 0 in z
    # to round-off, and gamman * (that) < 1e-12 F
    np.testing.assert_allclose(fn_single, fn, rtol=1e-12)

    # the torque on sphere 1 is -a n x f_t = a f_t y (lever arm a, eq. 4)
    np.testing.assert_allclose(t1[:, 1], RADIUS * ft, rtol=1e-14, atol=1e-20)
    assert np.all(t1[:, [0, 2]] == 0.0)

    # --- the independent reference, stepped over the same v_t and f_n ---
    ref = ReferenceContact(kt=KT, gammat=gammat, mus=MUS, mud=MUD, dt=DT)
    n = np.array([0.0, 0.0, -1.0])
    ref_ft, ref_sliding = [], []
    for k, s in enumerate(step):
        # the setup force of run 1 (step 0) does not advance the spring; the setups
        # of runs 2 and 3 recompute steps 1000 and 3000 without updating either and
        # are not dumped again, so only the dumped evaluations are stepped here
        force, slid = ref.step(n, surface_velocity(s), fn[k], update=(s > 0))
        ref_ft.append(force[0])
        ref_sliding.append(slid)
    ref_ft = np.array(ref_ft)
    # No evaluation came within 1e-9 of a Coulomb limit, so the two codes take the
    # same branch every step despite different round-off.
    assert ref.margin > 1e-9
    np.testing.assert_array_equal(sliding, ref_sliding)
    # The spring sums up to 1000 increments of V dt = 8.7e-9 m: round-off ~1e3 ulp
    # of 1e-5 m, i.e. 1e-18 m, times kt = 2e-14 N; 1e-12 N is 2e-11 of mus F.
    np.testing.assert_allclose(ft, ref_ft, rtol=0, atol=1e-12)

    # --- the physics, without the reference ---
    fs, fd = MUS * LOAD, MUD * LOAD
    tiny = 1e-12 * fs    # round-off of a few flops on forces of 0.05 N
    assert np.all(np.abs(ft[~sliding]) <= fs + tiny), "static contact above mus f_n"
    np.testing.assert_allclose(np.abs(ft[sliding]), fd, rtol=1e-12)    # slides at mud f_n

    # Loading from rest: static, |f_t| = kt k V dt + gammat V at step k (the spring
    # is zero at the setup, step 0, and each step adds its own V dt before eq. 5),
    # so the first slip is at the first k where this exceeds mus F.
    k_slip = math.floor((fs - gammat * SPEED) / (KT * SPEED * DT)) + 1
    first = int(np.argmax(sliding))
    assert step[first] == k_slip
    ramp = np.arange(0, k_slip)
    np.testing.assert_allclose(-ft[ramp], KT * ramp * SPEED * DT + gammat * SPEED,
                               rtol=1e-9)    # 1e-9: round-off of the summed spring (above)

    # Each half-wave: the contact slides without interruption (no stick-slip
    # sawtooth between mud and mus) from its first slip until the drive turns,
    # and re-sticks at the first step after the turn.
    ends = np.cumsum([n for _, n in SEGMENTS])    # last step of each segment
    starts = np.concatenate([[1], ends[:-1] + 1])
    for (sign, _), a, b in zip(SEGMENTS, starts, ends):
        seg = slice(a, b + 1)
        slid = sliding[seg]
        assert slid.any(), "the drive of 3.5 stick travels must reach sliding"
        k0 = int(np.argmax(slid))
        assert slid[k0:].all(), f"steps {a}-{b}: sliding interrupted while driven"
        assert not slid[:k0].any()
        # friction opposes the drive: force on sphere 1 along -sign x while sliding
        np.testing.assert_allclose(ft[seg][k0:], -sign * fd, rtol=1e-12)
        if a > 1:
            # after the turn the static force starts at the sliding value and
            # ramps by kt V dt per step, the damping term flips by 2 gammat V
            assert not sliding[a]
            assert abs(ft[a]) < fd
            # (1e-8: round-off ~1e-14 N of two forces against a difference of 1.7e-4 N)
            np.testing.assert_allclose(np.diff(ft[a:a + k0]), -sign * KT * SPEED * DT,
                                       rtol=1e-8)
            # it then crosses zero and reaches the opposite static limit before sliding
            assert np.max(-sign * ft[seg][:k0]) > fs - KT * SPEED * DT


@pytest.mark.parametrize("gammat", [0.0, 0.05])
def test_differs_from_the_papers_order_by_the_documented_terms_only(lmp, tmp_path, gammat):
    """Against a reference written from the paper's order of eqs. 5-8 (helpers.
    PaperOrderContact): in a sticking contact our force leads by exactly the
    step's increment, -kt v_t dt (first order: it halves with dt); in steady
    sliding ours stays at mud f_n, while the literal order re-sticks at the
    tie |f_o| = mud f_n and climbs back towards mus f_n (a stick-slip sawtooth
    that is an artefact of the order, not of the law)."""
    from helpers import PaperOrderContact
    step, f1, _, sliding, _ = drive(lmp, gammat, tmp_path)
    fn, ft = -f1[:, 2], f1[:, 0]
    paper = PaperOrderContact(kt=KT, gammat=gammat, mus=MUS, mud=MUD, dt=DT)
    n = np.array([0.0, 0.0, -1.0])
    out = [paper.step(n, surface_velocity(s), fn[k], update=(s > 0)) for k, s in enumerate(step)]
    p_ft = np.array([f[0] for f, _ in out])
    p_sliding = np.array([sl for _, sl in out])

    # the loading from rest: both static until ours slides; the difference is the
    # increment, kt V dt = 1.74e-4 N, to the round-off of the summed spring (1e-12 N)
    first = int(np.argmax(sliding))
    assert not p_sliding[:first].any()
    lead = ft[1:first] - p_ft[1:first]
    np.testing.assert_allclose(lead, -KT * SPEED * DT, rtol=0, atol=1e-12)
    assert ft[0] == p_ft[0]    # the setup (step 0) adds no increment in either
    # the literal order reaches mus f_n one increment later
    assert int(np.argmax(p_sliding)) == first + 1

    # steady sliding in the first segment (up to step 1000): ours never re-sticks;
    # the literal order does, at the tie, and its force never leaves [mud, mus] f_n
    fs, fd = MUS * LOAD, MUD * LOAD
    seg = slice(first + 1, SEGMENTS[0][1] + 1)
    assert sliding[seg].all()
    restick = ~p_sliding[seg]
    assert restick.any()
    mag = np.abs(p_ft[seg])
    assert np.all(mag >= fd * (1 - 1e-12)) and np.all(mag <= fs * (1 + 1e-12))
