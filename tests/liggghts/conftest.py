"""Fixtures of the LIGGGHTS checks (tests/liggghts).

GRANWAVE_LIGGGHTS: the LIGGGHTS executable with 'tangential stickslip' (set
by the env file tools/liggghts.sh prints).  GRANWAVE_LMP and GRANWAVE_PLUGIN:
LAMMPS and the granwave plugin, for the checks that compare the two engines
(set by the env file of tools/build.sh).  Without them the tests that need
them are skipped with the reason; with GRANWAVE_REQUIRE_LIGGGHTS=1 (as
tools/test.sh sets) they fail instead.

Fixtures: `liggghts` (Path of the executable), `lammps` (.lmp, .plugin),
`workdir` (a fresh directory per test) and `run` (run_engine of
liggghts_helpers in `workdir`: run(program, deck, name, nprocs=1,
variables=None, timeout=RUN_TIMEOUT, check=True) -> Run, failing the test
on a non-zero exit, an ERROR line (check=True) or the timeout).
"""
import functools
from types import SimpleNamespace

import pytest

from liggghts_helpers import lammps_and_plugin, liggghts_executable, run_engine


@pytest.fixture
def liggghts():
    """The LIGGGHTS executable with granwave's sub-model (GRANWAVE_LIGGGHTS)."""
    return liggghts_executable()


@pytest.fixture
def lammps():
    """LAMMPS (GRANWAVE_LMP) and the granwave plugin (GRANWAVE_PLUGIN)."""
    lmp, plugin = lammps_and_plugin()
    return SimpleNamespace(lmp=lmp, plugin=plugin)


@pytest.fixture
def workdir(tmp_path):
    """A fresh working directory for one test's runs (pytest keeps the last few)."""
    return tmp_path


@pytest.fixture
def run(workdir):
    """run(program, deck, name, ...): run_engine in this test's workdir."""
    return functools.partial(run_engine, cwd=workdir)
