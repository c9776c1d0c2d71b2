"""What the plugin relies on in LAMMPS, checked on every tested version.

- Neighbour lists and cutoffs: a polydisperse packing of two atom types of
  different sizes (plus a third type that has no atoms) gives, at run 0, the
  forces of eq. 1 summed over every overlapping pair found by brute force,
  with neighbor bin and multi (types as collections, and collection/interval
  by size), newton on and off, 1 and 2 ranks.  A contact missing from a list
  changes a force by kn delta, far above the round-off tolerance.
- Cutoffs that must hold when radii change: a pair_coeff / pair_style
  cutoff is used, a radius grown past the cutoff by fix adapt stops the run
  with an error naming the types, and write_data / read_data and restart
  files keep the cutoffs.
- Plugin registration: `plugin load` twice, `clear` then `plugin load`,
  and `plugin unload` of each style (also while it is in use).
"""
import math
from pathlib import Path

import numpy as np
import pytest

from lammps_run import PLUGIN, lammps_error, lammps_version, run_lammps
from helpers import read_dump, write_sphere_data

KN = 1e5
# bidisperse packing: big spheres (type 1) on a simple cubic lattice, small
# ones (type 2) at the cube centres; radii spread over a range each
SPACING = 1.98e-3        # m, lattice constant of the big spheres
BIG = (0.99e-3, 1.0e-3)  # radius range: big-big overlaps 0 .. 0.02 mm
SMALL = (0.712e-3, 0.73e-3)   # centre to corner sqrt(3)/2 SPACING = 1.7147 mm


def bidisperse(cells=4, seed=7):
    rng = np.random.default_rng(seed)
    grid = np.array([(i, j, k) for i in range(cells) for j in range(cells)
                     for k in range(cells)], float)
    big = grid * SPACING + rng.uniform(-5e-6, 5e-6, grid.shape)
    small = (grid + 0.5) * SPACING + rng.uniform(-5e-6, 5e-6, grid.shape)
    x = np.vstack([big, small])
    radius = np.concatenate([rng.uniform(*BIG, len(big)), rng.uniform(*SMALL, len(small))])
    types = np.array([1] * len(big) + [2] * len(small))
    box = [(-0.5 * SPACING, (cells - 0.5) * SPACING)] * 3
    return x, radius, types, box


def reference_forces(x, radius, box):
    """Eq. 1 without damping, f_i = sum_j kn delta n, over all overlapping
    pairs of a periodic box (minimum image), by brute force."""
    length = np.array([hi - lo for lo, hi in box])
    f = np.zeros_like(x)
    contacts = 0
    for i in range(len(x)):
        d = x[i] - x
        d -= length * np.round(d / length)
        r = np.sqrt((d * d).sum(axis=1))
        overlap = radius[i] + radius - r
        touching = (overlap > 0) & (np.arange(len(x)) != i)
        contacts += int(touching.sum())
        f[i] = (KN * overlap[touching, None] * d[touching] / r[touching, None]).sum(axis=0)
    return f, contacts // 2


NEIGHBOR = {
    "bin": "neighbor 1e-4 bin",
    "multi": "neighbor 1e-4 multi",
    # collections by size: small (diameter <= 1.5 mm) and big
    "multi-interval": "neighbor 1e-4 multi\nneigh_modify collection/interval 2 1.5e-3 2.1e-3",
}


def forces_against_reference(tmp_path, pair, neighbor="neighbor 1e-4 bin", newton="on", nprocs=1,
                             ntypes=2):
    """run 0 on the bidisperse packing: LAMMPS' per-atom forces and eq. 1 by brute force."""
    x, radius, types, box = bidisperse()
    write_sphere_data(tmp_path / "packing.data", x, 2 * radius, 2000.0, box, ntypes=ntypes, types=types)
    run_lammps(f"""
units si
atom_style sphere
atom_modify map array
boundary p p p
newton {newton}
comm_modify vel yes
read_data packing.data
{pair}
{neighbor}
fix integrate all nve/sphere
run 0
write_dump all custom forces.dump id fx fy fz modify sort id format float %20.15g
""", tmp_path, nprocs=nprocs)
    f_ref, contacts = reference_forces(x, radius, box)
    _, snap = read_dump(tmp_path / "forces.dump")[0]
    return np.column_stack([snap["fx"], snap["fy"], snap["fz"]]), f_ref, contacts, len(x)


@pytest.mark.parametrize("neighbor,newton,nprocs", [
    ("bin", "on", 1), ("multi", "on", 1), ("multi", "off", 2),
    ("multi-interval", "on", 2), ("bin", "off", 2)])
def test_every_contact_is_in_the_neighbor_list(tmp_path, neighbor, newton, nprocs):
    # a third atom type without atoms
    f, f_ref, contacts, n = forces_against_reference(
        tmp_path, f"pair_style gran/hooke/stickslip\npair_coeff * * kn {KN}", NEIGHBOR[neighbor],
        newton, nprocs, ntypes=3)
    # every big sphere touches some of its 6 big and 8 small neighbours
    assert contacts > 6 * n // 2 * 0.5
    # round-off: delta = a_i + a_j - r loses digits to cancellation (r/delta <= 2e4
    # for overlaps >= 1e-7 m: ~1e-16 * 2e4 * 14 terms of kn delta); 1e-9 of
    # kn x 0.03 mm is far above that and far below the kn delta >= 1e-2 N of a
    # missing contact
    np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-9 * KN * 0.03e-3)


def test_pair_hybrid_with_a_stock_granular_style(tmp_path):
    # ours for 1-1 and 2-2, the stock gran/hooke for 1-2 with the same eq. 1
    # (kn = 1e5 N/m, no damping, no friction): the forces are eq. 1 over
    # every overlapping pair, from two skip lists
    f, f_ref, _, _ = forces_against_reference(tmp_path, f"""
pair_style hybrid gran/hooke/stickslip gran/hooke {KN} NULL 0 NULL 0 0
pair_coeff 1 1 gran/hooke/stickslip kn {KN}
pair_coeff 2 2 gran/hooke/stickslip kn {KN}
pair_coeff 1 2 gran/hooke""")
    np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-9 * KN * 0.03e-3)
    assert np.abs(f_ref).max() > 1.0    # N: the 1-2 contacts carry most of it


def cutoff_script(style_args="", coeff_extra="", adapt=""):
    x, radius, types, box = bidisperse(cells=3)
    return x, radius, types, box, f"""
units si
atom_style sphere 1
atom_modify map array
boundary p p p
comm_modify vel yes
read_data packing.data
pair_style gran/hooke/stickslip {style_args}
pair_coeff * * kn {KN} {coeff_extra}
neighbor 1e-4 bin
fix integrate all nve/sphere
{adapt}
"""


def test_fix_deposit_into_an_empty_box(tmp_path):
    # the box is empty at setup: the cutoff comes from fix deposit's radius
    # (atoms of radius 0.5, LAMMPS' default: cutoff 1 + skin 0.2); the particles
    # land on a wall and on each other (40 spheres cover 31.4 > 16 of the 4 x 4
    # floor: they must pile) without passing through: overlaps stay
    # below a head-on impact at the fall speed (as in test_dropin.py)
    out = run_lammps("""
units lj
atom_style sphere
boundary p p fm
comm_modify vel yes
region box block 0 4 0 4 0 20
create_box 1 box
pair_style gran/hooke/stickslip
pair_coeff * * kn 2000 gamman 5 kt 571.4 mu 0.5
neighbor 0.2 bin
neigh_modify delay 0
fix integrate all nve/sphere
fix gravity all gravity 1.0 vector 0 0 -1
fix floor all wall/gran hooke/history 2000 NULL 20 NULL 0.5 0 zplane 0 NULL
region slab block 0 4 0 4 15 20
fix drop all deposit 40 1 100 4242 region slab near 1.0 vz -1 -1 attempt 100 id max
timestep 0.001
thermo 2000
run 12000
write_dump all custom end.dump id type x y z radius modify sort id format float %20.15g
""", tmp_path)
    assert "master list distance cutoff = 1.2" in out
    assert "Communication cutoff is 0.0" not in out
    _, snap = read_dump(tmp_path / "end.dump")[0]
    assert len(snap["x"]) == 40
    x = np.column_stack([snap["x"], snap["y"], snap["z"]])
    r = snap["radius"]
    # deposited at up to z = 20 with vz = -1, g = 1: v = sqrt(1 + 2 g 20); head-on 2 v
    v_rel = 2 * math.sqrt(1.0 + 2 * 1.0 * 20.0)
    bound = v_rel * math.sqrt((math.pi / 12) / 2000.0)
    worst = 0.0
    for i in range(len(r) - 1):
        d = x[i + 1:] - x[i]
        d[:, :2] -= 4.0 * np.round(d[:, :2] / 4.0)
        worst = max(worst, float((r[i] + r[i + 1:] - np.sqrt((d * d).sum(axis=1))).max()))
    assert 0 < worst < bound, f"overlap {worst:.3g}, bound {bound:.3g}"
    assert snap["z"].min() > 0.5 - bound    # resting on the floor, not through it


GROW = "variable d equal 1.46e-3+1e-6*step\nfix grow all adapt 1 atom diameter v_d reset no\n"


def test_a_radius_grown_past_the_cutoff_stops_the_run(tmp_path):
    # fix adapt sets every diameter to 1.46 mm + 1 um per step.  Automatic
    # cutoffs from the setup radii (big <= 1 mm, small <= 0.73 mm): the
    # radii of type 2 outgrow their 0.73 mm within the first steps
    x, radius, types, box, script = cutoff_script(adapt=GROW)
    write_sphere_data(tmp_path / "packing.data", x, 2 * radius, 2000.0, box, ntypes=2, types=types)
    line = lammps_error(script + "run 2000\n", tmp_path)
    assert "gran/hooke/stickslip" in line and "exceeds the cutoff" in line
    assert "fix adapt" in line and "cutoff <cutoff>" in line


def test_an_explicit_cutoff_holds_for_growing_radii(tmp_path):
    # a global cutoff of 2.3 mm holds the grown diameters (2.06 mm at step 600);
    # the contacts of the grown spheres, beyond the automatic cutoffs, are all
    # there: the forces are those of eq. 1 over every overlapping pair
    # LAMMPS' size neighbor lists take the radii of the last list build: with
    # radii that grow faster than the skin, rebuild on every step
    x, radius, types, box, script = cutoff_script(style_args="2.3e-3", adapt=GROW)
    write_sphere_data(tmp_path / "packing.data", x, 2 * radius, 2000.0, box, ntypes=2, types=types)
    out = run_lammps(script + """
neigh_modify every 1 delay 0 check no
run 600
write_dump all custom grown.dump id x y z radius fx fy fz modify sort id format float %20.15g
""", tmp_path)
    assert "master list distance cutoff = 0.0024" in out    # 2.3 mm + skin 0.1 mm
    _, snap = read_dump(tmp_path / "grown.dump")[0]
    assert snap["radius"].min() == pytest.approx(1.03e-3, rel=1e-12)
    grown = np.column_stack([snap["x"], snap["y"], snap["z"]])
    f_ref, contacts = reference_forces(grown, snap["radius"], box)
    assert contacts > 0
    f = np.column_stack([snap["fx"], snap["fy"], snap["fz"]])
    # same round-off bound as above, with overlaps up to 0.1 mm
    np.testing.assert_allclose(f, f_ref, rtol=0, atol=1e-9 * KN * 0.1e-3)


@pytest.mark.parametrize("read", ["data", "restart"])
def test_a_pair_cutoff_is_kept_in_data_and_restart_files(tmp_path, read):
    x, radius, types, box, script = cutoff_script(coeff_extra="cutoff 2.2e-3")
    write_sphere_data(tmp_path / "packing.data", x, 2 * radius, 2000.0, box, ntypes=2, types=types)
    out = run_lammps(script + "run 0\nwrite_data out.data pair ij\nwrite_restart out.restart\n",
                     tmp_path)
    assert "master list distance cutoff = 0.0023" in out
    coeffs = (tmp_path / "out.data").read_text().split("PairIJ Coeffs")[1]
    assert coeffs.count("cutoff 0.0022") == 3    # pairs 1 1, 1 2, 2 2
    command = {"data": "units si\natom_style sphere\npair_style gran/hooke/stickslip\nread_data out.data",
               "restart": "read_restart out.restart"}[read]
    out = run_lammps(command + "\ncomm_modify vel yes\nneighbor 1e-4 bin\nrun 0\n", tmp_path,
                     check=False)
    if read == "data" and "Fix command before simulation box is defined" in out:
        # LAMMPS 29 Sep 2021: a granular pair style (ours and the stock ones) creates
        # its history fix at once, so it cannot precede read_data
        version = lammps_version()
        assert version < 20250204, f"LAMMPS {version}: {out[-2000:]}"
        pytest.skip(f"LAMMPS {version}: a granular pair_style before read_data stops with "
                    "'Fix command before simulation box is defined' (the style creates its history "
                    "fix at once); the cutoff kept in a data file is not testable here")
    assert "ERROR" not in out, out[-2000:]
    assert "master list distance cutoff = 0.0023" in out, read


def test_plugin_load_twice_clear_and_unload(tmp_path):
    from lammps_run import two_sphere_script, RADIUS
    scene = two_sphere_script(1.9 * RADIUS, coeffs="kn 1e5 kt 2e4 mu 0.5") + """
unfix integrate
group source id 1
group rest id 2
fix integrate rest nve/sphere
compute layers all stress/layer dim x spacing 1e-3 nlayers 4
fix source source wave/source step 1e-6
run 5
"""
    # loading twice is harmless: the second registration is ignored
    out = run_lammps(f"plugin load {PLUGIN}\n" + scene, tmp_path / "twice")
    assert out.count("model friction with tangential spring") == 1
    # clear, then load again and run the same scene
    out = run_lammps(scene + f"clear\nplugin load {PLUGIN}\n" + scene, tmp_path / "clear")
    assert out.count("model friction with tangential spring") == 2
    # clear alone: LAMMPS 4 Jul 2026 keeps plugin styles registered across clear
    # (plugin_restore); earlier versions unload them with the rest of the state
    out = run_lammps(scene + "clear\n" + scene, tmp_path / "clear-only", check=False)
    kept = "ERROR" not in out and out.count("model friction with tangential spring") == 2
    dropped = "Unrecognized pair style 'gran/hooke/stickslip'" in out
    if lammps_version() >= 20260704:
        assert kept
    elif lammps_version() <= 20250204:
        assert dropped
    else:    # a release between the two tested ones: either, but one of them
        assert kept or dropped, out[-2000:]
    # unload every style, while in use: LAMMPS deletes the instances, then the
    # styles are unknown; loading again brings them back
    unload = """
plugin unload pair gran/hooke/stickslip
plugin unload pair gran/hertz/stickslip
plugin unload fix wave/source
plugin unload compute stress/layer
plugin unload fix GRANWAVE/NEIGH_HISTORY
"""
    out = run_lammps(scene + unload + "pair_style gran/hooke/stickslip\n", tmp_path / "unload",
                     check=False)
    assert "Unrecognized pair style 'gran/hooke/stickslip'" in out
    out = run_lammps(scene + unload + f"clear\nplugin load {PLUGIN}\n" + scene, tmp_path / "reload")
    assert out.count("model friction with tangential spring") == 2


def test_a_restart_of_another_law_stops_with_a_named_error(tmp_path):
    # the restart holds the law's name and coefficient count; a file whose law
    # name differs (patched here) is refused with both named
    x, radius, types, box, script = cutoff_script()
    write_sphere_data(tmp_path / "packing.data", x, 2 * radius, 2000.0, box, ntypes=2, types=types)
    run_lammps(script + "run 0\nwrite_restart good.restart\n", tmp_path)
    data = (tmp_path / "good.restart").read_bytes()
    assert data.count(b"mouraille-luding-2006") == 1
    (tmp_path / "other.restart").write_bytes(data.replace(b"mouraille-luding-2006", b"another-law-20xx-abcd"))
    line = lammps_error("read_restart other.restart\n", tmp_path)
    assert "holds 6 coefficients of the law 'another-law-20xx-abcd'" in line
    assert "reads 6 of 'mouraille-luding-2006'" in line
