"""granwave.studies.polydisperse (section 3.6): contacts, eq. 10 of a packing's own
fabric, the static modulus of a contact network, the damped column modes of the
relaxation, and the wave-record measures, on synthetic packings and signals."""

import numpy as np
import pytest

from pyhelpers import readonly
from granwave import chain, dispersion, lattice, stiffness
from granwave.studies import polydisperse as poly

A = 1e-3                       # m, radius (section 2.2)
KN = 1e5                       # N/m
M = 2000.0 * 4.0 / 3.0 * np.pi * A**3  # kg
DC = 2 * A * (1 - 1e-3)        # contact distance, delta/d = 1e-3 (fcc_packing.lmp)
L0 = DC / np.sqrt(2.0)         # layer spacing along z
DELTA = 2 * A - DC             # overlap of every contact of the ordered column


def fcc_column(ncell=4, n_layers=12):
    """The ordered column of examples/common/fcc_packing.lmp: square layers of spacing DC,
    every second one shifted by (DC/2, DC/2), l0 apart; x, y periodic, z from -l0/2."""
    pts = []
    for j in range(n_layers):
        off = 0.5 * DC * (j % 2)
        for ix in range(ncell):
            for iy in range(ncell):
                pts.append((ix * DC + off, iy * DC + off, j * L0))
    x = np.array(pts)
    box = np.array([[0.0, ncell * DC], [0.0, ncell * DC], [-0.5 * L0, (n_layers - 0.5) * L0]])
    return x, np.full(len(x), A), box


def test_ideal_column_contacts_and_coordination():
    n_layers, ncell = 12, 4
    x, r, box = fcc_column(ncell, n_layers)
    c = poly.find_contacts(readonly(x), readonly(r), box, margin=0.1 * DELTA)
    per_layer = ncell * ncell
    # 2 in-plane contacts per particle (4 shared) and 4 per particle to the next layer
    # (8 shared between both layers): the periodic images across x and y are found, none across z
    assert c.i.size == 2 * per_layer * n_layers + 4 * per_layer * (n_layers - 1)
    # every contact at the contact distance DC: overlap DELTA up to the positions' round-off (1e-19 m)
    np.testing.assert_allclose(c.overlap, DELTA, rtol=1e-9)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    mobile = (layer >= 1) & (layer <= n_layers - 2)
    co = poly.analyse_coordination(c, len(r), mobile)
    assert co["members"] == 12.0  # the paper's C = 12 (integer counts)
    assert co["all"] == pytest.approx((12 * (n_layers - 2) + 8 * 2) / n_layers, rel=1e-15)  # end layers have 8


def test_eq10_of_the_region_is_the_one_particle_fcc_fabric():
    n_layers = 12
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    area = (box[0, 1] - box[0, 0]) * (box[1, 1] - box[1, 0])
    got = poly.analyse_eq10(c, layer, n_layers, L0, area, np.full(len(r), M), KN)
    fab = stiffness.fcc_fabric(DC)
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, KN, fab.volume)
    rho = M / fab.volume
    # the mobile layers with half-weighted contacts to the held ones are exactly the
    # per-particle fabric: equal up to the round-off of the sums (~1e-15 relative)
    assert got["C_zzzz"] == pytest.approx(C[2, 2, 2, 2], rel=1e-12)
    assert got["rho"] == pytest.approx(rho, rel=1e-12)
    # and the long-wave speed of the lattice P branch, omega0 l0/2 with omega0 = 2 sqrt(2 kn/m)
    assert got["v"] == pytest.approx(lattice.layer_chain_omega0(KN, M, "P") * L0 / 2, rel=1e-12)


def _static(c, layer, n_layers, area, axis=2):
    return poly.static_modulus(c, layer.size, layer == 0, layer == n_layers - 1, KN, (n_layers - 1) * L0, area,
                               axis=axis)


def test_static_modulus_of_the_ordered_column_is_affine():
    n_layers = 12
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    area = (box[0, 1] - box[0, 0]) * (box[1, 1] - box[1, 0])
    fab = stiffness.fcc_fabric(DC)
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, KN, fab.volume)
    # in the lattice a uniform shift profile is the equilibrium, so the static modulus is eq. 10's
    # C_zzzz (P) and C_zxzx (S); the 1e-12 kn regularisation and the sparse solve of a chain of 10
    # layers (condition ~ n^2) keep the error below 1e-9
    assert _static(c, layer, n_layers, area, axis=2) == pytest.approx(C[2, 2, 2, 2], rel=1e-9)
    assert _static(c, layer, n_layers, area, axis=0) == pytest.approx(C[2, 0, 2, 0], rel=1e-9)


def test_static_modulus_of_a_weak_gap_is_springs_in_series():
    # keep only the (+,+) and (-,-) diagonals between layers 5 and 6: their lateral forces cancel,
    # the layers move along z only and that gap has K = kn per particle instead of 2 kn, so
    # M = L / (dc^2 sum_g 1/K_g) with L = (n - 1) l0 (each particle carries dc^2 of the layer)
    n_layers, weak = 12, 5
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    lo = np.minimum(layer[c.i], layer[c.j])
    across = (layer[c.i] != layer[c.j]) & (lo == weak)
    n = c.normals
    keep = ~across | (n[:, 0] * n[:, 1] > 0)
    c2 = poly.Contacts(c.i[keep], c.j[keep], c.branch[keep], c.distance[keep], c.overlap[keep])
    area = (box[0, 1] - box[0, 0]) * (box[1, 1] - box[1, 0])
    k_gap = np.full(n_layers - 1, 2 * KN)
    k_gap[weak] = KN
    expected = (n_layers - 1) * L0 / (DC**2 * np.sum(1.0 / k_gap))
    assert _static(c2, layer, n_layers, area) == pytest.approx(expected, rel=1e-9)  # as above: solver round-off


def test_static_modulus_never_exceeds_the_affine_one():
    # principle of minimum potential energy: the affine field u_z = eps z over the span is
    # admissible, so the equilibrium energy (the static modulus) is at most the affine one,
    # M_affine = kn sum_c l^2 n_z^4 / (area span); a randomly diluted column is non-affine
    n_layers = 12
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    rng = np.random.default_rng(4711)
    keep = rng.random(c.i.size) > 0.15
    c2 = poly.Contacts(c.i[keep], c.j[keep], c.branch[keep], c.distance[keep], c.overlap[keep])
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    area = (box[0, 1] - box[0, 0]) * (box[1, 1] - box[1, 0])
    span = (n_layers - 1) * L0
    nz = c2.normals[:, 2]
    m_affine = KN * np.sum(c2.distance**2 * nz**4) / (area * span)
    m = _static(c2, layer, n_layers, area)
    assert 0 < m <= m_affine * (1 + 1e-9)  # 1e-9: the solver round-off of the tests above
    assert m < m_affine * (1 - 1e-3)  # dilution makes the response non-affine, far beyond round-off


def _slowest_energy_rate(n_free, K, G, drag, m):
    """Kinetic-energy decay rate of the slowest mode of a held-end chain, from the
    eigenvalues of m u'' = -K L u - G L u' - drag u' (L the chain's Laplacian)."""
    lap = 2 * np.eye(n_free) - np.eye(n_free, k=1) - np.eye(n_free, k=-1)
    top = np.hstack([np.zeros((n_free, n_free)), np.eye(n_free)])
    bottom = np.hstack([-K * lap / m, -(G * lap + drag * np.eye(n_free)) / m])
    lam = np.linalg.eigvals(np.vstack([top, bottom]))
    return 2 * np.min(-lam.real)


@pytest.mark.parametrize("pol", ["P", "S"])
@pytest.mark.parametrize("drag,gamma", [(0.08, 0.05), (0.04, 0.05), (0.04, 0.0), (0.01, 0.0), (0.0, 0.05)])
def test_mode_decay_rate_is_the_slowest_mode_of_the_damped_chain(pol, drag, gamma):
    # the paper's column along z: 198 free layers between the held ends; per particle K = 2 kn,
    # G = 2 gamma (P: 4 contacts with n_z^2 = 1/2) or K = kn, G = gamma (S: n_x^2 = 1/4); the
    # slowest mode is the fundamental omega_1 = omega0 sin(pi/(2 x 199)) = 2439 (P), 1725 (S) 1/s,
    # against drag/(2m) = 4775, 2387, 597 1/s: overdamped and underdamped cases of both
    n_free = 198
    K, G = (2 * KN, 2 * gamma) if pol == "P" else (KN, gamma)
    omega1 = lattice.layer_chain_omega0(KN, M, pol) * np.sin(np.pi / (2 * (n_free + 1)))
    expected = _slowest_energy_rate(n_free, K, G, drag, M)
    # the modes decouple exactly (drag ~ identity, G ~ K): equal up to the eigensolver's round-off,
    # ~1e-16 of the largest eigenvalue (omega0 = 3e5 1/s) times the conditioning of the 396 x 396
    # companion matrix, measured 1e-10 relative on the smallest rate (1.5 1/s, contact damping only)
    assert poly.mode_decay_rate(omega1, drag, M, gamma, KN) == pytest.approx(expected, rel=1e-9)


def test_decay_rate_takes_the_last_decade():
    # a fast transient over a slow exponential, sampled every 2000 MD steps like the logs: the last
    # decade starts ln(10)/r before the end (t >= 9.6 ms), where the fast part is 1e5 exp(-4 r t)
    # ~ 1e-11 of the slow one, so the fitted slope is the slow rate to that order
    rate = 970.0
    t = np.arange(0, 0.012, 6.67e-4)
    ratio = 1e-3 * np.exp(-5 * rate * t) + 1e-8 * np.exp(-rate * t)
    got = poly.decay_rate(readonly(t), readonly(ratio))
    assert got == pytest.approx(rate, rel=1e-9)
    # over the whole record the transient would bias the slope: the window matters
    assert -np.polyfit(t[1:], np.log(ratio[1:]), 1)[0] > 1.2 * rate
    assert poly.decay_rate(t[:2], ratio[:2]) is None


def test_ridge_width_and_backscatter_of_tones():
    # two tones on bins at one k: |F| has two equal peaks, their spread around the ridge is half
    # their separation; no leakage on bins, so exact to round-off
    nt, nz, dt = 256, 64, 1e-6
    t = np.arange(nt)[:, None] * dt
    z = np.arange(nz)[None, :] * L0
    dk, dw = 2 * np.pi / (nz * L0), 2 * np.pi / (nt * dt)
    k0, w1, w2 = 5 * dk, 20 * dw, 30 * dw
    u = np.cos(k0 * z - w1 * t) + np.cos(k0 * z - w2 * t)
    spec = dispersion.spectrum(u, dt, L0)
    width = poly.analyse_ridge_width(spec, (4.5 * dk, 5.5 * dk))
    assert width == pytest.approx((w2 - w1) / 2, rel=1e-9)
    assert poly.analyse_backscatter(spec) == pytest.approx(0.0, abs=1e-20)
    back = u + np.cos(-k0 * z - w1 * t)  # a wave running to -z with a third of the energy
    assert poly.analyse_backscatter(dispersion.spectrum(back, dt, L0)) == pytest.approx(1 / 3, rel=1e-9)


def test_static_column_is_at_rest_before_the_front():
    # the paper's P layer chain (K = 2 kn per particle) with a step source: at z/l0 = 150 the front's
    # Airy head, width X = (V l0^2 t/8)^(1/3) = 2.5 l0 at t = 0.8 z/V, is 30 l0 = x = 12 X away; the
    # step's head int_x^inf Ai ~ exp(-(2/3) x^1.5)/(2 sqrt(pi) x^(3/4)) = 2e-14 of the shift there:
    # bound 1e-12 (50 times that continuum estimate), while the wave later moves the layer by the shift
    shift = 2e-7
    dt = 1e-6 / 3
    n = 200
    ch = chain.simulate_chain(n, 2 * KN, M, dt, 3600, sample_every=3, amplitude=shift)
    v_max = lattice.layer_chain_omega0(KN, M, "P") * L0 / 2
    j = 149  # mass index of the layer at z/l0 = 150 (the wall is layer 0)
    t_cut = poly.REST_FRONT_FRACTION * 150 * L0 / v_max
    rest = poly.analyse_rest(ch.t, readonly(ch.displacement[:, j]), readonly(ch.velocity[:, j]), t_cut)
    assert abs(rest["drift"]) < 1e-12 * shift
    assert rest["max_displacement"] < 1e-12 * shift
    assert np.max(ch.displacement[:, j]) > 0.5 * shift


def test_contacts_at_risk_open_at_the_overlap():
    # every interlayer contact has overlap DELTA and |n_z| = 1/sqrt(2): a uniform stretch s of one
    # gap opens all 4 x 16 of its contacts when s/sqrt(2) > DELTA and none below (1 % either side
    # of the threshold, far beyond round-off)
    n_layers = 8
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    for factor, opened in ((1.01, 64), (0.99, 0)):
        uz = np.zeros((3, n_layers))
        uz[1, 4:] = factor * DELTA * np.sqrt(2)  # gap 3-4 stretched at the second sample
        got = poly.analyse_contacts_at_risk(c, layer, uz)
        assert got["opening"] == opened
        assert got["closing"] == 0


LOG = """\
   Step         KinEng         PotEng      v_ekin_epot   c_mean_coordination
         0   0              0.013   0              8.7
      2000   2e-06          0.0108  1.9e-04        9.99
Fix halt condition for fix-id relaxed met on step 2100 with value 9e-08
Loop time of 0.5 on 1 procs for 2100 steps with 3200 atoms
timestep        3.33333333333333e-07
   Step         KinEng         PotEng      v_ekin_epot   c_mean_coordination
      2100   9.7e-10        0.0108  9e-08          10.0
Loop time of 2e-06 on 1 procs for 0 steps with 3200 atoms
   Step         KinEng         PotEng      v_ekin_epot   c_mean_coordination
      2100   9.7e-10        0.0108  9e-08          10.0
      4000   1e-14          0.0108  9.3e-13        10.0
Fix halt condition for fix-id relaxed met on step 4000 with value 9.3e-13
Loop time of 1.5 on 1 procs for 1900 steps with 3200 atoms
   Step          Time          KinEng         c_rot          PotEng        v_etotal       f_source         Pzz
         0  0 0 0 0.0108 0.0108 0 1.7e5
       360  0.00012 2.9e-08 0 0.0108 0.0108 2.3e-06 1.7e5
Loop time of 0.25 on 1 procs for 360 steps with 3200 atoms
"""


def test_relaxation_log_stages(tmp_path):
    # a halted stage prints no row at its last step: its end ratio is the next table's first row;
    # the 'Fix halt' line inside a table is skipped; the wave run is the table with Time
    path = tmp_path / "log.lammps"
    path.write_text(LOG)
    stages, dt = poly.read_log_stages(str(path))
    assert dt == pytest.approx(1e-6 / 3, rel=1e-14)
    cost = poly.analyse_relaxation_log(stages)
    assert cost["stage1_steps"] == 2100 and cost["stage1_ratio"] == 9e-08 and cost["reached_paper"]
    assert cost["total_steps"] == 4000 and cost["total_time"] == pytest.approx(2.0)
    assert cost["final_ratio"] == 9.3e-13
    assert cost["wave_steps"] == 360


def test_network_modes_of_the_ordered_column_are_the_layer_chain_fundamentals():
    """The ordered column with its end layers held: the slowest modes of its contact network are
    the layer-chain fundamentals omega0 sin(pi/(2 n_gaps)), n_gaps = n_layers - 1: the shear ones
    (x and y, degenerate) below the P one, each spread over the column (participation of a sin^2
    profile over the 10 free layers, (sum s^2)^2/(N sum s^4) = 2/3 for sin^2 profiles sampled at
    the layers), to the eigensolver's round-off."""
    n_layers = 12
    x, r, box = fcc_column(4, n_layers)
    c = poly.find_contacts(x, r, box)
    layer = poly.layer_index(x[:, 2], box[2, 0], L0)
    held = (layer == 0) | (layer == n_layers - 1)
    got = poly.network_modes(c, len(r), held, np.full(len(r), M), KN, n_modes=3)
    s1 = np.sin(np.pi / (2 * (n_layers - 1)))
    w_s = lattice.layer_chain_omega0(KN, M, "S") * s1
    w_p = lattice.layer_chain_omega0(KN, M, "P") * s1
    np.testing.assert_allclose(got["omega"], [w_s, w_s, w_p], rtol=1e-9)
    assert sorted(got["axis"][:2]) == ["x", "y"] and got["axis"][2] == "z"
    n_free = n_layers - 2
    prof = np.sin(np.pi * np.arange(1, n_free + 1) / (n_free + 1)) ** 2
    pr = prof.sum() ** 2 / (n_free * np.sum(prof**2))
    np.testing.assert_allclose(got["participation"], pr, rtol=1e-6)


def test_local_decay_rates_and_the_overdamped_root():
    """local_decay_rates of a sampled exponential with repeated rows (a halted run prints its last
    step twice) is its rate between every pair of distinct rows; from_step drops the earlier rows."""
    dt = 1e-6 / 3
    st = np.array([0, 2000, 4000, 4000, 6000, 6600, 6600], dtype=float)
    ratio = 1e-7 * np.exp(-2500.0 * st * dt)
    np.testing.assert_allclose(poly.local_decay_rates(st, ratio, dt), 2500.0, rtol=1e-12)
    assert poly.local_decay_rates(st, ratio, dt, from_step=4000).size == 2
    # _omega_for_rate inverts mode_decay_rate's overdamped root (drag only: beta = drag/(2 m))
    drag = 0.04
    beta = drag / (2 * M)
    for w in (500.0, 1439.1, 2000.0):
        rate = poly.mode_decay_rate(w, drag, M)
        assert poly._omega_for_rate(rate, beta) == pytest.approx(w, rel=1e-10)


def test_reset_acceleration_and_pulse_ends():
    """A layer released from rest under a constant force: v = a t, the fitted slope is a; a small
    oscillation on top shows as the nonlinearity. The first pulse's end is found inside the record
    and is None once the record ends before the pulse has fallen to 1 % of its peak."""
    t = np.arange(50) * 1e-6
    v = 4.9e-3 * t + 1e-12 * np.sin(2 * np.pi * t / 4e-6)
    acc = poly.reset_acceleration(readonly(t), readonly(v))
    assert acc["accel"] == pytest.approx(4.9e-3, rel=1e-3)
    assert acc["t_fit"] == pytest.approx(1e-5) and acc["nonlinear"] < 0.03
    dt = 1e-6
    tt = np.arange(400) * dt
    pulse = 0.01 * np.exp(-((tt - 200e-6) / 10e-6) ** 2)
    s0 = 1.4e5
    stress = s0 * (1.0 + np.column_stack([pulse, pulse]))
    ends = poly.analyse_pulse_ends(readonly(stress), dt, np.array([tt[-1], 215e-6]))
    # the Gaussian falls to 1 % of its peak at 200 us + 10 us sqrt(ln 100)
    assert ends[0] == pytest.approx(200e-6 + 10e-6 * np.sqrt(np.log(100.0)), abs=0.05e-6)
    assert ends[1] is None
