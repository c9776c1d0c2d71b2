"""The theory column of a run with mus = 0: the pair style then has no
tangential force whatever kt is (doc/pair_gran_hooke_stickslip.rst, the model
chosen from the coefficients), so the lattice is the frictionless one."""
import numpy as np
import pytest

from granwave import theory

A, KN, KT = 1e-3, 1e5, 2e4                     # paper section 2.2, kt = 0.2 k
M = 2000 * 4 / 3 * np.pi * A**3
L0 = 2 * A / np.sqrt(2)


def meta(**extra):
    return dict({"a": A, "k": KN, "m": M, "l0": L0, "direction": "z", "polarisation": "z"}, **extra)


def test_mus_zero_is_the_frictionless_lattice():
    # P along z, frictionless: omega0 = 2 sqrt(2 k/m) (doc/theory.md, the layer chain), exact for the
    # chain of square layers; the branch is computed on a grid ending at k = pi/l0: round-off only
    off = theory.theory(meta(kt=KT, mus=0.0))
    assert off.omega0 == pytest.approx(2 * np.sqrt(2 * KN / M), rel=1e-12)
    # with friction on, kt stiffens the P wave along z (the kt term of eq. 10)
    on = theory.theory(meta(kt=KT, mus=0.5))
    assert on.omega0 > off.omega0 * (1 + 1e-3)
    # a record without mus (a deck of one's own) keeps its kt
    assert theory.theory(meta(kt=KT)).omega0 == pytest.approx(on.omega0, rel=1e-15)
