"""granwave.studies.anisotropy: the ratios of section 3.3 from lattice speeds, the symmetries
the module relies on, and the analysis of a wave along x on a synthetic plane-chain record."""

import numpy as np
import pytest

from granwave import analysis as ana
from granwave.studies import anisotropy, waves
from test_study_waves import DC, KN, M, chain_run, lattice_branch, spacing


def lattice_long_wave(direction, pol):
    """Slope omega/k of the exact lattice branch at k = 1e-4 pi/l (m/s): its dispersion there
    is (k l)^2/24 ~ 4e-10, the eigensolver's round-off 1e-15 omega_max^2 / omega^2 ~ 1e-7."""
    k = np.array([1e-4 * np.pi / spacing(direction)])
    return lattice_branch(direction, pol, k, DC)[0] / k[0]


def test_lattice_moduli_are_eq10_and_the_papers_ratios():
    # without friction the micro-macro transition is exact for the FCC lattice: rho V^2 of
    # every axis wave is its eq. 10 component (the density m/(d^3/sqrt 2) of the same fabric)
    C = anisotropy.eq10_tensor(KN, DC)
    rho = M / (DC**3 / np.sqrt(2))
    speeds = {}
    for wave in anisotropy.WAVES:
        v = lattice_long_wave(*wave)
        assert rho * v * v == pytest.approx(anisotropy.tensor_component(C, wave), rel=1e-6)
        speeds[wave] = {"lattice": v}
    rows = anisotropy.analyse_ratios(speeds, C)
    assert [r["components"] for r in rows] == [r[4] for r in anisotropy.RATIOS]
    for r in rows:
        # the lattice gives the paper's ratios (section 3.3: 1.25, 2, 2) to the slopes' 1e-7
        assert r["lattice"] == pytest.approx(r["paper"], rel=1e-6)
        assert r["eq10"] == pytest.approx(r["paper"], rel=1e-12)


def test_the_symmetries_behind_the_measured_ratios():
    # Cyxyx (S along y, pol x) is measured as Cxyxy (S along x, pol y): the square layers'
    # 90 degree rotation about z maps one wave onto the other; and without friction
    # Czxzx = Cxzxz (central forces: C fully symmetric). Both to the slopes' round-off 1e-7
    assert lattice_long_wave("y", "x") == pytest.approx(lattice_long_wave("x", "y"), rel=1e-7)
    assert lattice_long_wave("z", "x") == pytest.approx(lattice_long_wave("x", "z"), rel=1e-7)
    # the rotation holds for the branch at every k, not only the long-wave limit
    k = np.linspace(0.1, 1, 10) * np.pi / spacing("x")
    np.testing.assert_allclose(lattice_branch("y", "x", k, DC), lattice_branch("x", "y", k, DC), rtol=1e-10)


def test_the_p_wave_along_x_is_not_a_sine():
    # planes d/2 apart couple to n +- 1 and n +- 2: omega(pi/l) = 2 sqrt(K1/m) comes from the
    # nearest planes alone while the long-wave slope has K1 + 4 K2, so omega0 l/2 of the zone
    # edge is sqrt(K1/(K1 + 4 K2)) = 1/sqrt(5) of the long-wave speed (K1 = K2 = kn)
    springs = waves.plane_springs("x", "x", KN, DC, 0.0)
    assert springs == pytest.approx((KN, KN), rel=1e-12)
    l = spacing("x")
    zone_edge_sine = waves.chain_omega0(springs, M) * l / 2
    assert zone_edge_sine / waves.long_wave_speed(springs, M, l) == pytest.approx(1 / np.sqrt(5), rel=1e-12)


@pytest.fixture(scope="module")
def x_chain():
    run = chain_run("x", "x")
    return run, ana.analyse_run(run)


def test_analyse_wave_along_x(x_chain):
    run, res = x_chain
    w = anisotropy.analyse_wave(run, res)
    assert w["wave"] == ["x", "x"] and w["label"] == "P along x"
    # the record is the pre-loaded chain (two source and two held planes, K2 > 0 integrated):
    # the chain reference gives the same peak times on the same planes to round-off, where a
    # plane off would shift every time by l/V = 4 samples; V1 is then the chain's
    t_chain = waves.chain_peak_times(run, res.track.layers, res.t_end)
    assert np.max(np.abs(t_chain - res.track.peaks.time)) < 1e-6 * run.meta["dt"]
    assert w["measured"]["V1"] == pytest.approx(w["theory"]["V1_chain"], rel=1e-12)
    # no sine fit along x for P, with the next-nearest coupling as the reason
    assert w["measured"]["sine"] is None and "n +- 2" in w["reasons"]["sine"]
    # the first peak lags, the front travels at the long-wave speed: V1 < front
    assert w["measured"]["V1"] < w["measured"]["front"]
    # the ridge's long-wave slope against the exact (unloaded) branch: the pre-load's shift
    # plus at most three times its resolution (independent per-point errors of 0.188 bins rms,
    # granwave.dispersion.RidgeComparison.v_long_expected_percent)
    rb = w["ridge_vs_branch"]
    assert abs(w["measured"]["ridge"] / w["theory"]["lattice"] - 1) * 100 <= 3 * rb["v_long_expected_percent"] + \
        100 * (1 - w["theory"]["preload"] / w["theory"]["lattice"])
