"""Micro-macro stiffness tensor, eq. 10 (paper section 3.3)."""

import numpy as np
import pytest

from pyhelpers import readonly
from granwave import stiffness as st


def dfact(n):
    """(n)!! with (-1)!! = 1."""
    return 1 if n <= 0 else n * dfact(n - 2)


def sphere_moment(e):
    """E[n_x^ex n_y^ey n_z^ez] for n uniform on the unit sphere (all exponents even)."""
    if any(x % 2 for x in e):
        return 0.0
    return dfact(e[0] - 1) * dfact(e[1] - 1) * dfact(e[2] - 1) / dfact(sum(e) + 1)


def test_ideal_fcc_geometry(paper_params):
    d = paper_params["d"]
    fab = st.fcc_fabric(d)
    # section 2.2: 12 contacts, all at l = d (l0 = d/sqrt 2 makes the out-of-plane ones length d)
    assert fab.normals.shape == (12, 3)
    np.testing.assert_allclose(fab.lengths, d, rtol=1e-14)
    # volume per particle Vu/2 with Vu = sqrt(2) d^3
    assert fab.volume == pytest.approx(np.sqrt(2) * d**3 / 2, rel=1e-14)
    # bulk density m/V = pi/(3 sqrt 2) rho0 = 0.7405 rho0
    rho = paper_params["m"] / fab.volume
    assert rho / paper_params["rho0"] == pytest.approx(np.pi / (3 * np.sqrt(2)), rel=1e-12)
    assert rho / paper_params["rho0"] == pytest.approx(0.7405, abs=5e-5)  # paper's rounding


def test_ideal_fcc_ratios_and_speeds(paper_params):
    p = paper_params
    fab = st.fcc_fabric(p["d"])
    C = st.stiffness_tensor(readonly(fab.normals), readonly(fab.lengths), p["k"], fab.volume)
    # section 3.3: Cxxxx/Czzzz = 1.25, Czxzx/Cyxyx = 2, Czzzz/Czxzx = 2, exact rationals (1e-12: round-off)
    assert C[0, 0, 0, 0] / C[2, 2, 2, 2] == pytest.approx(1.25, rel=1e-12)
    assert C[2, 0, 2, 0] / C[1, 0, 1, 0] == pytest.approx(2.0, rel=1e-12)
    assert C[2, 2, 2, 2] / C[2, 0, 2, 0] == pytest.approx(2.0, rel=1e-12)
    # README: Czzzz = sqrt(2) k/d, Czxzx = k/(sqrt(2) d)
    assert C[2, 2, 2, 2] == pytest.approx(np.sqrt(2) * p["k"] / p["d"], rel=1e-12)
    assert C[2, 0, 2, 0] == pytest.approx(p["k"] / (np.sqrt(2) * p["d"]), rel=1e-12)
    rho = p["m"] / fab.volume
    ws = st.wave_speeds(C, rho, (0, 0, 1))
    # Vpz^2 = Czzzz/rho = k d^2/m, Vsz = Vpz/sqrt 2 (exact, 1e-12)
    vp = p["d"] * np.sqrt(p["k"] / p["m"])
    assert ws.speeds[0] == pytest.approx(vp, rel=1e-12)
    np.testing.assert_allclose(ws.speeds[1:], vp / np.sqrt(2), rtol=1e-12)
    # paper's printed values 218.5 and 154.5 m/s (README: 218.51 and 154.51), to their rounding
    assert ws.speeds[0] == pytest.approx(218.51, abs=0.005)
    assert ws.speeds[1] == pytest.approx(154.51, abs=0.005)
    assert abs(ws.polarisations[2, 0]) == pytest.approx(1.0, rel=1e-12)  # P polarised along z


def test_voigt_of_ideal_fcc(paper_params):
    fab = st.fcc_fabric(paper_params["d"])
    C = st.stiffness_tensor(fab.normals, fab.lengths, paper_params["k"], fab.volume)
    V = st.voigt(C)
    np.testing.assert_allclose(V, V.T, rtol=0, atol=1e-9 * V.max())
    # Voigt order xx yy zz yz xz xy; C33 = Czzzz, C55 = Cxzxz, C66 = Cxyxy
    assert V[2, 2] == pytest.approx(C[2, 2, 2, 2], rel=1e-14)
    assert V[4, 4] == pytest.approx(C[0, 2, 0, 2], rel=1e-14)
    assert V[5, 5] == pytest.approx(C[0, 1, 0, 1], rel=1e-14)
    # central forces: Cauchy relation C13 = C55 (exact)
    assert V[0, 2] == pytest.approx(V[4, 4], rel=1e-12)


def test_isotropic_random_fabric():
    # N uniform random normals (seeded). E[n_a n_b n_c n_d] = (d_ab d_cd + d_ac d_bd + d_ad d_bc)/15.
    rng = np.random.default_rng(20060707)
    N = 40000
    n = rng.normal(size=(N, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    l = np.full(N, 2e-3)
    kn, V = 1e5, 1e-6
    C = st.stiffness_tensor(readonly(n), readonly(l), kn, V)
    scale = kn * (2e-3) ** 2 / 2 * N / V
    idx = np.indices((3, 3, 3, 3)).reshape(4, -1).T
    for a, b, c, d in idx:
        e = np.bincount([a, b, c, d], minlength=3)
        mean = sphere_moment(e)
        var = sphere_moment(2 * e) - mean**2
        # tolerance: 5 standard errors sqrt(var/N) of the mean of n_a n_b n_c n_d
        assert abs(C[a, b, c, d] / scale - mean) <= 5 * np.sqrt(var / N), (a, b, c, d)
    # isotropic solid from central forces: lambda = mu, Vp/Vs = sqrt(3); 5 standard errors of
    # C_xxxx (var 16/225) and C_xyxy (var 1/105 - 1/225) give ~1 % here
    rho = 1000.0
    for q in rng.normal(size=(5, 3)):
        sp = st.wave_speeds(C, rho, q).speeds
        assert sp[0] / sp[1] == pytest.approx(np.sqrt(3), rel=0.01)
        assert sp[1] == pytest.approx(sp[2], rel=0.01)


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def test_tangential_term_is_frame_independent():
    rng = np.random.default_rng(7)
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    l = rng.uniform(1.9e-3, 2.1e-3, 50)
    C = st.stiffness_tensor(n, l, 1e5, 1e-7, kt=3e4)
    R = random_rotation(rng)
    Cr = st.stiffness_tensor(n @ R.T, l, 1e5, 1e-7, kt=3e4)
    # C must transform as a rank-4 tensor (exact up to round-off)
    expect = np.einsum("ai,bj,ck,dl,ijkl->abcd", R, R, R, R, C)
    np.testing.assert_allclose(Cr, expect, rtol=0, atol=1e-12 * np.abs(C).max())
    # sum over both tangents = literal eq. 10 with t1 plus literal eq. 10 with t2,
    # for any orthonormal choice of t1, t2 per contact
    t1 = np.cross(n, rng.normal(size=(50, 3)))
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    kt_only = st.stiffness_tensor(n, l, 0.0, 1e-7, kt=3e4)
    lit = st.stiffness_tensor(n, l, 0.0, 1e-7, kt=3e4, tangents=t1) + \
        st.stiffness_tensor(n, l, 0.0, 1e-7, kt=3e4, tangents=t2)
    np.testing.assert_allclose(kt_only, lit, rtol=0, atol=1e-12 * np.abs(kt_only).max())
    # major symmetry C_abcd = C_cdab holds for both terms
    np.testing.assert_allclose(C, C.transpose(2, 3, 0, 1), rtol=0, atol=1e-12 * np.abs(C).max())


def test_pairs_listed_once_doubles_weight(paper_params):
    fab = st.fcc_fabric(paper_params["d"])
    twice = st.stiffness_tensor(fab.normals, fab.lengths, 1e5, fab.volume, kt=2e4)
    # the 6 pairs of opposite normals listed once give the same tensor (n -> -n is even in eq. 10)
    once = st.stiffness_tensor(fab.normals[::2], fab.lengths[::2], 1e5, fab.volume, kt=2e4, pairs_listed="once")
    np.testing.assert_allclose(once, twice, rtol=1e-12)


def test_fcc_frictional_p_wave(paper_params):
    # P along z with kt: Czzzz = (kn + kt) sqrt(2)/d, i.e. sum n_z^2 (1 - n_z^2) = 2 like sum n_z^4 = 2
    p = paper_params
    fab = st.fcc_fabric(p["d"])
    C = st.stiffness_tensor(fab.normals, fab.lengths, p["k"], fab.volume, kt=0.5 * p["k"])
    assert C[2, 2, 2, 2] == pytest.approx(1.5 * np.sqrt(2) * p["k"] / p["d"], rel=1e-12)


def test_rejects_zero_branch():
    with pytest.raises(ValueError, match="zero branch"):
        st.contacts_from_branch(np.zeros((2, 3)))
