"""A dilute list after a run that changed the atoms: the force loop's pairs made again.

The force loops run a dilute list (fewer than 4 pairs per atom: a gas, a loose
packing) over a copy of its pairs, made again when the list is new.  LAMMPS
counts the list's builds per run (each run's init resets the count), so the
first list of a run carries the count of the last run's first list; between two
runs the atoms can be deleted, added or reordered (delete_atoms, create_atoms,
the sort at setup after change_box).  Here a scene runs 2 steps, loses every
seventh atom (delete_atoms moves the last atoms into the holes) and runs 2
steps; the same atoms read afresh from the restart file written after the
deletion (with their contact history) must give the same forces and torques.  The gas (1.6 pairs per atom, a few in
contact: the loop branches on contact or not) and the loose lattice (3 pairs per
atom, two thirds in contact: each batch's contacts found first), each with the
batched and the scalar loop.

Tolerance: both decks start from the same positions, velocities, spins and
contact history (the restart file holds them bit for bit).  They can differ where the two lists hold a pair the other way round or
through another periodic image: the ghost's coordinate x + L rounds to within
eps L / 2 (L the box length), so each contact's overlap is the same to about
2 eps L and its force to kn 2 eps L (kt <= kn: the tangential spring of two
steps is smaller still); an atom sums at most 12 contacts, and the order of that
sum adds ~12 eps of its largest force.  So |df| <= 24 eps kn L + 12 eps |f|_max
and |dtorque| <= a_max of that.  A pair of the old atoms' indices gives forces
wrong by their own size (0.1-1 N here, against a bound of ~1e-11 N).
"""
import numpy as np
import pytest

from lammps_run import DENSITY, run_lammps
from helpers import read_dump, write_sphere_data
from test_batch_paths import gas_scene, loose_lattice_scene

HEAD = """
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary {boundary}
newton {newton}
read_data {data}
pair_style gran/hooke/stickslip loop {loop}
pair_coeff * * {coeffs}
"""
# after read_restart too (the file holds the rest: the style, its coefficients, the history)
RUN = """
comm_modify vel yes
neighbor 0.0002 bin
timestep 2e-7
fix integrate all nve/sphere
thermo 0
"""
# thermo 0: energy steps are the first and last only, so step 1 of each run 2 runs the
# loops without tallies (the scalar loop runs a dilute list over its pairs only then)
TAIL = """
run 2
write_dump all custom forces.dump id fx fy fz tqx tqy tqz modify format float %.17g sort id
"""
DELETE = """
run 2
group gone id 1:{n}:7
delete_atoms group gone compress no
write_restart after.restart
"""
COLUMNS = ["fx", "fy", "fz", "tqx", "tqy", "tqz"]


@pytest.mark.parametrize("loop", ["auto", "scalar"])
@pytest.mark.parametrize("scene", ["gas", "loose lattice"])
def test_forces_after_atoms_were_deleted_between_runs(tmp_path, scene, loop):
    x, diameter, box, v, w, boundary, newton, coeffs, _ = {"gas": gas_scene,
                                                           "loose lattice": loose_lattice_scene}[scene]()
    if scene == "gas":    # closer by 1 %: spheres placed 2.01 a or more apart, some of them now touch
        x, box = 0.99 * x, [(0.99 * lo, 0.99 * hi) for lo, hi in box]
    write_sphere_data(tmp_path / "one.data", x, diameter, DENSITY, box, v, w)
    head = dict(boundary=boundary, newton=newton, coeffs=coeffs, loop=loop)
    changed = tmp_path / "changed"
    run_lammps(HEAD.format(data=tmp_path / "one.data", **head) + RUN + DELETE.format(n=len(x)) + TAIL, changed)
    fresh = tmp_path / "fresh"
    run_lammps(f"read_restart {changed / 'after.restart'}\n" + RUN + TAIL, fresh)
    a = read_dump(changed / "forces.dump")[-1][1]
    b = read_dump(fresh / "forces.dump")[-1][1]
    np.testing.assert_array_equal(a["id"], b["id"])
    assert len(a["id"]) == len(x) - len(range(1, len(x) + 1, 7))
    eps = np.finfo(float).eps
    kn = float(coeffs.split()[coeffs.split().index("kn") + 1])
    length = max(hi - lo for lo, hi in box)
    force_max = np.abs(np.stack([b[c] for c in COLUMNS[:3]])).max()
    assert force_max > 0, f"{scene}: no contact forces to compare"
    bound = 24 * eps * kn * length + 12 * eps * force_max
    for group, lever in ((COLUMNS[:3], 1.0), (COLUMNS[3:], diameter.max() / 2)):
        diff = np.abs(np.stack([a[c] - b[c] for c in group])).max()
        assert diff <= lever * bound, f"{scene} loop {loop} {group}: {diff:.3g} against {lever * bound:.3g}"
