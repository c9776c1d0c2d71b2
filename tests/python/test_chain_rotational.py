"""The S wave's {u_x, theta_y} layer chain (granwave.chain.simulate_rotational_chain)
against the plain mass-spring chain (granwave.chain.simulate_chain)."""

import numpy as np

from granwave import chain, paper

KN = paper.NORMAL_STIFFNESS
A = paper.RADIUS
M = paper.PARTICLE_MASS
D = 2 * A * (1 - paper.OVERLAP_OVER_DIAMETER)
SHIFT = paper.SOURCE_SHIFT_OVER_DIAMETER * 2 * A


def test_frictionless_rotational_chain_is_the_plain_chain():
    """kt = 0, no pre-load: the 4 contacts of a layer with the next have n_x^2 = 1/2, 1/2, 0, 0,
    so a layer-uniform u_x couples to the next layer by one spring kn and the rotations do not
    act on it. Layer 0 (the step at full height from t = 0) and the held last layer are the
    plain chain's walls, n - 2 masses between. Both are velocity Verlet at the same dt; they
    differ in arithmetic only (mass-weighted coordinates, the layer blocks extracted from the
    dynamical matrix to round-off 1e-16 relative), which grows with omega t <= 2 per step to
    ~1e-12 of the shift over these 900 steps: 1e-9 of the shift bounds it."""
    n, dt, steps, every = 60, 1e-6 / 3, 900, 3
    rot = chain.simulate_rotational_chain(n, KN, 0.0, M, A, D, dt, steps, every, SHIFT)
    ref = chain.simulate_chain(n - 2, KN, M, dt, steps, sample_every=every, amplitude=SHIFT)
    np.testing.assert_array_equal(rot["t"], ref.t)
    assert np.max(np.abs(ref.displacement)) > 0.5 * SHIFT  # the wave has arrived in the chain
    np.testing.assert_allclose(rot["ux"][:, 1:-1], ref.displacement, rtol=0, atol=1e-9 * SHIFT)
    v_scale = np.max(np.abs(ref.velocity))
    np.testing.assert_allclose(rot["vx"][:, 1:-1], ref.velocity, rtol=0, atol=1e-9 * v_scale)
    # the source layer is the step, scaled by sqrt(m) and back (two roundings of 0.5 ulp)
    np.testing.assert_allclose(rot["ux"][:, 0], SHIFT, rtol=2.3e-16, atol=0)
    assert np.all(rot["ux"][:, -1] == 0.0)
