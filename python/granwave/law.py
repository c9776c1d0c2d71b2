"""The contact law of a run, and its linear stiffnesses for the lattice theory.

A run records its normal law (``law``: ``linear``, the paper's, or ``hertz``,
``pair_style gran/hertz/stickslip``) and the law's coefficients
(examples/common/record.lmp). The lattice theory (:mod:`granwave.theory`,
:mod:`granwave.lattice`) is linear: for a Hertz run it takes the tangent
stiffnesses at the static overlap delta0 of the FCC crystal (doc/hertz.md),

    kn_lin = d F_el/d delta = (3/2) kn a0,   kt_lin = kt a0,   a0 = sqrt(R delta0),

with F_el = kn a delta, a = sqrt(R delta) and R = a_i a_j/(a_i + a_j) = a/2
for equal spheres (doc/pair_gran_hertz_stickslip.rst). :func:`linearised`
is the one place that conversion is made; :func:`granwave.run.read_run_metadata`
applies it, so every consumer of a run's ``k`` and ``kt`` gets the tangent
stiffnesses.
"""

from __future__ import annotations

import math
from typing import Dict, Mapping, Tuple

__all__ = ["LAWS", "law_of", "hertz_tangent_stiffnesses", "linearised", "static_contact_force",
           "static_pressure"]

#: Normal laws a run may record (examples/common/fcc_packing.lmp, -var law).
LAWS = ("linear", "hertz")


def law_of(meta: Mapping[str, object]) -> str:
    """The run's normal law; runs recorded before the key existed are linear."""
    law = str(meta.get("law", "linear"))
    if law not in LAWS:
        raise ValueError(f"law must be one of {LAWS}, got {law!r}")
    return law


def _static_overlap(meta: Mapping[str, object]) -> float:
    """delta0 (m) of every contact of the FCC crystal: ``overlap`` (delta/d) times d = 2a."""
    if "overlap" not in meta:
        raise ValueError("the run's metadata have no static overlap 'overlap' (delta/d)")
    return float(meta["overlap"]) * 2.0 * float(meta["a"])


def hertz_tangent_stiffnesses(kn: float, kt: float, radius: float, overlap: float) -> Tuple[float, float]:
    """(normal, tangential) tangent stiffness (N/m) of a Hertz-Mindlin contact of equal spheres.

    kn, kt : Hertz and Mindlin coefficients (N/m^2); radius : a (m); overlap :
    delta0 (m). The normal one is d(kn sqrt(R delta) delta)/d delta at delta0,
    R = radius/2.
    """
    a0 = math.sqrt(0.5 * radius * overlap)
    return 1.5 * kn * a0, kt * a0


def linearised(meta: Mapping[str, object]) -> Dict[str, object]:
    """The run's metadata with ``k`` and ``kt`` (N/m) of the linear lattice theory.

    A linear run is returned unchanged (as a new dict). A Hertz run
    (``hertz_kn``, optional ``hertz_kt``, ``a``, ``overlap``) gets the
    tangent stiffnesses at its static overlap; recorded ``k``/``kt`` that
    differ from them are an error (they would be a second, different home).
    """
    out = dict(meta)
    if law_of(meta) != "hertz":
        return out
    kn, kt = hertz_tangent_stiffnesses(float(meta["hertz_kn"]), float(meta.get("hertz_kt", 0.0)),
                                       float(meta["a"]), _static_overlap(meta))
    for key, value in (("k", kn), ("kt", kt)):
        if key in meta and not math.isclose(float(meta[key]), value, rel_tol=1e-12, abs_tol=0.0):
            raise ValueError(f"Hertz run: {key} = {meta[key]!r} differs from the tangent stiffness {value!r} N/m")
        out[key] = value
    return out


def static_contact_force(meta: Mapping[str, object]) -> float:
    """f0 (N), the elastic force of every contact of the crystal at its static overlap.

    Linear: k delta0; Hertz: kn sqrt(R delta0) delta0, R = a/2.
    """
    delta0 = _static_overlap(meta)
    if law_of(meta) == "hertz":
        return float(meta["hertz_kn"]) * math.sqrt(0.5 * float(meta["a"]) * delta0) * delta0
    return float(meta["k"]) * delta0


def static_pressure(meta: Mapping[str, object]) -> float:
    """p (Pa) of the FCC crystal at rest, from its contact force and geometry.

    sigma = (1/V_p) sum_c (1/2) f0 d_c n n over the 12 contacts of a particle,
    with sum_c n n = 4 I and V_p = d_c^3/sqrt(2): sigma = 2 sqrt(2) f0/d_c^2 I,
    isotropic, so p = tr(sigma)/3 = 2 sqrt(2) f0/d_c^2, d_c = 2a (1 - delta0/d).
    """
    dc = 2.0 * float(meta["a"]) * (1.0 - float(meta["overlap"]))
    return 2.0 * math.sqrt(2.0) * static_contact_force(meta) / dc ** 2
