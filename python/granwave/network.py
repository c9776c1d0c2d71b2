"""Eq. 10 from a packing's own contact network: the affine stiffness and wave speeds.

The micro-macro stiffness tensor of eq. 10 (:func:`granwave.stiffness.stiffness_tensor`)
summed over the actual contacts of a packing, each with its own branch vector
(centre to centre) and its own tangent stiffnesses:

* linear contacts (``gran/hooke/stickslip``): kn and kt at every contact;
* Hertz-Mindlin (``gran/hertz/stickslip``): (3/2) kn a_c and kt a_c, a_c = sqrt(R_ij delta_c),
  R_ij = r_i r_j/(r_i + r_j), at each contact's overlap delta_c (the derivative of
  F = kn a delta, doc/pair_gran_hertz_stickslip.rst; :mod:`granwave.law` for equal spheres).

The tangential term counts only where the packing has friction (mus > 0 and kt > 0).
Every particle is displaced affinely: no relaxation, so the estimate is an upper bound
of the relaxed modulus (:mod:`granwave.modulus` measures that one). The bulk density is
the packing's total mass over its box volume. :func:`affine` works on arrays;
:func:`read_packing` and :func:`affine_of_packing` read a directory of ``granwave pack``
(packing.txt, atoms.dump, contacts.dump).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from . import stiffness as st

__all__ = ["Network", "Affine", "PackingTheory", "contact_stiffnesses", "branch_vectors", "affine", "bulk_density",
           "packing_theory", "read_packing", "affine_of_packing", "friction_acts"]

#: |branch| must equal r_i + r_j - overlap to this relative accuracy: the dumps hold 17
#: digits, so a larger difference means a wrong image or a wrong pair.
BRANCH_RTOL = 1e-9


@dataclass(frozen=True)
class Network:
    """Contacts of a packing, each pair listed once.

    branch : (n, 3) centre-to-centre vectors (m); overlap : (n,) delta (m);
    r_i, r_j : (n,) radii (m); volume : box volume (m^3); mass : total mass (kg).
    """

    branch: np.ndarray
    overlap: np.ndarray
    r_i: np.ndarray
    r_j: np.ndarray
    volume: float
    mass: float


@dataclass(frozen=True)
class Affine:
    """The affine stiffness of a packing and the wave speeds along z.

    C : eq. 10 as written (3, 3, 3, 3), Pa; voigt : its minor-symmetrised 6x6 matrix (Pa);
    M_zz = C_zzzz (P-wave modulus along z), G_xz = voigt[4, 4] (shear modulus a simple
    xz shear sees); rho : bulk density (kg/m^3); v_p = sqrt(M_zz/rho), v_s = sqrt(G_xz/rho)
    (m/s); contacts : number of contacts summed.
    """

    C: np.ndarray
    voigt: np.ndarray
    M_zz: float
    G_xz: float
    rho: float
    v_p: float
    v_s: float
    contacts: int


def contact_stiffnesses(law: str, kn: float, kt: float, r_i, r_j, overlap):
    """(kn_c, kt_c) arrays (N/m) of the tangent stiffness of each contact.

    law "linear": kn, kt as given (N/m); "hertz": kn, kt in N/m^2 and
    (3/2) kn a_c, kt a_c with a_c = sqrt(R_ij delta_c).
    """
    r_i, r_j, overlap = (np.asarray(x, dtype=float) for x in (r_i, r_j, overlap))
    if law == "linear":
        return np.full(overlap.shape, float(kn)), np.full(overlap.shape, float(kt))
    if law == "hertz":
        if np.any(overlap < 0):
            raise ValueError(f"{int(np.sum(overlap < 0))} contact(s) with negative overlap")
        a = np.sqrt(r_i * r_j / (r_i + r_j) * overlap)
        return 1.5 * float(kn) * a, float(kt) * a
    raise ValueError(f"law must be linear or hertz, got {law!r}")


def branch_vectors(x_i, x_j, box_lengths, periodic=(True, True, True)) -> np.ndarray:
    """x_j - x_i (m) under the minimum image of an orthogonal box (lengths (3,))."""
    b = np.asarray(x_j, dtype=float) - np.asarray(x_i, dtype=float)
    L = np.asarray(box_lengths, dtype=float)
    for k in range(3):
        if periodic[k]:
            b[:, k] -= L[k] * np.round(b[:, k] / L[k])
    return b


def bulk_density(meta: Mapping[str, object]) -> float:
    """The packing's bulk density (kg/m^3): ``rho_bulk`` (total mass/box volume) of its metadata,
    or phi times the material density, which is the same number for spheres of one material."""
    if "rho_bulk" in meta:
        return float(meta["rho_bulk"])
    if "phi" in meta and "density" in meta:
        return float(meta["phi"]) * float(meta["density"])
    raise ValueError("the packing's metadata give no bulk density (rho_bulk, or phi and density)")


def friction_acts(meta: Mapping[str, object]) -> bool:
    """True when the packing's contacts carry a tangential spring: kt > 0 and mus above the
    stand-in 1e-9 in.pack uses for a frictionless stage."""
    return float(meta.get("kt", 0.0)) > 0 and float(meta.get("mus", 0.0)) > 1e-9


def affine(net: Network, law: str, kn: float, kt: float, rho: Optional[float] = None) -> Affine:
    """Eq. 10 over the contacts of ``net`` with each contact's tangent stiffness.

    rho defaults to net.mass/net.volume. kt = 0 drops the tangential term.
    """
    kn_c, kt_c = contact_stiffnesses(law, kn, kt, net.r_i, net.r_j, net.overlap)
    n, l = st.contacts_from_branch(net.branch)
    C = st.stiffness_tensor(n, l, kn_c, net.volume, kt=kt_c, pairs_listed="once")
    V = st.voigt(C)
    rho = net.mass / net.volume if rho is None else float(rho)
    M, G = float(C[2, 2, 2, 2]), float(V[4, 4])
    return Affine(C=C, voigt=V, M_zz=M, G_xz=G, rho=rho, v_p=float(np.sqrt(M / rho)),
                  v_s=float(np.sqrt(G / rho)), contacts=int(len(l)))


def _dump(path):
    """(box lengths (3,), periodic flags, column names, data) of a one-snapshot text dump."""
    lines = Path(path).read_text().splitlines()
    box = None
    for i, line in enumerate(lines):
        if line.startswith("ITEM: BOX BOUNDS"):
            flags = line.split()[3:6]
            lo_hi = np.array([[float(v) for v in lines[i + 1 + k].split()[:2]] for k in range(3)])
            box = (lo_hi[:, 1] - lo_hi[:, 0], tuple(f == "pp" for f in flags))
        if line.startswith("ITEM: ATOMS") or line.startswith("ITEM: ENTRIES"):
            if box is None:
                raise ValueError(f"{path}: no BOX BOUNDS before line {i + 1}")
            names = line.split()[2:]
            rows = [r.split() for r in lines[i + 1:] if r.strip()]
            data = np.array(rows, dtype=float).reshape(len(rows), len(names))
            return box[0], box[1], names, data
    raise ValueError(f"{path}: no ATOMS or ENTRIES section")


def read_packing(directory) -> Network:
    """The contact network of a ``granwave pack`` directory: atoms.dump (id radius mass x y z)
    and contacts.dump (ids, normal force, overlap) of the periodic packing."""
    directory = Path(directory)
    L, periodic, an, atoms = _dump(directory / "atoms.dump")
    _, _, cn, contacts = _dump(directory / "contacts.dump")
    index = {int(t): k for k, t in enumerate(atoms[:, an.index("id")])}
    try:
        i = np.array([index[int(t)] for t in contacts[:, 0]], dtype=int)
        j = np.array([index[int(t)] for t in contacts[:, 1]], dtype=int)
    except KeyError as exc:
        raise ValueError(f"{directory / 'contacts.dump'}: atom id {exc} not in atoms.dump") from None
    x = atoms[:, [an.index(c) for c in ("x", "y", "z")]]
    r = atoms[:, an.index("radius")]
    overlap = contacts[:, 3]
    b = branch_vectors(x[i], x[j], L, periodic)
    expect = r[i] + r[j] - overlap
    bad = np.abs(np.linalg.norm(b, axis=1) - expect) > BRANCH_RTOL * expect
    if np.any(bad):
        raise ValueError(f"{directory}: {int(bad.sum())} contact(s) whose branch length differs from "
                         "r_i + r_j - overlap (atoms.dump and contacts.dump of different states?)")
    return Network(branch=b, overlap=overlap, r_i=r[i], r_j=r[j], volume=float(np.prod(L)),
                   mass=float(atoms[:, an.index("mass")].sum()))


def affine_of_packing(directory, meta: Optional[Mapping[str, object]] = None) -> Affine:
    """:func:`affine` of a ``granwave pack`` directory with the law, stiffnesses, friction and
    bulk density of its packing.txt."""
    from .pack import read_metadata

    meta = read_metadata(Path(directory) / "packing.txt") if meta is None else meta
    kt = float(meta["kt"]) if friction_acts(meta) else 0.0
    return affine(read_packing(directory), str(meta["law"]), float(meta["kn"]), kt, rho=bulk_density(meta))


@dataclass(frozen=True)
class PackingTheory:
    """The theory of a wave along z in a packing, from the packing itself (no FCC value).

    v_affine : eq. 10 as written (sqrt(C_zbzb/rho), b the polarisation); v_affine_sym : its
    minor-symmetrised tensor (the tensor a symmetric strain sees, :func:`affine`'s voigt);
    v_relaxed : sqrt(M/rho) of granwave modulus (modulus.txt: M_zz for P, G_xz for S along x),
    None when not measured, with ``relaxed_reason``; rho : bulk density; contacts : summed.
    """

    v_affine: float
    v_affine_sym: float
    v_relaxed: Optional[float]
    relaxed_reason: Optional[str]
    rho: float
    contacts: int
    directory: str


def packing_theory(directory, polarisation: str) -> PackingTheory:
    """:class:`PackingTheory` of a wave along z polarised along ``polarisation`` in the packing
    of a ``granwave pack`` directory (its modulus.txt, when granwave modulus has run)."""
    from .pack import read_metadata

    directory = Path(directory)
    meta = read_metadata(directory / "packing.txt")
    aff = affine_of_packing(directory, meta)
    b = "xyz".index(polarisation)
    sym = {0: aff.voigt[4, 4], 1: aff.voigt[3, 3], 2: aff.voigt[2, 2]}[b]
    v_aff = float(np.sqrt(aff.C[2, b, 2, b] / aff.rho))
    relaxed, why = None, None
    key = {"z": "v_p", "x": "v_s"}.get(polarisation)
    mod = directory / "modulus.txt"
    if key is None:
        why = "granwave modulus measures the xz shear, not yz"
    elif not mod.exists():
        why = f"no {mod.name} in the packing directory (run granwave modulus on it)"
    else:
        values = read_metadata(mod)
        if key in values:
            relaxed = float(values[key])
        else:
            why = f"{mod.name} has no {key} (granwave modulus --mode {'zz' if key == 'v_p' else 'xz'})"
    return PackingTheory(v_affine=v_aff, v_affine_sym=float(np.sqrt(sym / aff.rho)), v_relaxed=relaxed,
                         relaxed_reason=why, rho=aff.rho, contacts=aff.contacts, directory=str(directory))
