"""Guards against silently wrong physics.

- Energy balance (fix wave/source guard): past the stability limit the
  packing gains energy no source put in; the run stops with an error naming
  dt and the critical time step.  On stable runs, with damping and friction,
  the energy created stays within velocity Verlet's own fluctuation,
  (omega dt)^2/4 / (1 - (omega dt)^2/4) of the wave's energy (<= the work),
  omega <= omega_max of the setup estimate.
"""
import math
import re

import pytest

from lammps_run import KN, MASS, lammps_error, run_lammps
from test_wave_experiment import packing


# gran/hertz/stickslip at the packing's overlap delta_0 = 1e-3 d = 2e-6 m: contact
# radius a0 = sqrt(R delta_0) = sqrt(5e-4 x 2e-6) m, tangent stiffnesses (3/2) kn a0
# and kt a0 (doc/hertz.md); these coefficients give the linear law's k and kt there
A0 = math.sqrt(5e-4 * 2e-6)


def hertz(k, kt=0.0, **more):
    return dict(law="hertz", kn=k / (1.5 * A0), kt=kt / A0, **more)


@pytest.mark.parametrize("law", ["linear", "hertz"])
def test_energy_guard_stops_a_run_past_the_stability_limit(tmp_path, law):
    # kt = 2 k, mu = 0.5: the rotational branch sets the limit, omega_max^2 =
    # 40 kt/m (theory.md), dt_crit = 2/omega_max = 2.05e-6 s; dt = 1.3 dt_crit
    # (Hertz: the same tangent stiffnesses at the static overlap)
    kt = 2 * KN
    dtcrit = 2 / math.sqrt(40 * kt / MASS)
    dt = 1.3 * dtcrit
    coeffs = dict(kt=kt, mus=0.5) if law == "linear" else hertz(KN, kt, mus=0.5)
    line = lammps_error(packing(nlayers=20, waveform="ricker", wave_param=2e4,
                                sample=dt, steps_per_sample=1, nsamples=2000, outdir=tmp_path, **coeffs)
                        + "run 2000\n", tmp_path)
    assert "fix wave/source source: energy balance broken" in line
    got = float(re.search(r"timestep dt = (\S+) =", line).group(1))
    assert got == pytest.approx(dt, rel=1e-5)
    ratio = float(re.search(r"= (\S+) x the critical time step estimate", line).group(1))
    # the setup estimate is exact for this lattice's rotational branch (pair style doc)
    assert ratio == pytest.approx(1.3, rel=2e-3)


@pytest.mark.parametrize("coeffs", [dict(), dict(gamman=0.1), dict(kt=2e4, mus=0.5),
                                    dict(kt=2e4, mus=0.5, gamman=0.1, gammat=0.05),
                                    hertz(KN), hertz(KN, 2e4, mus=0.5, e=0.9, xgammat=0.05)])
def test_energy_guard_is_silent_on_stable_runs(tmp_path, coeffs):
    # Hertz: omega_max of the tangent stiffnesses at the static overlap; the wave's
    # 1e-4 d strain changes them by 5 % (a ~ delta^(1/2)), within the bound's margin
    # the paper's dt = 3.33e-7 s; a guard check every 100 steps over 1,200 steps
    out = run_lammps(packing(nlayers=40, outdir=tmp_path, **coeffs)
                     + "unfix source\n"
                     + "fix source source wave/source step ${source_amp} polarisation ${px} ${py} ${pz} "
                       "guard 100\n"
                     + "thermo 100\nthermo_style custom step f_source f_source[4]\nrun 1200\n",
                     tmp_path)
    rows = [l.split() for l in out.splitlines() if re.match(r"^\s+\d+\s+\S+\s+\S+\s*$", l)]
    work = [float(r[1]) for r in rows]
    created = [float(r[2]) for r in rows]
    assert len(rows) == 13 and work[-1] > 0
    assert "energy-balance guard off" not in out
    kt = coeffs.get("kt", 0.0) * (A0 if coeffs.get("law") == "hertz" else 1.0)
    omega_max = math.sqrt(max((8 * KN + 16 * kt) / MASS, 40 * kt / MASS))
    x = (omega_max * 1e-6 / 3) ** 2 / 4
    bound = x / (1 - x) * max(work)
    assert max(created) <= bound, f"created {max(created):.3g} J, bound {bound:.3g} J"


def test_a_dashpot_past_its_limit_is_named(tmp_path):
    # gamman = 5e4 kg/s: for one contact alone, velocity Verlet (dashpot fed the
    # half-step velocity) is stable iff (kn dt^2 + 2 gamman dt)(1/m + 1/m) < 4,
    # exact for the pair; at dt = 3.3e-7 s the dashpot part is 7.96e3: no packing
    # can be stable, an error at setup that names the dashpot, not the springs
    gamman = 5e4
    dt = 1e-6 / 3
    line = lammps_error(packing(nlayers=10, gamman=gamman, outdir=tmp_path) + "run 50\n", tmp_path)
    assert "makes a single contact unstable" in line
    assert "the dashpot makes velocity Verlet unstable: reduce gamman/gammat" in line
    parts = re.search(r"= (\S+) \+ (\S+) > 4", line)
    assert float(parts.group(1)) == pytest.approx(KN * dt**2 * 2 / MASS, rel=1e-5)
    assert float(parts.group(2)) == pytest.approx(2 * gamman * dt * 2 / MASS, rel=1e-5)


def test_the_damping_limit_of_the_packing_warns(tmp_path):
    # gamman = 5 kg/s on the FCC packing: nu_max = 2 x 4 gamman/m (fabric 4 I),
    # 2/nu_max = 4.2e-7 s; with the springs (omega_max^2 = 8 kn/m) the mode is
    # stable iff omega^2 dt^2 + 2 nu dt < 4: dt < 4/(nu + sqrt(nu^2 + 4 omega^2)).
    # At 1.3 of that (below the single contact's exact limit) a warning names the
    # dashpots, and the run goes on
    gamman = 5.0
    nu, w2 = 8 * gamman / MASS, 8 * KN / MASS
    limit = 4 / (nu + math.sqrt(nu * nu + 4 * w2))
    dt = 1.3 * limit
    assert (KN * dt**2 + 2 * gamman * dt) * 2 / MASS < 4
    out = run_lammps(packing(nlayers=10, gamman=gamman, sample=3 * dt, outdir=tmp_path)
                     + "run 0\n", tmp_path)
    assert float(re.search(r"damping limit 2/nu_max = ([0-9.eE+-]+)", out).group(1)) == pytest.approx(2 / nu, rel=1e-5)
    assert float(re.search(r"with the springs 4/\(nu \+ sqrt\(nu\^2 \+ 4 omega\^2\)\) = ([0-9.eE+-]+)",
                           out).group(1)) == pytest.approx(limit, rel=1e-5)
    assert "exceeds the damping limit of the dashpots (gamman, gammat) with the springs" in out
    assert "reduce gamman/gammat" in out


def test_springs_and_dashpots_combine_in_the_limit(tmp_path):
    # gamma0 = 0.1 kg/s (the paper's damping): nu/omega = 0.31 on the lattice, so
    # the combined limit is 0.86 of 2/omega_max; a dt between the two warns
    gamman = 0.1
    nu, w2 = 8 * gamman / MASS, 8 * KN / MASS
    limit = 4 / (nu + math.sqrt(nu * nu + 4 * w2))
    assert limit < 0.9 * 2 / math.sqrt(w2)
    dt = 0.5 * (limit + 2 / math.sqrt(w2))
    out = run_lammps(packing(nlayers=10, gamman=gamman, sample=3 * dt, outdir=tmp_path)
                     + "run 0\n", tmp_path)
    assert "exceeds the critical time step estimate" in out and "(springs with the dashpots)" in out
    out = run_lammps(packing(nlayers=10, gamman=gamman, sample=3 * 0.95 * limit, outdir=tmp_path)
                     + "run 0\n", tmp_path / "below")
    assert "exceeds" not in out


@pytest.mark.parametrize("coeffs,warning", [
    (dict(mus=0.5), "have mus = 0.5 but kt = gammat = 0: no tangential force"),
    (dict(kt=2e4), "but mus = 0: the Coulomb limit is zero")])
def test_half_set_friction_is_named(tmp_path, coeffs, warning):
    out = run_lammps(packing(nlayers=6, outdir=tmp_path, **coeffs) + "run 0\n", tmp_path)
    assert warning in out


def test_torques_without_a_rotation_integrator_warn(tmp_path):
    out = run_lammps(packing(nlayers=6, kt=2e4, mus=0.5, outdir=tmp_path)
                     + "unfix integrate\nfix integrate mobile nve\nrun 0\n", tmp_path)
    assert "no fix integrates rotations" in out
    quiet = run_lammps(packing(nlayers=6, kt=2e4, mus=0.5, outdir=tmp_path) + "run 0\n",
                       tmp_path / "sphere")
    assert "no fix integrates rotations" not in quiet
    # a command that initialises LAMMPS before the integrator is defined (balance,
    # as in LAMMPS' examples/granregion/in.granregion.funnel) is not a run: no warning
    early = run_lammps(packing(nlayers=6, kt=2e4, mus=0.5, outdir=tmp_path)
                       + "unfix integrate\nbalance 1.0 shift z 5 1.1\nfix integrate mobile nve/sphere\nrun 0\n",
                       tmp_path / "balance")
    assert "no fix integrates rotations" not in early


def test_layers_that_do_not_fit_the_packing_warn(tmp_path):
    # the packing's layers are l0 = 1.4128 mm apart with 16 atoms each; 1 mm
    # bins: packing layer k falls in bin round(1.4128 k), so bins 2, 5 and 9 of
    # 0..11 stay empty and the others hold one layer each
    base = packing(nlayers=12, outdir=tmp_path)
    out = run_lammps(base + "compute odd all stress/layer dim z spacing 1e-3 origin 0 nlayers 12\n"
                     "thermo_style custom step c_odd[1][3]\nrun 0\n", tmp_path)
    assert "compute stress/layer odd: its 12 layers hold 0 to 16 atoms (3 empty)" in out
    # the packing's own layers: equal counts, no warning
    out = run_lammps(base + "thermo_style custom step c_layers[1][3]\nrun 0\n", tmp_path / "fit")
    assert "do not fit the layers" not in out


def test_a_one_plane_source_along_x_warns(tmp_path):
    # along x a particle touches the planes n +- 1 and n +- 2: with only the end
    # plane as source, the next plane misses its contact at -d and carries a net
    # force of one contact force, against ~ the sum of a few on a source particle
    base = packing(nlayers=20, direction="x", outdir=tmp_path)
    one_plane = base + """
unfix source
unfix integrate
region plane0 block INF $(v_lo+v_layer_spacing) INF INF INF INF units box
group src0 region plane0
group moving subtract all src0 receiver
fix integrate moving nve
fix source src0 wave/source step ${source_amp} polarisation 1 0 0
run 0
"""
    out = run_lammps(one_plane, tmp_path)
    warning = re.search(r"WARNING: fix wave/source source: the packing is not static before the "
                        r"source starts: an integrated particle carries a net force of \S+, (\S+) of", out)
    assert warning and float(warning.group(1)) > 0.1
    # the deck's own two-plane source: static (round-off forces), no warning
    out = run_lammps(base + "run 0\n", tmp_path / "two")
    assert "not static before the source starts" not in out


def test_work_booked_for_the_dashpots_of_a_step_shift(tmp_path):
    # In the jump step of a step source the source contacts' dashpots push back
    # with gamma0 (A/dt) (n.p)^2 each; 16 source particles x 4 contacts to the
    # next layer, (n.p)^2 = 1/2: F_d = 32 gamma0 A/dt.  The trapezoid
    # -(f_before + f_after) du/2 books half of F_d A (exact for springs, half for
    # a force that jumps with the velocity): W(gamma0) - W(0) = 16 gamma0 A^2/dt
    # after the first step (with (n.p)^2 at the shifted positions: 1/2 - 1.4e-4),
    # to round-off: the springs are the same in both runs.
    work = {}
    for gamman in (0.0, 0.1):
        out = run_lammps(packing(nlayers=10, gamman=gamman, outdir=tmp_path)
                         + "thermo 1\nthermo_style custom step f_source\nthermo_modify format float %.17g\n"
                           "run 1\n", tmp_path / str(gamman))
        rows = [l.split() for l in out.splitlines() if re.match(r"^\s+1\s+\S+\s*$", l)]
        work[gamman] = float(rows[-1][1])
    amplitude = 1e-4 * 2 * 1e-3    # Delta/d = 1e-4 (fcc_packing.lmp default)
    dt = 1e-6 / 3
    # n at the step's force evaluation, after the shift: (dc/2, dc/2, l0 - A)/r
    dc = 2e-3 * (1 - 1e-3)
    l0 = dc / math.sqrt(2)
    np2 = (l0 - amplitude) ** 2 / ((l0 - amplitude) ** 2 + dc**2 / 2)
    booked = 0.5 * (64 * 0.1 * amplitude / dt * np2) * amplitude
    assert work[0.1] - work[0.0] == pytest.approx(booked, rel=1e-9)


def test_the_default_guard_yields_to_other_energy_sources(tmp_path):
    # fix gravity does work that compute pe does not count (fix_modify energy
    # no): the default guard steps aside with a warning naming it; an explicit
    # 'guard N' stays on
    base = packing(nlayers=10, outdir=tmp_path) + "fix g mobile gravity 9.81 vector 0 0 -1\n"
    out = run_lammps(base + "run 10\n", tmp_path)
    assert "energy-balance guard off: fix g (gravity) also changes the packing's energy" in out
    out = run_lammps(base + "unfix source\nfix source source wave/source step ${source_amp} "
                     "polarisation ${px} ${py} ${pz} guard 500\nrun 10\n", tmp_path / "explicit")
    assert "energy-balance guard off" not in out


def test_the_default_guard_yields_to_stock_pair_styles(tmp_path):
    # gran/hooke/history and granular tally no potential energy, so the balance
    # would miss the springs' share of the source's work (a Ricker pulse: the
    # kinetic energy alone is not the work): the default guard steps aside with
    # a warning naming the style; an explicit 'guard N' stays on
    base = packing(nlayers=20, waveform="ricker", wave_param=2e4, outdir=tmp_path)
    for style in ("gran/hooke/history ${kn} 0 0 0 0 0", "granular"):
        coeff = "* *" if style != "granular" else "* * hooke ${kn} 0 tangential linear_nohistory 0 0"
        deck = base + f"pair_style {style}\npair_coeff {coeff}\n"
        out = run_lammps(deck + "run 600\n", tmp_path / style.split()[0].replace("/", "_"))
        name = style.split()[0]
        assert f"energy-balance guard off: pair_style {name} tallies no potential energy" in out
    out = run_lammps(deck + "unfix source\nfix source source wave/source ricker ${source_amp} 2e4 "
                     "polarisation ${px} ${py} ${pz} guard 500\nrun 10\n", tmp_path / "explicit")
    assert "energy-balance guard off" not in out
