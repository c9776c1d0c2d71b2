"""2D FFT dispersion analysis (paper section 3.4)."""

import subprocess
import sys
import os

import numpy as np
import pytest

from pyhelpers import readonly
from granwave import chain, dispersion as disp

NT, NZ = 240, 64
DT, DZ = 1e-6, 1.5e-3  # s, m: arbitrary sample spacings


def plane_wave(p, q, sign=-1):
    """cos(k0 z + sign w0 t) with k0 = p d_k, w0 = q d_omega on the FFT grid."""
    k0 = 2 * np.pi * p / (NZ * DZ)
    w0 = 2 * np.pi * q / (NT * DT)
    t = np.arange(NT)[:, None] * DT
    z = np.arange(NZ)[None, :] * DZ
    return k0, w0, np.cos(k0 * z + sign * w0 * t)


def test_plane_wave_peaks_on_its_grid_point():
    k0, w0, u = plane_wave(5, 17)
    spec = disp.spectrum(readonly(u), DT, DZ)
    # two peaks of equal height, (k0, w0) and (-k0, -w0); take the omega > 0 one
    pos = spec.omega > 0
    ip, jp = np.unravel_index(np.argmax(spec.amplitude[pos]), spec.amplitude[pos].shape)
    # exact grid values: omega and k are integer multiples of the spacings (1e-12: round-off)
    assert spec.omega[pos][ip] == pytest.approx(w0, rel=1e-12)
    assert spec.k[jp] == pytest.approx(k0, rel=1e-12)
    # a cosine on grid points puts N_t N_z / 2 into each of its two bins, nothing elsewhere
    assert spec.amplitude.max() == pytest.approx(NT * NZ / 2, rel=1e-12)
    rest = spec.amplitude.copy()
    rest[spec.amplitude > 0.25 * NT * NZ] = 0
    assert rest.max() < 1e-9 * NT * NZ
    # fftshift: omega = 0 and k = 0 at the centre index
    assert spec.omega[NT // 2] == 0 and spec.k[NZ // 2] == 0
    assert spec.d_omega == pytest.approx(2 * np.pi / (NT * DT), rel=1e-12)
    assert spec.d_k == pytest.approx(2 * np.pi / (NZ * DZ), rel=1e-12)


def test_backward_wave_at_negative_k():
    # cos(k0 z + w0 t) travels towards -z: peak at (-k0, +w0) in the omega > 0 half
    k0, w0, u = plane_wave(3, 11, sign=+1)
    spec = disp.spectrum(u, DT, DZ)
    pos = spec.omega > 0
    ip, jp = np.unravel_index(np.argmax(spec.amplitude[pos]), spec.amplitude[pos].shape)
    assert spec.k[jp] == pytest.approx(-k0, rel=1e-12)
    assert spec.omega[pos][ip] == pytest.approx(w0, rel=1e-12)


def test_paper_spacing_scales_omega_by_n_over_n_minus_1():
    # section 3.4: d_omega = 2 pi / t_max, t_max = (N_t - 1) dt
    _, w0, u = plane_wave(5, 17)
    paper = disp.spectrum(u, DT, DZ, spacing="paper")
    assert paper.d_omega == pytest.approx(2 * np.pi / ((NT - 1) * DT), rel=1e-12)
    om = disp.ridge(paper)
    j = np.argmax(paper.amplitude[paper.omega > 0].max(axis=0))
    assert om[j] == pytest.approx(w0 * NT / (NT - 1), rel=1e-12)


def test_ridge_of_plane_wave_is_its_frequency():
    k0, w0, u = plane_wave(7, 30)
    spec = disp.spectrum(u, DT, DZ)
    om = disp.ridge(spec)
    j = int(np.argmin(np.abs(spec.k - k0)))
    # column k0 has one bin above 1e-9 of the peak; phi = 4 weighting gives it to ~1e-12
    assert om[j] == pytest.approx(w0, rel=1e-9)


def test_sine_fit_exact_points():
    l0 = DZ
    k = np.linspace(-np.pi / l0, np.pi / l0, 41)
    w = 3.2e5 * np.abs(np.sin(k * l0 / 2))
    fit = disp.fit_sine(readonly(k), readonly(w), l0)
    assert fit.omega0 == pytest.approx(3.2e5, rel=1e-12)
    assert fit.velocity == pytest.approx(3.2e5 * l0 / 2, rel=1e-12)
    assert np.all(fit.k > 0)  # default range (0, pi/l0]


def test_mass_spring_chain_recovers_omega0():
    # 1D chain, 200 masses, fixed ends, step displacement of one end, velocity Verlet.
    # Paper layer chain for a P wave: K = 2k per particle (k = 1e5 N/m), m = 8.3776e-6 kg;
    # exact omega0 = 2 sqrt(K/m) = 309019 1/s (shared/paper/README.md).
    K, m, l0 = 2e5, 8.377580409572781e-6, 1.4142135623730951e-3
    w = np.sqrt(K / m)
    dt = 0.02 / w               # 1 % of the Verlet limit 2/omega0: integration error ~1e-4 %
    n = 200
    n_steps = int(0.8 * n / w / dt)  # front crosses one mass in 1/w: stop before it reaches the far end
    run = chain.simulate_chain(n, K, m, dt, n_steps, sample_every=5)
    spec, om, fit = disp.dispersion_pipeline(readonly(run.displacement), run.t[1], l0)
    # tolerance 0.1 %: the brief's requirement; the ridge is resolved to ~2 % of omega0
    # per k (d_omega = 2 pi/t_max) and the fit over 100 k values averages that down.
    assert fit.omega0 == pytest.approx(2 * np.sqrt(K / m), rel=1e-3)
    assert fit.velocity == pytest.approx(np.sqrt(K / m) * l0, rel=1e-3)


def test_rejects_bad_input():
    with pytest.raises(ValueError, match="2D"):
        disp.spectrum(np.zeros(10), DT, DZ)
    with pytest.raises(ValueError, match="spacing"):
        disp.spectrum(np.zeros((4, 4)), DT, DZ, spacing="matlab")


def test_numpy_fallback_warns_and_agrees():
    # block pyfftw in a fresh interpreter: the module must warn and use numpy.fft
    code = (
        "import sys, warnings; sys.modules['pyfftw'] = None\n"
        "import numpy as np\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    from granwave import dispersion as d\n"
        "assert d.fft_backend() == 'numpy', d.fft_backend()\n"
        "assert any('pyfftw not available' in str(x.message) for x in w), [str(x.message) for x in w]\n"
        "u = np.random.default_rng(3).normal(size=(50, 20))\n"
        "np.save(sys.argv[1], d.spectrum(u, 1e-6, 1e-3).amplitude)\n"
    )
    here = os.path.dirname(__file__)
    out = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"granwave_fallback_{os.getpid()}.npy")
    env = dict(os.environ, PYTHONPATH=os.path.join(here, "..", "..", "python"))
    subprocess.run([sys.executable, "-c", code, out], check=True, env=env)
    ref = np.load(out)
    os.remove(out)
    u = np.random.default_rng(3).normal(size=(50, 20))
    assert disp.fft_backend() == "pyfftw"
    # same transform, two libraries: agreement to round-off (1e-12 of the largest value)
    np.testing.assert_allclose(disp.spectrum(u, 1e-6, 1e-3).amplitude, ref, rtol=0, atol=1e-12 * ref.max())


def test_plots_return_axes():
    # style guide: plot(ax=None) creates and returns the Axes; Agg backend, nothing shown
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k0, w0, u = plane_wave(5, 17)
    spec = disp.spectrum(u, DT, DZ)
    ax = spec.plot(theory=[(spec.k, np.abs(spec.k) * w0 / k0, "linear")])
    assert isinstance(ax, matplotlib.axes.Axes)
    _, given = plt.subplots()
    assert spec.plot(ax=given) is given
    plt.close("all")


def test_ramp_source_fit_is_free_of_the_source_spectrum_slope():
    # paper P-wave layer chain, 200 masses, driven by a ramp of T = 2 pi/(0.3 omega0): the ramp's
    # displacement spectrum |sin(w T/2)|/w^2 has its first zero at 0.3 omega0, inside the branch,
    # so the excited band ends just below it where ln S falls steeply
    K, m, l0 = 2e5, 8.377580409572781e-6, 1.4142135623730951e-3
    w = np.sqrt(K / m)
    omega0 = 2 * w
    n, dt = 200, 0.02 / w
    r = chain.simulate_chain(n, K, m, dt, int(n / w / dt), sample_every=3, amplitude=2e-7,
                             waveform="ramp", param=2 * np.pi / (0.3 * omega0))
    nt = int(0.85 * n / w / (3 * dt)) + 1  # window of granwave report: 0.85 of the crossing time
    spec = disp.spectrum(readonly(r.velocity[:nt]), 3 * dt, l0)
    om = disp.ridge(spec)
    band = disp.excited_band(spec, om)
    assert band.k_hi < 0.2 * np.pi / l0  # omega(k_hi) below the spectral zero 0.3 omega0
    # fit resolution over the band: ridge points within half a bin of the branch bound the error
    # by (d_omega/2) sum|s| / sum s^2 (s = sin(k l0/2) of the fitted k)
    cols = disp.fit_sine(spec.k, om, l0, k_range=band.k_range)
    s = np.sin(cols.k * l0 / 2)
    bound = 0.5 * spec.d_omega * np.sum(np.abs(s)) / np.sum(s * s)
    fit = disp.fit_sine_both_ridges(spec, om, l0, band.k_range)
    # the column ridge alone is pulled low by the slope, the row ridge high
    assert cols.omega0 < omega0 and fit.omega0_rows > omega0
    assert fit.omega0_columns == cols.omega0
    # the combination is inside the resolution bound and closer than either ridge alone
    assert abs(fit.omega0 - omega0) < bound
    assert abs(fit.omega0 - omega0) < min(abs(cols.omega0 - omega0), abs(fit.omega0_rows - omega0))
    # c^2 = ((d omega/dk) d_k/d_omega)^2 at low k: (omega0 l0/2 * 2 pi/(n l0))^2 / d_omega^2
    c_low = (omega0 * l0 / 2) * spec.d_k / spec.d_omega
    assert 0.9 * c_low**2 < fit.row_weight <= c_low**2
