"""gran/hertz/stickslip warns when growing overlaps put dt above the critical
time step (doc/pair_gran_hertz_stickslip.rst, "Stability").

A Hertz contact stiffens as it is loaded: the tangent stiffness (3/2) kn a
grows with a = sqrt(R delta), so dt_crit ~ omega^-1 ~ delta^(-1/4).  The
setup report estimates dt_crit at the setup overlaps; during the run the
style follows the stiffest single contact and warns (once) when the setup
estimate, scaled by it, falls below dt.

The compressed block does go unstable some 200 steps after the warning
(the modes grow from the round-off of the remap), and the overlap guard
stops it: the test checks that order.

Scene: the periodic FCC block of helpers.fcc_block_script, every contact at
delta = 2a eps, compressed affinely (fix deform ... remap x: the crystal stays
perfect and static, every contact keeps the same overlap) over STEPS steps,
so that eps(t) = 1 - (1 - eps0) L(t)/L0 with L linear in t.  With dt = F
dt_crit(setup) the warning is due when (eps/eps0)^(1/4) = 1/F, i.e. at
eps = eps0 F^-4; a compression that stays below it must stay silent.
"""
import re

import pytest

from helpers import fcc_block_script
from lammps_run import run_lammps

EPS0 = 1e-3        # delta/d at setup
KN = 2e9           # N/m^2
F = 0.8            # dt / dt_crit(setup): the warning is due at eps = EPS0 / F^4 = 2.44 EPS0
STEPS = 2000


def run(tmp_path, eps_end):
    script = fcc_block_script(f"kn {KN!r} e 1", eps=EPS0).replace(
        "pair_style gran/hooke/stickslip", "pair_style gran/hertz/stickslip")
    probe = run_lammps(script + "fix integrate all nve/sphere\ntimestep 1e-9\nrun 0\n", tmp_path / "probe")
    dtcrit = float(re.search(r"2/omega_max = (\S+)", probe).group(1))
    scale = (1 - eps_end) / (1 - EPS0)
    out = run_lammps(script + f"""fix integrate all nve/sphere
timestep {F * dtcrit!r}
fix squeeze all deform 1 x scale {scale!r} y scale {scale!r} z scale {scale!r} remap x
thermo 100
run {STEPS}
""", tmp_path / "run", check=False)
    return dtcrit, out


def test_warns_where_the_scaled_estimate_passes_dt(tmp_path):
    eps_end = 3 * EPS0
    dtcrit, out = run(tmp_path, eps_end)
    found = re.search(r"at step (\d+) the stiffest contact's tangent stiffness .*? scaled with it is (\S+) "
                      r"< dt = (\S+);", out)
    assert found, "no warning while the overlaps tripled"
    step, now, dt = int(found.group(1)), float(found.group(2)), float(found.group(3))
    assert dt == pytest.approx(F * dtcrit, rel=1e-5)
    # due at eps = EPS0 / F^4; eps grows by (eps_end - EPS0)/STEPS per step (to first
    # order in the box strain), so the first step past it is that step or the next
    # (the warning reads the forces of the step's positions)
    due = (EPS0 / F**4 - EPS0) / (eps_end - EPS0) * STEPS
    assert due <= step <= due + 2, (step, due)
    # and the estimate it names is just below dt: one step's growth of
    # (eps)^(1/4), (1/4) (eps_end - EPS0)/(STEPS eps) < 1e-4
    assert 1 - 1e-4 < now / dt < 1
    # the warning is right: the block does go unstable afterwards (the overlap
    # guard stops it), and not before
    blowup = re.search(r"overlap by \S+ = \S+ of the smaller radius at step (\d+)", out)
    assert blowup and int(blowup.group(1)) > step


def test_silent_while_the_scaled_estimate_stays_above_dt(tmp_path):
    # eps = 2 EPS0 < 2.44 EPS0: dt_crit falls to 0.84 of the setup's, still above 0.8
    _, out = run(tmp_path, 2 * EPS0)
    assert "stiffest contact's tangent stiffness" not in out
    assert "ERROR" not in out and "Loop time" in out
