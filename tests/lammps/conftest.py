"""Hooks and fixtures of tests/lammps (the LAMMPS under test: lammps_run.py).

Without GRANWAVE_LMP / GRANWAVE_PLUGIN (set by tools/test.sh) these tests are
skipped with the reason, or fail when GRANWAVE_REQUIRE_LAMMPS=1.  Test modules
import what they share from lammps_run and helpers, never from this file
(`pytest tests` imports three conftest.py files as one module name).
"""
import pytest

from lammps_run import PLUGIN, REQUIRE, missing_lammps


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: heavier reproductions, run with bash tools/test.sh -m slow")


def pytest_collection_modifyitems(config, items):
    # heavier reproductions only when asked for with -m (skipped with the reason, never silently)
    if not config.getoption("markexpr"):
        for item in items:
            if "slow" in item.keywords:
                item.add_marker(pytest.mark.skip(reason="slow: run with bash tools/test.sh -m slow"))
    reason = missing_lammps()
    if reason is None:
        return
    if REQUIRE:
        raise pytest.UsageError(f"granwave LAMMPS tests required but unavailable: {reason}")
    for item in items:
        if "tests/lammps" in str(item.fspath):
            item.add_marker(pytest.mark.skip(reason=reason))


@pytest.fixture
def lmp():
    """An in-process LAMMPS (serial) with the plugin loaded."""
    import lammps

    inst = lammps.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
    inst.command(f"plugin load {PLUGIN}")
    yield inst
    inst.close()
