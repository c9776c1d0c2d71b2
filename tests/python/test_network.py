"""granwave.network: eq. 10 from a packing's own contacts.

References are written from the geometry, not from granwave.stiffness' fabric: the FCC
crystal with square x-y layers (section 2.2) has, per particle, 8 of its 12 contacts out of
plane with n_z = +-1/sqrt(2), volume d^3/sqrt(2), so C_zzzz = sqrt(2) (kn + kt)/d and
rho V_P^2 = C_zzzz gives V_P = d sqrt((kn + kt)/m); the Hertz tangent stiffness is the
numerical derivative of F = kn sqrt(R delta) delta.
"""
import math

import numpy as np
import pytest

from granwave import network as nw

D, RHO0 = 2e-3, 2000.0
M = RHO0 * math.pi / 6 * D**3


def _fcc(cells, d):
    """Periodic cubic FCC block of nearest-neighbour distance d (cube side sqrt(2) d, z along a
    cube axis: square x-y layers, d/sqrt(2) apart, whose neighbours lie along the x-y diagonals)."""
    side = math.sqrt(2) * d
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    grid = np.array([(i, j, k) for i in range(cells[0]) for j in range(cells[1]) for k in range(cells[2])], float)
    x = ((grid[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * side
    return x, np.array(cells, float) * side


def _write_packing(tmp, x, L, radius, overlap_of_pairs=None, law="linear", kn=1e5, kt=0.0, mus=0.0):
    """atoms.dump, contacts.dump and packing.txt of the pairs closer than the sum of radii."""
    n = len(x)
    ids = np.arange(1, n + 1)
    rows, pairs = [], []
    for i in range(n):
        b = x - x[i]
        b -= L * np.round(b / L)
        r = np.linalg.norm(b, axis=1)
        for j in np.nonzero((r < 2 * radius) & (np.arange(n) > i))[0]:
            pairs.append((ids[i], ids[j], 0.0, 2 * radius - r[j]))
    box = "".join(f"0 {l:.17g}\n" for l in L)
    m = RHO0 * 4 / 3 * math.pi * radius**3
    atoms = "".join(f"{ids[k]} 1 {radius:.17g} {m:.17g} {x[k, 0]:.17g} {x[k, 1]:.17g} {x[k, 2]:.17g}\n"
                    for k in range(n))
    (tmp / "atoms.dump").write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS pp pp pp\n{box}"
                                    f"ITEM: ATOMS id type radius mass x y z\n{atoms}")
    cont = "".join(f"{a} {b} {f:.17g} {o:.17g}\n" for a, b, f, o in pairs)
    (tmp / "contacts.dump").write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n{len(pairs)}\n"
                                       f"ITEM: BOX BOUNDS pp pp pp\n{box}ITEM: ENTRIES c_pairs[1] c_pairs[2] "
                                       f"c_pl[1] c_pl[2]\n{cont}")
    (tmp / "packing.txt").write_text(f"law {law}\nkn {kn}\nkt {kt}\nmus {mus}\nrho_bulk {n * m / np.prod(L):.17g}\n"
                                     f"lx {L[0]}\nly {L[1]}\nlz {L[2]}\n")
    return len(pairs)


@pytest.mark.parametrize("kt, mus", [(0.0, 0.0), (5e4, 0.5)])
def test_fcc_crystal_gives_the_lattice_values(tmp_path, kt, mus):
    overlap = 1e-3  # delta/d: contact distance d_c = d (1 - 1e-3)
    dc = D * (1 - overlap)
    x, L = _fcc((3, 3, 3), dc)
    n_pairs = _write_packing(tmp_path, x, L, D / 2, kn=1e5, kt=kt, mus=mus)
    assert n_pairs == 6 * len(x)  # 12 contacts per particle, each pair once
    aff = nw.affine_of_packing(tmp_path)
    # C_zzzz = sqrt(2) (kn + kt)/d_c, rho = m sqrt(2)/d_c^3: the closed forms of the module docstring;
    # the tolerance is the round-off of a sum of 324 contacts written with 17 digits
    assert aff.M_zz == pytest.approx(math.sqrt(2) * (1e5 + kt) / dc, rel=1e-12)
    assert aff.rho == pytest.approx(M * math.sqrt(2) / dc**3, rel=1e-12)
    assert aff.v_p == pytest.approx(dc * math.sqrt((1e5 + kt) / M), rel=1e-12)
    # shear xz, frictionless: C_xzxz = (sqrt(2)/d^3)(1/2) kn d^2 sum n_x^2 n_z^2, the 4 contacts
    # (+-1, 0, +-1)/sqrt(2) giving 1/4 each: kn/(sqrt(2) d_c)
    if kt == 0.0:
        assert aff.G_xz == pytest.approx(math.sqrt(2) / 2 * 1e5 / dc, rel=1e-12)


def test_friction_off_drops_the_tangential_term(tmp_path):
    x, L = _fcc((2, 2, 2), D * (1 - 1e-3))
    _write_packing(tmp_path, x, L, D / 2, kn=1e5, kt=5e4, mus=1e-9)  # in.pack's stand-in for mu = 0
    assert nw.affine_of_packing(tmp_path).M_zz == pytest.approx(math.sqrt(2) * 1e5 / (D * (1 - 1e-3)), rel=1e-12)


def test_hertz_tangent_stiffness_is_the_force_derivative():
    kn, kt = 2e9, 1e9
    ri, rj, delta = np.array([1e-3, 0.9e-3]), np.array([1e-3, 1.1e-3]), np.array([2e-6, 5e-6])
    R = ri * rj / (ri + rj)
    force = lambda d: kn * np.sqrt(R * d) * d  # noqa: E731
    h = 1e-4 * delta
    deriv = (force(delta + h) - force(delta - h)) / (2 * h)  # central difference: O(h^2/delta^2) = 1e-8
    kn_c, kt_c = nw.contact_stiffnesses("hertz", kn, kt, ri, rj, delta)
    np.testing.assert_allclose(kn_c, deriv, rtol=1e-7)
    np.testing.assert_allclose(kt_c, kt * np.sqrt(R * delta), rtol=1e-15)


def test_branch_across_the_periodic_boundary(tmp_path):
    L = np.array([5 * D, 5 * D, 5 * D])
    x = np.array([[0.1 * D, D, D], [L[0] - 0.899 * D, D, D]])  # 0.999 D apart through x = 0
    _write_packing(tmp_path, x, L, D / 2)
    net = nw.read_packing(tmp_path)
    np.testing.assert_allclose(net.branch, [[-0.999 * D, 0, 0]], rtol=1e-12, atol=1e-18)


def test_mismatched_dumps_are_refused(tmp_path):
    x, L = _fcc((2, 2, 2), D * (1 - 1e-3))
    _write_packing(tmp_path, x, L, D / 2)
    text = (tmp_path / "atoms.dump").read_text().replace(f"{x[0, 0]:.17g}", f"{x[0, 0] + 1e-5:.17g}", 1)
    (tmp_path / "atoms.dump").write_text(text)
    with pytest.raises(ValueError, match="branch length differs"):
        nw.read_packing(tmp_path)


def test_bulk_density_from_metadata():
    assert nw.bulk_density({"rho_bulk": "1234.5", "phi": "0.6", "density": "2000"}) == 1234.5
    assert nw.bulk_density({"phi": "0.6", "density": "2000"}) == pytest.approx(1200.0, rel=1e-15)
    with pytest.raises(ValueError, match="no bulk density"):
        nw.bulk_density({"density": "2000"})


def test_v_max_refused_for_a_crystal(tmp_path):
    # a crystal's windows come from its lattice: a v_max of one's own would be a second home
    from granwave import analysis, cli
    from granwave.run import load_run

    assert cli.main(["synth", str(tmp_path / "run"), "--layers", "20"]) == 0
    with pytest.raises(ValueError, match="v_max replaces the lattice's fastest signal"):
        analysis.analyse_run(load_run(str(tmp_path / "run")), v_max=100.0)
