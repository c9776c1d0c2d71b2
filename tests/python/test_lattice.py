"""Bloch-wave dispersion of the FCC sphere lattice with rotations."""

import itertools

import numpy as np
import pytest

from pyhelpers import readonly
from granwave import lattice as lat
from granwave import stiffness as st


def supercell(nx, ny, nz, a, kn, kt, m):
    """Brute-force real stiffness and mass of a periodic FCC supercell.

    Independent of granwave.lattice: positions of nx x ny x nz layers, contacts
    found by distance over periodic images, each contact assembled from the
    eq. 4 kinematics Delta = u_i - u_j + a n x (th_i + th_j), n = (r_i - r_j)/|r_i - r_j|.
    """
    d = 2 * a
    l0 = d / np.sqrt(2)
    pos = np.array([((ix + 0.5 * (j % 2)) * d, (iy + 0.5 * (j % 2)) * d, j * l0)
                    for j in range(nz) for ix in range(nx) for iy in range(ny)])
    box = np.array([nx * d, ny * d, nz * l0])
    N = len(pos)
    K = np.zeros((6 * N, 6 * N))
    n_contacts = 0
    for i in range(N):
        for j in range(i + 1, N):
            for s in itertools.product((-1, 0, 1), repeat=3):
                r = pos[i] - (pos[j] + np.array(s) * box)
                if abs(np.linalg.norm(r) - d) > 1e-9 * d:
                    continue
                n = r / d
                n_contacts += 1
                Kc = kn * np.outer(n, n) + kt * (np.eye(3) - np.outer(n, n))
                X = np.array([np.cross(n, e) for e in np.eye(3)]).T  # X @ v = n x v
                Bi = np.hstack([np.eye(3), a * X])
                Bj = np.hstack([-np.eye(3), a * X])
                for p, Bp in ((i, Bi), (j, Bj)):
                    for q, Bq in ((i, Bi), (j, Bj)):
                        K[6 * p:6 * p + 6, 6 * q:6 * q + 6] += Bp.T @ Kc @ Bq
    assert n_contacts == 6 * N  # 12 contacts per particle, each shared by two
    inertia = 0.4 * m * a * a
    M = np.tile([m, m, m, inertia, inertia, inertia], N)
    return K, M, d, l0


@pytest.mark.parametrize("kt_over_kn", [0.0, 0.3, 2.0])
def test_bloch_matches_supercell_diagonalisation(paper_params, kt_over_kn):
    p = paper_params
    kn, kt, m, a = p["k"], kt_over_kn * p["k"], p["m"], p["a"]
    nx, ny, nz = 3, 2, 4  # nz even: layer j+2 is the copy of layer j
    K, M, d, l0 = supercell(nx, ny, nz, a, kn, kt, m)
    w = 1 / np.sqrt(M)
    full = np.sort(np.linalg.eigvalsh(K * np.outer(w, w)))
    # commensurate k: 2 pi (h/(nx d), q/(ny d), r/(nz l0)); this box is a fundamental
    # domain of the reciprocal lattice, so the set has one k per particle
    ks = [(2 * np.pi * h / (nx * d), 2 * np.pi * q / (ny * d), 2 * np.pi * r / (nz * l0))
          for h in range(nx) for q in range(ny) for r in range(nz)]
    bloch = np.sort(np.concatenate([np.linalg.eigvalsh(lat.dynamical_matrix(k, kn, kt, m, a)) for k in ks]))
    # same eigenvalues omega^2 up to round-off of a 144 x 144 eigenproblem (1e-10 of the largest)
    np.testing.assert_allclose(bloch, full, rtol=0, atol=1e-10 * full.max())


def test_dynamical_matrix_is_hermitian(paper_params):
    p = paper_params
    k = np.random.default_rng(1).normal(size=3) * 1e3
    D = lat.dynamical_matrix(k, p["k"], 0.4 * p["k"], p["m"], p["a"])
    np.testing.assert_allclose(D, D.conj().T, rtol=0, atol=1e-12 * np.abs(D).max())


def test_frictionless_zone_boundary_omega0(paper_params):
    p = paper_params
    kz = np.pi / p["l0"]  # zone boundary of the layer chain along z (X point)
    om = lat.branches_along((0, 0, 1), [kz], p["k"], 0.0, p["m"], p["a"]).omega[0]
    # README: omega0(P) = 2 sqrt(2k/m) = 309019 1/s, omega0(S) = 2 sqrt(k/m) = 218510 1/s (twice);
    # kt = 0 leaves the 3 rotations without stiffness (omega = 0). Exact up to round-off.
    wP, wS = 2 * np.sqrt(2 * p["k"] / p["m"]), 2 * np.sqrt(p["k"] / p["m"])
    np.testing.assert_allclose(om, [0, 0, 0, wS, wS, wP], rtol=1e-12, atol=1e-2)
    assert wP == pytest.approx(309019, abs=1) and wS == pytest.approx(218510, abs=1)
    assert lat.layer_chain_omega0(p["k"], p["m"], "P") == pytest.approx(wP, rel=1e-14)
    assert lat.layer_chain_omega0(p["k"], p["m"], "S") == pytest.approx(wS, rel=1e-14)


def test_frictionless_branches_are_the_layer_chain(paper_params):
    # along z with kt = 0 every branch is omega0 sin(k l0/2) (section 3.4), exactly
    p = paper_params
    k = readonly(np.linspace(0, np.pi / p["l0"], 9))
    om = lat.branches_along(readonly([0, 0, 1]), k, p["k"], 0.0, p["m"], p["a"]).omega
    for pol, col in (("S", 3), ("P", 5)):
        expect = lat.layer_chain_omega(k, lat.layer_chain_omega0(p["k"], p["m"], pol), p["l0"])
        # atol: omega at k = 0 is the sqrt of round-off in omega^2 (1e-16 * 1e11 1/s^2)
        np.testing.assert_allclose(om[:, col], expect, rtol=1e-12, atol=1e-2)


@pytest.mark.parametrize("kt_over_kn", [0.0, 0.1, 0.25, 0.5, 2.0])
def test_omega_max_formula_matches_zone_search(paper_params, kt_over_kn):
    p = paper_params
    kt = kt_over_kn * p["k"]
    num = lat.omega_max_numeric(p["k"], kt, p["m"], p["a"], n_grid=4)
    # the mesh contains k = 0 and the X point, where the two candidates of the formula sit:
    # agreement to round-off; denser meshes and random k never exceeded it (checked by hand)
    assert num == pytest.approx(lat.omega_max_formula(p["k"], kt, p["m"]), rel=1e-12)
    assert lat.dt_crit(p["k"], kt, p["m"]) == pytest.approx(2 / num, rel=1e-12)


def test_random_wavevectors_stay_below_omega_max(paper_params):
    p = paper_params
    rng = np.random.default_rng(11)
    for kt in (0.2 * p["k"], 1.0 * p["k"]):
        wmax = lat.omega_max_formula(p["k"], kt, p["m"])
        ks = rng.uniform(-1, 1, size=(200, 3)) * 2 * np.pi / p["d"] * np.array([1, 1, np.sqrt(2)])
        top = max(np.linalg.eigvalsh(lat.dynamical_matrix(k, p["k"], kt, p["m"], p["a"]))[-1] for k in ks)
        assert np.sqrt(top) <= wmax * (1 + 1e-12)


@pytest.mark.parametrize("kt_over_kn", [0.1, 1.0])
def test_velocity_verlet_stability_at_dt_crit(paper_params, kt_over_kn):
    # integrate the supercell (it contains k = 0 and the X point) with velocity Verlet:
    # bounded at 0.98 dt_crit, growing at 1.02 dt_crit (amplification ~1.5 per step there)
    p = paper_params
    kt = kt_over_kn * p["k"]
    K, M, _, _ = supercell(2, 2, 4, p["a"], p["k"], kt, p["m"])
    dtc = lat.dt_crit(p["k"], kt, p["m"])
    rng = np.random.default_rng(5)
    q0 = rng.normal(size=K.shape[0]) * 1e-9

    def amplitude(dt, steps=400):
        q, v = q0.copy(), np.zeros_like(q0)
        a = -(K @ q) / M
        for _ in range(steps):
            v += 0.5 * dt * a
            q += dt * v
            a = -(K @ q) / M
            v += 0.5 * dt * a
        # mass-weighted norm: translations (m) and rotations (rad) on one scale
        return np.sqrt(np.sum(M * q * q) / np.sum(M * q0 * q0))

    # stable: a mode with omega dt = 1.96 oscillates with amplitude at most
    # 1/sqrt(1 - (omega dt/2)^2) = 5 times its start value, and nothing grows
    assert amplitude(0.98 * dtc) < 10
    # unstable: the top mode grows by |lambda| = 1.5 per step, 1.5^400 far beyond 1e6
    assert amplitude(1.02 * dtc) > 1e6


def test_rotational_branch_and_long_wave_limit(paper_params):
    p = paper_params
    kt = 0.5 * p["k"]
    k = np.array([0.0, 1e-3 / p["l0"]])
    br = lat.frictional_s_branches(k, p["k"], kt, p["m"], p["a"])
    # k = 0: rotational branch omega^2 = 16 a^2 kt / I = 40 kt/m (I = 0.4 m a^2), shear at 0
    assert br[0, 1] == pytest.approx(np.sqrt(40 * kt / p["m"]), rel=1e-12)
    assert br[0, 0] == pytest.approx(0.0, abs=1e-6)
    # long waves: the shear slope equals the Christoffel speed of the minor-symmetrised
    # eq. 10 tensor (rotations relax the antisymmetric part), V^2 = (kn + kt) d^2 / (2 m);
    # k l0 = 1e-3 makes the dispersion correction (k l0)^2/24 ~ 4e-8
    fab = st.fcc_fabric(p["d"])
    C = st.stiffness_tensor(fab.normals, fab.lengths, p["k"], fab.volume, kt=kt)
    rho = p["m"] / fab.volume
    v_sym = st.wave_speeds(st.symmetrize_minor(C), rho, (0, 0, 1)).speeds[1]
    assert br[1, 0] / k[1] == pytest.approx(v_sym, rel=1e-6)
    assert v_sym == pytest.approx(p["d"] * np.sqrt((p["k"] + kt) / (2 * p["m"])), rel=1e-12)
    # eq. 10 as written (t t -> 1 - n n, no rotations) overestimates it: rho V^2 = (kn + 3 kt)/(sqrt2 d)
    v_lit = st.wave_speeds(C, rho, (0, 0, 1)).speeds[1]
    assert v_lit == pytest.approx(p["d"] * np.sqrt((p["k"] + 3 * kt) / (2 * p["m"])), rel=1e-12)


def test_rotational_branch_is_a_backward_wave_for_kt_2kn(paper_params):
    # section 3.5, figure 7 (kt/kn = 2): the new S branch shows up at k of the other sign than
    # the shear branch with a "positive trend". The rotational branch falls monotonically from
    # sqrt(40 kt/m) at k = 0 to the zone boundary, so its group velocity has the sign opposite
    # to its phase velocity: energy travelling with the S wave sits at the other sign of k.
    p = paper_params
    kt = 2 * p["k"]
    k = np.linspace(0, np.pi / p["l0"], 33)
    br = lat.frictional_s_branches(k, p["k"], kt, p["m"], p["a"])
    assert np.all(np.diff(br[:, 1]) < 0)
    assert np.all(np.diff(br[:, 0]) > 0)
    # the acoustic branch deviates from the sine towards higher frequencies (section 3.5):
    # above the frictionless layer chain omega0 sin(k l0/2) with omega0 = 2 sqrt(k/m)
    chain = lat.layer_chain_omega(k[1:], lat.layer_chain_omega0(p["k"], p["m"], "S"), p["l0"])
    assert np.all(br[1:, 0] > chain)
