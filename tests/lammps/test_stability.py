"""Stability of velocity Verlet where it fails (doc/theory.md, "Critical time step").

A thin, fully periodic block of the paper's FCC packing (4 x 4 particles per
layer, 20 layers, every contact pre-compressed by delta/d = 1e-3) gets small
random velocities (and, with friction, random spins); it is run just below
and just above the exact critical time step of the lattice,

    dt_crit = 2/omega_max,  omega_max^2 = max(8 (kn + kt)/m, 40 kt/m)

(granwave.lattice.dt_crit: the P wave along z at the zone boundary
k = pi/l0, or the uniform rotation at k = 0 with I = 0.4 m a^2).  Both modes
are in the Bloch set of the periodic block (20 layers hold the wavelength
2 l0; the uniform rotation is k = 0).

Margins 0.99 and 1.01 dt_crit.  For a mode with omega dt = 2 (1 + e)
velocity Verlet has the amplification |lambda| = c + sqrt(c^2 - 1) per step,
c = 2 (1 + e)^2 - 1: 1.33 per step at e = 0.01 (1.63 at e = 0.03, 1.09 at
e = 0.001), so the kinetic energy of the unstable mode grows by 1e4 within
~35 steps, and 300 steps leave a wide margin whatever the seed's projection
on the mode (measured: 1e3 reached after 30-40 steps at 1.01, after 90-110
steps even at 1.001).  Below the limit no mode grows at all in the linear
lattice (measured: KE(t) <= KE(0) at 0.9, 0.97, 0.99 and 0.999); 1 % covers
the approximation of the formula (it neglects the geometric stiffness of
the pre-load, about delta/d = 1e-3 of kn, i.e. a 0.05 % shift of dt_crit)
20 times over, and 1.01 is tight enough that any wrong formula (e.g. the
translational limit alone, 1.83x too large with kt/k = 2) fails.  The perturbation is 1e-6 of the overlap
(tangential springs far below the Coulomb limit) so the run stays linear
while stable.

Stable: the kinetic energy (translation + rotation) never exceeds 2 times
its start value (the run starts at the equilibrium positions, so KE(0) is
the whole perturbation energy).  Unstable: it grows by more than 1e4, or
LAMMPS stops the run with an error about the instability / critical time
step.  The unstable runs saturate nonlinearly once contacts slide (Coulomb
limit, friction) or open (frictionless): with a perturbation of 1e-6 of the
overlap that happens only after a growth by 1e7-1e12, far above 1e4.

Further past the limit (1.1 dt_crit, 3000 steps) the frictionless block
blows up until an overlap exceeds half the smaller radius, where the
plugin's guard stops the run with an error naming the instability and the
critical time step estimate.  The frictional (rotational) instability
saturates at the Coulomb limit instead (kinetic energy x1e7-1e8, overlaps
stay small): the overlap guard does not see it, the setup warning
(dt above the critical time step estimate) does.
"""
import math
import re

import numpy as np
import pytest

from lammps_run import DENSITY, KN, MASS, RADIUS, run_lammps
from helpers import thermo

from granwave.lattice import dt_crit

OVERLAP = 1e-3      # delta/d at every contact
NCELL = 4           # particles per side of a layer
NLAYERS = 20        # layers along z (even: holds the zone-boundary mode)
STEPS = 300
BELOW, ABOVE = 0.99, 1.01

CASES = {
    # name: (kt, mu), omega_max from granwave.lattice
    "frictionless": (0.0, 0.0),
    "frictional": (2.0 * KN, 0.5),    # kt/k = 2: the rotational mode sets dt_crit
}


def block_script(kt, mu, dt, seed=20240613):
    d = 2 * RADIUS
    dc = d * (1 - OVERLAP)
    l0 = dc / math.sqrt(2.0)
    rotations = mu > 0 and kt > 0
    # random velocities: rms ~ 1e-6 of overlap x omega_max (linear regime)
    vscale = 1e-6 * OVERLAP * d * math.sqrt(8 * KN / MASS)
    temp = MASS * vscale**2 / 1.380649e-23
    spin = ""
    if rotations:
        spin = f"""
variable wx atom normal(0.0,{vscale / RADIUS},{seed + 1})
variable wy atom normal(0.0,{vscale / RADIUS},{seed + 2})
variable wz atom normal(0.0,{vscale / RADIUS},{seed + 3})
set group all omega v_wx v_wy v_wz
"""
    return f"""
units si
atom_style sphere
atom_modify map array
dimension 3
boundary p p p
comm_modify vel yes
newton on
lattice custom {dc} a1 1 0 0 a2 0 1 0 a3 0 0 {math.sqrt(2.0)} basis 0 0 0 basis 0.5 0.5 0.5 spacing 1 1 1
region box block {-0.25 * dc} {(NCELL - 0.25) * dc} {-0.25 * dc} {(NCELL - 0.25) * dc} {-0.25 * l0} {(NLAYERS - 0.25) * l0} units box
create_box 1 box
create_atoms 1 box
set type 1 diameter {d}
set type 1 density {DENSITY}
pair_style gran/hooke/stickslip
pair_coeff * * kn {KN} kt {kt} mu {mu}
neighbor {0.1 * RADIUS} bin
neigh_modify delay 0 every 1 check yes
fix integrate all {"nve/sphere" if rotations else "nve"}
velocity all create {temp} {seed} dist gaussian mom yes rot no loop geom
{spin}
timestep {dt}
compute rot all erotate/sphere
thermo_style custom step ke c_rot pe
thermo_modify format float %.15g norm no
thermo 10
run {STEPS}
"""


def kinetic_energy(out):
    """Translational + rotational kinetic energy per thermo row.  The run
    starts at the equilibrium positions, so KE(0) is the whole perturbation
    energy and bounds KE(t) while the integration is stable."""
    t = thermo(out)
    return t["Step"], t["KinEng"] + t["c_rot"]


def unstable_error(out):
    """The first ERROR line of the pair style, or None."""
    lines = [l for l in out.splitlines() if "ERROR" in l]
    return next((l for l in lines if "gran/hooke/stickslip" in l), None)


def test_block_is_the_expected_lattice(tmp_path):
    """Sanity: 320 particles, 12 contacts each (6 per particle in the half list)."""
    out = run_lammps(block_script(0.0, 0.0, 1e-8).replace(f"run {STEPS}", "run 0")
                     .replace("thermo_style custom step ke c_rot pe",
                              "compute nc all contact/atom\ncompute ncs all reduce sum c_nc\n"
                              "thermo_style custom step atoms c_ncs"), tmp_path)
    t = thermo(out)
    assert t["Atoms"][0] == NCELL * NCELL * NLAYERS
    assert t["c_ncs"][0] == 12 * t["Atoms"][0]


@pytest.mark.parametrize("case", sorted(CASES))
def test_stable_just_below_dt_crit(tmp_path, case):
    kt, mu = CASES[case]
    dt = BELOW * dt_crit(KN, kt, MASS)
    out = run_lammps(block_script(kt, mu, dt), tmp_path)
    steps, e = kinetic_energy(out)
    assert e[0] > 0
    assert steps[-1] == STEPS
    assert np.all(np.isfinite(e))
    growth = e.max() / e[0]
    assert growth < 2.0, f"{case}: energy grew by {growth:.3g} at dt = {BELOW} dt_crit"


@pytest.mark.parametrize("case", sorted(CASES))
def test_unstable_just_above_dt_crit(tmp_path, case):
    kt, mu = CASES[case]
    dt = ABOVE * dt_crit(KN, kt, MASS)
    out = run_lammps(block_script(kt, mu, dt), tmp_path, check=False)
    guard = unstable_error(out)
    if guard is not None:
        # the plugin's guard: names the cause and the critical time step estimate
        assert "went unstable" in guard and "critical time step estimate" in guard, guard
        return
    assert "ERROR" not in out, out[-2000:]
    steps, e = kinetic_energy(out)
    growth = np.nanmax(np.where(np.isfinite(e), e, np.inf)) / e[0]
    assert growth > 1e4, f"{case}: energy grew only by {growth:.3g} at dt = {ABOVE} dt_crit"


def test_guard_names_the_cause_and_dt_crit(tmp_path):
    """Past the limit the frictionless block blows up; the plugin stops the run
    (overlap beyond half the smaller radius) with an error that names the
    instability and the critical time step estimate of the setup report."""
    dt = 1.1 * dt_crit(KN, 0.0, MASS)
    out = run_lammps(block_script(0.0, 0.0, dt).replace(f"run {STEPS}", "run 3000"), tmp_path, check=False)
    guard = unstable_error(out)
    assert guard is not None, out[-2000:]
    assert "went unstable" in guard and "critical time step estimate" in guard, guard
    m = re.search(r"critical time step estimate 2/omega_max = ([0-9.eE+-]+)", guard)
    # exact for the frictionless lattice (pair style doc), printed to 6 digits: 5e-6
    assert m and float(m.group(1)) == pytest.approx(dt_crit(KN, 0.0, MASS), rel=5e-6), guard
    assert "1.1 x" in guard, guard
    assert "Likely cause: the timestep" in guard and "not the timestep" not in guard, guard


def test_guard_names_a_drive_within_dt_crit(tmp_path):
    """The same guard when the timestep is well within the estimate: two
    spheres touching at setup (1e-6 m overlap, the estimate's contact) meet
    head on at 200 m/s, so the linear contact's largest overlap would be
    u sqrt(m_ij/kn) = 1.3 radii, past the guard's half radius within a few
    steps of dt = 0.05 x (2/omega of that contact): an impact the contact law
    cannot stop, not an unstable integration.  The error must say so, not
    name the timestep, and give dt against the estimate (the block above, at
    1.1 dt_crit, gets the other wording)."""
    mass_ij = MASS / 2
    dt = 0.05 * 2.0 / math.sqrt(KN / mass_ij)
    gap = 2 * RADIUS - 1e-6
    out = run_lammps(f"""
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box
create_box 1 box
create_atoms 1 single 0 0 0 units box
create_atoms 1 single {gap} 0 0 units box
set type 1 diameter {2 * RADIUS}
set type 1 density {DENSITY}
pair_style gran/hooke/stickslip
pair_coeff * * kn {KN} kt 0 mu 0
neighbor {0.1 * RADIUS} bin
fix integrate all nve/sphere
velocity all set 100 0 0 units box
set atom 2 vx -100
timestep {dt}
run 100
""", tmp_path, check=False)
    guard = unstable_error(out)
    assert guard is not None, out[-2000:]
    assert "driven together" in guard and "not the timestep" in guard, guard
    m = re.search(r"dt = ([0-9.eE+-]+) = ([0-9.eE+-]+) x the critical time step estimate "
                  r"2/omega_max = ([0-9.eE+-]+)", guard)
    assert m, guard
    dt_printed, ratio, estimate = (float(g) for g in m.groups())
    # printed to 6 and 4 digits; the estimate of the one contact at setup is within
    # its overlap's share of 2/omega (1e-6 m in 2 mm): the ratio is 0.05
    assert dt_printed == pytest.approx(dt, rel=5e-6)
    assert ratio == pytest.approx(dt_printed / estimate, rel=5e-4) and ratio < 1.0
    assert ratio == pytest.approx(0.05, rel=1e-3)
