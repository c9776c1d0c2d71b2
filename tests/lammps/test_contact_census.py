"""`compute pair gran/hooke/stickslip`: [1] sliding contacts, [2] contacts,
[3] contacts whose law the scalar code evaluated.

A frictional FCC block (ends held, the middle sheared by an initial velocity
field) run so that some contacts slide (mu small) and some open.  At the
last step the census must equal, exactly (they are counts):
- [2]: the overlapping pairs found by brute force over the dumped positions
  and radii (periodic in x and y), the definition of a contact in eq. 1;
- [1]: the pairs whose stick/slip state (the pair style's single(), value 7
  of compute pair/local) is sliding.
This holds on 1 and 2 ranks, newton on and off (a pair across ranks is in
both ranks' lists with newton off and counts 1/2 on each).
[3]: with one atom type the batched loop evaluates a contact's law in the
vectorised pass, which leaves a state of 0 (sticking), unless its spring is
tilted or it slides; those it redoes with the scalar law.  So every contact
sliding after the step was done by the scalar law: [1] <= [3] <= [2].  The
scalar loop (pair_style ... loop scalar) does every contact: [3] = [2].
"""
import numpy as np
import pytest

from lammps_run import run_lammps
from helpers import read_dump

SCRIPT = """
units si
atom_style sphere
atom_modify map array
comm_modify vel yes
newton {newton}
boundary p p f
lattice custom 1.998e-3 a1 1 0 0 a2 0 1 0 a3 0 0 1.4142135623730951 basis 0 0 0 basis 0.5 0.5 0.5
region box block 0 4 0 4 -0.4 11.6
create_box 1 box
create_atoms 1 box
set type 1 diameter 2e-3
set type 1 density 2000
pair_style gran/hooke/stickslip loop {loop}
pair_coeff * * 1e5 0 1e5 0 0.002 0.001
neighbor 1e-4 bin
region lo block INF INF INF INF INF 0.5
region hi block INF INF INF INF 10.5 INF
group lo region lo
group hi region hi
group ends union lo hi
group mobile subtract all ends
fix integrate mobile nve/sphere
fix hold ends setforce 0 0 0
velocity ends set 0 0 0
velocity mobile set 0 0 0
variable vx atom 0.02*sin(0.7*z/1.998e-3)
variable vz atom 0.005*cos(1.3*z/1.998e-3+x/1.998e-3)
velocity mobile set v_vx NULL v_vz
timestep 3e-7
compute census all pair gran/hooke/stickslip
compute pl all pair/local p7
dump contacts all local 400 contacts.dump c_pl
dump_modify contacts format float %.3g
dump atoms all custom 400 atoms.dump id x y z radius
dump_modify atoms format float %.17g
thermo_style custom step c_census[1] c_census[2] c_census[3]
thermo_modify format float %.6f
thermo 400
run 400
"""


LX = LY = 4 * 1.998e-3    # the periodic box: 4 lattice cells


def brute_force_contacts(atoms):
    x = np.column_stack([atoms["x"], atoms["y"], atoms["z"]])
    r = atoms["radius"]
    lx, ly = LX, LY
    d = x[:, None, :] - x[None, :, :]
    d[..., 0] -= lx * np.round(d[..., 0] / lx)
    d[..., 1] -= ly * np.round(d[..., 1] / ly)
    dist = np.sqrt((d**2).sum(-1))
    touch = dist < r[:, None] + r[None, :]
    np.fill_diagonal(touch, False)
    return int(touch.sum() // 2)


@pytest.mark.parametrize("nprocs,newton,loop", [(1, "on", "auto"), (1, "off", "auto"), (2, "on", "auto"),
                                                (2, "off", "auto"), (1, "on", "scalar"), (2, "off", "scalar")])
def test_census_counts_contacts_and_sliding(tmp_path, nprocs, newton, loop):
    out = run_lammps(SCRIPT.format(newton=newton, loop=loop), tmp_path, nprocs=nprocs)
    rows = [l.split() for l in out.splitlines() if l.strip().startswith("400 ")]
    sliding, contacts, scalar_law = float(rows[-1][1]), float(rows[-1][2]), float(rows[-1][3])
    step, atoms = read_dump(tmp_path / "atoms.dump")[-1]
    assert step == 400
    n_contacts = brute_force_contacts(atoms)
    n_sliding = int(read_dump(tmp_path / "contacts.dump")[-1][1]["c_pl"].sum())
    assert contacts == n_contacts
    assert sliding == n_sliding
    # the scene must exercise both: contacts opened and contacts sliding
    assert 0 < n_sliding < n_contacts < 6 * len(atoms["x"])
    if loop == "auto":
        assert sliding <= scalar_law <= contacts
        assert scalar_law < contacts    # most contacts stick: the vectorised pass did them
    else:
        assert scalar_law == contacts
