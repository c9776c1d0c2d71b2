"""The batched loop's two ways through a list of 4-7 pairs per atom give the same results bit for bit.

On such a list (a flow, a loose packing) the batched loop of gran/hooke/stickslip
runs over the list's pairs or over its atoms, whichever it timed faster on the
list (src/pair_gran_hooke_stickslip.h, LoopTrial): the choice depends on the
machine's timing, so the results must not.  Both gather the same contacts into
the same batches in the same order, and the forces of an atom's consecutive
contacts are summed before they are added, so every sum is the same: the
trajectories must be equal bit for bit, whatever the loop.
GRANWAVE_LIST_LOOP=atoms or pairs fixes the loop; unset, the run times both (a
block of passes of each at its start and again later), so it runs both.

Scene: stacked square layers, the loose lattice of test_batch_paths (6x6x6
spheres, +-0.1 % polydisperse, in contact within each layer: spacing 2a (1 - 1e-3))
with its layers 2.4a apart, random velocities of 0.3 m/s and spins that open and close
contacts and make them slide.  With a skin of a (cutoff 3a), each atom's half
list holds its 2 in-plane contacts, the sphere above (0.4a apart) and 2 of its 4
in-plane diagonal neighbours (2.83a): 5 pairs per atom, 2 of 5 in contact, where
the loop over the atoms could mispredict more than a quarter of a branch per pair
(1/5 + 0.4: the lists the loop times).
"""
import numpy as np
import pytest

from lammps_run import DENSITY, RADIUS, run_lammps
from helpers import read_dump, write_sphere_data
from test_batch_paths import FIELDS, SCRIPT, loose_lattice_scene

SKIN = RADIUS


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("list_loop_choice")
    x, diameter, box, v, w, boundary, newton, coeffs, extra = loose_lattice_scene(2.4 * RADIUS, seed=17)
    write_sphere_data(root / "one.data", x, diameter, DENSITY, box, v, w)
    script = SCRIPT.format(boundary=boundary, newton=newton, data=root / "one.data",
                           style="gran/hooke/stickslip", coeffs=coeffs, extra=extra, steps=1500)
    script = script.replace("neighbor 0.0002 bin", f"neighbor {SKIN!r} bin")
    out = {}
    for loop in ("timed", "atoms", "pairs"):
        d = root / loop
        text = run_lammps(script, d, env={"GRANWAVE_LIST_LOOP": "" if loop == "timed" else loop})
        atoms = read_dump(d / "atoms.dump")[-1][1]
        out[loop] = {"state": np.stack([atoms[c] for c in FIELDS], axis=1), "contacts": atoms["c_contacts"],
                     "text": text,
                     "neighbors": [int(ln.split("=")[1]) for ln in text.splitlines()
                                   if ln.startswith("Total # of neighbors")]}
    return out


def test_the_list_is_one_the_loop_times(runs):
    timed = runs["timed"]
    n = len(timed["contacts"])
    ppa = timed["neighbors"][-1] / n
    in_contact = timed["contacts"].sum() / 2 / timed["neighbors"][-1]
    assert 4 <= ppa < 8, ppa
    # FLAT_TRIAL_MISPREDICTED: one loop exit per atom and the rarer of contact or not
    assert 1 / ppa + min(in_contact, 1 - in_contact) > 0.25, (ppa, in_contact)
    assert "GRANWAVE_LIST_LOOP=atoms" in runs["atoms"]["text"]
    assert "GRANWAVE_LIST_LOOP=pairs" in runs["pairs"]["text"]
    assert "GRANWAVE_LIST_LOOP" not in timed["text"]


@pytest.mark.parametrize("loop", ["atoms", "pairs"])
def test_either_loop_gives_the_timed_run_bit_for_bit(runs, loop):
    np.testing.assert_array_equal(runs[loop]["state"], runs["timed"]["state"])
    np.testing.assert_array_equal(runs[loop]["contacts"], runs["timed"]["contacts"])
