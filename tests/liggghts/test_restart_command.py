"""LIGGGHTS 3.8 keeps the springs and stick/slip states of 'tangential
stickslip' in restart files written by the write_restart command after a run.

LIGGGHTS' write_restart command calls setup_pre_exchange() before it remaps
and exchanges the atoms, and its FixContactHistory copies the neighbour
lists' history into the per-atom arrays there, only when the pair computed
forces since the last copy: the lists still match the atoms then.  (LAMMPS'
FixNeighHistory copies after the remap instead, which is what
src/fix_neigh_history_granwave.h mends for the LAMMPS plugin.)

The scene of tests/lammps/test_write_restart.py: a periodic FCC block of 256
spheres with atoms on the box faces, radii spread by +-0.2 %, random
velocities (1 m/s rms) and spins, kn 2e5, kt 6e4, mus 0.5, mud 0.2, so that
contacts slide, stick, open and close.  The forces and torques computed
after read_restart in a fresh process (run 0) equal those of step 300
before the write, to the round-off derived there: the remap of the atoms
into the box (2 ulp of the box length per contact overlap, 12 contacts)
and the sum over an atom's contacts in the order of a new list.
"""
import numpy as np
import pytest

HALF = 300
RADIUS = 1e-3
DENSITY = 2000.0
KN, KT, MUS, MUD = 2e5, 6e4, 0.5, 0.2
FORCE_ULPS = 2 * 12
SUM_ROUND_OFF = 4 * 11 * 12 * 2.0**-53

HEAD = """
atom_style      granular
atom_modify     map array
boundary        p p p
newton          off
communicate     single vel yes
units           si
"""
MODEL = f"""
fix             m1 all property/global kn peratomtypepair 1 {KN}
fix             m2 all property/global kt peratomtypepair 1 {KT}
fix             m3 all property/global gamman_abs peratomtypepair 1 0
fix             m4 all property/global gammat_abs peratomtypepair 1 0
fix             m5 all property/global coefficientFriction peratomtypepair 1 {MUS}
fix             m6 all property/global coefficientFrictionDynamic peratomtypepair 1 {MUD}
pair_style      gran model hooke/stiffness tangential stickslip absolute_damping on
pair_coeff      * *
neighbor        0.0004 bin
neigh_modify    delay 0 every 1 check yes
timestep        2e-7
fix             integrate all nve/sphere
"""
DUMP = """
dump            forces all custom {half} {path} id x y z radius fx fy fz tqx tqy tqz
dump_modify     forces sort id format "%d{fmt}"
""".format(half=HALF, path="{path}", fmt=" %.17g" * 10)


def write_scene(path):
    """The data file of the block; returns the box length."""
    rng = np.random.default_rng(23)
    spacing = 2 * RADIUS * (1 - 1e-3)
    side = np.sqrt(2) * spacing
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([(i, j, k) for i in range(4) for j in range(4) for k in range(4)], float)
    x = (grid[:, None, :] + basis[None, :, :]).reshape(-1, 3) * side    # atoms on the faces
    count, length = len(x), 4 * side
    diameter = 2 * RADIUS * (1 + 4e-3 * (rng.random(count) - 0.5))
    v = rng.normal(size=(count, 3)) / np.sqrt(3)
    v -= v.mean(axis=0)
    w = rng.normal(size=(count, 3)) / RADIUS / np.sqrt(3)
    lines = ["granwave write_restart scene", "", f"{count} atoms", "1 atom types", ""]
    lines += [f"0.0 {length!r} {a}lo {a}hi" for a in "xyz"] + ["", "Atoms", ""]
    lines += [f"{i + 1} 1 {diameter[i]!r} {DENSITY!r} {x[i, 0]!r} {x[i, 1]!r} {x[i, 2]!r}"
              for i in range(count)]
    lines += ["", "Velocities", ""]
    lines += [f"{i + 1} " + " ".join(repr(float(c)) for c in (*v[i], *w[i])) for i in range(count)]
    path.write_text("\n".join(lines) + "\n")
    return length


def snapshot(path, step):
    """{column: array} of the dump's snapshot at `step` (the last one written)."""
    text = path.read_text()
    found = None
    for block in text.split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        if int(lines[0]) != step:
            continue
        head = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
        names = lines[head].split()[2:]
        count = int(lines[2])
        rows = np.array([l.split() for l in lines[head + 1:head + 1 + count]], float)
        found = {n: rows[:, k] for k, n in enumerate(names)}
    assert found is not None, f"no step {step} in {path}"
    return found


def largest_contact_force(snap, length):
    """(1 + mus) kn times the largest overlap (minimum image): a bound on any
    contact force of the scene (normal kn delta, tangential at most mus of it)."""
    x = np.stack([snap[c] for c in "xyz"], axis=1)
    d = x[:, None, :] - x[None, :, :]
    d -= length * np.round(d / length)
    overlap = snap["radius"][:, None] + snap["radius"][None, :] - np.linalg.norm(d, axis=2)
    np.fill_diagonal(overlap, 0.0)
    return (1 + MUS) * KN * overlap.max()


@pytest.mark.parametrize("nprocs", [1, 2])
def test_write_restart_after_a_run_is_exact(liggghts, run, workdir, nprocs):
    length = write_scene(workdir / "block.data")
    straight = workdir / f"straight{nprocs}"
    write = workdir / f"write{nprocs}"
    read = workdir / f"read{nprocs}"
    for d in (straight, write, read):
        d.mkdir()
    (straight / "in.deck").write_text(HEAD + f"read_data {workdir / 'block.data'}\n" + MODEL
                                      + DUMP.format(path=straight / "forces.dump") + f"run {2 * HALF}\n")
    (write / "in.deck").write_text(HEAD + f"read_data {workdir / 'block.data'}\n" + MODEL
                                   + f"run {HALF}\nwrite_restart {write / 'state.restart'}\n")
    (read / "in.deck").write_text(HEAD.replace("atom_style      granular\n", "").replace(
        "boundary        p p p\n", "") + f"read_restart {write / 'state.restart'}\n" + MODEL
                                  + DUMP.format(path=read / "forces.dump") + "run 0\n")
    for d in (straight, write, read):
        run(liggghts, d / "in.deck", d.name, nprocs=nprocs)
    before, after = snapshot(straight / "forces.dump", HALF), snapshot(read / "forces.dump", HALF)
    np.testing.assert_array_equal(before["id"], after["id"])
    bound = FORCE_ULPS * KN * np.spacing(length) + SUM_ROUND_OFF * largest_contact_force(before, length)
    for kind, columns, lever in (("force", ("fx", "fy", "fz"), 1.0), ("torque", ("tqx", "tqy", "tqz"), RADIUS)):
        f0, f1 = (np.stack([s[c] for c in columns], axis=1) for s in (before, after))
        worst = np.abs(f1 - f0).max() / lever
        print(f"{nprocs} rank(s): largest {kind} difference after read_restart {worst:.3g} "
              f"(bound {bound:.3g}, largest force {np.abs(f0).max() / lever:.3g})")
        assert np.abs(f0).max() > 1e6 * bound    # the comparison is not of zeros
        assert worst <= bound
