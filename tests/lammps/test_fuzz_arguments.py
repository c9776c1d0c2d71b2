"""Random mutations of valid pair_coeff, fix wave/source and compute
stress/layer commands (fixed seeds): every case either runs with finite
thermo output or stops with an ERROR from the style itself, naming it -
never an uncaught C++ exception, a signal or a hang.

The mutations touch the style's own arguments (after `pair_coeff I J`,
`fix ID group wave/source`, `compute ID group stress/layer`): the type
ranges, IDs and groups before them are parsed by LAMMPS.  Each case runs in
a fresh LAMMPS instance of LAMMPS' Python module (exceptions on), 300 cases
per LAMMPS version by default, 1,500 more under -m slow; a few run on 2 ranks
under mpirun with a timeout (an error on one rank must stop both).

The in-process cases run one after the other in a child Python process
(multiprocessing, spawn) that reports each case before and after it: a case
that gives no answer within CASE_TIMEOUT fails the test as a hang, and a
child that dies (a signal, an abort from an uncaught C++ exception) fails it
naming the case, instead of taking pytest down with it.
"""
import math
import multiprocessing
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


# One case (a LAMMPS instance, 20 steps of two spheres) takes well under a second,
# the first one with the import of LAMMPS' module and MPI start-up a few seconds:
# a case without an answer after this long hangs.
CASE_TIMEOUT = 60


def _run_cases(seed, count, conn):
    """In the child process: run each case, sending ("start", k) before it and
    ("done", k, message, failure) after it (failure: an assertion of run_case)."""
    import lammps
    for k, (name, command) in enumerate(cases(seed, count)):
        conn.send(("start", k))
        try:
            conn.send(("done", k, run_case(lammps, name, command), None))
        except AssertionError as exc:
            conn.send(("done", k, None, str(exc)))
    conn.close()


def run_cases(seed, count):
    """[(name, command, message)] of every case, each run in a fresh LAMMPS in one
    child process; a hang (CASE_TIMEOUT) or a dead child fails the test, naming
    the case it was running."""
    listing = list(cases(seed, count))
    ctx = multiprocessing.get_context("spawn")    # no fork of a process that may hold MPI
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_run_cases, args=(seed, count, send), daemon=True)
    child.start()
    send.close()
    results, current = [], None
    try:
        while len(results) < count:
            if not receive.poll(CASE_TIMEOUT):
                where = f"case {current}: {listing[current][1]!r}" if current is not None else "start-up"
                pytest.fail(f"no answer from the fuzz process in {CASE_TIMEOUT} s: a hang at {where}")
            try:
                msg = receive.recv()
            except EOFError:
                child.join(5)
                where = f"case {current}: {listing[current][1]!r}" if current is not None else "start-up"
                pytest.fail(f"the fuzz process died (exit code {child.exitcode}) at {where}")
            if msg[0] == "start":
                current = msg[1]
                continue
            _, k, message, failure = msg
            assert failure is None, failure
            results.append(listing[k] + (message,))
    finally:
        child.kill()
        child.join()
    return results


def fuzz(seed, count):
    """Run and check every case; the cases that ran and that stopped, by style."""
    ran, stopped = {}, {}
    for name, command, message in run_cases(seed, count):
        check(name, command, message)
        kind = name.split("_")[0]
        tally = ran if message is None else stopped
        tally[kind] = tally.get(kind, 0) + 1
    return ran, stopped


def test_fuzzed_arguments_run_or_stop_with_a_named_error():
    ran, stopped = fuzz(seed=20261216, count=300)
    # the mutations reach both outcomes for each style: some still valid (the
    # scene runs), some stopped by the style's own parser
    assert set(ran) == set(stopped) == set(PREFIX), (ran, stopped)


@pytest.mark.slow
def test_more_fuzzed_arguments():
    ran, stopped = fuzz(seed=4242, count=1500)
    assert set(ran) == set(stopped) == set(PREFIX), (ran, stopped)


@pytest.mark.parametrize("seed", [11, 12, 13, 14])
def test_fuzzed_errors_stop_both_ranks(tmp_path, seed):
    # the first erroring cases of a seed, under mpirun -np 2 (timeout: no hang)
    picked = [(n, c) for n, c, message in run_cases(seed, 60) if message][:2]
    assert picked, f"none of the 60 cases of seed {seed} stopped with an error"
    for k, (name, command) in enumerate(picked):
        out = run_lammps(scene(name, command), tmp_path / str(k), nprocs=2, timeout=60, check=False)
        errors = [l for l in out.splitlines() if l.startswith("ERROR")]
        assert errors, f"{command!r}: no ERROR on 2 ranks:\n{out[-1500:]}"
        check(name, command, errors[0])
