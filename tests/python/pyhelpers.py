"""Helpers shared by the Python tests (a module of its own: `pytest tests` imports
every conftest.py under the one module name "conftest")."""

import numpy as np


def readonly(a):
    """Copy of a as a read-only array (to prove inputs are not modified)."""
    b = np.array(a, dtype=float, copy=True)
    b.setflags(write=False)
    return b
