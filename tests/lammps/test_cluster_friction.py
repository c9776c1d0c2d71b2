"""Friction in a many-body scene: mu_d and the persistent stick/slip state of
pair_style gran/hooke/stickslip against a Python reference of Mouraille &
Luding 2006, eqs. 1-8, written from the paper and the pair doc.

The single-contact tests (test_tangential_loading.py) drive one contact along
one line.  Here 28 polydisperse spheres in a periodic box, with random
velocities and spins, push, roll and slide on ~110 contacts at once: the
springs turn with their contacts (eq. 2), contacts form and separate (history
dropped), many slide at mu_d and stick again, all with free rotations
(fix nve/sphere).  Two tangential models of the pair doc ("Model chosen from
the coefficients"): the spring-dashpot (kt > 0) and the dashpot alone (kt = 0,
gammat > 0: f_o = -gammat v_t, capped by mu_s / mu_d |f_n| with the stick/slip
state).

The reference (helpers.ReferenceCluster) integrates the same spheres as
LAMMPS' fix nve/sphere does (velocity Verlet, dtf = dt/2, I = 0.4 m a^2; a
setup evaluation that updates no history), with eq. 1 and eqs. 3-4 per pair
and helpers.ReferenceContact per contact (eqs. 2, 5-8 in the documented step
order).  It thus encodes exactly the documented ordering differences from the
paper's literal order, and must equal LAMMPS to round-off, every step:
- the set of sliding contacts (compute pair/local p7, by atom-id pair) and the
  number of contacts, exactly; the contact census (compute pair
  gran/hooke/stickslip, [1] and [2]) agrees with them;
- positions, velocities, angular velocities, forces and torques within the
  round-off scale below.

Round-off scale.  A second LAMMPS run of the same spheres, translated by a
fraction of the box (so that every position, at every step, is rounded at
another place) and stored in shuffled order (other summation orders), is the
same physics with other rounding: what an independent implementation of the
same arithmetic differs by, grown by this run's own dynamics.  Its deviation
from the first run is measured per quantity and step (the maximum over atoms
and components, relative to the quantity's largest value in the run) and
taken as the running maximum over the steps so far.  Over 300 steps (6
contact durations) it grows from 1e-16..1e-14 to 1e-15 (positions) and
3-7e-13 (the rest): chaotic growth is far from dominating (asserted below
1e-8).  Three translations measured against each other differ by at most 2.6x;
the reference measured 0.5-1.0x of such a twin, in both models.  The
tolerance is 10x the twin (4x the twin-to-twin scatter).  A shuffled run
alone is not enough: it changes only the order of the sums over contacts, not
the rounding of positions and overlaps (delta = a_i + a_j - r loses two to three
digits to cancellation), and stays 1e-16 on the forces while the reference
differs by 1e-14 from the first evaluation on.

The test can fail: the same reference with mud = mus, or with a contact law
that forgets its stick/slip state every step (static limit mu_s always),
slides on other contacts from step 7-9 on and is off by 7e-3..3e-2 of the
largest force by step 10 and 5e-2..1.3e-1 at the end, 1e10 times the
tolerance; both are asserted to fail the comparison.  The
exact state comparison is not decided by round-off: no test force came closer
to its Coulomb limit, and no pair closer to touching, than 1e3 times the
round-off of forces and positions (asserted).

The paper's literal order (helpers.PaperOrderContact in place of
ReferenceContact) is not round-off away either, when this test was written:
with the spring it slides on other contacts from step 8 on (the spring force
one step late, the tie after eq. 7: pair doc, "Time stepping"); with the
dashpot alone the order does not matter, and it differs (by 6e-4 of the
forces at the end, the same contacts sliding) only where the dashpot makes
f_n attractive, through the paper's limit mu f_n in place of the style's
mu |f_n| (pair doc, "Coulomb limits"): with |f_n| it equals LAMMPS to 2e-13.
"""
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from helpers import (ReferenceCluster, ReferenceContact, fcc_positions, read_dump, thermo,
                     write_shuffled_data, write_sphere_data)
from lammps_run import DENSITY, KN, RADIUS, run_lammps

SEED = 7
SITES = (2, 2, 2)          # FCC cells: 32 sites, 4 left empty at random (an irregular cluster)
VACANCIES = 4
SQUEEZE = 0.004            # lattice contact distance 2a (1 - 0.004): overlap 8 um on the lattice
POLYDISPERSITY = 0.02      # radii a (1 +- 0.02), uniform: per-atom masses and lever arms differ;
                           # overlaps -28..+43 um, 99 of the 145 neighbour pairs touch at the
                           # start, median f_n 1.6 N
JITTER = 0.002             # site displacements, 0.002 of 2a rms: no two contacts alike
SPEED = 0.1                # m/s rms per component of v, and of a omega: surface speeds v_t of
                           # 0.27 m/s rms, so a spring of kt = 2e4 N/m gains 0.1 N in 2e-5 s,
                           # against mu_s f_n = 0.5 N at the median f_n
DT = 4e-7                  # s: 0.02 tc, 0.07 of the critical step the setup estimates
STEPS = 300                # 6 contact durations: slides and re-sticks, round-off still ~1e-13
ROUND_OFF_FACTOR = 10      # the tolerance: 10x the translated twin (module docstring)
QUANTITIES = ("x", "v", "omega", "f", "torque")

# kn N/m (paper), gamman kg/s (r = 0.95), kt N/m (0.2 kn, paper section 3.5), gammat kg/s
MODELS = {
    # mus 0.3, mud 0.15: 19 of ~110 contacts slide at a time on average, up to 36
    "spring": dict(kn=KN, gamman=0.02, kt=0.2 * KN, gammat=0.01, mus=0.3, mud=0.15,
                   model="model friction with tangential spring"),
    # gammat v_t = 0.03 N rms against mus f_n = 0.16 N at the median f_n: 35 of ~110
    # contacts slide at a time on average, up to 64
    "dashpot": dict(kn=KN, gamman=0.02, kt=0.0, gammat=0.1, mus=0.1, mud=0.04,
                    model="model friction, tangential dashpot only"),
}


def scene():
    """(x, v, omega, radius, box side): the 28 spheres, SI units."""
    rng = np.random.default_rng(SEED)
    x, box = fcc_positions(SITES, 2 * RADIUS * (1 - SQUEEZE))
    x = x[np.sort(rng.permutation(len(x))[VACANCIES:])]
    x = x + rng.normal(size=x.shape) * JITTER * 2 * RADIUS
    count = len(x)
    radius = RADIUS * (1 + POLYDISPERSITY * rng.uniform(-1, 1, count))
    v = rng.normal(size=(count, 3)) * SPEED
    omega = rng.normal(size=(count, 3)) * SPEED / RADIUS
    return x, v, omega, radius, box[0][1]


def run_cluster(data, c, workdir):
    """LAMMPS on the data file: per step (setup = step 0) the dumped atoms,
    the sliding and the touching pairs (sets of 0-based (i, j), i < j), the
    contact count, the census and the log."""
    script = f"""
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
comm_modify vel yes
read_data {data}
pair_style gran/hooke/stickslip
pair_coeff * * {c['kn']!r} {c['gamman']!r} {c['kt']!r} {c['gammat']!r} {c['mus']!r} {c['mud']!r}
neighbor {0.1 * RADIUS} bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere
timestep {DT}
compute census all pair gran/hooke/stickslip
compute contact all pair/local p2 p7
compute ids all property/local patom1 patom2
thermo_style custom step c_census[1] c_census[2]
thermo 1
dump atoms all custom 1 atoms.dump id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz
dump_modify atoms format float %.17g sort id
dump pairs all local 1 pairs.dump c_ids[1] c_ids[2] c_contact[1] c_contact[2]
dump_modify pairs format float %.17g
run {STEPS}
"""
    log = run_lammps(script, workdir)
    atoms = read_dump(Path(workdir) / "atoms.dump")
    pairs = read_dump(Path(workdir) / "pairs.dump")
    assert [s for s, _ in atoms] == [s for s, _ in pairs] == list(range(STEPS + 1))

    def columns(names):
        return np.array([np.stack([snap[n] for n in names], axis=1) for _, snap in atoms])

    out = {"x": columns(["x", "y", "z"]), "v": columns(["vx", "vy", "vz"]),
           "omega": columns(["omegax", "omegay", "omegaz"]), "f": columns(["fx", "fy", "fz"]),
           "torque": columns(["tqx", "tqy", "tqz"]), "sliding": [], "touching": [], "log": log}
    for _, snap in pairs:
        ij = np.sort(np.stack([snap["c_ids[1]"], snap["c_ids[2]"]], axis=1).astype(int) - 1, axis=1)
        touching, slides = snap["c_contact[1]"] > 0, snap["c_contact[2]"] == 1.0
        assert not (slides & ~touching).any()
        out["sliding"].append({tuple(p) for p in ij[slides].tolist()})
        out["touching"].append({tuple(p) for p in ij[touching].tolist()})
    out["contacts"] = np.array([len(t) for t in out["touching"]])
    table = thermo(log)
    out["census"] = np.stack([table["c_census[1]"], table["c_census[2]"]], axis=1)
    return out


def reference(c, law=ReferenceContact, **changes):
    """The Python reference of the scene with the coefficients c (and `changes`)."""
    c = dict(c, **changes)
    x, v, omega, radius, length = scene()
    tangential = partial(law, kt=c["kt"], gammat=c["gammat"], mus=c["mus"], mud=c["mud"], dt=DT)
    cluster = ReferenceCluster(x, v, omega, radius, DENSITY, length, c["kn"], c["gamman"],
                               tangential, DT)
    return cluster, cluster.trajectory(STEPS)


def deviation(run, base, length):
    """Per quantity: the running maximum over steps of max |run - base| over
    atoms and components (positions by nearest image), relative to max |base|."""
    out = {}
    for k in QUANTITIES:
        d = run[k] - base[k]
        if k == "x":
            d -= length * np.round(d / length)
        out[k] = np.maximum.accumulate(np.abs(d).max(axis=(1, 2))) / np.abs(base[k]).max()
    return out


class ForgetfulContact(ReferenceContact):
    """A deliberately wrong law: the stick/slip state is forgotten before every
    evaluation, so a sliding contact is tested against mu_s again."""

    def step(self, n, vt, fn, update=True):
        self.sliding = False
        return super().step(n, vt, fn, update)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_cluster_equals_paper_reference(tmp_path, name):
    c = MODELS[name]
    x, v, omega, radius, length = scene()
    box = [(0.0, length)] * 3
    write_sphere_data(tmp_path / "cluster.data", x, 2 * radius, DENSITY, box, v=v, omega=omega)
    # the round-off twin: translated by an irrational-looking fraction of the box, shuffled
    shift = np.array([0.31, 0.57, 0.13]) * length
    write_sphere_data(tmp_path / "moved.data", np.mod(x + shift, length), 2 * radius, DENSITY, box,
                      v=v, omega=omega)
    write_shuffled_data(tmp_path / "moved.data", tmp_path / "twin.data", len(x),
                        np.random.default_rng(1))
    base = run_cluster(tmp_path / "cluster.data", c, tmp_path / "base")
    twin = run_cluster(tmp_path / "twin.data", c, tmp_path / "twin")
    twin["x"] = twin["x"] - shift
    assert c["model"] in base["log"], "the coefficients select the intended tangential model"

    # LAMMPS' own bookkeeping: the census counts what pair/local reports
    np.testing.assert_array_equal(base["census"][:, 0], [len(s) for s in base["sliding"]])
    np.testing.assert_array_equal(base["census"][:, 1], base["contacts"])

    cluster, ref = reference(c)

    # the scene exercises what it is meant to, as LAMMPS reports it: contacts slide,
    # re-stick (sliding, then static and still touching), form and separate
    sliding_now = np.array([len(s) for s in base["sliding"]])
    slid = set().union(*base["sliding"])
    steps = list(zip(base["sliding"][:-1], base["sliding"][1:], base["touching"][:-1],
                     base["touching"][1:]))
    restuck = sum(len((s0 - s1) & t1) for s0, s1, _, t1 in steps)
    formed = sum(len(t1 - t0) for _, _, t0, t1 in steps)
    broken = sum(len(t0 - t1) for _, _, t0, t1 in steps)
    assert sliding_now.max() >= 10, f"at most {sliding_now.max()} contacts slide at once"
    assert len(slid) >= 30 and restuck >= 30, (len(slid), restuck)
    assert formed >= 10 and broken >= 3, (formed, broken)

    # the stick/slip state of every contact and the contact count, every step, exactly
    assert base["sliding"] == ref["sliding"], next(
        f"step {s}: LAMMPS only {sorted(a - b)}, reference only {sorted(b - a)}"
        for s, (a, b) in enumerate(zip(base["sliding"], ref["sliding"])) if a != b)
    np.testing.assert_array_equal(base["contacts"], ref["contacts"])
    assert (cluster.restuck, cluster.formed, cluster.broken) == (restuck, formed, broken)

    # everything else to round-off: 10x the translated twin, step by step
    scale = deviation(twin, base, length)
    diff = deviation(ref, base, length)
    report = {k: f"reference {diff[k][-1]:.2g}, twin {scale[k][-1]:.2g}" for k in QUANTITIES}
    for k in QUANTITIES:
        assert scale[k][-1] < 1e-8, f"{k}: chaos dominates the twin, {report[k]}"
        worst = int(np.argmax(diff[k] - ROUND_OFF_FACTOR * scale[k]))
        assert np.all(diff[k] <= ROUND_OFF_FACTOR * scale[k]), \
            f"{k} at step {worst}: {diff[k][worst]:.3g} > {ROUND_OFF_FACTOR} x {scale[k][worst]:.3g}"

    # ... which does not decide a branch or a contact: every test force stayed
    # further from its limit, every pair further from touching, than 1e3 times the
    # round-off of the forces (N) and of the positions (m)
    force_round_off = scale["f"][-1] * np.abs(base["f"]).max()
    position_round_off = scale["x"][-1] * np.abs(base["x"]).max()
    assert cluster.margin > 1e3 * force_round_off, (cluster.margin, force_round_off)
    assert cluster.gap > 1e3 * position_round_off, (cluster.gap, position_round_off)

    # the comparison can fail: mu_d and the persistent state both matter here
    for label, (_, wrong) in {"mud = mus": reference(c, mud=c["mus"]),
                              "state forgotten": reference(c, law=ForgetfulContact)}.items():
        off = deviation(wrong, base, length)["f"]
        assert off[-1] > 1e3 * ROUND_OFF_FACTOR * scale["f"][-1], f"{label}: {off[-1]:.3g}"
        assert wrong["sliding"] != base["sliding"], label
