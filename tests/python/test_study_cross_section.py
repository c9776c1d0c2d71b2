"""granwave.studies.cross_section (section 2.2) on arrays with a known answer: no LAMMPS, no sweep tree."""

import numpy as np
import pytest

from granwave import paper
from granwave.studies import cross_section as cs
from pyhelpers import readonly

L0 = 2 * paper.RADIUS * (1 - paper.OVERLAP_OVER_DIAMETER) / np.sqrt(2)   # layer spacing (m)
DELTA = 2 * paper.RADIUS * paper.OVERLAP_OVER_DIAMETER                     # overlap (m)
SIGMA0 = 141704.62378  # Pa, sigma0_zz of the paper's packing (layers.dat of the P wave)


def test_ulp_scale_bounds_the_rounding_of_an_overlap_from_positions():
    # two touching layers near the far end (z ~ 0.28 m, one binade): true positions in extended precision,
    # stored as float64 (each rounded by up to half a unit in the last place); the gap of the stored ones
    # (an exact float64 subtraction, Sterbenz) differs from the true gap by up to one unit, i.e. a stress
    # error sigma0 |d gap|/delta of up to one ulp scale, and it reaches most of it over many draws
    if not np.finfo(np.longdouble).eps < 1e-3 * np.finfo(np.float64).eps:
        pytest.skip("numpy.longdouble is not an extended precision on this platform: no finer reference")
    rng = np.random.default_rng(4711)
    z_true = np.longdouble(199 * L0) + np.longdouble(L0) * rng.uniform(0, 1, 20000).astype(np.longdouble)
    far_true = z_true + np.longdouble(L0) + np.longdouble(1e-7) * rng.uniform(-1, 1, z_true.size).astype(np.longdouble)
    z, far = z_true.astype(np.float64), far_true.astype(np.float64)
    err = float(np.max(np.abs((far - z).astype(np.longdouble) - (far_true - z_true)))) * SIGMA0 / DELTA
    scale = cs.ulp_stress_scale(SIGMA0, float(far.max()), DELTA)
    assert err <= scale
    assert err >= 0.5 * scale


@pytest.mark.parametrize("value", [141704.62378, 70852.3118901, 1.23456789e-3, 9.9e5])
def test_print_unit_is_the_last_digit_of_the_record(value):
    # %.12g keeps 12 significant digits: it rounds to half the unit and a change of one unit shows
    unit = cs.print_unit(value)
    x = value * (1 + np.linspace(-1e-9, 1e-9, 1001))
    printed = np.array([float(f"{v:.12g}") for v in x])
    # (plus the float64 rounding of the reference values themselves, two units in their last place)
    assert np.max(np.abs(printed - x)) <= 0.5 * unit + 2 * np.spacing(value)
    assert float(f"{value + unit:.12g}") != float(f"{value:.12g}")


def test_layer_noise_model_against_independent_packings():
    # layer signal = common wave + the mean of n^2 independent particle terms; the rms difference of two
    # packings of a and b particles per side is the model's (Monte Carlo: 4000 pairs of 200 samples,
    # relative standard error 1/sqrt(2 x 4000 x 200) = 0.1 %, so 2 % is 20 of them)
    rng = np.random.default_rng(1)
    wave = np.sin(np.linspace(0, 3, 200))

    def layer(n, count):
        return wave + rng.normal(0.0, 1.0, (count, 200)) * (1.0 / n)  # the mean of n^2 unit variances

    ref = float(np.sqrt(np.mean((layer(4, 4000) - layer(4, 4000)) ** 2)))
    for a, b in ((4, 8), (8, 16), (4, 16)):
        d = float(np.sqrt(np.mean((layer(a, 4000) - layer(b, 4000)) ** 2)))
        assert d == pytest.approx(cs.layer_noise_model(ref, 4, a, b), rel=0.02)


def test_largest_difference_names_its_sample_and_layer():
    a = np.zeros((50, 7))
    b = a.copy()
    b[31, 4] = -3e-9
    b[10, 2] = 1e-9
    d = cs.largest_difference(readonly(a), readonly(b), 1e-9)
    assert (d.sample, d.layer) == (31, 4)
    assert d.value == pytest.approx(3.0, rel=1e-12)


def test_signal_difference_reads_only_up_to_t_end():
    dt = 1e-6
    a = np.zeros(100)
    b = np.zeros(100)
    b[60] = 5.0      # after t_end: the reflection, not compared
    b[40] = 0.5
    assert cs.signal_difference(a, b, 50 * dt, dt, 2.0) == pytest.approx(0.25, rel=1e-12)
