"""Fast tests of granwave.studies.friction (section 3.5) on synthetic signals with a known answer:
the layer chains of the lattice (granwave.chain, and the {u_x, theta_y} chain of the module),
a travelling wave packet, and white noise. No LAMMPS, no sweep tree."""

import numpy as np
import pytest

from granwave import chain, dispersion, lattice
from granwave.studies import friction as fr
from pyhelpers import fronted_signal, readonly

# the paper's packing (section 2.2): a = 1 mm, rho0 = 2000 kg/m^3, k = 1e5 N/m, delta/d = 1e-3
A = 1e-3
KN = 1e5
M = 2000.0 * 4.0 / 3.0 * np.pi * A**3
D = 2 * A * (1 - 1e-3)
L0 = D / np.sqrt(2.0)
SHIFT = 2e-7           # source shift Delta = 1e-4 d (m)
DT_MD = 1e-6 / 3       # the decks' time step (s), 3 steps per 1 us sample


def _branches(kt):
    return (lambda k: lattice.frictional_s_branches(np.asarray(k), KN, kt, M, A, d=D)[:, 0],
            lambda k: lattice.frictional_s_branches(np.asarray(k), KN, kt, M, A, d=D)[:, 1])


def test_long_wave_speeds_follow_the_fabric_sums():
    """For the FCC fabric, sum n_z^4 = 2, sum n_z^2 (1 - n_z^2) = 2, sum n_z^2 n_x^2 = 1,
    sum n_z^2 (1 - n_x^2) = 3 and, minor-symmetrised, (1/4) sum (n_z^2 + n_x^2 - 4 n_x^2 n_z^2) = 1
    over the 12 contacts: rho Vp^2 ~ 2 (k + kt), rho Vs^2 ~ k + 3 kt (eq. 10 as written, rotations
    held) and k + kt (free rotations). So the lattice speeds scale as sqrt(1 + kt/k), eq. 10's S speed
    as sqrt(1 + 3 kt/k), and eq. 10's P speed is the lattice's."""
    kt = np.array([0.0, 0.2, 0.5, 1.0, 2.0]) * KN
    v = fr.long_wave_speeds(kt, KN, M, A, D)
    # the lattice slopes are omega/k at k = 1e-4 pi/l0, low by (k l0)^2/24 ~ 4e-10 (sine
    # dispersion); eq. 10 is exact: 1e-7 covers both
    np.testing.assert_allclose(v["P_lattice"] / v["P_lattice"][0], np.sqrt(1 + kt / KN), rtol=1e-7)
    np.testing.assert_allclose(v["S_lattice"] / v["S_lattice"][0], np.sqrt(1 + kt / KN), rtol=1e-7)
    np.testing.assert_allclose(v["S_eq10"] / v["S_eq10"][0], np.sqrt(1 + 3 * kt / KN), rtol=1e-7)
    np.testing.assert_allclose(v["S_eq10"], v["S_frozen"], rtol=1e-7)
    np.testing.assert_allclose(v["P_eq10"], v["P_lattice"], rtol=1e-7)
    # Vp/Vs = sqrt(2) at every kt (section 3.3: (Vpz/Vsz)^2 = 2 without friction)
    np.testing.assert_allclose(v["P_lattice"] / v["S_lattice"], np.sqrt(2.0), rtol=1e-7)


def test_dispersion_c3_of_a_sine_branch():
    """omega0 sin(k l0/2) = v k - v l0^2 k^3/24 + ...: c3 = v l0^2/24. The Richardson step
    removes the k^5 term; the k^7 term left is (k1 l0)^4/(5! ...) ~ 1e-6 of c3 at k1 = 0.02 pi/l0."""
    v = 218.0
    c3 = fr.dispersion_c3(lambda k: 2 * v / L0 * np.sin(k * L0 / 2), v, L0)
    assert c3 == pytest.approx(v * L0**2 / 24, rel=1e-5)


def _chain_t_end(z_over_l0, n_last, v, t_record):
    """End of a chain layer's record before the wave reflected at the far wall (layer n_last)
    arrives, less 4 Airy-head widths (as granwave.windows.usable_record)."""
    t_r = (2 * n_last - z_over_l0) * L0 / v
    width = np.cbrt(v * L0 * L0 * t_r / 8)
    return np.minimum(t_r - 4 * width / v, t_record)


def test_speeds_of_a_step_in_the_layer_chain():
    """The P wave along z at kt = k is the layer chain with springs 2 (k + kt) (no rotation couples
    to u_z). The front speed recovers the long-wave speed; V1 lies below it by the lag of the Airy
    peak, and airy_peak_speed predicts that lag."""
    kt = KN
    K = 2 * (KN + kt)
    n = 198  # layers 1..198 between the source wall (layer 0) and the held wall (layer 199)
    run = chain.simulate_chain(n, K, M, DT_MD, 3600, sample_every=3, amplitude=SHIFT)
    z = np.arange(1, n + 1) * L0
    v = L0 * np.sqrt(K / M)
    t_end = _chain_t_end(np.arange(1, n + 1), n + 1, v, run.t[-1])
    res = fr.analyse_speeds(z, readonly(run.force), readonly(run.displacement), 1e-6, t_end, SHIFT, v,
                            v * L0**2 / 24, L0)
    # velocity Verlet at omega_max dt = 0.15 has an O((omega dt)^2/24) = 1e-3 phase error at the
    # zone edge and far less at the front's long waves: 3e-3 covers the fit (as test_speed)
    assert res["front"] == pytest.approx(v, rel=3e-3)
    lag = 1 - res["V1"] / v
    assert 0.005 < lag < 0.02  # the peak lags: about 1 % over this record (section 3.3: 216 vs 218.5)
    # the Airy peak is the leading far-field term; it must account for the lag to 20 % of it
    assert res["V1"] == pytest.approx(res["V1_airy"], abs=0.2 * lag * v)


def test_gap_mode_of_the_held_source_layer():
    """The S wave with rotations at kt = 2 k: the {u_x, theta_y} chain with the source layer held
    (no rotation) keeps an oscillation at the source whose frequency lies in the gap between the
    shear and the rotational branch, so it cannot propagate: its amplitude falls away from the
    source. The frequency is read to the window's bin (2 pi/0.6 ms)."""
    kt = 2 * KN
    ch = chain.simulate_rotational_chain(200, KN, kt, M, A, D, DT_MD, 3600, 3, SHIFT)
    g = fr.gap_mode(readonly(ch["vx"]), 1e-6)
    shear, rot = _branches(kt)
    k = np.linspace(0, np.pi / L0, 801)
    lo, hi = shear(k).max(), rot(k).min()
    assert lo + g["bin"] < g["omega"] < hi - g["bin"]
    assert g["decay"] < 0.9  # evanescent: at least 10 % per layer (a propagating mode keeps ~1)
    assert np.all(np.diff(g["profile"]) < 0)


def test_branch_contrast_of_white_noise_is_the_rayleigh_ratio():
    """|F| of white Gaussian noise is Rayleigh distributed in every bin: mean/median =
    sqrt(pi/2)/sqrt(2 ln 2) = 1.0645 for any band. The band holds ~400 bins per half, the mean of
    a Rayleigh variable has relative spread sqrt(4/pi - 1) = 0.52: 5 sigma is 0.13."""
    rng = np.random.default_rng(11)
    spec = dispersion.spectrum(rng.standard_normal((899, 200)), 1e-6, L0)
    shear, rot = _branches(2 * KN)
    c = fr.branch_contrast(spec, rot, others=(shear,), l0=L0)
    expected = np.sqrt(np.pi / 2) / np.sqrt(2 * np.log(2))
    for key in ("forward", "backward"):
        assert c[key] == pytest.approx(expected, abs=5 * 0.523 * expected / np.sqrt(400))


def test_rotational_branch_of_a_ricker_source_travels_forward():
    """A Ricker source at f0 = 120 kHz (omega = 7.5e5 1/s, inside the rotational band
    5.78e5 .. 9.77e5 1/s, above the shear branch's 4.89e5 1/s) drives the rotational branch. The
    source radiates towards +z only and no reflection is in the 0.9 ms window, so the branch's
    forward half (k < 0, d omega/dk > 0 there) holds the wave and the backward half only the
    spatial window's leakage, whose sinc sidelobes fall below 0.1 three bins from the wave: the
    forward contrast is over ten times the backward one. The broadband step puts less of its
    power there than the Ricker, which is centred in the band."""
    kt = 2 * KN
    shear, rot = _branches(kt)
    share = {}
    for waveform, f0 in (("ricker", 1.2e5), ("step", 0.0)):
        ch = chain.simulate_rotational_chain(200, KN, kt, M, A, D, DT_MD, 2700, 3, SHIFT, waveform=waveform, param=f0)
        spec = dispersion.spectrum(ch["vx"][:899], 1e-6, L0)
        c = fr.branch_contrast(spec, rot, others=(shear,), l0=L0)
        assert c["forward"] > 10 * c["backward"]
        # the ridge is on the lattice branch: its local maximum within a bin
        # (RIDGE_TONE_BIAS_MAX_BINS = 0.28 for one wave, up to ~1 where columns mix)
        assert fr.branch_offset(spec, rot, L0)["max_bins"] <= 1.0
        share[waveform] = c["power_share"]
    assert share["ricker"] > 2 * share["step"]


def test_p_wave_with_kt_is_the_rescaled_frictionless_wave():
    """A chain with springs K (1 + kt/k) is the chain K with time / sqrt(1 + kt/k): stress
    x(1 + kt/k), and every measure taken in the wave's own time is the same: the coda RMS in a
    window scaled by 1/sqrt(1 + kt/k) equals the frictionless one, while a fixed window covers
    more of the faster wave's decay. Integrated at dt = 1/40 of the Verlet limit (phase error
    (omega dt)^2/24 < 1e-4 at the zone edge) and sampled every step: the differences left are the
    linear interpolation of s_ref at t sqrt(f), (omega_max dt_sample)^2/8 < 2e-3 of the peak."""
    f = 3.0
    K = 2 * KN
    w_max = 2 * np.sqrt(K * f / M)
    dt = 0.05 / w_max
    n_steps = int(0.6e-3 / dt)
    r0 = chain.simulate_chain(60, K, M, dt, n_steps, amplitude=SHIFT)
    r1 = chain.simulate_chain(60, K * f, M, dt, n_steps, amplitude=SHIFT)
    j = 9  # layer 10
    c = fr.scaling_check(r0.t, readonly(r0.force[:, j]), readonly(r1.force[:, j]), f)
    assert c["peak_ratio"] == pytest.approx(f, rel=2e-3)
    assert c["shape_max"] < 4e-3  # twice the interpolation bound: both signals are sampled
    window = 0.15e-3
    p0 = fr.pulse_amplitude_and_coda(r0.force[:, j], dt, r0.t[-1], window=window, windows=(window,))
    p1 = fr.pulse_amplitude_and_coda(r1.force[:, j], dt, r1.t[-1], window=window, windows=(window / np.sqrt(f),))
    assert p1["peak"] / p0["peak"] == pytest.approx(f, rel=2e-3)
    # the coda windows start and end on the sample grid, one sample of ~900 (stiff chain) to 1600:
    # quantisation ~1e-3 of the RMS at each end, besides the 4e-3 shape difference above
    assert p1["coda_windows"][0] == pytest.approx(p0["coda"], rel=5e-3)
    assert p1["coda"] < 0.95 * p0["coda"]  # the fixed window reaches further into the decay


def test_pulse_peak_is_the_crest_at_the_airy_time():
    """With t_head the pulse's peak is speed.crest_nearest's crest at the study's threshold, its
    half-rule peak speed.first_peaks'; the pulse end (1 % down-crossing) follows the main crest,
    before the trough (signals of test_speed's leading-lobe check)."""
    from granwave import speed
    dt = 1e-6
    t = np.arange(300) * dt
    t_head = 100e-6
    for lead, later in ((0.45, 0.0), (0.55, 0.0), (0.45, 2.5)):
        x = fronted_signal(t, t_head, lead, later)
        tp, hp, _ = speed.crest_nearest(x, dt, t_head, fr.HEAD_PEAK_MIN_REL_HEIGHT)
        pu = fr.pulse_amplitude_and_coda(readonly(x), dt, t[-1], window=50e-6, t_head=t_head)
        assert pu["peak"] == pytest.approx(hp) and pu["t_peak"] == pytest.approx(tp)
        assert t_head < pu["t_pulse_end"] < t_head + 12e-6
        assert pu["peak_half_rule"] == pytest.approx(speed.first_peaks(x[:, None], dt).amplitude[0])


def test_airy_peak_time_inverts_the_head_lag():
    """airy_peak_time solves z = V t - 1.0188 (3 c3 t)^(1/3): put back, the distance is z to
    round-off; without dispersion it is z/V."""
    v, c3 = 267.35, 0.6 * 267.35 * L0**2 / 24
    for zl in (1.0, 10.0, 80.0, 150.0):
        z = zl * L0
        t = fr.airy_peak_time(z, v, c3)
        assert v * t + fr.AIRY_PEAK_ARGUMENT * np.cbrt(3 * c3 * t) == pytest.approx(z, rel=1e-12)
        assert t > z / v
    assert fr.airy_peak_time(10 * L0, v, 0.0) == 10 * L0 / v


def test_rotational_chain_stress_has_the_long_wave_modulus():
    """A uniform shear u_x = gamma z with every layer rotated to its torque balance (the
    rotational row of the layer chain) is the long-wave S deformation with free rotations:
    rotational_chain_stress gives sigma_xz = -(k + kt) d^2/(2 V) gamma, the C_zxzx of the
    lattice with rotations (S_lattice^2 rho), not eq. 10's (k + 3 kt)."""
    kt = 2 * KN
    V = D**3 / np.sqrt(2.0)
    gamma = 1e-6
    n = 8
    z = np.arange(n) * L0
    phi0, phi1 = chain.layer_chain_blocks(KN, kt, M, A, D)
    w = np.sqrt(np.array([M, 0.4 * M * A * A]))
    # rotational row at a layer: phi0[1] y_j + phi1[1] y_{j+1} + phi1^T[1] y_{j-1} = 0, y = (sqrt(m) u, sqrt(I) th)
    # with u linear in z and theta uniform: solve for theta
    du = gamma * L0
    a_u = w[0] * (phi1[1, 0] - phi1[0, 1]) * du  # the u_j terms cancel (no coupling at k = 0)
    a_t = w[1] * (phi0[1, 1] + phi1[1, 1] + phi1[1, 1])
    theta = -a_u / a_t
    ch = {"ux": (gamma * z)[None, :], "theta": np.full((1, n), theta)}
    sig = chain.rotational_chain_stress(ch, KN, kt, A, D)[0, 1:-1]
    np.testing.assert_allclose(sig, -(KN + kt) * D**2 / (2 * V) * gamma, rtol=1e-9)
    v = fr.long_wave_speeds([kt], KN, M, A, D)["S_lattice"][0]
    assert (KN + kt) * D**2 / (2 * V) == pytest.approx(M / V * v**2, rel=1e-7)


def test_source_velocity_is_the_derivative_of_the_source():
    """The velocity fix wave/source gives the source layer: d/dt of chain.source_displacement
    (central differences at 1e-10 s, relative error ~ (h/T)^2)."""
    t = np.linspace(1e-7, 3e-5, 301)
    h = 1e-10
    for waveform, p in (("ricker", 1.2e5), ("halfsine", 2e-5), ("ramp", 2e-5)):
        num = (chain.source_displacement(t + h, waveform, SHIFT, p) - chain.source_displacement(t - h, waveform, SHIFT, p)) / (2 * h)
        inside = (t > 2 * h) & (np.abs(t - p) > 2 * h) if waveform != "ricker" else t < 3 / p - 2 * h
        np.testing.assert_allclose(chain.source_velocity(t, waveform, SHIFT, p)[inside], num[inside],
                                   rtol=1e-5, atol=1e-9 * np.max(np.abs(num)))
    assert np.all(chain.source_velocity(t, "step", SHIFT) == 0)
