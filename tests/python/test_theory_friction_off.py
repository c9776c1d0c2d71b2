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


# --- rotations held: fcc_packing.lmp integrates them (fix nve/sphere) only when needed, and
# records it as 'rotations'; a run with them held has the translational lattice only

def test_frozen_rotations_s_wave_is_the_translational_chain():
    # S along z, rotations held: each sphere's 4 contacts with the next layer give the spring
    # kn + 3 kt along x (sum of kn (n.x)^2 + kt (1 - (n.x)^2) over n = (+-1/2, +-1/2, 1/sqrt(2))),
    # a nearest-layer chain omega(k) = 2 sqrt((kn + 3 kt)/m) sin(k l0/2); grid round-off only
    frozen = theory.theory(meta(polarisation="x", kt=KT, mus=0.5, rotations=0))
    assert frozen.omega0 == pytest.approx(2 * np.sqrt((KN + 3 * KT) / M), rel=1e-12)
    assert frozen.branch_labels == ("lattice S",) and frozen.is_sine
    # long-wave slope at k = 1e-4 pi/l0: omega0 l0/2 up to (k l0)^2/24 ~ 4e-9
    assert frozen.v_long == pytest.approx(frozen.omega0 * L0 / 2, rel=1e-8)
    # with the rotations integrated the S wave couples to theta_y (section 3.5): softer, two branches
    free = theory.theory(meta(polarisation="x", kt=KT, mus=0.5, rotations=1))
    assert free.branch_labels == ("lattice S", "lattice rotational")
    assert free.v_long < frozen.v_long * (1 - 1e-2)
    # the acoustic branch the analysis compares the ridge with is the same translational one
    k = np.linspace(0.1, 1.0, 5) * np.pi / L0
    assert np.allclose(theory.acoustic_branch(meta(polarisation="x", kt=KT, mus=0.5, rotations=0), k),
                       frozen.omega0 * np.sin(k * L0 / 2), rtol=1e-12, atol=0)


def test_rotations_of_a_record_without_the_key():
    from granwave.params import RunParams
    # as fcc_packing.lmp chooses: rotations only with friction and a tangential spring or damping
    assert RunParams.from_meta(meta(kt=KT, mus=0.5)).rotations
    assert not RunParams.from_meta(meta(kt=0.0, mus=0.5, gammat=0.0)).rotations
    assert not RunParams.from_meta(meta(kt=KT, mus=0.0)).rotations
    # no mus recorded (a deck of one's own): friction and rotations as the lattice of eq. 4
    assert RunParams.from_meta(meta(kt=KT)).rotations
    with pytest.raises(ValueError):
        RunParams.from_meta(meta(kt=KT, rotations="maybe"))
