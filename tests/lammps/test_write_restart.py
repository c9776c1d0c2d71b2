"""Restart files of gran/hooke/stickslip are exact whichever command wrote
them: the write_restart command after a run, as well as periodic restart
files (test_parallel_restart, test_checkpoint_resume).

Scene: a periodic FCC block of 256 spheres, radii spread by +-0.2 %, random
velocities (1 m/s rms) and spins, low friction with mu_d < mu_s (kn 2e5, kt
6e4, mus 0.5, mud 0.2: contacts open, close, slide and stick again),
reneighbouring whenever an atom moved half the 0.4 mm skin.  LAMMPS'
write_restart command remaps and exchanges the atoms and rebuilds the ghosts
before it asks the history fix for its data; LAMMPS' own FixNeighHistory then
copies the neighbour lists' history through lists that no longer match the
atoms (doc/pair_gran_hooke_stickslip.rst, section "Mixing, shift, table, tail
correction, restart, rRESPA info").

Checks, on 1 and 2 ranks with newton on and off, for the file of the
write_restart command after `run 300` and for a periodic restart file
written at the run's last step:
- the forces and torques a fresh process computes after read_restart (run 0)
  equal those of step 300 before the write, to the round-off of remapping the atoms into the box and of summing an atom's
  contact forces in another order (derived at FORCE_ULPS);
- the run continued from the file for 300 steps equals the straight 600-step
  run to round-off, measured by the same straight run with the atoms stored in
  another order (helpers.assert_within_round_off).
Both checks are shown to fail when the history is lost on purpose (the test
hook GRANWAVE_TEST_HISTORY_MUTATION of src/fix_neigh_history_granwave.h):
copying the pages in write_restart as FixNeighHistory does, and reading
every stick/slip state as sticking.
"""
import numpy as np
import pytest

from lammps_run import DENSITY, RADIUS, run_lammps
from helpers import (STATE_FIELDS, assert_within_round_off, atom_state, fcc_positions, read_dump, thermo,
                     write_shuffled_data, write_sphere_data)

HALF = 300
FIELDS = STATE_FIELDS

HEAD = """
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
newton {newton}
comm_modify vel yes
"""
PHYSICS = """
pair_style gran/hooke/stickslip
pair_coeff * * 2e5 0 6e4 0 0.5 0.2
neighbor 0.0004 bin
neigh_modify delay 0 every 1 check yes
timestep 2e-7
fix integrate all nve/sphere
compute census all pair gran/hooke/stickslip
compute ids all property/local patom1 patom2
compute contact all pair/local p7 force
thermo_style custom step c_census[1] c_census[2]
thermo_modify format float %.17g
thermo 100
"""
# the forces, torques and contacts of every step that is a multiple of HALF
DUMPS = f"""
dump forces all custom {HALF} forces.dump id fx fy fz tqx tqy tqz
dump_modify forces format float %.17g sort id
dump contacts all local {HALF} contacts.dump c_ids[1] c_ids[2] c_contact[1] c_contact[2]
dump_modify contacts format float %.17g
"""
FINAL = """
dump atoms all custom 1 atoms.dump id xu yu zu vx vy vz omegax omegay omegaz
dump_modify atoms format float %.17g sort id
run 0
"""
CASES = [(1, "on"), (1, "off"), (2, "on"), (2, "off")]

# Round-off of the forces recomputed after read_restart, from two sources:
# - the write remaps the atoms that left the box since the last reneighbouring
#   (x + L, rounded to the ulp of the box length L): a contact's overlap moves
#   by at most 2 ulp(L), its force by kn 2 ulp(L), an atom's by C times that
#   (C <= 12 contacts of an FCC sphere); FORCE_ULPS = 2 x 12;
# - the same contact forces (the spring read back bit for bit, eq. 2's
#   rotation into a plane it already lies in changing it by a few ulps) summed
#   over an atom's contacts in the order of a new neighbour list: a sum of C
#   terms reordered changes by at most (C - 1) eps sum |f_c|, eps = 2^-53,
#   i.e. 11 x 12 eps of the largest contact force, 4x that for the rotation's
#   ulps and the torque's cross products.
FORCE_ULPS = 2 * 12
SUM_ROUND_OFF = 4 * 11 * 12 * 2.0**-53
KN = 2e5


def write_scene(directory):
    rng = np.random.default_rng(23)
    spacing = 2 * RADIUS * (1 - 1e-3)
    x, box = fcc_positions((4, 4, 4), spacing)
    # atoms on the box faces: the write remaps those that moved out (without
    # remapped atoms the ghosts come back in the same order and a stale copy
    # goes unseen)
    x -= 0.25 * np.sqrt(2) * spacing
    count = len(x)
    diameter = 2 * RADIUS * (1 + 4e-3 * (rng.random(count) - 0.5))    # +-0.2 %
    v = rng.normal(size=(count, 3)) / np.sqrt(3)    # 1 m/s rms
    v -= v.mean(axis=0)
    w = rng.normal(size=(count, 3)) / RADIUS / np.sqrt(3)
    write_sphere_data(directory / "block.data", x, diameter, DENSITY, box, v, w)
    write_shuffled_data(directory / "block.data", directory / "shuffled.data", count, rng)
    return box[0][1] - box[0][0]


def at(path, step):
    return dict(read_dump(path))[step]


def atoms_state(directory):
    return atom_state(read_dump(directory / "atoms.dump")[-1][1])


def forces_at(directory):
    f = at(directory / "forces.dump", HALF)
    c = at(directory / "contacts.dump", HALF)
    return (np.stack([f[k] for k in ("fx", "fy", "fz")], axis=1),
            np.stack([f[k] for k in ("tqx", "tqy", "tqz")], axis=1),
            c)


# (commands that write a restart file at step HALF, the file's name)
WRITE_COMMAND = (f"run {HALF}\nwrite_restart state.restart\n", "state.restart")
WRITE_AFTER_RUN0 = (f"run {HALF}\nrun 0 post no\nwrite_restart state.restart\n", "state.restart")
WRITE_PERIODIC = (f"restart {HALF} periodic.*\nrun {HALF}\n", f"periodic.{HALF}")    # at the run's last step


def scenario(root, nprocs, newton, mutation=None, physics=PHYSICS, writer=WRITE_COMMAND, tag=""):
    """The straight 600-step run, its shuffled twin, and the run split at step
    300 by the restart file `writer` writes and a fresh process (which starts
    with run 0)."""
    head = HEAD.format(newton=newton)
    env = {"GRANWAVE_TEST_HISTORY_MUTATION": mutation} if mutation else None
    tag = f"{nprocs}-{newton}-{mutation or 'exact'}{tag}"
    runs = {}
    if mutation is None:
        for name, data in (("straight", "block.data"), ("shuffled", "shuffled.data")):
            d = root / f"{name}-{tag}"
            runs[name + "_log"] = run_lammps(head + f"read_data {root / data}\n" + physics
                                             + DUMPS + f"run {2 * HALF}\n" + FINAL,
                                             d, nprocs=nprocs)
            runs[name] = d
    write = root / f"write-{tag}"
    commands, restart_file = writer
    run_lammps(head + f"read_data {root / 'block.data'}\n" + physics + commands, write, nprocs=nprocs, env=env)
    read = root / f"read-{tag}"
    # the pair style, its coefficients and the atoms come from the file
    physics = "\n".join(line for line in physics.splitlines()
                        if not line.startswith(("pair_style", "pair_coeff")))
    run_lammps(head.replace("atom_style sphere\n", "").replace("boundary p p p\n", "")
               + f"read_restart {write / restart_file}\n" + physics + "\n" + DUMPS
               + f"run 0\nrun {HALF}\n" + FINAL, read, nprocs=nprocs, env=env)
    runs["read"] = read
    return runs


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    directory = tmp_path_factory.mktemp("write_restart")
    length = write_scene(directory)
    return directory, length


def force_error(before, after, box_length, stiffness=KN):
    """Largest force and torque (over the radius) differences, in units of
    the round-off bound derived above (`stiffness`: the largest contact
    stiffness dF/d delta, kn for the linear law)."""
    f0, t0, c0 = before
    f1, t1, _ = after
    bound = FORCE_ULPS * stiffness * np.spacing(box_length) + SUM_ROUND_OFF * np.abs(c0["c_contact[2]"]).max()
    return np.abs(f1 - f0).max() / bound, np.abs(t1 - t0).max() / (RADIUS * bound)


@pytest.mark.parametrize("writer", ["write_restart", "periodic"])
@pytest.mark.parametrize("nprocs,newton", CASES)
def test_restart_files_are_exact(root, nprocs, newton, writer):
    root, length = root
    runs = scenario(root, nprocs, newton, writer=WRITE_COMMAND if writer == "write_restart" else WRITE_PERIODIC,
                    tag=f"-{writer}")
    # the scene exercises the stick/slip state: contacts slide at the write, and
    # the number sliding changes during the run (slip, then stick again)
    table = thermo(runs["straight_log"], 0)    # the 600-step run, thermo every 100
    sliding = table["c_census[1]"]
    assert sliding[list(table["Step"]).index(HALF)] >= 5, sliding
    assert len(set(sliding)) > 2, sliding
    before, after = forces_at(runs["straight"]), forces_at(runs["read"])
    assert len(after[2]["c_ids[1]"]) == len(before[2]["c_ids[1]"])
    df, dt = force_error(before, after, length)
    scale = np.abs(before[2]["c_contact[2]"]).max()
    print(f"{writer}, {nprocs} rank(s), newton {newton}: forces after read_restart off by "
          f"{np.abs(after[0] - before[0]).max() / scale:.2g} of the largest contact force; "
          f"forces and torques {df:.2g}, {dt:.2g} of the round-off bound")
    assert df <= 1 and dt <= 1, (df, dt)
    base, shuffled, other = (atoms_state(runs[k]) for k in ("straight", "shuffled", "read"))
    for group in FIELDS:
        assert_within_round_off(base[group], other[group], shuffled[group], group)


@pytest.mark.parametrize("mutation", ["stale_copy", "drop_state"])
def test_lost_history_fails_the_checks(root, mutation):
    """The checks above see a lost history: the pages copied through stale
    lists (the stock behaviour) or every state read as sticking."""
    root, length = root
    runs = scenario(root, 1, "on")
    lost = scenario(root, 1, "on", mutation=mutation)
    before, after = forces_at(runs["straight"]), forces_at(lost["read"])
    df, dt = force_error(before, after, length)
    base, shuffled, other = (atoms_state(r) for r in (runs["straight"], runs["shuffled"], lost["read"]))
    round_off = max(np.abs(shuffled[g] - base[g]).max() / np.abs(base[g]).max() for g in FIELDS)
    drift = max(np.abs(other[g] - base[g]).max() / np.abs(base[g]).max() for g in FIELDS)
    if mutation == "stale_copy":
        # springs on the wrong pairs: the forces right after the read are off
        assert max(df, dt) > 1e6, (df, dt)
    else:
        # the springs are right, so the forces right after the read are too; the
        # states matter once a sliding contact would stay sliding at mud f_n
        # but, read as sticking, holds up to mus f_n
        assert max(df, dt) <= 1, (df, dt)
    assert drift > 1e3 * max(round_off, 1e-15), (drift, round_off)


STOCK = "pair_style gran/hooke/history 2e5 6e4 0 0 0.2 0\npair_coeff * *"


@pytest.mark.parametrize("newton", ["on", "off"])
def test_stock_style_as_documented(root, newton):
    """doc/pair_gran_hooke_stickslip.rst, on restart files: LAMMPS' own
    gran/hooke/history (here with mu = mud = 0.2, the same springs) restarts
    wrong after `run N` + `write_restart` (its forces tens of percent off:
    more than 1 % is asserted), and exactly with `run 0 post no` between the
    two (the run's setup has remapped the atoms already, so the write's remap
    keeps the lists valid) and from a periodic restart file written by the
    run itself."""
    root, length = root
    physics = PHYSICS.replace("pair_style gran/hooke/stickslip\npair_coeff * * 2e5 0 6e4 0 0.5 0.2", STOCK) \
        .replace("compute census all pair gran/hooke/stickslip\n", "") \
        .replace("thermo_style custom step c_census[1] c_census[2]", "thermo_style custom step pe")
    assert physics.count("gran/hooke/history") == 1
    runs = scenario(root, 1, newton, physics=physics, tag="-stock")
    before = forces_at(runs["straight"])
    scale = np.abs(before[2]["c_contact[2]"]).max()
    bound = FORCE_ULPS * KN * np.spacing(length) + SUM_ROUND_OFF * scale
    lost = max(force_error(before, forces_at(runs["read"]), length)) * bound / scale
    print(f"gran/hooke/history, newton {newton}: forces after write_restart off by {lost:.3g} "
          "of the largest contact force")
    assert lost > 1e-2
    for writer, tag in ((WRITE_AFTER_RUN0, "-stock-run0"), (WRITE_PERIODIC, "-stock-periodic")):
        exact = scenario(root, 1, newton, physics=physics, writer=writer, tag=tag)
        assert max(force_error(before, forces_at(exact["read"]), length)) <= 1, tag


@pytest.mark.parametrize("nprocs,newton", [(1, "on"), (2, "off")])
def test_a_file_written_again_without_a_run_is_exact(root, nprocs, newton):
    """read_restart, then write_restart at once (no run, so no force computation
    and no neighbour list): the history read from the first file is written
    into the second unchanged."""
    root, length = root
    runs = scenario(root, nprocs, newton, tag="-again")
    first = root / f"write-{nprocs}-{newton}-exact-again" / "state.restart"
    head = HEAD.format(newton=newton).replace("atom_style sphere\n", "").replace("boundary p p p\n", "")
    again = root / f"again-{nprocs}-{newton}"
    run_lammps(head + f"read_restart {first}\nwrite_restart state.restart\n", again, nprocs=nprocs)
    read = root / f"again-read-{nprocs}-{newton}"
    physics = "\n".join(line for line in PHYSICS.splitlines() if not line.startswith(("pair_style", "pair_coeff")))
    run_lammps(head + f"read_restart {again / 'state.restart'}\n" + physics + "\n" + DUMPS + "run 0\n", read,
               nprocs=nprocs)
    df, dt = force_error(forces_at(runs["straight"]), forces_at(read), length)
    assert df <= 1 and dt <= 1, (df, dt)


# gran/hertz/stickslip (doc/pair_gran_hertz_stickslip.rst) in the same scene:
# kn 4e9 N/m^2 gives tangent stiffnesses (3/2) kn a of the linear law's order;
# e = 1 is its undamped contact (a dashpot would make the restarted setup's
# full-step velocities differ from the run's half-step ones, a physical
# difference, not round-off)
HERTZ_KN = 4e9
HERTZ = PHYSICS.replace("pair_style gran/hooke/stickslip\npair_coeff * * 2e5 0 6e4 0 0.5 0.2",
                        f"pair_style gran/hertz/stickslip\npair_coeff * * {HERTZ_KN!r} 1 2e9 0 0.5 0.2") \
    .replace("compute census all pair gran/hooke/stickslip", "compute census all pair gran/hertz/stickslip")


@pytest.mark.parametrize("nprocs,newton", [(1, "on"), (2, "off")])
def test_hertz_restart_files_are_exact(root, nprocs, newton):
    root, length = root
    assert HERTZ.count("gran/hertz/stickslip") == 2
    runs = scenario(root, nprocs, newton, physics=HERTZ, tag="-hertz")
    sliding = thermo(runs["straight_log"], 0)["c_census[1]"]
    assert sliding.max() > 0, sliding
    before, after = forces_at(runs["straight"]), forces_at(runs["read"])
    # the largest stiffness, from the largest contact force F = kn a delta = kn a^3/R_ij
    # (R_ij <= a_max/2 ~ 0.5 mm): a = (F R_ij/kn)^(1/3), dF/d delta = (3/2) kn a
    f_max = np.abs(before[2]["c_contact[2]"]).max()
    stiffness = 1.5 * HERTZ_KN * (f_max * 0.51 * RADIUS / HERTZ_KN) ** (1 / 3)
    df, dt = force_error(before, after, length, stiffness)
    assert df <= 1 and dt <= 1, (df, dt)
    base, shuffled, other = (atoms_state(runs[k]) for k in ("straight", "shuffled", "read"))
    for group in FIELDS:
        assert_within_round_off(base[group], other[group], shuffled[group], f"hertz {group}")
