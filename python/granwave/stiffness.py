"""Micro-macro stiffness tensor, eq. 10 of Mouraille & Luding (2006), section 3.3.

    C_abcd = (1/V) sum_p sum_c [ kn (l^2/2) n_a n_b n_c n_d
                               + kt (l^2/2) n_a t_b n_c t_d ]

Index convention (the paper's): the tensor acts on displacement gradients,
the elastic energy density is W = 1/2 C_abcd (du_b/dx_a) (du_d/dx_c); a and c
are gradient directions, b and d displacement directions, so the S wave
along z polarised in x has rho V^2 = C_zxzx. The plane-wave (Christoffel)
matrix is therefore Gamma_bd = C_abcd q_a q_c / rho for propagation
direction q; for the fully symmetric normal term this is the usual
Gamma_ik = C_ijkl q_j q_l / rho.

Tangential term: in a general static packing a contact has no preferred
tangential direction, so by default the term is summed over both
orthonormal tangential directions t1, t2 of each contact, i.e.
t_b t_d -> t1_b t1_d + t2_b t2_d = delta_bd - n_b n_d. This makes C
independent of the choice of t1, t2 and of the frame. Passing explicit
``tangents`` (one unit vector per contact, e.g. the direction of the
tangential spring as the paper does from simulation data) uses eq. 10
literally with that single direction.

The tangential term has the major symmetry C_abcd = C_cdab but not the
minor one (it stores energy under a rigid rotation of the packing because
the particle rotations are not relaxed). :func:`voigt` uses the
minor-symmetrised part, which is what a symmetric strain sees; for the FCC
lattice that is also the long-wavelength limit with free particle
rotations (see :mod:`granwave.lattice`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

__all__ = [
    "Fabric",
    "WaveSpeeds",
    "stiffness_tensor",
    "symmetrize_minor",
    "voigt",
    "christoffel",
    "wave_speeds",
    "fcc_fabric",
    "FCC_VOLUME_FRACTION",
    "contacts_from_branch",
]

#: Volume fraction of the FCC packing, pi/(3 sqrt 2) = 0.7405 (section 2.2).
FCC_VOLUME_FRACTION = np.pi / (3.0 * np.sqrt(2.0))

_VOIGT = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


@dataclass(frozen=True)
class Fabric:
    """Contacts of a representative volume.

    Attributes
    ----------
    normals : ndarray, shape (n_contacts, 3), unit contact normals.
    lengths : ndarray, shape (n_contacts,), branch lengths l (m).
    volume : float, representative volume V (m^3).
    """

    normals: np.ndarray
    lengths: np.ndarray
    volume: float


def contacts_from_branch(branch: np.ndarray):
    """Split branch vectors (n, 3) (m) into unit normals (n, 3) and lengths (n,)."""
    b = np.asarray(branch, dtype=float)
    lengths = np.linalg.norm(b, axis=1)
    if np.any(lengths <= 0.0):
        raise ValueError(f"{int(np.sum(lengths <= 0))} contact(s) with zero branch length")
    return b / lengths[:, None], lengths


def stiffness_tensor(
    normals: np.ndarray,
    lengths: np.ndarray,
    kn: float,
    volume: float,
    kt: float = 0.0,
    tangents: Optional[np.ndarray] = None,
    pairs_listed: str = "twice",
) -> np.ndarray:
    """Stiffness tensor of eq. 10, shape (3, 3, 3, 3), units Pa.

    Parameters
    ----------
    normals : ndarray (n_contacts, 3), unit normals (normalised here again).
    lengths : ndarray (n_contacts,), branch length l (m), l ~ d.
    kn, kt : normal and tangential contact stiffness (N/m), one number or one per contact.
    volume : representative volume V (m^3).
    tangents : ndarray (n_contacts, 3), optional
        Single tangential direction per contact (made orthogonal to n and
        normalised). Default: sum over both tangential directions,
        t t -> 1 - n n (frame independent, see module docstring).
    pairs_listed : "twice" or "once"
        "twice": every contact appears once for each of its two particles,
        as in the double sum of eq. 10 (weight l^2/2). "once": every pair is
        listed once (LAMMPS ``compute pair/local`` with newton on), weight l^2.
    """
    n = np.asarray(normals, dtype=float)
    n = n / np.linalg.norm(n, axis=1)[:, None]
    l = np.asarray(lengths, dtype=float)
    if n.ndim != 2 or n.shape[1] != 3 or l.shape != (n.shape[0],):
        raise ValueError(f"normals must be (n, 3) and lengths (n,), got {n.shape} and {l.shape}")
    if pairs_listed == "twice":
        w = l * l / 2.0
    elif pairs_listed == "once":
        w = l * l
    else:
        raise ValueError(f"pairs_listed must be 'twice' or 'once', got {pairs_listed!r}")
    kn_c = np.broadcast_to(np.asarray(kn, dtype=float), l.shape)
    kt_c = np.broadcast_to(np.asarray(kt, dtype=float), l.shape)
    C = np.einsum("c,ca,cb,cd,ce->abde", w * kn_c, n, n, n, n)
    if np.any(kt_c != 0.0):
        wt = w * kt_c
        if tangents is None:
            proj = np.eye(3)[None, :, :] - np.einsum("ca,cb->cab", n, n)
            C += np.einsum("c,ca,cbe,cd->abde", wt, n, proj, n)
        else:
            t = np.asarray(tangents, dtype=float)
            if t.shape != n.shape:
                raise ValueError(f"tangents must have shape {n.shape}, got {t.shape}")
            t = t - n * np.sum(t * n, axis=1)[:, None]
            tl = np.linalg.norm(t, axis=1)
            if np.any(tl <= 1e-12):
                raise ValueError("a tangent is parallel to its normal")
            t = t / tl[:, None]
            C += np.einsum("c,ca,cb,cd,ce->abde", wt, n, t, n, t)
    return C / volume


def symmetrize_minor(C: np.ndarray) -> np.ndarray:
    """Average of C over a<->b and c<->d (the part a symmetric strain sees)."""
    return 0.25 * (C + C.transpose(1, 0, 2, 3) + C.transpose(0, 1, 3, 2) + C.transpose(1, 0, 3, 2))


def voigt(C: np.ndarray) -> np.ndarray:
    """6x6 Voigt matrix (order xx, yy, zz, yz, xz, xy) of the minor-symmetrised C."""
    S = symmetrize_minor(np.asarray(C, dtype=float))
    out = np.empty((6, 6))
    for I, (i, j) in enumerate(_VOIGT):
        for J, (k, l) in enumerate(_VOIGT):
            out[I, J] = S[i, j, k, l]
    return out


def christoffel(C: np.ndarray, rho: float, direction: Sequence[float]) -> np.ndarray:
    """Christoffel matrix Gamma_bd = C_abcd q_a q_c / rho (m^2/s^2), shape (3, 3)."""
    q = np.asarray(direction, dtype=float)
    q = q / np.linalg.norm(q)
    G = np.einsum("abcd,a,c->bd", np.asarray(C, dtype=float), q, q) / rho
    return 0.5 * (G + G.T)


@dataclass(frozen=True)
class WaveSpeeds:
    """Plane-wave speeds for one propagation direction.

    Attributes
    ----------
    direction : ndarray (3,), unit propagation direction.
    speeds : ndarray (3,), phase speeds (m/s), descending (quasi-P first).
    polarisations : ndarray (3, 3), ``polarisations[:, i]`` belongs to
        ``speeds[i]``.
    """

    direction: np.ndarray
    speeds: np.ndarray
    polarisations: np.ndarray


def wave_speeds(C: np.ndarray, rho: float, direction: Sequence[float]) -> WaveSpeeds:
    """Speeds from the eigenvalues of the Christoffel matrix (rho in kg/m^3)."""
    q = np.asarray(direction, dtype=float)
    q = q / np.linalg.norm(q)
    w, v = np.linalg.eigh(christoffel(C, rho, q))
    if np.any(w < -1e-12 * np.max(np.abs(w))):
        raise ValueError(f"stiffness tensor not positive along {q}: eigenvalues {w}")
    order = np.argsort(w)[::-1]
    return WaveSpeeds(direction=q, speeds=np.sqrt(np.clip(w[order], 0.0, None)), polarisations=v[:, order])


def fcc_fabric(d: float) -> Fabric:
    """Ideal FCC fabric of one particle (section 2.2).

    Square x-y layers of spacing d stacked in z at l0 = d/sqrt(2): 12
    contacts of length l = d, normals (+-1, 0, 0), (0, +-1, 0) and
    (+-1/2, +-1/2, +-1/sqrt(2)). Volume per particle V = Vu/2 = d^3/sqrt(2)
    (unit cell Vu = sqrt(2) d^3 with two particles), so the bulk density
    is rho = m/V = (pi/(3 sqrt 2)) rho0 = 0.7405 rho0. Each contact is
    listed once for this particle, i.e. ``pairs_listed="twice"`` in
    :func:`stiffness_tensor`.
    """
    from .lattice import fcc_neighbour_offsets

    off = fcc_neighbour_offsets(d)
    lengths = np.linalg.norm(off, axis=1)
    return Fabric(normals=off / lengths[:, None], lengths=lengths, volume=d**3 / np.sqrt(2.0))
