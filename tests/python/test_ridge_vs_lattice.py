"""The fit-free comparison of the ridge omega_max(k) with a theory branch (dispersion.compare_ridge),
on a layer chain with next-nearest-layer springs: the planes of the FCC packing along x."""

import numpy as np
import pytest

from granwave import chain, dispersion as disp, report
from granwave import analysis as ana, run as grun, theory as gth
from pyhelpers import readonly

A, KN = 1e-3, 1e5                      # paper particle (section 2.2)
KT = 0.5 * KN
M = 2000 * 4 / 3 * np.pi * A**3
L = A                                  # plane spacing d/2 along x (d = 2a)
# P wave along x (doc/theory.md): 8 contacts to the nearest planes with n_x^2 = 1/4, 2 to the
# next-nearest with n_x^2 = 1: K = 8 (kn/4 + 3 kt/4)/2 = kn + 3 kt per side, K2 = kn
K, K2 = KN + 3 * KT, KN
V_LONG = L * np.sqrt((K + 4 * K2) / M)  # omega -> (2/sqrt(m)) sqrt(K (kl/2)^2 + K2 (kl)^2)
DT_MD = 0.02 / np.sqrt(K / M)          # 1 % of the Verlet limit of the K spring alone
EVERY = 5
N = 200

# Tolerances, from the ridge's resolution: a wave's column ridge (centroid of |F|^4) is pulled
# towards its nearest frequency bin by <= 0.276 d_omega, 0.188 d_omega rms over offsets spread
# uniformly (checked below); a band-edge column, where the source spectrum falls, collects the
# neighbouring k's waves and stays within the two bins bracketing its wave (1 d_omega). With
# >= 20 points and <= 2 such edge points: rms <= sqrt(0.188^2 + 2/20) = 0.36 -> 0.4 d_omega.
MAX_BINS = 1.0
RMS_BINS = 0.4
MIN_POINTS = 20


def exact_branch(k):
    """omega(k) of the chain, written out: omega^2 = (4/m) (K sin^2(k l/2) + K2 sin^2(k l))."""
    return np.sqrt(4 / M * (K * np.sin(k * L / 2) ** 2 + K2 * np.sin(k * L) ** 2))


def test_tone_bias_of_the_ridge():
    # centroid of sinc^4(i - delta) over the bins i (|F|^4 of one tone in a rectangular window),
    # summed directly (+-2000 bins: the tail beyond is ~1e-10), against the stated constants
    i = np.arange(-2000, 2001)
    deltas = np.linspace(0.0, 1.0, 1001)[:-1]
    bias = np.array([np.sum(i * np.sinc(i - d) ** 4) / np.sum(np.sinc(i - d) ** 4) - d for d in deltas])
    # the constants are printed to 3 digits: 5e-4
    assert np.max(np.abs(bias)) == pytest.approx(disp.RIDGE_TONE_BIAS_MAX_BINS, abs=5e-4)
    assert np.sqrt(np.mean(bias**2)) == pytest.approx(disp.RIDGE_TONE_BIAS_RMS_BINS, abs=5e-4)
    # the package's ridge on a plane wave cos(k0 z - w t), k0 on a bin, w off it by delta
    nt, nz, dt, dz = 400, 16, 1.0, 1.0
    t, z = np.arange(nt)[:, None] * dt, np.arange(nz)[None, :] * dz
    d_omega = 2 * np.pi / (nt * dt)
    errs = []
    for d in (0.0, 0.2, 1 / 3, 0.5, 0.8):
        w = (40 + d) * d_omega
        spec = disp.spectrum(readonly(np.cos(2 * np.pi * 3 / nz * z - w * t)), dt, dz)
        om = disp.ridge(spec)
        errs.append((om[np.argmin(np.abs(spec.k - 2 * np.pi * 3 / (nz * dz)))] - w) / d_omega)
    # Dirichlet kernel of 400 samples vs sinc: ~1e-3 bins
    np.testing.assert_allclose(np.abs(errs), np.abs(np.interp([0.0, 0.2, 1 / 3, 0.5, 0.8], deltas, bias)),
                               atol=2e-3)


@pytest.fixture(scope="module")
def chain_spectrum():
    """Spectrum, ridge and sine fit (excited band) of the velocity of a step-driven chain,
    0.8 crossing times at the long-wave speed (no reflection in the record)."""
    n_steps = int(0.8 * N * L / V_LONG / DT_MD)
    run = chain.simulate_chain(N, K, M, DT_MD, n_steps, sample_every=EVERY, K2=K2)
    spec = disp.spectrum(readonly(run.velocity), EVERY * DT_MD, L)
    om = disp.ridge(spec)
    band = disp.excited_band(spec, om)
    fit = disp.fit_sine(spec.k, om, L, k_range=band.k_range)
    return spec, fit


def test_simulated_chain_has_the_next_nearest_branch():
    # the package's closed form against the one written here, and its maximum inside the zone
    k = np.linspace(0, np.pi / L, 1001)
    np.testing.assert_allclose(chain.chain_omega(k, K, M, L, K2=K2), exact_branch(k), rtol=1e-14)
    assert chain.chain_omega_max(K, M, K2) == pytest.approx(exact_branch(k).max(), rel=1e-5)  # grid of pi/1000
    with pytest.raises(ValueError, match="Verlet limit"):
        chain.simulate_chain(10, K, M, 2.01 / chain.chain_omega_max(K, M, K2), 10, K2=K2)


def test_ridge_follows_a_non_sine_branch_within_its_resolution(chain_spectrum):
    spec, fit = chain_spectrum
    rc = disp.compare_ridge(fit.k, fit.omega, exact_branch(fit.k), spec.d_omega, V_LONG)
    assert rc.k.size >= MIN_POINTS
    assert rc.max_bins <= MAX_BINS and rc.rms_bins <= RMS_BINS
    # the relative numbers are the same deviations divided by the branch
    rel = fit.omega / exact_branch(fit.k) - 1
    assert rc.max_percent == pytest.approx(100 * np.max(np.abs(rel)), rel=1e-12)
    # long-wave slope: independent per-point errors give the stated resolution as one sigma: 3 sigma
    assert rc.n_long >= 3
    assert abs(rc.v_long_percent) <= 3 * rc.v_long_expected_percent
    # the sine fit of this band is far from the zone-edge frequency (the report's old comparison)
    w_edge = exact_branch(np.pi / L)
    assert fit.omega0 / w_edge - 1 > 0.2


def test_wrong_branch_fails_the_comparison(chain_spectrum):
    spec, fit = chain_spectrum
    # the sine through the zone-edge frequency: right at k = pi/l, 61 % low in slope at k -> 0
    w_edge = exact_branch(np.pi / L)
    rc = disp.compare_ridge(fit.k, fit.omega, w_edge * np.sin(fit.k * L / 2), spec.d_omega, w_edge * L / 2)
    assert rc.rms_bins > 10 * RMS_BINS
    # the ridge's slope is that of the true branch: sqrt((K + 4 K2)/K) = 1.61 times the sine's
    assert rc.v_long_percent > 10 * 3 * rc.v_long_expected_percent
    # a branch 3 % high: the band's omega spans ~1..34 bins (rms ~22), so it moves by ~0.66 bins rms
    rc2 = disp.compare_ridge(fit.k, fit.omega, 1.03 * exact_branch(fit.k), spec.d_omega, 1.03 * V_LONG)
    assert rc2.rms_bins > RMS_BINS


def test_compare_ridge_rejects_bad_input():
    with pytest.raises(ValueError, match="one shape"):
        disp.compare_ridge(np.ones(3), np.ones(2), np.ones(3), 1.0, 1.0)
    with pytest.raises(ValueError, match="positive"):
        disp.compare_ridge(np.ones(3), np.ones(3), np.zeros(3), 1.0, 1.0)


@pytest.fixture(scope="module")
def x_run(tmp_path_factory):
    """The chain written as a P-wave run along x with kt = kn/2 (one particle per plane)."""
    d = tmp_path_factory.mktemp("xrun")
    n_steps = int(1.0 * N * L / V_LONG / DT_MD)
    r = chain.simulate_chain(N, K, M, DT_MD, n_steps, sample_every=EVERY, amplitude=2e-7, K2=K2)
    chain.write_run_dir(str(d), r, L, KN, M, A, timestep=DT_MD, polarisation="x", direction="x",
                        extra={"kt": KT, "waveform": "step", "amplitude": 2e-7})
    run = grun.load_run(str(d))
    return run, ana.analyse_run(run)


def test_report_along_x_compares_the_ridge_with_the_lattice_branch(x_run):
    run, res = x_run
    th = res.theory
    # the lattice P branch along x is the chain's (u_x decouples from the rotations: mirrors y, z)
    k = np.linspace(0.01, 1, 50) * np.pi / L
    np.testing.assert_allclose(gth.acoustic_branch(run.meta, k), exact_branch(k), rtol=1e-10)
    assert th.v_long == pytest.approx(V_LONG, rel=1e-6)  # slope at 1e-4 pi/l0: dispersion 1e-9
    # not a sine: the ratio to the zone-edge sine is sqrt((K + 4 K2)/K) = 1.612 at k -> 0 (first
    # point of k_axis at pi/(120 l0): dispersion ~1e-4)
    assert not th.is_sine and th.sine_deviation == pytest.approx(np.sqrt((K + 4 * K2) / K) - 1, rel=1e-3)
    rows = {q["name"]: q for q in report.report_quantities(run, res)}
    for name in ("omega0_fft", "omega0_paper", "V_omega_fft", "V_omega_paper"):
        assert rows[name]["measured"] is not None and rows[name]["theory"] is None
        assert "not omega0 sin(k l0/2)" in rows[name]["theory_reason"]
    rc = res.ridge_check
    assert rc.k.size >= MIN_POINTS and rc.max_bins <= MAX_BINS and rc.rms_bins <= RMS_BINS
    assert abs(rows["V_long_ridge"]["measured_vs_theory_percent"]) <= 3 * rc.v_long_expected_percent
    data = report.report_data(run, res)
    rv = data["ridge_vs_lattice"]
    assert rv["rms_bins"]["value"] == rc.rms_bins and rv["branch"] == "lattice P" and rv["reason"] is None
    assert "Ridge vs lattice P branch" in report.report_markdown(data)


@pytest.mark.parametrize("direction, pol, kt", [("z", "z", 0.0), ("z", "z", KT), ("z", "x", 0.0),
                                                ("x", "z", 0.0), ("x", "y", 0.0)])
def test_nearest_layer_branches_keep_the_sine_theory(direction, pol, kt):
    # nearest-layer chains: P along z (u_z does not couple to rotations), S without kt; along x a
    # transverse wave has no next-nearest coupling without kt (the in-plane contact is normal to it)
    l0 = 2 * A / np.sqrt(2) if direction == "z" else A
    meta = {"a": A, "k": KN, "kt": kt, "m": M, "l0": l0, "direction": direction, "polarisation": pol}
    th = gth.theory(meta)
    assert th.is_sine
    # with rotations the S wave along z bends away from the sine (section 3.5)
    th_s = gth.theory(dict(meta, kt=KT, direction="z", polarisation="x", l0=2 * A / np.sqrt(2)))
    assert not th_s.is_sine and th_s.sine_deviation > 0.01
