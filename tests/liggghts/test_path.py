"""The two-sphere stick-slip path (in.path.liggghts, in.path.lammps) in
LIGGGHTS with 'tangential stickslip' and in LAMMPS with gran/hooke/stickslip:
the same law (src/contact_law.h) must give the same trajectory to round-off
scale, and a different law must not.

Sphere 1 is held; sphere 2 (translation only) is pressed on it by 0.2 N and
pulled sideways by 0.11 sin(2 pi t/T) N, T = 0.4 ms: loading, sliding at
mud |f_n| once the pull passes mus |f_n| = 0.1 N, re-sticking and reversal,
twice; 8,000 steps, thermo every 100 (%.17g).
"""
import numpy as np
import pytest

from liggghts_helpers import HERE, lammps_and_plugin, liggghts_executable, run_engine, thermo

COLUMNS = ("x2", "y2", "vy2")
# 1e-9 of each quantity's range: the two engines sum the same forces in another
# order (~1e-16 relative per step); over 8,000 steps of a stable, non-chaotic
# path this grows at most linearly (~1e-12).  1e-9 leaves a margin of 1000,
# while a different law (test_a_different_law_is_told_apart) moves the path by
# more than 1e-2 of its range.
TOL = 1e-9


@pytest.fixture(scope="module")
def paths(tmp_path_factory):
    """paths(name) -> thermo table: 'liggghts', 'lammps', 'liggghts-history';
    each run once per module."""
    done = {}
    workdir = tmp_path_factory.mktemp("path")

    def get(name):
        if name not in done:
            if name.startswith("liggghts"):
                variables = {"tangential": "history"} if name == "liggghts-history" else {}
                run = run_engine(liggghts_executable(), HERE / "in.path.liggghts", name,
                                 cwd=workdir, variables=variables)
            else:
                lmp, plugin = lammps_and_plugin()
                run = run_engine(lmp, HERE / "in.path.lammps", name, cwd=workdir,
                                 variables={"plugin": plugin})
            table = thermo(run.output)
            assert list(table["Step"]) == list(range(0, 8001, 100))
            done[name] = table
        return done[name]

    return get


def largest_difference(a, b):
    """{column: largest |a - b| over the path / range of b's column}."""
    return {c: np.max(np.abs(a[c] - b[c])) / (np.ptp(b[c]) or 1.0) for c in COLUMNS}


def test_path_has_every_phase(paths):
    """The path visits every state: static, sliding, static again
    (re-sticking), and the pull reverses (vy changes sign)."""
    lmp = paths("lammps")
    sliding = lmp["c_census[1]"]     # LAMMPS only: the number of sliding contacts
    changes = np.count_nonzero(np.diff(sliding) != 0)
    print(f"stick/slip changes of state: {changes}")
    assert changes >= 4
    assert set(np.unique(sliding)) == {0.0, 1.0}
    assert np.any(lmp["vy2"] > 0) and np.any(lmp["vy2"] < 0)


def test_same_path_in_both_engines(paths):
    diff = largest_difference(paths("liggghts"), paths("lammps"))
    print("largest LIGGGHTS - LAMMPS difference / range: "
          + ", ".join(f"{c} {d:.3g}" for c, d in diff.items()))
    assert max(diff.values()) < TOL, diff


def test_a_different_law_is_told_apart(paths):
    """LIGGGHTS' own 'history' model (a Coulomb cap at mus, no mud, another
    spring update) on the same deck: the comparison above must see it."""
    diff = largest_difference(paths("liggghts-history"), paths("lammps"))
    print("largest LIGGGHTS history - LAMMPS difference / range: "
          + ", ".join(f"{c} {d:.3g}" for c, d in diff.items()))
    assert max(diff.values()) > 1e-2, diff
