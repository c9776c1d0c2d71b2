"""Make the in-tree package importable without installing it."""

import os
import sys

_PY = os.path.join(os.path.dirname(__file__), "..", "..", "python")
if os.path.abspath(_PY) not in [os.path.abspath(p) for p in sys.path]:
    sys.path.insert(0, os.path.abspath(_PY))

import numpy as np  # noqa: E402
import pytest  # noqa: E402


from pyhelpers import readonly  # noqa: E402,F401  (kept importable for fixtures)


@pytest.fixture
def paper_params():
    # Section 2.2 / shared/paper/README.md: a = 1 mm, rho0 = 2000 kg/m^3, k = 1e5 N/m
    a = 1e-3
    rho0 = 2000.0
    m = rho0 * 4.0 / 3.0 * np.pi * a**3  # 8.3776e-6 kg
    return {"a": a, "d": 2 * a, "rho0": rho0, "m": m, "k": 1e5, "l0": 2 * a / np.sqrt(2)}
