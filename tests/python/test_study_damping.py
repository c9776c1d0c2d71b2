"""granwave.studies.damping (section 3.2) on arrays with a known answer: no LAMMPS, no sweep tree."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from granwave import paper
from granwave.studies import damping as dm
from pyhelpers import readonly

K = paper.NORMAL_STIFFNESS
M = paper.PARTICLE_MASS


@pytest.mark.parametrize("gamma0", [0.0, 0.01, paper.DAMPING_GAMMA0, 1.0])
def test_contact_scales_match_an_integrated_collision(gamma0):
    # two spheres m_i = m_j = M meeting at v_n: the overlap x obeys m_ij x'' = -k x - gamma0 x';
    # the contact ends when x returns to 0 (tc) with the speed r v_n (section 2.1)
    sc = dm.contact_scales(K, M, M, gamma0)
    m_ij = M / 2

    def rhs(t, y):
        return [y[1], (-K * y[0] - gamma0 * y[1]) / m_ij]

    def leaves(t, y):
        return y[0]

    leaves.terminal, leaves.direction = True, -1
    sol = solve_ivp(rhs, (0, 10 * sc.tc), [0.0, 1.0], events=leaves, rtol=1e-12, atol=1e-20, first_step=1e-3 * sc.tc)
    tc = sol.t_events[0][0]
    r = -sol.y_events[0][0][1]
    # rtol 1e-12 of the integrator: tc and r to 1e-9 is two orders above it
    assert tc == pytest.approx(sc.tc, rel=1e-9)
    assert r == pytest.approx(sc.r, rel=1e-9)
    assert sc.m_ij == pytest.approx(m_ij, rel=1e-15)


def test_contact_scales_of_figure_3_as_printed():
    # figure 3 caption: r = 0.78, tc = 2.039e-5 s, t_gamma = 4.19e-5 s at gamma0 = 0.1 kg/s; section 2.2:
    # tc = 2.033e-5 s undamped. Each printed value is met to half a unit of its last printed digit.
    sc = dm.contact_scales(K, M, M, paper.DAMPING_GAMMA0)
    assert abs(sc.r - paper.DAMPING_RESTITUTION) <= 0.005
    assert abs(sc.tc - paper.DAMPING_CONTACT_DURATION) <= 0.0005e-5
    assert abs(sc.t_gamma - paper.DAMPING_TIMESCALE) <= 0.005e-5
    assert abs(dm.contact_scales(K, M, M, 0.0).tc - paper.CONTACT_DURATION) <= 0.0005e-5


def test_overdamped_contact_is_refused():
    # eta0^2 = k/m_ij at gamma0 = 2 sqrt(k m_ij): no half period, no tc
    with pytest.raises(ValueError, match="overdamps"):
        dm.contact_scales(K, M, M, 2.0 * np.sqrt(K * M / 2) * 1.0001)


@pytest.mark.parametrize("ratio", [0.5, 2.0, 10.0])
def test_gamma_for_tgamma_over_tc_solves_its_equation(ratio):
    m_ij = M / 2
    g = dm.gamma_for_tgamma_over_tc(K, m_ij, ratio)
    sc = dm.contact_scales(K, M, M, g)
    # a closed form against the definitions: agreement to a few ulps (1e-13 relative)
    assert sc.t_gamma / sc.tc == pytest.approx(ratio, rel=1e-13)


def _decay_grid(per_decade, offset):
    return 10 ** (np.arange(-3, 0.001, 1 / per_decade) + offset / per_decade)


@pytest.mark.parametrize("offset", [0.0, 0.25, 0.4])
def test_strongest_decay_of_an_exponential_converges_quadratically(offset):
    # A = exp(-gamma0/gc): -dA/dln(gamma0) = (gamma0/gc) exp(-gamma0/gc) is largest exactly at gamma0 = gc
    gc = 0.1
    err = []
    for per in (3, 6, 12):
        g = _decay_grid(per, offset)
        sd = dm.strongest_decay(readonly(g), readonly(np.exp(-g / gc)))
        assert not sd.at_edge
        err.append(abs(np.log10(sd.gamma0 / gc)))
    # the discrete argmin alone places it within half a grid step; the parabola does better
    assert err[0] < 0.5 / 3
    # second order in the grid step: halving it divides the error by 4 (3 allows the grid's offset)
    assert err[1] < err[0] / 3 and err[2] < err[1] / 3


def test_strongest_decay_of_the_paper_grid_and_its_slope():
    # the sweep's grid (three points per decade, 1e-3 .. 1 kg/s): the vertex is within 0.05 decade of gc
    # (the convergence test above: err ~ 0.03 .. 0.05 at this step); the slope at gc is -ln10/e per decade,
    # the parabola through secant slopes underestimates it by O(step^2): 5 % here
    g = np.array([0.001, 0.00215, 0.00464, 0.01, 0.0215, 0.0464, 0.1, 0.215, 0.464, 1.0])
    gc = 0.1027
    sd = dm.strongest_decay(np.concatenate([[0.0], g]), np.concatenate([[1.0], np.exp(-g / gc)]))
    assert abs(np.log10(sd.gamma0 / gc)) < 0.05
    assert sd.slope == pytest.approx(-np.log(10) / np.e, rel=0.06)


def test_strongest_decay_beyond_the_grid_is_flagged():
    g = _decay_grid(3, 0.0)
    sd = dm.strongest_decay(g, np.exp(-g / 30.0))  # steepest at 30 kg/s, far above the grid's 1 kg/s
    assert sd.at_edge and sd.gamma0 == pytest.approx(10 ** (-1 / 6), rel=1e-12)


def test_decay_gamma_estimate_is_the_steepest_point_of_its_mode_decay():
    # a mode of omega = 2 pi/T decaying as exp(-gamma0 omega^2 t/(2 k)) for t = z/v: the steepest
    # -dA/dlog gamma0 of that amplitude is the estimate (to the 12-per-decade grid's 0.0035 decade)
    v, T, z = 216.0, 77e-6, 80 * 1.4128e-3
    est = dm.decay_gamma_estimate(K, v, T, z)
    g = 10 ** np.arange(-4, 1.0, 1 / 12)
    a = np.exp(-g * (2 * np.pi / T) ** 2 * (z / v) / (2 * K))
    assert abs(np.log10(dm.strongest_decay(g, a).gamma0 / est)) < 0.0035


def _gauss(t, t0, sigma):
    return np.exp(-0.5 * ((t - t0) / sigma) ** 2)


def test_pulse_and_coda_of_a_lobe_and_a_burst():
    # a Gaussian lobe of height 1 (sigma = 20 samples) and, after it, a sine burst of amplitude 0.3
    dt = 1e-6
    t = np.arange(2000) * dt
    sigma, t1, t2 = 20 * dt, 200 * dt, 400 * dt
    omega = 0.1 / dt
    burst = np.where(t > t2, 0.3 * np.sin(omega * (t - t2)), 0.0)
    s = _gauss(t, t1, sigma) + burst
    pc = dm.pulse_and_coda(readonly(s), dt)
    # parabolic interpolation of a Gaussian sampled at sigma/20: height error ~ (dt/sigma)^2/8 = 3e-4
    assert pc.peak == pytest.approx(1.0, abs=3e-4)
    assert pc.peak_time == pytest.approx(t1, abs=1e-3 * dt)
    # the lobe falls to 1 % at t1 + sigma sqrt(2 ln 100); linear interpolation there errs by
    # dt^2/8 |f''/f'| = dt (x^2 - 1)/(8 x) dt/sigma with x = 3.03: 0.017 dt
    assert pc.end_time == pytest.approx(t1 + sigma * np.sqrt(2 * np.log(100)), abs=0.02 * dt)
    # the largest sample of the burst is within cos(omega dt/2) of its amplitude (the Gaussian's tail
    # adds < 1e-40 at the burst)
    assert 0.3 * np.cos(omega * dt / 2) <= pc.coda_ratio * pc.peak <= 0.3
    # the lobe's share of sum s^2: sqrt(pi) sigma/dt against the burst's 0.09/2 per sample
    lobe, tail = np.sqrt(np.pi) * 20, 0.09 / 2 * (2000 - 400)
    assert pc.lobe_energy_fraction == pytest.approx(lobe / (lobe + tail), rel=0.01)
    assert pc.coda_window == pytest.approx(1999 * dt - pc.end_time, rel=1e-12)


def test_pulse_and_coda_needs_the_lobe_to_end_inside_the_record():
    dt = 1e-6
    t = np.arange(500) * dt
    s = _gauss(t, 200 * dt, 20 * dt)
    with pytest.raises(ValueError, match="does not fall below"):
        dm.pulse_and_coda(s, dt, t_end=230 * dt)


def test_pulse_and_coda_takes_the_first_lobe_not_the_largest():
    # a coda lobe twice the first (the velocity source far from it): the first lobe is still the pulse
    dt = 1e-6
    t = np.arange(1500) * dt
    s = 0.5 * _gauss(t, 200 * dt, 15 * dt) + 1.0 * _gauss(t, 600 * dt, 15 * dt)
    pc = dm.pulse_and_coda(s, dt)
    assert pc.peak_time == pytest.approx(200 * dt, abs=1e-3 * dt)
    assert pc.coda_ratio == pytest.approx(2.0, rel=1e-3)  # both heights to their interpolation error 3e-4


def test_power_law_exponent_of_the_airy_widening():
    z = np.array([10.0, 45, 80, 115, 150])
    assert dm.power_law_exponent(z, 3.0 * z ** (1 / 3)) == pytest.approx(1 / 3, rel=1e-12)
