"""Head-on collision of two spheres (in.smoke, LIGGGHTS; in.smoke.lammps, the
same scene with the LAMMPS plugin): contact duration and restitution.

The paper's scene (a = 1 mm, rho = 2000 kg/m^3, k = 1e5 N/m, gamma0 = 0.1
kg/s absolute), spheres approaching at 2 x 0.05 m/s, dt = 1e-7 s (tc/dt =
204).  Checked, from positions and velocities printed every step (%.17g):
- every run (LIGGGHTS 'tangential stickslip' on 1 and 2 ranks, LIGGGHTS'
  own 'history' and 'no_history', elastic, and the LAMMPS plugin) gives the
  linear spring-dashpot's duration tc = pi/omega and restitution
  r = exp(-eta0 tc) (omega = sqrt(k/m_ij - eta0^2), eta0 = gamma0/(2 m_ij))
  within the error the time step makes (derived below, and checked against
  a model of the integrator over every phase of the contact's edges);
- the runs have the same contact steps and trajectory to round-off scale:
  LIGGGHTS on 2 ranks, LIGGGHTS' own models (head-on: no tangential force)
  and the LAMMPS plugin against LIGGGHTS 'tangential stickslip' on 1 rank.
"""
import math
import re

import numpy as np
import pytest

from liggghts_helpers import (HERE, Dashpot, Scene, lammps_and_plugin, liggghts_executable,
                              measure_contact, roundoff_vrel, run_engine, thermo)

SCENE = Scene.from_deck(HERE / "in.smoke")
DECKS = {"liggghts": HERE / "in.smoke", "lammps": HERE / "in.smoke.lammps"}

# name: (engine, ranks, deck variables); the 'every 1' of all runs is added below
RUNS = {
    "liggghts-stickslip-np1": ("liggghts", 1, {}),
    "liggghts-stickslip-np2": ("liggghts", 2, {}),
    "liggghts-history-np1": ("liggghts", 1, {"tangential": "history"}),
    "liggghts-no_history-np1": ("liggghts", 1, {"tangential": "no_history"}),
    "liggghts-elastic-np1": ("liggghts", 1, {"gamman": 0}),
    "liggghts-elastic-np2": ("liggghts", 2, {"gamman": 0}),
    "lammps-np1": ("lammps", 1, {}),
    "lammps-elastic-np1": ("lammps", 1, {"gamman": 0}),
}
# what each run must equal to round-off: the LIGGGHTS sub-model on one rank
# with the same damping
REFERENCE = {name: "liggghts-elastic-np1" if "elastic" in name else "liggghts-stickslip-np1"
             for name in RUNS}


def gamma0(name):
    return float(RUNS[name][2].get("gamman", SCENE.gamman))


@pytest.fixture(scope="module")
def collision(tmp_path_factory):
    """collision(name) -> (Run, thermo table, Contact); each run once per module
    (skipped or failed, as conftest.py says, without the executables)."""
    done = {}
    workdir = tmp_path_factory.mktemp("collision")

    def get(name):
        if name not in done:
            engine, nprocs, variables = RUNS[name]
            variables = dict(variables, every=1)
            if engine == "liggghts":
                program = liggghts_executable()
            else:
                program, variables["plugin"] = lammps_and_plugin()
            run = run_engine(program, DECKS[engine], name, cwd=workdir, nprocs=nprocs,
                             variables=variables)
            table = thermo(run.output)
            done[name] = (run, table, measure_contact(table, SCENE))
        return done[name]

    return get


def test_decks_describe_the_same_scene():
    """in.smoke.lammps is in.smoke's scene: same geometry, motion, time step,
    neighbour settings and decomposition, and its pair_coeff (kn gamman kt
    gammat mus mud) are in.smoke's properties."""
    lig, lmp = (DECKS[e].read_text() for e in ("liggghts", "lammps"))

    def lines(text):
        keep = ("units", "boundary", "newton", "processors", "region", "neighbor", "neigh_modify",
                "create_atoms", "set", "group", "velocity", "timestep", "run", "thermo")
        return [" ".join(l.split()) for l in text.splitlines()
                if l.split()[:1] and l.split()[0] in keep]

    assert lines(lig) == lines(lmp)
    for var in ("gamman", "x0", "every"):
        pattern = rf"^variable\s+{var}\s+index\s+(\S+)"
        assert re.search(pattern, lig, re.M).group(1) == re.search(pattern, lmp, re.M).group(1)

    def prop(name):
        value = re.search(rf"property/global {name} peratomtypepair 1 (\S+)", lig).group(1)
        return SCENE.gamman if value == "${gamman}" else float(value)

    coeff = re.search(r"^pair_coeff\s+\* \*\s+(.*)$", lmp, re.M).group(1).split()
    coeff = [SCENE.gamman if c == "${gamman}" else float(c) for c in coeff]
    assert coeff == [prop("kn"), prop("gamman_abs"), prop("kt"), prop("gammat_abs"),
                     prop("coefficientFriction"), prop("coefficientFrictionDynamic")]
    assert re.search(r"^pair_style\s+gran model hooke/stiffness tangential \$\{tangential\} "
                     r"absolute_damping on\s*$", lig, re.M)


def bounds(gamma, dt=SCENE.dt):
    """The linear spring-dashpot and what velocity Verlet with the time step dt
    makes of it: (theory, duration centre, duration tolerance, restitution
    centre, restitution tolerance).

    Velocity Verlet as both engines run it (nve/sphere): half kick, drift,
    force from the new positions and the half-step velocity, half kick.
    - The dashpot sees the half-step velocity v - a dt/2:
      m_ij x'' (1 - eta0 dt) = -k x - gamma0 x', so omega0^2 and eta0 both grow
      by (1 + eta0 dt): tc becomes tc (1 - lag), lag = (omega0/omega)^2 eta0 dt/2,
      and ln r becomes ln r (1 + eta0 dt/2) (as tests/lammps/test_normal_collision.py).
    - Duration from the sampled steps: the contact starts in the step before
      the first step with overlap and ends in the step after the last, so
      (last - first + 1) dt (the midpoints of those two steps) is within
      dt/2 + dt/2 of the contact's duration; the leapfrog's own period is
      shorter by (omega0 dt)^2/24 of it.
    - Restitution, the contact's edges: a step's force acts from half a step
      before to half a step after it, so at the entry and at the exit the
      dashpot force 2 eta0 m_ij v acts up to dt/2 too long or too short: an
      impulse error <= eta0 dt m_ij v per edge, v = v0 at the entry (which
      the contact then scales by r) and r v0 at the exit: 2 r eta0 dt in all.
      The spring at the edges: in contact the leapfrog keeps
      v_n^2 + omega0^2 x_n^2 (1 - (omega0 dt)^2/4) exactly, so an elastic
      contact entered with overlap s u dt (0 < s <= 1) at its first step and
      left with s' |u'| dt at its last gives
      e^2 = (1 - s(1-s) (omega0 dt)^2) / (1 - s'(1-s') (omega0 dt)^2):
      |e - 1| <= 1/sqrt(1 - (omega0 dt)^2/4) - 1.  Cross terms of the two:
      omega0 dt eta0 dt.
    """
    d = Dashpot(SCENE.kn, SCENE.meff, gamma)
    wdt, edt = d.omega0 * dt, d.eta * dt
    lag = (d.omega0 / d.omega) ** 2 * edt / 2
    r = d.restitution
    spring_edges = 1 / math.sqrt(1 - wdt**2 / 4) - 1
    return (d, d.duration * (1 - lag), dt + d.duration * wdt**2 / 24,
            r * (1 + math.log(r) * edt / 2) if gamma else 1.0,
            2 * r * edt + spring_edges + wdt * edt)


def verlet_contact(gamma, phase_in, dt):
    """The relative motion of the collision under velocity Verlet as above, in
    plain Python: (steps with overlap, restitution), the first step with
    overlap having phase_in u dt of it (Contact.phase_in)."""
    k, meff, u0 = SCENE.kn, SCENE.meff, 2 * SCENE.v0
    x, u, a = -(20 - phase_in) * u0 * dt, u0, 0.0     # x: overlap, u = dx/dt
    inside = 0
    while inside == 0 or x > 0 or a != 0.0:
        u += a * dt / 2
        x += u * dt
        a = -(k * x + gamma * u) / meff if x > 0 else 0.0
        u += a * dt / 2
        inside += x > 0
    return inside, -u / u0


@pytest.mark.parametrize("dt_factor", [1, 4])
@pytest.mark.parametrize("gamma", [0.0, SCENE.gamman])
def test_bounds_hold_for_every_phase(gamma, dt_factor):
    """The tolerances of bounds() against the integrator itself (no engine),
    over 199 phases of the contact's entry (which set the exit's), at the
    scene's dt and 4 dt: never exceeded, and not loose (more than half of
    each is reached)."""
    dt = dt_factor * SCENE.dt
    _, tc, tc_tol, e_centre, e_tol = bounds(gamma, dt)
    worst_tc = worst_e = 0.0
    for phase in np.linspace(0.005, 0.995, 199):
        steps, e = verlet_contact(gamma, phase, dt)
        worst_tc = max(worst_tc, abs(steps * dt - tc) / tc_tol)
        worst_e = max(worst_e, abs(e - e_centre) / e_tol)
    assert 0.5 < worst_tc <= 1 and 0.5 < worst_e <= 1, (worst_tc, worst_e)


@pytest.mark.parametrize("name", RUNS)
def test_duration_and_restitution(collision, name):
    run, table, contact = collision(name)
    d, tc, tc_tol, e_centre, e_tol = bounds(gamma0(name))
    if gamma0(name) == SCENE.gamman:
        # the paper's numbers (sections 2.1 and 3.2, 4 significant digits)
        assert d.duration == pytest.approx(2.039e-5, rel=3e-4)
        assert d.restitution == pytest.approx(0.784, abs=5e-4)
    if RUNS[name][0] == "liggghts":
        # LIGGGHTS compiles the whitelisted model combinations optimised and
        # warns when it falls back to the generic template
        assert "not located in any whitelist" not in run.output
    duration = contact.steps * SCENE.dt
    print(f"{name}: steps {contact.first}..{contact.last} ({contact.steps}), duration "
          f"{duration:.6g} s (theory {d.duration:.6g}, lagged {tc:.6g}, tol {tc_tol:.3g}); "
          f"e {contact.restitution:.9f} (theory {d.restitution:.9f}, centre {e_centre:.9f}, "
          f"tol {e_tol:.3g}); phases {contact.phase_in:.6f} {contact.phase_out:.6f}")
    assert duration == pytest.approx(tc, abs=tc_tol)
    assert contact.restitution == pytest.approx(e_centre, abs=e_tol)
    # momentum: the pair force on the two spheres is one number with two signs
    # (on 2 ranks: computed by each rank from the mirrored positions), so what
    # can break vx1 = -vx2 is the rounding of the velocity updates: <= ulp(v0)
    # per half kick (|v| <= v0), two half kicks a step, for each sphere
    momentum_tol = 4 * SCENE.steps * math.ulp(SCENE.v0)
    assert np.max(np.abs(table["vx1"] + table["vx2"])) <= momentum_tol
    # head-on: no tangential motion
    assert np.all(table["vy1"] == 0) and np.all(table["wz1"] == 0)
    if gamma0(name) == 0:
        # elastic: the leapfrog's invariant (bounds()) gives the restitution
        # from the two edge phases exactly; what is left is round-off: that of
        # the velocities and of the phases (overlaps from positions: 2 ulp(x)
        # of 1e-8 m, times de/ds <= (omega0 dt)^2/2)
        w2 = (d.omega0 * SCENE.dt) ** 2
        s, s_out = contact.phase_in, contact.phase_out
        e_exact = math.sqrt((1 - s * (1 - s) * w2) / (1 - s_out * (1 - s_out) * w2))
        phase_err = 2 * math.ulp(contact.xmax) / (contact.u_out * SCENE.dt)
        tol = roundoff_vrel(SCENE, contact.steps, contact.xmax) / contact.u_in + w2 * phase_err
        print(f"{name}: elastic restitution - the leapfrog invariant's "
              f"{contact.restitution - e_exact:.3g} (tol {tol:.3g})")
        assert contact.restitution == pytest.approx(e_exact, abs=tol)


@pytest.mark.parametrize("name", [n for n in RUNS if REFERENCE[n] != n])
def test_same_as_the_sub_model_on_one_rank(collision, name):
    """2 ranks, LIGGGHTS' own tangential models (no tangential force head-on)
    and the LAMMPS plugin: the same contact and trajectory as LIGGGHTS'
    'tangential stickslip' on one rank, to round-off (roundoff_vrel)."""
    _, ref_table, ref = collision(REFERENCE[name])
    _, table, contact = collision(name)
    tol = roundoff_vrel(SCENE, max(ref.steps, contact.steps), max(ref.xmax, contact.xmax))
    # the edges must lie farther from a step than round-off can move them
    # (positions: 4 ulp(x), plus tol over the contact), else the step counts
    # of two correct runs could differ by one
    margin = (4 * math.ulp(ref.xmax) + tol * ref.steps * SCENE.dt) / (ref.u_out * SCENE.dt)
    assert margin < min(ref.phase_in, 1 - ref.phase_in, ref.phase_out, 1 - ref.phase_out), \
        "a contact edge lies within round-off of a step: shift it with in.smoke's x0"
    assert (contact.first, contact.last) == (ref.first, ref.last)
    vrel = table["vx1"] - table["vx2"]
    ref_vrel = ref_table["vx1"] - ref_table["vx2"]
    worst = np.max(np.abs(vrel - ref_vrel))
    print(f"{name}: largest relative-velocity difference {worst:.3g} m/s (tol {tol:.3g}); "
          f"restitution {contact.restitution!r} vs {ref.restitution!r}")
    assert worst <= tol
    assert contact.restitution == pytest.approx(ref.restitution, abs=tol / ref.u_in)
