"""The batched one-type force loop against the scalar loop.

gran/hooke/stickslip evaluates one-type scenes in batches of 64 contacts (a
vectorised pass, then the scalar law for tilted or sliding contacts); scenes
with several atom types use the scalar loop.  The batched loop is compiled
for three instruction sets, the best the CPU has chosen at run time
(AVX-512, AVX2/FMA, x86-64 baseline); GRANWAVE_ISA caps the choice, so each
one the machine has runs here (one it lacks is skipped with the reason; the
choice itself is checked against the CPU's flags in /proc/cpuinfo).  Thermo
steps (energy and global virial, every 50 steps) run the batched loop too,
tallying both; they are compared in the same way.  The scalar loop runs the
same one-type scene with `pair_style ... loop scalar`, and a scene of two
types with identical coefficients (the same physics) must give what it
gives, in the scalar loop (loop scalar: read through the per-type
coefficient table) and in the batched one (auto: one set of coefficients for
every type pair).  The trajectories must
agree to round-off: the two loops differ only in the order of a few sums (the force
and torque of an atom whose contacts span two batches) and in FMA
contraction, ~1e-16 relative per step.  The dynamics amplifies round-off, so
its scale is measured by the same one-type run with the atoms stored in
another order (as in test_parallel_restart.py); the scalar runs must stay
within 10x of it.  A wrong or missing contact changes trajectories at 1e-6
or more.

Scenes (test_parallel_restart.py covers the spring-friction law):
- a loose lattice (3 pairs per atom, two thirds in contact), which the batched
  loop runs over its pairs, finding each batch's contacts first;
- dashpot friction (kt = 0, gammat > 0): the history is the stick/slip state
  alone, and contacts slide and stick;
- a big sphere (radius 8a) touching 200 small ones with friction: its
  neighbour list holds more than 64 contacts, which the batched loop splits
  across two batches;
- both again with gran/hertz/stickslip (the same loops with the Hertz law:
  R_ij and m_ij per contact), coefficients chosen for the same forces at the
  scenes' overlaps: kn_Hertz = kn/a with a = sqrt(R_ij delta); the gas also
  undamped (e = 1), which the batched loop evaluates without the damping
  prefactor's square root (eta = 0 exactly).
"""
import math

import numpy as np
import pytest

from lammps_run import DENSITY, RADIUS, run_lammps
from helpers import (assert_within_round_off, fcc_positions, read_dump, thermo, write_shuffled_data,
                     write_sphere_data)

SCRIPT = """
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary {boundary}
newton {newton}
comm_modify vel yes
read_data {data}
pair_style {style}
pair_coeff * * {coeffs}
neighbor 0.0002 bin
timestep 2e-7
fix integrate all nve/sphere
{extra}
compute contacts all contact/atom
compute sliding all pair/local p7
compute vir all pressure NULL virial
thermo_style custom step pe c_vir[1] c_vir[2] c_vir[3] c_vir[4] c_vir[5] c_vir[6]
thermo_modify format float %.17g
thermo 50
dump contacts all local 100 contacts.dump c_sliding
run {steps}
dump atoms all custom 1 atoms.dump id xu yu zu vx vy vz omegax omegay omegaz c_contacts
dump_modify atoms format float %.17g sort id
run 0
"""
FIELDS = ["xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz"]
# energy and global virial every 50 steps: the batched loop tallies them (EV_GLOBAL)
THERMO = ["PotEng"] + [f"c_vir[{k}]" for k in range(1, 7)]


def dashpot_scene():
    """Periodic 4x4x4-cell FCC block, +-0.1 % polydisperse, random velocities and spins."""
    rng = np.random.default_rng(7)
    x, box = fcc_positions((4, 4, 4), 2 * RADIUS * (1 - 1e-3))
    n = len(x)
    diameter = 2 * RADIUS * (1 + 2e-3 * (rng.random(n) - 0.5))
    v = rng.normal(size=(n, 3)) * 0.3 / np.sqrt(3)
    w = rng.normal(size=(n, 3)) * 0.3 / RADIUS / np.sqrt(3)
    return x, diameter, box, v, w, "p p p", "on", "kn 1e5 gamman 0 kt 0 gammat 0.05 mus 0.2 mud 0.1", ""


def big_sphere_scene():
    """A sphere of radius 8a at the centre, 200 spheres of radius a on a Fibonacci
    shell overlapping it by 2e-6 m (the nearest two small ones are 2.1a apart).
    With newton off a half list stores a pair of owned atoms with the lower
    index, so the big sphere, atom 1, holds all 200 contacts in its list."""
    rng = np.random.default_rng(11)
    count = 200
    k = np.arange(count) + 0.5
    polar, azimuth = np.arccos(1 - 2 * k / count), math.pi * (1 + 5 ** 0.5) * k
    shell = np.stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth),
                      np.cos(polar)], axis=1) * (9 * RADIUS - 2e-6)
    x = np.vstack([[0.0, 0.0, 0.0], shell])
    diameter = np.array([16 * RADIUS] + [2 * RADIUS] * count)
    # tangential velocities (the contacts stay closed) and spins: the springs reach
    # the Coulomb limit mus kn delta / kt = 3e-6 m after ~300 steps, then slide
    radial = shell / np.linalg.norm(shell, axis=1, keepdims=True)
    v = rng.normal(size=(count + 1, 3)) * 0.05
    v[1:] -= np.sum(v[1:] * radial, axis=1, keepdims=True) * radial
    v[0] = 0.0
    w = rng.normal(size=(count + 1, 3)) * 0.05 / RADIUS
    box = [(-0.015, 0.015)] * 3
    # each small sphere pulled to the centre by kn delta = 0.2 N: the contacts stay closed
    pull = """group small id 2:201
variable r atom sqrt(x*x+y*y+z*z)
variable fx atom -0.2*x/v_r
variable fy atom -0.2*y/v_r
variable fz atom -0.2*z/v_r
fix pull small addforce v_fx v_fy v_fz"""
    return x, diameter, box, v, w, "f f f", "off", "kn 1e5 gamman 0.01 kt 2e4 gammat 0 mus 0.3 mud 0.2", pull


def loose_lattice_scene(layer_spacing=2 * RADIUS * (1 + 1e-3), seed=13):
    """A periodic simple cubic block of 6x6x6 spheres (+-0.1 % polydisperse), in contact
    along x and y (spacing 2a (1 - 1e-3)) and 2 um apart along z: 3 pairs per atom in the
    half list, two thirds of them in contact.  The batched loop runs over the list's pairs
    (a dilute list) and finds each batch's contacts first (FLAT_FILTER_CONTACTS); random
    velocities of 0.3 m/s and spins open and close contacts and make them slide.
    `layer_spacing`: the layers' distance along z."""
    rng = np.random.default_rng(seed)
    n, sx, sz = 6, 2 * RADIUS * (1 - 1e-3), layer_spacing
    grid = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)], float)
    x = (grid + 0.5) * np.array([sx, sx, sz])
    count = len(x)
    diameter = 2 * RADIUS * (1 + 2e-3 * (rng.random(count) - 0.5))
    v = rng.normal(size=(count, 3)) * 0.3 / np.sqrt(3)
    w = rng.normal(size=(count, 3)) * 0.3 / RADIUS / np.sqrt(3)
    box = [(0.0, n * sx), (0.0, n * sx), (0.0, n * sz)]
    return x, diameter, box, v, w, "p p p", "on", "kn 1e5 gamman 0.01 kt 2e4 gammat 0 mus 0.3 mud 0.2", ""


def gas_scene():
    """A granular gas: 300 spheres (+-0.1 % polydisperse) placed at random in a
    periodic box at packing fraction 0.3, 3 m/s random velocities and spins:
    contacts form, slide and end (their history is zeroed when they end), and the
    atoms move 0.4 d in the run, so the list is rebuilt several times.  About 1.6
    pairs per atom in the half list (0.3 (2.2a/a)^3/2 within a + a + skin): the
    batched loop runs over the list's pairs, not its atoms (FLAT_PAIRS_PER_ATOM)."""
    rng = np.random.default_rng(5)
    count, side = 300, (300 * 4.0 / 3.0 * math.pi * RADIUS ** 3 / 0.3) ** (1.0 / 3.0)
    x = []
    while len(x) < count:
        p = rng.random(3) * side
        d = np.array(x) - p if x else np.zeros((0, 3))
        d -= side * np.round(d / side)
        if not x or np.min(np.sum(d * d, axis=1)) > (2.01 * RADIUS) ** 2:
            x.append(p)
    diameter = 2 * RADIUS * (1 + 2e-3 * (rng.random(count) - 0.5))
    v = rng.normal(size=(count, 3)) * 3.0 / np.sqrt(3)
    w = rng.normal(size=(count, 3)) * 3.0 / RADIUS / np.sqrt(3)
    return (np.array(x), diameter, [(0.0, side)] * 3, v, w, "p p p", "on",
            "kn 1e5 gamman 0.01 kt 2e4 gammat 0 mus 0.3 mud 0.2", "")


# the Hertz law at the scenes' overlaps: dashpot scene delta = 2e-6 m, R_ij = a/2,
# contact radius 3.2e-5 m (kn 1e5 N/m -> 3.2e9 N/m^2); big sphere delta = 2e-6 m,
# R_ij = (8/9) a, contact radius 4.2e-5 m (kn 1e5 -> 2.4e9, kt 2e4 -> 4.8e8)
HERTZ_COEFFS = {"dashpot friction": "kn 3.2e9 e 0.9 kt 0 xgammat 0.05 mus 0.2 mud 0.1",
                "big sphere": "kn 2.4e9 e 0.9 kt 4.8e8 xgammat 0 mus 0.3 mud 0.2",
                "gas": "kn 3.2e9 e 0.9 kt 6.4e8 xgammat 0 mus 0.3 mud 0.2",
                "loose lattice": "kn 3.2e9 e 0.9 kt 6.4e8 xgammat 0 mus 0.3 mud 0.2",
                # e = 1: no damping, the batched pass that leaves out Tsuji's square root
                "undamped gas": "kn 3.2e9 e 1 kt 6.4e8 xgammat 0 mus 0.3 mud 0.2"}


@pytest.fixture(scope="module", params=["dashpot friction", "big sphere", "gas", "loose lattice",
                                        "hertz dashpot friction", "hertz big sphere", "hertz gas",
                                        "hertz undamped gas", "hertz loose lattice"])
def runs(request, tmp_path_factory):
    root = tmp_path_factory.mktemp(request.param.replace(" ", "_"))
    law_case = request.param.removeprefix("hertz ")
    base = law_case.removeprefix("undamped ")
    x, diameter, box, v, w, boundary, newton, coeffs, extra = {"dashpot friction": dashpot_scene,
                                                               "big sphere": big_sphere_scene,
                                                               "gas": gas_scene,
                                                               "loose lattice": loose_lattice_scene}[base]()
    style = "gran/hooke/stickslip"
    if request.param.startswith("hertz "):
        style, coeffs = "gran/hertz/stickslip", HERTZ_COEFFS[law_case]
    n = len(x)
    write_sphere_data(root / "one.data", x, diameter, DENSITY, box, v, w)
    write_sphere_data(root / "two.data", x, diameter, DENSITY, box, v, w, ntypes=2,
                      types=1 + np.arange(n) % 2)
    write_shuffled_data(root / "one.data", root / "shuffled.data", n, np.random.default_rng(3))
    out = {}
    cases = [("one", "one", "", "auto"), ("one-avx2", "one", "avx2", "auto"),
             ("one-baseline", "one", "baseline", "auto"), ("scalar", "one", "", "scalar"),
             ("two", "two", "", "scalar"), ("two-batched", "two", "", "auto"), ("shuffled", "shuffled", "", "auto")]
    if base == "gas":    # a skin of d: ~10 pairs per atom, so both loops run over the atoms
        cases += [("atoms", "one", "", "auto"), ("atoms-wider", "one", "", "auto")]
    for name, data, isa, loop in cases:
        d = root / name
        script = SCRIPT.format(boundary=boundary, newton=newton, data=root / f"{data}.data", style=style,
                               coeffs=coeffs, extra=extra, steps=1500)
        script = script.replace(f"pair_style {style}", f"pair_style {style} loop {loop}")
        if name.startswith("atoms"):
            skin = 2 * RADIUS * (1.5 if name == "atoms-wider" else 1.0)
            script = script.replace("neighbor 0.0002 bin", f"neighbor {skin!r} bin")
        text = run_lammps(script, d, env={"GRANWAVE_ISA": isa})
        atoms = read_dump(d / "atoms.dump")[-1][1]
        loop = [ln.split("force loop:")[1].split(",")[0].strip() for ln in text.splitlines() if "force loop:" in ln]
        steps = thermo(text, 0)
        out[name] = {"state": np.stack([atoms[c] for c in FIELDS], axis=1),
                     "thermo": np.stack([steps[c] for c in THERMO], axis=1),
                     "contacts": atoms["c_contacts"], "loop": loop[0] if loop else None,
                     "kind": [ln.split("force loop:")[1].split(",", 1)[1].strip() for ln in text.splitlines()
                              if "force loop:" in ln][0],
                     "sliding": [snap["c_sliding"].sum() for _, snap in read_dump(d / "contacts.dump")],
                     "neighbors": [int(ln.split("=")[1]) for ln in text.splitlines()
                                   if ln.startswith("Total # of neighbors")]}
    return request.param, out


def test_scene_exercises_the_batched_paths(runs):
    scene, out = runs
    one = out["one"]
    assert max(one["sliding"]) > 0, "no contact slid"
    assert one["sliding"][-1] < one["contacts"].sum() / 2, "every contact slides"
    if scene.endswith("big sphere"):
        # the big sphere keeps (nearly) all its 200 contacts: more than 64 in its list
        assert one["contacts"][0] > 2 * 64
    if scene.endswith("loose lattice"):
        # at the end (the run 0 of the dump): 3 pairs per atom (a dilute list, fewer than 4), more
        # than 0.1 of them in contact, which the batched loop finds before it gathers them
        pairs = one["neighbors"][-1]
        assert pairs == 3 * len(one["contacts"])
        assert one["contacts"].sum() / 2 / pairs > 0.1


def test_an_unknown_isa_cap_is_named(tmp_path):
    x, diameter, box, v, w, boundary, newton, coeffs, extra = dashpot_scene()
    write_sphere_data(tmp_path / "one.data", x, diameter, DENSITY, box, v, w)
    text = run_lammps(SCRIPT.format(boundary=boundary, newton=newton, data=tmp_path / "one.data",
                                    style="gran/hooke/stickslip", coeffs=coeffs, extra=extra, steps=10),
                      tmp_path, env={"GRANWAVE_ISA": "avx"})
    assert "GRANWAVE_ISA='avx' ignored: give avx2 or baseline" in text


# the loops in the order of preference, each with the CPU flags the plugin asks
# for before it chooses it (cpu_has_avx2_fma, cpu_has_avx512 in
# src/pair_gran_hooke_stickslip.cpp), and the run that caps the choice there
LOOPS = [("AVX-512", {"avx2", "fma", "avx512f", "avx512dq", "avx512vl", "avx512bw", "avx512cd"}, "one"),
         ("AVX2/FMA", {"avx2", "fma"}, "one-avx2"),
         ("x86-64 baseline", set(), "one-baseline")]


def cpu_flags():
    """The flags of this CPU (/proc/cpuinfo), or None where there is none to read."""
    try:
        text = open("/proc/cpuinfo").read()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return None


def expected_loop(run):
    """The loop the plugin must choose for a run: the best the CPU has, at most the cap."""
    flags = cpu_flags()
    if flags is None:
        pytest.skip("no /proc/cpuinfo flags: the loop the plugin should choose is not known here")
    runs = [r for _, _, r in LOOPS]
    for name, needs, _ in LOOPS[runs.index(run):]:
        if needs <= flags:
            return name
    raise AssertionError("the baseline needs no flags")


def test_isa_cap_takes_effect(runs):
    _, out = runs
    for _, _, run in LOOPS:
        assert out[run]["loop"] == expected_loop(run), run


@pytest.mark.parametrize("isa", ["one", "one-avx2", "one-baseline"])
def test_each_instruction_set_equals_the_scalar_loop_to_round_off(runs, isa):
    """The batched loop of each instruction set against the scalar loop (loop scalar)."""
    scene, out = runs
    loop = {run: name for name, _, run in LOOPS}[isa]
    if expected_loop(isa) != loop:
        # the run fell back to a lower loop, which its own parameter tests: the
        # comparison here would repeat that one, not test this instruction set
        pytest.skip(f"this CPU has no {loop}: run '{isa}' ran the {expected_loop(isa)} loop, "
                    "which its own case compares")
    for group, cols in (("positions", slice(0, 3)), ("velocities", slice(3, 6)),
                        ("spins", slice(6, 9))):
        assert_within_round_off(out[isa]["state"][:, cols], out["scalar"]["state"][:, cols],
                                out["shuffled"]["state"][:, cols], f"{scene} {isa} {group}", floor=1e-15)
    np.testing.assert_array_equal(out["scalar"]["contacts"], out[isa]["contacts"])
    # energy and virial, every 50 steps: each column against its own round-off scale
    for k, name in enumerate(THERMO):
        assert_within_round_off(out[isa]["thermo"][:, k], out["scalar"]["thermo"][:, k],
                                out["shuffled"]["thermo"][:, k], f"{scene} {isa} {name}", floor=1e-15)


@pytest.mark.parametrize("run", ["one", "scalar"])
def test_a_dilute_list_run_by_its_pairs_equals_the_loops_over_its_atoms(runs, run):
    """The gas with a skin of d (both loops over the atoms) against the gas with
    the skin of the other runs (over the pairs): the same contacts.  Another skin
    rebuilds the list at other steps, where the periodic images are wrapped (a
    rounding of x), so the round-off scale is that of the skin alone: the run with
    a skin of 1.5 d against the one of d, both over the atoms (the shuffled run
    differs by nothing here: an atom of the gas rarely has two contacts at once)."""
    scene, out = runs
    if not scene.endswith("gas"):
        pytest.skip("a dense list: its loops run over the atoms")
    for group, cols in (("positions", slice(0, 3)), ("velocities", slice(3, 6)),
                        ("spins", slice(6, 9))):
        assert_within_round_off(out["atoms"]["state"][:, cols], out[run]["state"][:, cols],
                                out["atoms-wider"]["state"][:, cols], f"{scene} {run} {group}", floor=1e-15)


def test_the_runs_ran_the_loops_they_chose(runs):
    _, out = runs
    assert out["scalar"]["kind"].startswith("scalar (loop scalar)")
    assert out["two"]["kind"].startswith("scalar (loop scalar)")
    assert out["two-batched"]["kind"].startswith("batched (one set of coefficients for every type pair")
    for run in ("one", "one-avx2", "one-baseline", "shuffled"):
        assert out[run]["kind"].startswith("batched (one atom type"), run


def test_several_types_equal_the_scalar_loop_to_round_off(runs):
    """Two types with identical coefficients: the same physics as one type."""
    scene, out = runs
    for run in ("two", "two-batched"):
        for group, cols in (("positions", slice(0, 3)), ("velocities", slice(3, 6)),
                            ("spins", slice(6, 9))):
            assert_within_round_off(out[run]["state"][:, cols], out["scalar"]["state"][:, cols],
                                    out["shuffled"]["state"][:, cols], f"{scene} {run} types {group}",
                                    floor=1e-15)
        np.testing.assert_array_equal(out["scalar"]["contacts"], out[run]["contacts"])

