"""Same trajectories on 1 and 2 MPI ranks, with newton on and off, and across a restart.

Scene: a periodic 4x4x4-cell FCC block (256 spheres, slightly polydisperse,
compressed to overlaps ~2 um) with random velocities (0.3 m/s rms) and spins,
low friction (mus = 0.2, mud = 0.1) so that contacts slide, stick and open
during the run; contacts cross the periodic boundaries everywhere and the
mid-plane between the two ranks' subdomains.

"Same to round-off": runs that differ only in the order of floating-point sums
(atom order, ghost pairs computed on both sides with newton off, processor
split) drift apart from ~1e-16 as the chaotic dynamics amplifies round-off.
The scale of that drift is measured by a reference run of the same physics
with the atoms stored in another order (a shuffled data file); the other runs
must stay within 10x of it (the maximum over 256 atoms of a random growth
scatters by ~2x between realisations).  A real error, such as a torque or a
history value missing on a ghost pair, changes trajectories at 1e-6 or more.

Two atom types with the same coefficients run the force loop for several types
(scalar) instead of the batched, vectorised one-type loop: the same to round-off.

Restart: write_restart at step 750 and read_restart in a new process equals
the same run split at step 750 (`run 750` twice) bit for bit, positions,
velocities, spins and every contact's stick/slip state, with sliding contacts
at the restart; and it equals the uninterrupted run to round-off.  The scene
is undamped: with damping, the setup of any new run in LAMMPS evaluates the
dashpots with the full-step instead of the half-step velocities (as for every
velocity-dependent pair style), a physical-size difference, not round-off.
"""
import re

import numpy as np
import pytest

from lammps_run import DENSITY, RADIUS, run_lammps
from helpers import (STATE_FIELDS, assert_within_round_off, atom_state, fcc_positions, read_dump, thermo,
                     write_shuffled_data, write_sphere_data)

STEPS = 1500
HALF = STEPS // 2
FIELDS = STATE_FIELDS

HEAD = """
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
newton {newton}
comm_modify vel yes
read_data {data}
pair_style gran/hooke/stickslip
pair_coeff * * kn 1e5 gamman 0 kt 28571.4 gammat 0 mus 0.2 mud 0.1
neighbor 0.0002 bin
timestep 2e-7
"""
# (atom_modify sort 0: LAMMPS' spatial sort would reorder atoms every 1000 steps;
# off, the atom order stays that of the data file, which the shuffled run changes)
COMMON = """
fix integrate all nve/sphere
compute contact all pair/local p7
compute ids all property/local patom1 patom2
compute vir all pressure NULL virial
thermo_style custom step pe c_vir[1] c_vir[2] c_vir[3] c_vir[4] c_vir[5] c_vir[6]
thermo_modify format float %.17g
thermo 100
"""
# energy and global virial every 100 steps (the batched loop tallies them with
# ev_tally_xyz's halves for ghost pairs with newton off; the scalar loop for two types)
THERMO = ["PotEng"] + [f"c_vir[{k}]" for k in range(1, 7)]
RUN_DIR = {"base": "base", "shuffled": "shuffled", "newton off": "n1off", "2 ranks": "n2on",
           "2 ranks newton off": "n2off", "two types": "types2"}
FINAL = """
dump atoms all custom 1 atoms.dump id xu yu zu vx vy vz omegax omegay omegaz
dump_modify atoms format float %.17g sort id
dump contacts all local 1 contacts.dump c_ids[1] c_ids[2] c_contact
dump_modify contacts format float %.17g
run 0
"""


def write_scene(directory):
    """The data file, and the same with the Atoms lines in another order."""
    rng = np.random.default_rng(2024)
    spacing = 2 * RADIUS * (1 - 1e-3)
    x, box = fcc_positions((4, 4, 4), spacing)
    count = len(x)
    diameter = 2 * RADIUS * (1 + 2e-3 * (rng.random(count) - 0.5))    # +-0.1%
    v = rng.normal(size=(count, 3)) * 0.3 / np.sqrt(3)
    v -= v.mean(axis=0)
    w = rng.normal(size=(count, 3)) * 0.3 / RADIUS / np.sqrt(3)
    write_sphere_data(directory / "block.data", x, diameter, DENSITY, box, v, w)
    write_shuffled_data(directory / "block.data", directory / "shuffled.data", count, rng)
    return box


def state(directory):
    """Final per-atom arrays by group and the contacts {(id_lo, id_hi): sliding}."""
    atoms = read_dump(directory / "atoms.dump")[-1][1]
    out = atom_state(atoms)
    out["ids"] = atoms["id"]
    contacts = read_dump(directory / "contacts.dump")[-1][1]
    out["contacts"] = contacts_of(contacts)
    return out


def contacts_of(local):
    pairs = {}
    for a, b, s in zip(local["c_ids[1]"], local["c_ids[2]"], local["c_contact"]):
        pairs[(int(min(a, b)), int(max(a, b)))] = s    # with newton off a pair may come twice
    return pairs


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("parallel")
    box = write_scene(root)
    out = {}

    def go(name, script, nprocs=1):
        d = root / name
        out[name] = run_lammps(script, d, nprocs=nprocs)
        return d

    serial = HEAD.format(newton="on", data=root / "block.data") + COMMON
    dirs = {
        "base": go("base", serial + f"run {STEPS}\n" + FINAL),
        "shuffled": go("shuffled", HEAD.format(newton="on", data=root / "shuffled.data")
                       + COMMON + f"run {STEPS}\n" + FINAL),
        "newton off": go("n1off", HEAD.format(newton="off", data=root / "block.data") + COMMON
                         + f"run {STEPS}\n" + FINAL),
        "2 ranks": go("n2on", serial + f"run {STEPS}\n" + FINAL, nprocs=2),
        "2 ranks newton off": go("n2off", HEAD.format(newton="off", data=root / "block.data")
                                 + COMMON + f"run {STEPS}\n" + FINAL, nprocs=2),
        "split": go("split", serial + f"run {HALF}\nrun {STEPS - HALF}\n" + FINAL),
        # half the atoms of a second type with the same coefficients: the force loop
        # for several types (scalar) instead of the batched one-type loop
        "two types": go("types2", serial.replace(
            "read_data " + str(root / "block.data"),
            "read_data " + str(root / "block.data") + " extra/atom/types 1\n"
            "set type 1 type/fraction 2 0.5 4242") + f"run {STEPS}\n" + FINAL),
    }
    first = go("restart1", serial + f"""
dump contacts all local {HALF} contacts.dump c_ids[1] c_ids[2] c_contact
run {HALF}
write_restart state.restart
""")
    dirs["restarted"] = go("restart2", f"""
atom_modify map array sort 0 0.0
read_restart {first}/state.restart
comm_modify vel yes
neighbor 0.0002 bin
""" + COMMON + f"run {STEPS - HALF}\n" + FINAL)
    states = {name: state(d) for name, d in dirs.items()}
    at_restart = contacts_of(read_dump(first / "contacts.dump")[-1][1])
    return states, out, at_restart, box


def test_scene_exercises_boundaries_and_friction(runs):
    states, out, at_restart, box = runs
    base = states["base"]
    length = box[0][1] - box[0][0]
    x = dict(zip(base["ids"].astype(int), base["positions"]))
    pairs = list(base["contacts"])
    d = np.array([x[a] - x[b] for a, b in pairs])
    # ~6 contacts per sphere, of which some cross the periodic box and the rank boundary
    assert len(pairs) > 3 * len(x)
    assert np.any(np.abs(d) > length / 2), "no contact through a periodic boundary"
    # the two ranks split the cubic box in half along one axis
    grid = [int(g) for g in re.search(r"(\d) by (\d) by (\d) MPI processor grid",
                                      out["n2on"]).groups()]
    axis = grid.index(2)
    xi = np.array([(x[a][axis] - box[axis][0]) % length for a, b in pairs])
    xj = np.array([(x[b][axis] - box[axis][0]) % length for a, b in pairs])
    assert np.any((xi < length / 2) != (xj < length / 2)), "no contact across the ranks"
    # sliding and sticking contacts at the end and at the restart
    for contacts in (base["contacts"], at_restart):
        slid = sum(contacts.values())
        assert 5 <= slid < len(contacts)


@pytest.mark.parametrize("name", ["newton off", "2 ranks", "2 ranks newton off", "restarted",
                                  "two types"])
def test_trajectory_equals_serial_to_round_off(runs, name):
    states = runs[0]
    base, other, shuffled = states["base"], states[name], states["shuffled"]
    for group in FIELDS:
        assert np.abs(shuffled[group] - base[group]).max() > 0    # the shuffled run does differ
        assert_within_round_off(base[group], other[group], shuffled[group], f"{name} {group}")
    # the same contacts with the same stick/slip states (no decision was within
    # the ~1e-10 relative round-off of its Coulomb limit)
    assert other["contacts"] == base["contacts"]


def test_restart_equals_split_run_exactly(runs):
    # bitwise on purpose: the restart file holds every double exactly and the
    # restarted run rebuilds the same atom order, lists and history, so it does
    # the same operations in the same order as the run split at the same step
    # (true on all three tested LAMMPS versions); any difference is lost state
    states = runs[0]
    restarted, split = states["restarted"], states["split"]
    for group in FIELDS:
        np.testing.assert_array_equal(restarted[group], split[group])
    assert restarted["contacts"] == split["contacts"]


@pytest.mark.parametrize("name", ["newton off", "2 ranks", "2 ranks newton off", "two types"])
def test_energy_and_virial_equal_serial_to_round_off(runs, name):
    out = runs[1]
    table = {key: thermo(out[RUN_DIR[key]], 0) for key in ("base", "shuffled", name)}
    for column in THERMO:
        base, other, shuffled = (table[key][column] for key in ("base", name, "shuffled"))
        assert len(base) == len(other) > 1
        assert_within_round_off(base, other, shuffled, f"{name} {column}", floor=1e-15)
