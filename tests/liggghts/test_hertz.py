"""LIGGGHTS 3.8 'model hertz tangential stickslip' against LAMMPS: the
mapping of doc/liggghts.md ("Hertz-Mindlin") from LIGGGHTS' material
properties (Young's modulus Y, Poisson ratio nu, restitution e) onto the
coefficients of pair_style gran/hertz/stickslip (F_el = kn a delta,
a = sqrt(R_ij delta), tangential stiffness kt a):

  Y* = 1/((1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j),  kn = 4/3 Y*
  G* = 1/(2 (2 - nu_i)(1 + nu_i)/Y_i + 2 (2 - nu_j)(1 + nu_j)/Y_j),  kt = 8 G*
  xgammat = sqrt(S_t/S_n) = sqrt(2 kt/(3 kn))     (S_n = 2 Y* a, S_t = 8 G* a)

and LIGGGHTS' normal damping 2 sqrt(5/6) |beta| sqrt(S_n m_ij) =
sqrt(5) |beta| sqrt(m_ij kn a), beta = ln e/sqrt(ln^2 e + pi^2): Tsuji's form
with alpha = sqrt(5) |beta|, which is LAMMPS' stock 'damping
coeff_restitution' for Hertz (GRANULAR/gran_sub_mod_damping.cpp).

Checked, with positions, velocities and spins printed every step (%.17g):
- an undamped (e = 1) oblique collision that slides, sticks and slides
  again: LIGGGHTS against gran/hertz/stickslip at the mapped coefficients, to
  round-off;
- a damped (e = 0.8) oblique collision, rotations frozen: LIGGGHTS against
  LAMMPS' stock pair_style granular hertz ... damping coeff_restitution
  tangential mindlin (an engine that shares none of our code), to round-off;
- the wave of a frictional FCC packing with sliding contacts: the stress
  record equal to gran/hertz/stickslip's to 1e-6 of the first peak, and the
  same number of sliding contacts (read from each engine's stick/slip state);
- bad material properties stop the run with an ERROR that names them.
"""
import math

import numpy as np
import pytest

from granwave import io
from liggghts_helpers import thermo

RADIUS, DENSITY = 1e-3, 2000.0
MASS = DENSITY * 4.0 / 3.0 * math.pi * RADIUS**3
MEFF = MASS / 2
INERTIA = 0.4 * MASS * RADIUS**2
DT = 1e-7
# Y within LIGGGHTS' default SI range (5e6 <= Y <= 1e9 without soft/hard_particles)
YOUNGS, POISSON = 1e8, 0.25


def mapped(youngs=YOUNGS, poisson=POISSON):
    """(kn, kt, xgammat) of gran/hertz/stickslip for one material (both
    spheres alike), the formulas above in LIGGGHTS' order of operations."""
    ystar = 1.0 / ((1.0 - poisson**2) / youngs + (1.0 - poisson**2) / youngs)
    gstar = 1.0 / (2.0 * (2.0 - poisson) * (1.0 + poisson) / youngs
                   + 2.0 * (2.0 - poisson) * (1.0 + poisson) / youngs)
    kn, kt = 4.0 / 3.0 * ystar, 8.0 * gstar
    return kn, kt, math.sqrt(2.0 * kt / (3.0 * kn))


# ---------------------------------------------------------------- collisions
# Two spheres approach along x at 2 x 0.05 m/s with centres offset by 0.6 mm
# in y (0.3 a): the normal turns during the contact (eq. 2), the tangential
# velocity at the contact starts the contact sliding.  The gap closes in 99.7
# steps (x0), so no contact edge lies on a step.
COLLISION = """
variable        x0 index 0.00095443785
variable        y0 index 0.0003
atom_style      {atom_style}
atom_modify     map array
boundary        f f f
newton          off
{comm}
units           si
region          box block -0.005 0.005 -0.004 0.004 -0.002 0.002 units box
create_box      1 box
neighbor        0.0005 bin
neigh_modify    delay 0 every 1 check no
{model}
create_atoms    1 single -${{x0}} -${{y0}} 0.0 units box
create_atoms    1 single ${{x0}} ${{y0}} 0.0 units box
set             atom 1*2 diameter {diameter!r} density {density!r}
group           left id 1
group           right id 2
velocity        left set 0.05 0.0 0.0 units box
velocity        right set -0.05 0.0 0.0 units box
fix             integr all {integrator}
timestep        {dt!r}
variable        x1 equal x[1]
variable        x2 equal x[2]
variable        y1 equal y[1]
variable        y2 equal y[2]
variable        vx1 equal vx[1]
variable        vx2 equal vx[2]
variable        vy1 equal vy[1]
variable        vy2 equal vy[2]
{spins}
thermo_style    custom step v_x1 v_x2 v_y1 v_y2 v_vx1 v_vx2 v_vy1 v_vy2 v_wz1 v_wz2 {extra}
thermo_modify   format float %.17g norm no
thermo          1
run             {steps}
"""
COLLISION_STEPS = 1600    # contact in steps 100-1301 (undamped), 100-1331 (damped)
LIGGGHTS_SPINS = "variable wz1 equal omegaz[1]\nvariable wz2 equal omegaz[2]"
LAMMPS_SPINS = """compute         spin all property/atom omegaz
compute         wz1 left reduce sum c_spin
compute         wz2 right reduce sum c_spin
variable        wz1 equal c_wz1
variable        wz2 equal c_wz2"""


def liggghts_model(restitution, mus, mud, youngs=YOUNGS, poisson=POISSON):
    return f"""
fix             m1 all property/global youngsModulus peratomtype {youngs!r}
fix             m2 all property/global poissonsRatio peratomtype {poisson!r}
fix             m3 all property/global coefficientRestitution peratomtypepair 1 {restitution!r}
fix             m5 all property/global coefficientFriction peratomtypepair 1 {mus!r}
fix             m6 all property/global coefficientFrictionDynamic peratomtypepair 1 {mud!r}
pair_style      gran model hertz tangential stickslip
pair_coeff      * *"""


def collision_deck(engine, model, integrator="nve/sphere", extra=""):
    lig = engine == "liggghts"
    text = COLLISION.format(
        atom_style="granular" if lig else "sphere",
        comm="communicate     single vel yes" if lig else "comm_modify     vel yes",
        model=model, diameter=2 * RADIUS, density=DENSITY, integrator=integrator, dt=DT,
        spins=LIGGGHTS_SPINS if lig else LAMMPS_SPINS, extra=extra, steps=COLLISION_STEPS)
    return text if lig else "plugin load ${plugin}\n" + text


def run_deck(run, workdir, program, name, text, variables=None, check=True):
    deck = workdir / f"in.{name}"
    deck.write_text(text)
    return run(program, deck, name, variables=variables, check=check)


def collision_roundoff(table, kn, kt):
    """Round-off bound for the difference of two runs of the same law, the
    argument of liggghts_helpers.roundoff_vrel with the stiffest the contact
    gets: k = max((3/2) kn a, kt a) at the largest overlap (the tangent
    stiffness of F_el = kn a delta and the Mindlin spring), omega0 =
    sqrt(k/m_ij), n = the contact's steps.  (The Hertz contact is not
    linear; this takes its perturbations to grow no faster than those of
    the stiffest linear spring it passes through: an assumption, not a
    strict bound.)  Returns (velocity tol, surface-speed tol a |w|: the
    torque's kick a f_t dt/I is 2.5 times the force's f_t dt/m)."""
    dx, dy = table["x2"] - table["x1"], table["y2"] - table["y1"]
    overlap = 2 * RADIUS - np.hypot(dx, dy)
    inside = np.count_nonzero(overlap > 0)
    assert inside > 0, "the spheres never touched"
    a = math.sqrt(RADIUS / 2 * overlap.max())
    k = max(1.5 * kn * a, kt * a)
    xmax = float(np.max(np.abs(np.concatenate([table["x1"], table["x2"], table["y1"], table["y2"]]))))
    tol = 2 * inside * math.ulp(xmax) * (math.sqrt(k / MEFF) + 4 * k * DT / MASS)
    return tol, 2.5 * tol


def compare(lig, ref, tol, tol_spin, what):
    worst = {}
    for col in ("vx1", "vx2", "vy1", "vy2"):
        worst[col] = float(np.max(np.abs(lig[col] - ref[col])))
    for col in ("wz1", "wz2"):
        worst[col] = float(RADIUS * np.max(np.abs(lig[col] - ref[col])))
    print(f"{what}: largest differences {worst} (tol {tol:.3g} m/s, spins a|w| {tol_spin:.3g} m/s)")
    assert np.array_equal(lig["Step"], ref["Step"])
    for col, value in worst.items():
        assert value <= (tol_spin if col.startswith("w") else tol), col


def test_undamped_collision_equals_gran_hertz_stickslip(liggghts, lammps, run, workdir):
    """e = 1 (no damping in either), mus 0.3, mud 0.2, free rotations."""
    kn, kt, xgammat = mapped()
    lig = thermo(run_deck(run, workdir, liggghts, "liggghts",
                          collision_deck("liggghts", liggghts_model(1.0, 0.3, 0.2))).output)
    model = f"pair_style gran/hertz/stickslip\npair_coeff * * {kn!r} 1.0 {kt!r} {xgammat!r} 0.3 0.2"
    ref = thermo(run_deck(run, workdir, lammps.lmp, "lammps",
                          collision_deck("lammps", model, extra="c_census[1] c_census[2]")
                          .replace("thermo_style", "compute census all pair gran/hertz/stickslip\nthermo_style"),
                          variables={"plugin": lammps.plugin}).output)
    # the contact goes through every state: sliding, static, sliding again
    sliding, touching = ref["c_census[1]"], ref["c_census[2]"]
    changes = np.count_nonzero(np.diff(sliding) != 0)
    print(f"contact for {int(touching.sum())} steps, sliding in {int(sliding.sum())}, "
          f"{changes} changes of the census")
    assert sliding.sum() > 0 and (touching - sliding).sum() > 0 and changes >= 3
    assert np.max(np.abs(ref["wz1"])) > 0    # the spheres spin
    tol, tol_spin = collision_roundoff(ref, kn, kt)
    compare(lig, ref, tol, tol_spin, "undamped, LIGGGHTS vs gran/hertz/stickslip")


def test_damped_collision_equals_granular_coeff_restitution(liggghts, lammps, run, workdir):
    """e = 0.8, mus = mud = 0.3, rotations frozen (fix nve): LAMMPS'
    granular uses other torque arms (a - delta/2) and has no mu_s/mu_d pair,
    so the translation with mu_s = mu_d is what the two share."""
    kn, kt, xgammat = mapped()
    lig = thermo(run_deck(run, workdir, liggghts, "liggghts",
                          collision_deck("liggghts", liggghts_model(0.8, 0.3, 0.3), integrator="nve")).output)
    model = (f"pair_style granular\npair_coeff * * hertz {kn!r} 0.8 damping coeff_restitution "
             f"tangential mindlin {kt!r} {xgammat!r} 0.3")
    result = run_deck(run, workdir, lammps.lmp, "granular", collision_deck("lammps", model, integrator="nve"),
                      variables={"plugin": lammps.plugin}, check=False)
    if result.returncode != 0 and "coeff_restitution" in (result.error_line() or ""):
        pytest.skip(f"this LAMMPS has no damping coeff_restitution: {result.error_line()}")
    assert result.returncode == 0 and result.error_line() is None, result.output[-2000:]
    ref = thermo(result.output)
    tol, _ = collision_roundoff(ref, kn, kt)
    assert np.max(np.abs(ref["vy1"])) > 1e-4    # a tangential force acted
    # damped: the spheres leave slower than they came (0.1 m/s)
    exit_speed = math.hypot(ref["vx1"][-1] - ref["vx2"][-1], ref["vy1"][-1] - ref["vy2"][-1])
    print(f"damped: exit speed {exit_speed:.9g} m/s of 0.1")
    assert exit_speed < 0.09
    compare(lig, ref, tol, tol, "damped, LIGGGHTS vs granular coeff_restitution")


# ---------------------------------------------------------------- the wave
# The packing of examples/common (FCC, square x-y layers stacked in z, every
# contact at overlap delta, periodic across the wave, end layers held), with
# Hertz contacts: delta/d = 2e-3 (a = sqrt(R delta) = 44.7 um, tangent
# stiffness (3/2) kn a = 4.8e4 N/m at Y = 1e9, nu = 0.25: the linear scene's
# time scales).  A step of 1e-4 d at the source layer; mu_s = 0.001, mu_d =
# 0.0005, so that the wave makes contacts slide.
WAVE_YOUNGS = 1e9
OVERLAP = 2e-3
NCELL, NLAYERS = 4, 60
LAYER = 40
SAMPLE, STEPS_PER_SAMPLE, NSAMPLES = 1e-6, 3, 500
MUS, MUD = 0.001, 0.0005
SZZ = 5    # column of sigma_zz in the layer record (granwave.columns)
PRINT_REL = 5e-12    # 12 printed digits: half a unit of the 12th


def wave_deck(engine):
    d = 2 * RADIUS
    dc = d * (1 - OVERLAP)
    l0 = dc / math.sqrt(2.0)
    lo, hi = -0.5 * l0, (NLAYERS - 0.5) * l0
    lig = engine == "liggghts"
    if lig:
        model = liggghts_model(1.0, MUS, MUD, youngs=WAVE_YOUNGS)
        record = (f'fix record all write/array {STEPS_PER_SAMPLE} c_layers file layers.dat format " %.12g"\n'
                  # the stick/slip state is history value 4 of each contact
                  "compute gl all pair/gran/local history\n"
                  "compute sliding all reduce sum c_gl[4]\n"
                  "thermo_style custom step atoms c_sliding")
    else:
        kn, kt, xgammat = mapped(WAVE_YOUNGS)
        model = f"pair_style gran/hertz/stickslip\npair_coeff * * {kn!r} 1.0 {kt!r} {xgammat!r} {MUS!r} {MUD!r}"
        record = (f"fix record all ave/time {STEPS_PER_SAMPLE} 1 {STEPS_PER_SAMPLE} c_layers[*] mode vector "
                  'file layers.dat format " %.12g"\n'
                  "compute census all pair gran/hertz/stickslip\n"
                  "thermo_style custom step atoms c_census[1]")
    text = f"""
units           si
atom_style      {'granular' if lig else 'sphere'}
atom_modify     map array
newton          {'off' if lig else 'on'}
{'communicate single vel yes' if lig else 'comm_modify vel yes'}
boundary        p p f
lattice         custom {dc!r} a1 1 0 0 a2 0 1 0 a3 0 0 {math.sqrt(2.0)!r} basis 0 0 0 basis 0.5 0.5 0.5 spacing 1 1 1
region          box block 0 {NCELL * dc!r} 0 {NCELL * dc!r} {lo!r} {hi!r} units box
create_box      1 box
create_atoms    1 box
set             type 1 diameter {d!r} density {DENSITY!r}
velocity        all set 0 0 0
{model}
region          source_region block INF INF INF INF INF {lo + l0!r} units box
region          receiver_region block INF INF INF INF {hi - l0!r} INF units box
group           source region source_region
group           receiver region receiver_region
group           ends union source receiver
group           mobile subtract all ends
neighbor        {0.1 * RADIUS!r} bin
neigh_modify    delay 0 every 1 check yes
fix             integrate mobile nve/sphere
timestep        {SAMPLE / STEPS_PER_SAMPLE!r}
fix             source source wave/source step {1e-4 * d!r} polarisation 0 0 1
fix             receiver receiver setforce 0 0 0
compute         layers all stress/layer dim z spacing {l0!r} origin 0 nlayers {NLAYERS}
{record}
thermo_modify   norm no
thermo          {STEPS_PER_SAMPLE * 10}
run             {NSAMPLES * STEPS_PER_SAMPLE}
"""
    return text if lig else "plugin load ${plugin}\n" + text


def test_frictional_wave_equals_gran_hertz_stickslip(liggghts, lammps, run, workdir):
    records, counts = {}, {}
    for engine, program, variables, column in (("liggghts", liggghts, None, "sliding"),
                                               ("lammps", lammps.lmp, {"plugin": lammps.plugin}, "c_census[1]")):
        out = workdir / engine
        out.mkdir()
        deck = out / "in.wave"
        deck.write_text(wave_deck(engine))
        result = run(program, deck, engine, variables=variables, cwd=out)
        counts[engine] = thermo(result.output)[column]
        records[engine] = io.read_ave_time_record(str(out / "layers.dat"), truncated="error")
    lig, lmp = records["liggghts"], records["lammps"]
    assert np.array_equal(lig.timesteps, lmp.timesteps) and len(lmp.timesteps) == NSAMPLES + 1
    # contacts slide, and the two engines' stick/slip states agree on how many
    # (LIGGGHTS: the state in its contact history; LAMMPS: the style's census)
    print(f"sliding contacts every 30 steps: LIGGGHTS {counts['liggghts'].astype(int).tolist()}, "
          f"LAMMPS {counts['lammps'].astype(int).tolist()}")
    assert counts["lammps"].max() > 0
    assert np.array_equal(counts["liggghts"], counts["lammps"])
    s_lig = lig.data[:, LAYER, SZZ] - lig.data[0, LAYER, SZZ]
    s_lmp = lmp.data[:, LAYER, SZZ] - lmp.data[0, LAYER, SZZ]
    # the first peak of the pulse at the layer: the pulse reaches the far end
    # (layer 59) after the layer's peak, and its reflection needs as long again
    # to come back, so the largest |signal| before t_back is the first peak
    arrival = int(np.argmax(np.abs(s_lmp) > 0.01 * np.max(np.abs(s_lmp))))
    t_back = arrival * (2 * (NLAYERS - 1) - LAYER) // LAYER
    peak = float(np.max(np.abs(s_lmp[:t_back])))
    assert peak > 1.0    # a pulse (Pa), not round-off: sigma0 is 9e4 Pa
    worst = float(np.max(np.abs(s_lig - s_lmp)))
    print(f"first peak {peak:.6g} Pa at layer {LAYER}; largest difference {worst:.3g} Pa = "
          f"{worst / peak:.3g} of it")
    assert worst <= 1e-6 * peak
    # the whole record to round-off (as test_wave.py's bound, with Hertz's
    # d ln F/d delta = 3/(2 delta)): print resolution of both, and the position
    # ulp over the overlap, random-walked over the steps
    szz = lmp.data[:, :, SZZ]
    l0 = 2 * RADIUS * (1 - OVERLAP) / math.sqrt(2.0)
    ulp = np.spacing(NLAYERS * l0) * math.sqrt(NSAMPLES * STEPS_PER_SAMPLE)
    bound = (2 * PRINT_REL + 1.5 * ulp / (OVERLAP * 2 * RADIUS)) * np.max(np.abs(szz))
    whole = float(np.max(np.abs(lig.data[:, :, SZZ] - szz)))
    print(f"whole record: largest sigma_zz difference {whole:.3g} Pa (bound {bound:.3g})")
    assert whole <= bound


# ---------------------------------------------------------------- bad input
def bad_cases():
    model = liggghts_model(1.0, 0.3, 0.2)
    lines = {k: next(l for l in model.splitlines() if k in l)
             for k in ("youngsModulus", "poissonsRatio", "coefficientRestitution")}
    return {
        # LIGGGHTS' own checks of the normal model's properties
        "youngs_missing": (lines["youngsModulus"], "", "youngsModulus"),
        "poisson_missing": (lines["poissonsRatio"], "", "poissonsRatio"),
        "restitution_missing": (lines["coefficientRestitution"], "", "coefficientRestitution"),
        "poisson_above_half": (lines["poissonsRatio"], lines["poissonsRatio"].replace("0.25", "0.6"),
                               "poissonsRatio"),
        "restitution_above_one": (lines["coefficientRestitution"],
                                  lines["coefficientRestitution"].replace("1.0", "1.2"), "coefficientRestitution"),
        # ours: mud <= mus, and a negative stiffness (LIGGGHTS' range check of Y
        # is off with soft_particles yes) from the normal model
        "mud_above_mus": ("coefficientFrictionDynamic peratomtypepair 1 0.2",
                          "coefficientFrictionDynamic peratomtypepair 1 0.4", "coefficientFrictionDynamic 1 1"),
        "youngs_negative": (lines["youngsModulus"],
                            "soft_particles yes\n" + lines["youngsModulus"].replace("100000000.0", "-100000000.0"),
                            "gives kn = "),
    }


BAD = bad_cases()


@pytest.mark.parametrize("name", BAD)
def test_bad_hertz_input_is_refused(liggghts, run, workdir, name):
    old, new, needle = BAD[name]
    text = collision_deck("liggghts", liggghts_model(1.0, 0.3, 0.2))
    assert text.count(old) == 1, f"the deck no longer has exactly one {old!r}"
    result = run_deck(run, workdir, liggghts, name, text.replace(old, new), check=False)
    line = result.error_line()
    print(f"{name}: exit {result.returncode}: {line}")
    assert result.returncode != 0
    assert line is not None and needle in line, result.output[-2000:]
