"""granwave.studies.waves: the plane chain, the V(z) methods, the pulse durations and the
wavelength inversions of sections 3.3 and 3.4, on synthetic signals with known answers."""

import numpy as np
import pytest

from pyhelpers import readonly
from granwave import columns, lattice, paper
from granwave import analysis as ana, run as grun
from granwave.studies import waves

A, KN = 1e-3, 1e5                         # paper particle and stiffness (section 2.2)
M = 2000 * 4 / 3 * np.pi * A**3
OVERLAP = 2 * A * 1e-3                    # delta = 1e-3 d, the decks' overlap
DC = 2 * A - OVERLAP                      # contact distance
WAVES = (("z", "z"), ("z", "x"), ("x", "x"), ("x", "y"), ("x", "z"))
AXIS = {"x": 0, "y": 1, "z": 2}


def spacing(direction):
    return DC / np.sqrt(2) if direction == "z" else DC / 2


def lattice_branch(direction, pol, k, d):
    """omega(k) (1/s) of the exact 6-dof lattice (kt = 0) whose eigenvector is most along pol."""
    e = np.zeros(3)
    e[AXIS[direction]] = 1.0
    br = lattice.branches_along(e, k, KN, 0.0, M, A, d=d)
    pick = np.argmax(np.abs(br.modes[:, AXIS[pol], :]), axis=1)
    return br.omega[np.arange(k.size), pick]


def chain_run(direction="z", pol="z", n_layers=120, n_samples=700, per_sample=3, dt=1e-6):
    """A RunData in the decks' layout (source layers, mobile layers, held layers) whose
    mobile layers are the pre-loaded plane chain of the paper's packing."""
    l0 = spacing(direction)
    end = 1 if direction == "z" else 2
    springs = waves.plane_springs(direction, pol, KN, DC, OVERLAP)
    stress, c = waves.chain_signals(springs, M, dt / per_sample, (n_samples - 1) * per_sample, per_sample,
                                    n_layers - 2 * end, 2e-7)
    sigma0 = 1.417e5                      # Pa, the static stress (doc/compute_stress_layer.rst)
    area = DC * DC                        # m^2 per particle, any constant: only times matter here
    fields = {name: np.zeros((n_samples, n_layers)) for name in
              ("sxx", "syy", "szz", "sxy", "sxz", "syz", "ux", "uy", "uz", "vx", "vy", "vz")}
    for name in ("sxx", "syy", "szz"):
        fields[name] += sigma0
    mobile = slice(end, n_layers - end)
    fields[columns.stress_name(direction, pol)][:, mobile] += stress / area
    fields["u" + pol][:, :end] = c.source[:, None]
    fields["u" + pol][0, :end] = 0.0      # the record's first sample is before the shift
    fields["u" + pol][:, mobile] = c.displacement
    fields["v" + pol][:, mobile] = c.velocity
    meta = {"dt": dt, "l0": l0, "direction": direction, "polarisation": pol, "k": KN, "kt": 0.0, "m": M,
            "a": A, "n_layers": n_layers, "z_source": 0.0, "waveform": "step", "amplitude": 2e-7,
            "steps_per_sample": per_sample}
    return grun.RunData(t=np.arange(n_samples) * dt, z=np.arange(n_layers) * l0, fields=fields, meta=meta)


@pytest.mark.parametrize("direction,pol", WAVES)
def test_plane_springs_are_the_exact_lattice_branch(direction, pol):
    # without pre-load the plane chain omega^2 = (4/m) sum_p K_p sin^2(k p l/2) is the
    # 6-dof Bloch branch along an axis (kt = 0: no rotations): equal to the eigensolver's
    # round-off, ~1e-15 of omega_max^2 relative to omega^2 >= 0.02 omega_max^2 at k >= 0.1 pi/l
    l = spacing(direction)
    k = np.linspace(0.1, 1.0, 10) * np.pi / l
    springs = waves.plane_springs(direction, pol, KN, DC, 0.0)
    w2 = 4 / M * sum(K * np.sin(k * p * l / 2) ** 2 for p, K in enumerate(springs, start=1))
    np.testing.assert_allclose(np.sqrt(w2), lattice_branch(direction, pol, k, DC), rtol=1e-10)
    # and its long-wave speed is the branch's slope at k -> 0 (dispersion (k l)^2/24 ~ 4e-10 at 1e-4 pi/l)
    k0 = np.array([1e-4 * np.pi / l])
    assert waves.long_wave_speed(springs, M, l) == pytest.approx(
        lattice_branch(direction, pol, k0, DC)[0] / k0[0], rel=1e-7)


@pytest.mark.parametrize("direction,pol", WAVES)
def test_plane_springs_with_preload_are_the_hessian_of_the_compressed_contacts(direction, pol):
    # Hookean repulsion f = kn (2a - r) along the centre line, every contact at r = d_c:
    # displacing the neighbours of plane p by +-eps along pol changes the force on the
    # centre sphere by K_p (2 eps). Central difference: truncation (eps/d)^2 K = 5e-8 N/m;
    # round-off of the positions (2e-16 x 1.4e-3 m) gives kn x 3e-19 m = 3e-14 N per contact,
    # 4 contacts over 2 eps = 2e-9 m: 6e-5 N/m, far below the pre-load term f0/d = 100 N/m
    l = spacing(direction)
    e, q = np.eye(3)[AXIS[direction]], np.eye(3)[AXIS[pol]]
    offsets = lattice.fcc_neighbour_offsets(DC)
    plane = np.rint(offsets @ e / l).astype(int)
    eps = 1e-9

    def force(p, shift):
        r = offsets + np.where(plane[:, None] == p, shift * q, 0.0)
        dist = np.linalg.norm(r, axis=1)
        return float(np.sum(-KN * (2 * A - dist)[:, None] * r / dist[:, None], axis=0) @ q)

    hessian = [(force(p, eps) - force(p, -eps)) / (2 * eps) for p in range(1, plane.max() + 1)]
    springs = waves.plane_springs(direction, pol, KN, DC, OVERLAP)
    np.testing.assert_allclose(springs, hessian, rtol=0, atol=1e-3)
    unloaded = waves.plane_springs(direction, pol, KN, DC, 0.0)
    assert max(abs(u - s) for u, s in zip(unloaded, springs)) > 50  # the pre-load term is resolved


def test_local_speed_methods_converge_at_second_order():
    # peak times t(z) = z/V0 + b z^(1/3) (an Airy-like lag, V(10 l0) = 0.96 V0): the exact
    # local speed is 1/t'(z). Every local method is a centred second-order estimate, so
    # halving the layer spacing h divides its error by 4; the next order is O((w h/z)^2)
    # with the window half-width w <= 5 layers: <= (5 x 0.5/20)^2 = 1.6 % per error, so the
    # ratio is 4 within 0.2
    l0, v0 = spacing("z"), 218.3
    b = 0.12 * (10 * l0) ** (2 / 3) / v0
    zq = np.array([20.0, 80.0]) * l0
    exact = 1 / (1 / v0 + b / 3 * zq ** (-2 / 3))
    for method in ("five_layer", "centred", "linear_window"):
        err = []
        for h in (l0 / 2, l0 / 4):
            z = np.arange(1, 200 * l0 / h) * h
            zz, vv = waves.local_speed(readonly(z), readonly(z / v0 + b * np.cbrt(z)), method)
            err.append(np.interp(zq, zz, vv) - exact)
        assert np.all(np.abs(err[0]) > 0)
        np.testing.assert_allclose(err[0] / err[1], 4.0, atol=0.2, err_msg=method)
    # the mean speed from the source is distance over time, lower than the local speed (acceleration)
    z = np.arange(1, 200) * l0
    zz, vm = waves.local_speed(z, z / v0 + b * np.cbrt(z), "mean_from_source")
    assert np.all(vm < 1 / (1 / v0 + b / 3 * z ** (-2 / 3)))


def test_first_oscillation_of_a_sine():
    # two periods P of sin(2 pi (t - t0)/P) after t0, zero before, 2000 samples a period (the
    # 1 % level is reached 3.2 samples after t0): the 1 % arrival is at t0 + P asin(0.01)/(2 pi),
    # the peak at P/4, the 1 % down-crossing at P/2 minus that, the minimum at 3P/4 and the
    # zero up-crossing at P. Linear interpolation of a crossing errs by dt^2 |s''|/(8 |s'|)
    # <= 0.01 omega dt^2/8 there; a parabola's vertex on a sine sampled at omega dt = 0.0031
    # errs by < (omega dt)^2 dt
    P, dt = 2000e-7, 1e-7
    t0 = 50.3e-6
    t = np.arange(5000) * dt
    s = np.where((t > t0) & (t < t0 + 2 * P), np.sin(2 * np.pi * (t - t0) / P), 0.0)
    osc = waves.first_oscillation(readonly(s), dt)
    lead = P * np.arcsin(0.01) / (2 * np.pi)
    tol = (2 * np.pi * dt / P) ** 2 * dt
    assert osc.arrival[0] == pytest.approx(t0 + lead, abs=tol)
    assert osc.peak[0] == pytest.approx(t0 + P / 4, abs=tol)
    assert osc.level_end[0] == pytest.approx(t0 + P / 2 - lead, abs=tol)
    assert osc.minimum[0] == pytest.approx(t0 + 3 * P / 4, abs=tol)
    assert osc.zero_up[0] == pytest.approx(t0 + P, abs=tol)
    assert osc.duration("full")[0] == pytest.approx(P - lead, abs=2 * tol)
    assert osc.duration("twice_rise")[0] == pytest.approx(P / 2 - 2 * lead, abs=2 * tol)
    # a record ending inside the negative lobe has no full oscillation
    cut = waves.first_oscillation(s, dt, t_end=t0 + 0.9 * P)
    assert np.isnan(cut.zero_up[0]) and np.isfinite(cut.level_end[0])


def test_wavelength_inversions_invert_the_sine_branch():
    # omega = omega0 sin(k l0/2): group velocity V0 cos(x), phase velocity V0 sin(x)/x, x = k l0/2
    l0, v0 = spacing("z"), 218.29
    k = np.linspace(0.05, 0.95, 19) * np.pi / l0
    x = k * l0 / 2
    # arccos is exact to round-off (~1e-15 / sin(x) relative near x -> 0: 1e-13 at x = 0.08)
    np.testing.assert_allclose(waves.wavelength_group(v0 * np.cos(x), v0, l0), 2 * np.pi / k, rtol=1e-12)
    # bisection to 1e-13 in x: relative 1e-13/x <= 1.3e-12
    np.testing.assert_allclose(waves.wavelength_phase(v0 * np.sin(x) / x, v0, l0), 2 * np.pi / k, rtol=1e-11)
    # the amplification is (V0/lambda) d lambda/dV: central difference, truncation ~h^2 = 1e-12
    v = v0 * np.cos(x)
    h = 1e-6 * v0
    num = (waves.wavelength_group(v + h, v0, l0) - waves.wavelength_group(v - h, v0, l0)) / (2 * h)
    np.testing.assert_allclose(waves.group_amplification(v, v0), num * v0 / (2 * np.pi / k), rtol=1e-5)
    # speeds above V0 have no wavenumber
    assert np.isnan(waves.wavelength_group(np.array([1.01 * v0]), v0, l0)[0])
    assert np.isnan(waves.wavelength_phase(np.array([1.01 * v0]), v0, l0)[0])


def test_the_paper_inverts_the_group_velocity():
    # section 3.4: lambda20 = 10.1 l0 from V(20 l0) ~ 208 m/s with V0 = 218.59 m/s. The group
    # inversion maps it back within the printed digits: lambda to +-0.05 l0 moves V by
    # V0 sin(pi/lambda) pi/lambda^2 0.05 = 0.10 m/s, "208" is +-0.5 m/s
    i = paper.WAVELENGTH_POSITIONS.index(20)
    lam = paper.WAVELENGTH_K_L0[i]
    v = waves.paper_implied_speeds([lam], paper.V_OMEGA_PZ)[0]
    assert abs(v - paper.V_OMEGA_PZ_AT_20) <= 0.6
    # the phase velocity of that wavelength is 7 m/s faster: not the paper's relation
    x = np.pi / lam
    assert paper.V_OMEGA_PZ * np.sin(x) / x - paper.V_OMEGA_PZ_AT_20 > 5


@pytest.fixture(scope="module")
def p_chain():
    run = chain_run("z", "z")
    return run, ana.analyse_run(run)


def test_analyse_mode_maps_the_run_layers_onto_the_chain(p_chain):
    # the record is the pre-loaded chain itself, so the chain reference must give the same
    # peak times on the same layers: zero lag to round-off, where a layer off would lag by
    # l0/V = 6.5 samples; V1 then equals the chain's V1 to round-off
    run, res = p_chain
    out = waves.analyse_mode(run, res)
    assert abs(out["V1"]["peak_lag_vs_chain"]) < 1e-6 * run.meta["dt"]
    assert out["V1"]["value"] == pytest.approx(out["V1"]["chain"], rel=1e-12)
    # V1 of a step pulse is below the long-wave speed: the first peak accelerates (section 3.3)
    assert out["V1"]["value"] < out["theory"]["v_long_preload"] < out["theory"]["v_long"]
    # omega0 of the pre-loaded chain is 2 sqrt(K/m) with K = 2 kn (1 - delta/d). The column
    # fit omega0 = sum(s w)/sum(s^2), s = sin(k l0/2), of ridge points w each within one
    # frequency bin of the branch (0.276 bin inside the band, about one at its edges:
    # granwave.dispersion.RidgeComparison) errs by at most d_omega sum(s)/sum(s^2)
    s = np.sin(res.fit.k * run.meta["l0"] / 2)
    bound = res.spectrum.d_omega * np.sum(s) / np.sum(s * s)
    assert abs(res.fit.omega0_columns - out["theory"]["omega0_preload"]) < bound


def test_wavelength_speeds_of_the_record_equal_the_finely_sampled_chain(p_chain):
    # five-layer speeds from 1 us samples (parabolic peaks) against the chain sampled every
    # MD step: the parabola's bias is <= 4.8e-4 dt for a lobe of width >= 10 dt (test_speed),
    # the rise time here is >= 28 dt; two such errors over the layer-to-layer time of
    # 6.5 dt give <= 1.5e-4 of V
    run, res = p_chain
    wl = waves.analyse_mode_wavelengths(run, res)
    five = np.array([np.nan if v is None else v for v in wl["speeds"]["five_layer"]])
    fine = np.array([np.nan if v is None else v for v in wl["speeds"]["chain"]])
    ok = np.isfinite(five)
    assert ok.sum() >= 3                  # z/l0 = 10, 15, 20 (and 80) inside a 120-layer record
    np.testing.assert_allclose(five[ok], fine[ok], rtol=1.5e-4)
    # the durations of the record are the chain's (the same signal)
    for name, _ in waves.DURATIONS:
        a = np.array([np.nan if v is None else v for v in wl["durations"][name]])
        b = np.array([np.nan if v is None else v for v in wl["durations_chain"][name]])
        np.testing.assert_allclose(a[ok], b[ok], rtol=1e-12)
    # the first full oscillation is longer than its first lobe, and both grow with distance
    full = np.array(wl["durations"]["full"], dtype=float)[ok]
    lobe = np.array(wl["durations"]["level"], dtype=float)[ok]
    assert np.all(full > lobe) and np.all(np.diff(full) > 0) and np.all(np.diff(lobe) > 0)
