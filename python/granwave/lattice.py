"""Exact Bloch-wave dispersion of the FCC sphere lattice (Mouraille & Luding 2006).

Lattice (section 2.2): square x-y layers of spacing d, stacked in z with
layer spacing l0 = d/sqrt(2), each layer sitting in the holes of the one
below. The 12 neighbours of a sphere are at (+-d, 0, 0), (0, +-d, 0) in its
layer and at (+-d/2, +-d/2, +-l0) in the two neighbouring layers, all at
distance d (d^2/4 + d^2/4 + d^2/2 = d^2). z is a cubic [001] axis of the FCC
crystal, x and y are [110] directions.

Kinematics (eq. 4): each sphere has 6 degrees of freedom, translation u and
rotation theta. For the contact of sphere i with sphere j, with
n = (r_i - r_j)/|r_i - r_j|, the relative surface displacement is

    Delta = u_i - u_j + a n x theta_i + a n x theta_j,

the normal spring kn acts on n.Delta and the tangential spring kt on the
projection of Delta on the tangential plane, so the contact force on i is
f_i = -(kn n n^T + kt (1 - n n^T)) Delta and the torque on both spheres is
-a n x f_i. The contact is linearised around a force-free reference state:
the geometric stiffness of the static pre-load (f0/d, about 1e-3 kn for the
paper's overlap delta/d = 1e-3) is neglected.

Bloch waves u_j = U exp(i k.R_j), theta_j = Theta exp(i k.R_j) give the 6x6
Hermitian dynamical matrix of :func:`dynamical_matrix`; its eigenvalues are
omega^2 for the 6 branches.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

__all__ = [
    "MOMENT_OF_INERTIA_FACTOR",
    "LatticeBranches",
    "fcc_neighbour_offsets",
    "cross_matrix",
    "dynamical_matrix",
    "dynamical_matrices",
    "branches",
    "branches_along",
    "omega_max_formula",
    "omega_max_numeric",
    "dt_crit",
    "layer_chain_omega0",
    "layer_chain_omega",
    "frictional_s_branches",
    "excited_branches",
]

#: Solid sphere: I = (2/5) m a^2.
MOMENT_OF_INERTIA_FACTOR = 0.4


def fcc_neighbour_offsets(d: float) -> np.ndarray:
    """Offsets r_j - r_i (m) of the 12 neighbours, shape (12, 3).

    Order: 4 in-plane (+-x, +-y), then 4 above, then 4 below.
    """
    l0 = d / np.sqrt(2.0)
    h = d / 2.0
    inplane = [(d, 0, 0), (-d, 0, 0), (0, d, 0), (0, -d, 0)]
    above = [(sx * h, sy * h, l0) for sx in (1, -1) for sy in (1, -1)]
    below = [(sx * h, sy * h, -l0) for sx in (1, -1) for sy in (1, -1)]
    return np.array(inplane + above + below, dtype=float)


def cross_matrix(n: np.ndarray) -> np.ndarray:
    """Matrix N with N @ v = n x v, for n of shape (3,)."""
    return np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])


def _contact_blocks(n: np.ndarray, kn: float, kt: float, a: float):
    """Return (B_i^T K B_i, B_i^T K B_j) for a contact with normal n (6x6 each).

    Delta = B_i q_i + B_j q_j, q = (u, theta), B_i = [1, a N], B_j = [-1, a N].
    """
    nn = np.outer(n, n)
    K = kn * nn + kt * (np.eye(3) - nn)
    N = cross_matrix(n)
    Bi = np.hstack([np.eye(3), a * N])
    Bj = np.hstack([-np.eye(3), a * N])
    return Bi.T @ K @ Bi, Bi.T @ K @ Bj


def dynamical_matrix(
    k: Sequence[float],
    kn: float,
    kt: float,
    m: float,
    a: float,
    d: Optional[float] = None,
    inertia: Optional[float] = None,
) -> np.ndarray:
    """Mass-weighted 6x6 dynamical matrix D(k) of the FCC sphere lattice.

    Parameters
    ----------
    k : wavevector (1/m), shape (3,).
    kn, kt : normal and tangential contact stiffness (N/m).
    m : particle mass (kg); a : radius (m); d : contact distance (m),
        default 2a; inertia : moment of inertia (kg m^2), default 0.4 m a^2.

    Returns
    -------
    ndarray, shape (6, 6), complex, Hermitian, units 1/s^2. Ordering of the
    degrees of freedom: (u_x, u_y, u_z, theta_x, theta_y, theta_z).
    Its eigenvalues are omega^2. With kt = 0 the rotations have no stiffness
    and the three rotational eigenvalues are zero.
    """
    return dynamical_matrices(np.asarray(k, dtype=float)[None, :], kn, kt, m, a, d, inertia)[0]


def dynamical_matrices(k: np.ndarray, kn: float, kt: float, m: float, a: float, d: Optional[float] = None,
                       inertia: Optional[float] = None) -> np.ndarray:
    """:func:`dynamical_matrix` at each wavevector of ``k`` (shape (n_k, 3), 1/m): shape (n_k, 6, 6)."""
    d = 2.0 * a if d is None else d
    inertia = MOMENT_OF_INERTIA_FACTOR * m * a * a if inertia is None else inertia
    kk = np.asarray(k, dtype=float).reshape(-1, 3)
    phi = np.zeros((len(kk), 6, 6), dtype=complex)
    for r in fcc_neighbour_offsets(d):
        n = -r / np.linalg.norm(r)  # n points from neighbour j to i (eq. 4)
        kii, kij = _contact_blocks(n, kn, kt, a)
        phi += kii + kij * np.exp(1j * (kk @ r))[:, None, None]
    w = 1.0 / np.sqrt(np.array([m, m, m, inertia, inertia, inertia]))
    D = phi * np.outer(w, w)
    return 0.5 * (D + np.conj(np.swapaxes(D, 1, 2)))  # remove round-off asymmetry


@dataclass(frozen=True)
class LatticeBranches:
    """Dispersion branches at a set of wavevectors.

    Attributes
    ----------
    k : ndarray, shape (n_k, 3), wavevectors (1/m).
    omega : ndarray, shape (n_k, 6), angular frequencies (1/s), ascending
        per wavevector.
    modes : ndarray, shape (n_k, 6, 6), complex; ``modes[i, :, j]`` is the
        mass-weighted eigenvector of ``omega[i, j]``.
    """

    k: np.ndarray
    omega: np.ndarray
    modes: np.ndarray

    def plot(self, ax=None, k_axis: Optional[np.ndarray] = None, **kwargs):
        """Plot all branches against ``k_axis`` (default |k|); returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        x = np.linalg.norm(self.k, axis=1) if k_axis is None else k_axis
        kwargs.setdefault("color", "k")
        ax.plot(x, self.omega, **kwargs)
        ax.set_xlabel("k (1/m)")
        ax.set_ylabel("omega (1/s)")
        return ax


def branches(k: np.ndarray, kn: float, kt: float, m: float, a: float, d: Optional[float] = None,
             inertia: Optional[float] = None, rotations: bool = True) -> LatticeBranches:
    """All 6 branches at the wavevectors ``k`` (shape (n_k, 3), 1/m).

    ``rotations=False``: the rotations are held (not integrated), theta = 0, so only
    the 3x3 translation block of :func:`dynamical_matrix` moves and there are 3
    branches (modes of shape (3, 3)); the tangential springs still act on u_i - u_j.
    """
    kk = np.atleast_2d(np.asarray(k, dtype=float))
    n = 6 if rotations else 3
    w2, modes = np.linalg.eigh(dynamical_matrices(kk, kn, kt, m, a, d, inertia)[:, :n, :n])
    return LatticeBranches(k=kk.copy(), omega=np.sqrt(np.clip(w2, 0.0, None)), modes=modes)


def branches_along(direction: Sequence[float], k: np.ndarray, kn: float, kt: float, m: float,
                   a: float, d: Optional[float] = None, inertia: Optional[float] = None,
                   rotations: bool = True) -> LatticeBranches:
    """Branches for wavenumbers ``k`` (shape (n_k,), 1/m) along ``direction`` (:func:`branches`)."""
    e = np.asarray(direction, dtype=float)
    e = e / np.linalg.norm(e)
    return branches(np.outer(np.asarray(k, dtype=float), e), kn, kt, m, a, d, inertia, rotations=rotations)


def omega_max_formula(kn: float, kt: float, m: float) -> float:
    """Largest lattice frequency (1/s): omega_max^2 = max(8 (kn+kt)/m, 40 kt/m).

    8 (kn + kt)/m is the P wave along z at the zone boundary k = pi/l0
    (4 contacts per neighbouring layer, each with n_z^2 = 1/2); 40 kt/m is
    the rotational mode at k = 0 (16 a^2 kt / I with I = 0.4 m a^2). Valid
    for the solid-sphere inertia only; :func:`omega_max_numeric` checks it.
    """
    return float(np.sqrt(max(8.0 * (kn + kt) / m, 40.0 * kt / m)))


def omega_max_numeric(kn: float, kt: float, m: float, a: float, n_grid: int = 12,
                      progress: bool = False) -> float:
    """Largest branch frequency on an n_grid^3 mesh of the Brillouin zone (1/s).

    The mesh covers the box [0, 2pi/d)^2 x [0, 2pi/l0], a fundamental domain
    of the reciprocal lattice (reciprocal vectors are (2pi h/d, 2pi p/d,
    pi (2 q - h - p)/l0)); the z range is closed so that the zone boundary
    k_z = pi/l0 is always on the mesh when n_grid is even. ``progress``
    shows a tqdm bar (n_grid = 12 takes a few seconds).
    """
    d = 2.0 * a
    l0 = d / np.sqrt(2.0)
    g = np.arange(n_grid) / n_grid
    gz = np.arange(n_grid + 1) / n_grid
    best = 0.0
    outer = g
    if progress:
        from tqdm import tqdm

        outer = tqdm(g, desc="Brillouin zone", unit="plane")
    for fx in outer:
        for fy in g:
            for fz in gz:
                k = (2 * np.pi * fx / d, 2 * np.pi * fy / d, 2 * np.pi * fz / l0)
                best = max(best, float(np.linalg.eigvalsh(dynamical_matrix(k, kn, kt, m, a))[-1]))
    return float(np.sqrt(best))


def dt_crit(kn: float, kt: float, m: float) -> float:
    """Velocity-Verlet stability limit dt_crit = 2/omega_max (s)."""
    return 2.0 / omega_max_formula(kn, kt, m)


def layer_chain_omega0(kn: float, m: float, polarisation: str = "P", kt: float = 0.0) -> float:
    """omega0 (1/s) of the layer chain along z, omega(k) = omega0 sin(k l0/2).

    Each sphere has 4 contacts with the next layer, normals
    (+-1/2, +-1/2, 1/sqrt(2)). With translations only, the effective
    spring per sphere between layers is K = sum_c [kn (n.e)^2 + kt (1 - (n.e)^2)]
    for polarisation e, and omega0 = 2 sqrt(K/m):

    * P (e = z): K = 2 (kn + kt), omega0 = 2 sqrt(2 (kn + kt)/m);
      exact also with rotations (u_z does not couple to rotations along z).
    * S (e = x or y): K = kn + 3 kt, omega0 = 2 sqrt((kn + 3 kt)/m); exact
      only for kt = 0 -- with kt > 0 the shear couples to rotations, see
      :func:`frictional_s_branches`.
    """
    pol = polarisation.upper()
    if pol == "P":
        K = 2.0 * (kn + kt)
    elif pol == "S":
        K = kn + 3.0 * kt
    else:
        raise ValueError(f"polarisation must be 'P' or 'S', got {polarisation!r}")
    return float(2.0 * np.sqrt(K / m))


def layer_chain_omega(k: np.ndarray, omega0: float, l0: float) -> np.ndarray:
    """omega(k) = omega0 |sin(k l0/2)| (1/s) of a chain with spacing l0 (m)."""
    return omega0 * np.abs(np.sin(np.asarray(k, dtype=float) * l0 / 2.0))


def frictional_s_branches(k: np.ndarray, kn: float, kt: float, m: float, a: float,
                          d: Optional[float] = None, rotations: bool = True) -> np.ndarray:
    """Shear (u_x) and rotational (theta_y) branches along z, shape (n_k, 2), 1/s.

    Along z the 6x6 problem splits by the mirror symmetries x -> -x and
    y -> -y into {u_z}, {u_x, theta_y}, {u_y, theta_x}, {theta_z}. The
    x-polarised S wave is the lower eigenvalue of the {u_x, theta_y} block
    (column 0); the upper one (column 1) is the rotational branch that
    starts at omega^2 = 40 kt/m at k = 0, the second branch of the
    frictional S wave (section 3.5, figure 7). For kt = 0 the rotation has
    no stiffness: column 0 is then the shear branch and column 1 is zero.
    ``rotations=False`` (rotations held, theta = 0): column 0 is the u_x branch
    sqrt(D_xx), with kt acting on the translations only, and column 1 is zero.
    """
    kz = np.asarray(k, dtype=float).ravel()
    D = dynamical_matrices(np.stack([np.zeros_like(kz), np.zeros_like(kz), kz], axis=1), kn, kt, m, a, d)
    out = np.zeros((kz.size, 2))
    if kt == 0.0 or not rotations:
        out[:, 0] = np.sqrt(np.clip(D[:, 0, 0].real, 0.0, None))
    else:
        out[:] = np.sqrt(np.clip(np.linalg.eigvalsh(D[:, [0, 4]][:, :, [0, 4]]), 0.0, None))
    return out


def excited_branches(direction: str, polarisation: str, k: np.ndarray, kn: float, kt: float, m: float,
                     a: float, d: Optional[float] = None, rotations: bool = True) -> np.ndarray:
    """The branches a source polarised along the axis ``polarisation`` excites along the axis
    ``direction`` ("x", "y" or "z"), at wavenumbers k (1/m), shape (n_k, n), 1/s; the excited
    branch is column 0.

    Along z an S wave excites the {u_x, theta_y} pair of :func:`frictional_s_branches` (n = 2, the
    same for both shear polarisations). Otherwise (n = 1) it is the branch whose eigenvector has the
    largest u_pol component, per k: along an axis the mirrors normal to the other two axes separate
    u_pol of a P wave from the rotations and the other translations, so its branch is pure u_pol
    and the pick is unambiguous where branches cross (along x with friction the P branch crosses
    rotational ones near 0.6 pi/l0).
    """
    k = np.atleast_1d(np.asarray(k, dtype=float))
    if direction == "z" and polarisation != "z":
        return frictional_s_branches(k, kn, kt, m, a, d=d, rotations=rotations)
    e = np.zeros(3)
    e["xyz".index(direction)] = 1.0
    br = branches_along(e, k, kn, kt, m, a, d=d, rotations=rotations)
    pick = np.argmax(np.abs(br.modes[:, "xyz".index(polarisation), :]), axis=1)
    return br.omega[np.arange(k.size), pick][:, None]
