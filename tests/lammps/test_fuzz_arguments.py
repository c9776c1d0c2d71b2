"""Random mutations of valid pair_coeff, fix wave/source and compute
stress/layer commands (fixed seeds): every case either runs with finite
thermo output or stops with an ERROR from the style itself, naming it -
never an uncaught C++ exception, a signal or a hang.

The mutations touch the style's own arguments (after `pair_coeff I J`,
`fix ID group wave/source`, `compute ID group stress/layer`): the type
ranges, IDs and groups before them are parsed by LAMMPS.  Each case runs in
a fresh in-process LAMMPS (exceptions on), 300 cases per LAMMPS version by
default, 1,500 more under -m slow; a few run on 2 ranks under mpirun with a
timeout (an error on one rank must stop both).
"""
import math
import random

import pytest

from lammps_run import PLUGIN, RADIUS, run_lammps, two_sphere_script

VALID = {
    "pair": ("pair_coeff * *", "kn 1e5 gamman 0.1 kt 2e4 gammat 0.05 mus 0.5 mud 0.3 cutoff 3e-3"),
    "pair_positional": ("pair_coeff * *", "1e5 0.1 2e4 0.05 0.5 0.3"),
    "fix": ("fix src source wave/source", "ricker 2e-7 5e4 polarisation 1 0 0 start 0 guard 100 1"),
    "fix_step": ("fix src source wave/source", "ramp 2e-7 1e-5 polarisation 0 1 0 guard no"),
    "compute": ("compute layers all stress/layer", "dim x spacing 1e-3 origin 0 nlayers 4 stress yes"),
}
PREFIX = {"pair": "gran/hooke/stickslip", "fix": "fix wave/source", "compute": "compute stress/layer"}
NASTY = ["1e400", "-1e400", "1e-310", "nan", "NaN", "inf", "-inf", "", "0", "-0", "-1", "1e5e5",
         "0x10", "abc", "*", "1.5", "2147483648", "-2147483649", "1e308", "4.9e-324", "+", "-",
         ".", "e5", "1e", "--1", "yes", "no", "x", "z", "cutoff", "kn", "mu", "guard", "start",
         "polarisation", "dim", "spacing", "nlayers", "stress", "ricker", "step", "velocity"]


def mutate(tokens, rng):
    tokens = list(tokens)
    for _ in range(rng.randint(1, 3)):
        op = rng.random()
        k = rng.randrange(len(tokens)) if tokens else 0
        if op < 0.5 and tokens:
            tokens[k] = rng.choice(NASTY)
        elif op < 0.65 and tokens:
            del tokens[k]
        elif op < 0.8:
            tokens.insert(k, rng.choice(NASTY + tokens))
        elif op < 0.9 and len(tokens) > 1:
            j = rng.randrange(len(tokens))
            tokens[k], tokens[j] = tokens[j], tokens[k]
        else:
            tokens = tokens[:k]
    return [t if t != "" else '""' for t in tokens]


def cases(seed, count):
    rng = random.Random(seed)
    names = sorted(VALID)
    for n in range(count):
        name = names[n % len(names)]
        head, args = VALID[name]
        yield name, head + " " + " ".join(mutate(args.split(), rng))


def scene(name, command):
    """Two overlapping spheres, sphere 1 the source group; the mutated command
    replaces the valid one of its kind; then a short run."""
    pair = VALID["pair"][0] + " " + VALID["pair"][1]
    fix = VALID["fix"][0] + " " + VALID["fix"][1]
    compute = VALID["compute"][0] + " " + VALID["compute"][1]
    if name.startswith("pair"):
        pair = command
    elif name.startswith("fix"):
        fix = command
    else:
        compute = command
    base = two_sphere_script(1.9 * RADIUS, coeffs="kn 1e5").replace("pair_coeff * * kn 1e5", pair)
    return base + f"""
group source id 1
group rest id 2
unfix integrate
fix integrate rest nve/sphere
{fix}
{compute}
thermo_style custom step ke pe
run 20
"""


def run_case(lammps, name, command):
    lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
    try:
        lmp.command(f"plugin load {PLUGIN}")
        try:
            lmp.commands_string(scene(name, command))
        except Exception as exc:    # LAMMPS' error, raised as a Python exception
            return str(exc)
        values = [lmp.get_thermo("ke"), lmp.get_thermo("pe")]
        assert all(math.isfinite(v) for v in values), f"{command!r}: thermo {values}"
        return None
    finally:
        lmp.close()


def check(name, command, message):
    if message is None:
        return
    kind = name.split("_")[0]
    assert PREFIX[kind] in message, f"{command!r} stopped without naming the style: {message!r}"
    # an uncaught C++ exception would show its what() (stod, stoi, bad_alloc ...)
    for leak in ("stod", "stoi", "std::", "bad_alloc", "out_of_range"):
        assert leak not in message, f"{command!r}: {message!r}"


def fuzz(seed, count):
    import lammps
    tried = 0
    for name, command in cases(seed, count):
        check(name, command, run_case(lammps, name, command))
        tried += 1
    return tried


def test_fuzzed_arguments_run_or_stop_with_a_named_error():
    assert fuzz(seed=20261216, count=300) == 300


@pytest.mark.slow
def test_more_fuzzed_arguments():
    assert fuzz(seed=4242, count=1500) == 1500


@pytest.mark.parametrize("seed", [11, 12, 13, 14])
def test_fuzzed_errors_stop_both_ranks(tmp_path, seed):
    # the first erroring cases of a seed, under mpirun -np 2 (timeout: no hang)
    import lammps
    picked = [(n, c) for n, c in cases(seed, 60) if run_case(lammps, n, c)][:2]
    assert picked
    for k, (name, command) in enumerate(picked):
        out = run_lammps(scene(name, command), tmp_path / str(k), nprocs=2, timeout=60, check=False)
        errors = [l for l in out.splitlines() if l.startswith("ERROR")]
        assert errors, f"{command!r}: no ERROR on 2 ranks:\n{out[-1500:]}"
        check(name, command, errors[0])
