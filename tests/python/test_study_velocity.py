"""granwave.studies.velocity (section 3.1) on layer chains with a known answer: no LAMMPS, no sweep tree."""

import numpy as np
import pytest
from scipy.special import jv

from granwave import chain, lattice, paper
from granwave.studies import velocity as vel
from pyhelpers import readonly

# the P-wave layer chain of the paper's packing: spring 2 k per particle (4 contacts at 45 degrees)
K = 2 * paper.NORMAL_STIFFNESS
M = paper.PARTICLE_MASS
OMEGA0 = lattice.layer_chain_omega0(paper.NORMAL_STIFFNESS, M)  # 2 sqrt(K/M)
DT_MD = 1e-6 / 3      # the decks' time step: sample / 3
SAMPLE = 1e-6
AMPLITUDE = 2e-7      # m, the step's shift Delta = 1e-4 d
V0 = 0.01             # m/s, the velocity source of examples/section3.toml


def kicked_chain(n, n_steps, sample_every):
    """Velocity Verlet on the chain of granwave.chain (walls at both ends held), mass 1 kicked
    with V0 at t = 0: the velocity source of section 3.1. Returns displacements [sample, mass]."""
    u = np.zeros(n + 2)
    v = np.zeros(n + 2)
    v[1] = V0
    w2 = K / M

    def acc(x):
        a = np.zeros_like(x)
        a[1:-1] = w2 * (x[:-2] - 2 * x[1:-1] + x[2:])
        return a

    a = acc(u)
    out = [u[1:-1].copy()]
    for s in range(1, n_steps + 1):
        v[1:-1] += 0.5 * DT_MD * a[1:-1]
        u[1:-1] += DT_MD * v[1:-1]
        a = acc(u)
        v[1:-1] += 0.5 * DT_MD * a[1:-1]
        if s % sample_every == 0:
            out.append(u[1:-1].copy())
    return np.array(out)


def kicked_exact(n, t):
    """Exact displacement of mass j = 1..n of the semi-infinite chain after the kick of mass 1:
    u_j = (2 V0/omega0) (4 j/x) J_2j(x), x = omega0 t (image of the infinite chain's Bessel solution)."""
    x = OMEGA0 * np.asarray(t)[:, None]
    j = np.arange(1, n + 1)[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = (2 * V0 / OMEGA0) * (4 * j / x) * jv(2 * j, x)
    u[x[:, 0] == 0] = 0.0
    return u


@pytest.fixture(scope="module")
def stepped():
    # 80 masses, 600 us: no reflection from the far wall reaches the first 40 (the front needs
    # 80 l0/218 m/s = 520 us to get there and back to mass 40 after 700 us)
    return chain.simulate_chain(80, K, M, DT_MD, 1800, sample_every=3, amplitude=AMPLITUDE)


def test_kick_is_the_derivative_of_the_step_in_the_same_integrator(stepped):
    # both chains by velocity Verlet with the same dt: the relation holds up to the five-point
    # derivative's truncation (omega h)^4/30 = 3e-4 at omega0 h = 0.31 (h = 1e-6 s)
    kick = kicked_chain(80, 1800, 3)
    fit = vel.derivative_relation(readonly(kick[:, :40]), readonly(stepped.displacement[:, :40]), SAMPLE)
    assert fit.scale == pytest.approx(vel.kick_over_step_scale(V0, AMPLITUDE, OMEGA0), rel=1e-3)
    assert abs(fit.shift) < 0.01 * DT_MD
    assert fit.rms_residual < 1e-3


def test_kick_is_the_derivative_of_the_step_against_the_exact_chain(stepped):
    # the exact kicked chain against the Verlet step: Verlet's frequency error (omega dt)^2/24 = 4.4e-4 at
    # omega0 dt = 0.103 bounds the scale's error, and its phase drift over the 600 us window,
    # t omega0 (omega0 dt)^2/24 / omega0 = t (omega0 dt)^2/24 = 2.7e-7 s, bounds the fitted lag
    kick = kicked_exact(40, stepped.t)
    fit = vel.derivative_relation(kick, stepped.displacement[:, :40], SAMPLE)
    assert fit.scale == pytest.approx(vel.kick_over_step_scale(V0, AMPLITUDE, OMEGA0), rel=1e-3)
    assert abs(fit.shift) < stepped.t[-1] * (OMEGA0 * DT_MD) ** 2 / 24


def test_kicked_strain_carries_no_net_impulse(stepped):
    # the strain between masses 10 and 11: the kicked one is C times the time derivative of the stepped one
    # (same integrator, to 1e-3: the first test), so its integral over the window is C times the stepped strain
    # at the window's end; the sum of the samples differs from the integral by the Euler-Maclaurin end terms,
    # h |f(T)|/2 + h^2 |f'(T)|/12 < h max|f| (omega0 h = 0.31)
    kick = kicked_chain(80, 1800, 3)
    strain_kick = kick[:, 9] - kick[:, 10]
    strain_step = stepped.displacement[:, 9] - stepped.displacement[:, 10]
    scale = vel.kick_over_step_scale(V0, AMPLITUDE, OMEGA0)
    bound = (1.001 * scale * abs(strain_step[-1]) + SAMPLE * np.max(np.abs(strain_kick))) \
        / (np.sum(np.abs(strain_kick)) * SAMPLE)
    assert abs(vel.net_impulse_ratio(strain_kick)) < bound < 0.02  # against 0.25 of the step, below
    assert vel.net_impulse_ratio(strain_step) > 0.2  # a compression pulse: mostly of one sign


def test_net_impulse_ratio_of_one_signed_and_antisymmetric_pulses():
    t = np.linspace(-1, 1, 2001)
    g = np.exp(-0.5 * (t / 0.1) ** 2)
    assert vel.net_impulse_ratio(g) == pytest.approx(1.0, rel=1e-15)
    assert abs(vel.net_impulse_ratio(-t * g)) < 1e-14  # odd on a symmetric grid: sums cancel to round-off


def test_ringing_of_the_layer_next_to_the_step():
    # mass 1 after the step: u_1' = Delta omega0 (2/x) J_2(x); the zeros of J_2 tend to a spacing of pi,
    # from above: by McMahon's j ~ beta - 15/(8 beta) the mean spacing from x = 30 on over ~110 zeros is
    # pi (1 + 15/(8 pi beta_1 N)) = pi (1 + 1.8e-4); linear interpolation between samples adds
    # less than that: 1e-3
    t = np.arange(1201) * SAMPLE
    x = OMEGA0 * t
    with np.errstate(invalid="ignore", divide="ignore"):
        v1 = np.where(x > 0, AMPLITUDE * OMEGA0 * 2 / x * jv(2, x), 0.0)
    assert vel.ringing_frequency(v1, SAMPLE, t_start=30 / OMEGA0) == pytest.approx(OMEGA0, rel=1e-3)


def test_ringing_needs_crossings():
    with pytest.raises(ValueError, match="zero crossings"):
        vel.ringing_frequency(np.ones(100), SAMPLE)


def test_first_lobe_speeds_track_the_first_lobe_under_a_larger_coda():
    # layers at z_j = j l0, a first lobe (height 1) at t = z/V and a coda lobe twice as high 150 us later:
    # the rel_height-0.5 tracking of the report would follow the coda; the first lobe gives V up to the
    # parabolic interpolation of the peak times: below 1e-3 dt for a Gaussian of 12 samples, which varies
    # with the sub-sample phase; over the 360 us the layers span that is 3e-6 of V
    l0, V = 1.4128e-3, 216.0
    z = np.arange(5, 60) * l0
    t = np.arange(1200) * SAMPLE
    tp = z / V + 20e-6
    sig = 12e-6
    s = np.exp(-0.5 * ((t[:, None] - tp) / sig) ** 2) + 2.0 * np.exp(-0.5 * ((t[:, None] - tp - 150e-6) / sig) ** 2)
    sp = vel.first_lobe_speeds(z, readonly(s), SAMPLE, np.full(z.size, t[-1]))
    assert sp.layers.size == z.size
    assert sp.v1 == pytest.approx(V, rel=1e-5)
    # the 5 % arrivals by linear interpolation: the interpolation error varies with the sub-sample phase,
    # up to dt^2/8 |f''/f'| = dt (x^2 - 1)/(8 x) dt/sig (x = sqrt(2 ln 20) = 2.45: 0.018 dt), which the
    # free t^(1/3) term partly absorbs: 1e-3 of V
    assert sp.front == pytest.approx(V, rel=1e-3)
