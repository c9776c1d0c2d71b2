"""The dispersion map has no empty (white) k columns: the field is tapered along z before it is drawn."""

import numpy as np
import pytest

from granwave import chain, dispersion as disp, paper

A, KN, M = paper.RADIUS, paper.NORMAL_STIFFNESS, paper.PARTICLE_MASS

#: Largest dip (decades) of a column below the mean of its two neighbours. The Hann window's
#: leakage falls off as m^-3 with the distance m (bins) from its main lobe; on a smooth m^-3 envelope
#: a column lies 1.5 log10(m^2 / (m^2 - 1)) <= 0.19 decade (m >= 2) below its neighbours' mean.
#: A factor 2 (0.3 decade) leaves room for the ridge's own curvature.
MAX_DIP = 0.3


def _column_levels(spec, levels, omega0, l0):
    """Median grey level of each k column (k > 3 d_k, k < 0.9 pi/l0) over 0 < omega < omega(k)/2:
    below the ridge, where only leakage lies."""
    ks = np.flatnonzero((spec.k > 3 * spec.d_k) & (spec.k < 0.9 * np.pi / l0))
    ridge = omega0 * np.sin(spec.k[ks] * l0 / 2)
    return np.array([np.median(levels[(spec.omega > 0) & (spec.omega < r / 2), j]) for j, r in zip(ks, ridge)])


def _dips(med):
    return -(med[1:-1] - 0.5 * (med[:-2] + med[2:]))


@pytest.fixture(scope="module")
def front_spectrum():
    # the step-driven P layer chain (80 layers, K = 2k) read until its front is 0.85 of the way
    # along, as granwave report's window: a wave train that ends inside the chain
    K = 2 * KN
    w = np.sqrt(K / M)
    dt = 0.02 / w
    n = 80
    run = chain.simulate_chain(n, K, M, dt, int(0.85 * n / w / dt), sample_every=5, amplitude=2e-7)
    l0 = 2 * A / np.sqrt(2)
    u = run.velocity - run.velocity[0]
    return disp.spectrum(u, 5 * dt, l0), 2 * w, l0


def test_untapered_map_has_empty_columns(front_spectrum):
    # the cause: the rectangular window of the train's length puts leakage zeros on some bins
    spec, omega0, l0 = front_spectrum
    bare = disp.Spectrum(spec.omega, spec.k, spec.amplitude, spec.spacing)  # no field: |F| itself
    assert _dips(_column_levels(spec, disp.map_levels(bare, decades=30), omega0, l0)).max() > 2 * MAX_DIP


def test_map_has_no_empty_columns(front_spectrum):
    spec, omega0, l0 = front_spectrum
    assert _dips(_column_levels(spec, disp.map_levels(spec, decades=30), omega0, l0)).max() < MAX_DIP


def test_analysed_amplitude_is_untapered(front_spectrum):
    # ridge and fits read spec.amplitude: Parseval's sum |F|^2 = n_t n_z sum u^2 holds for the
    # untapered field (a Hann taper along z would keep only about 3/8 of it); round-off 1e-12
    spec, _, _ = front_spectrum
    nt, nz = spec.field.shape
    np.testing.assert_allclose(np.sum(spec.amplitude**2), nt * nz * np.sum(spec.field**2), rtol=1e-12)
