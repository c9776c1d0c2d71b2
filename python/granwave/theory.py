"""Predictions for a run's parameters: eq. 10 continuum speeds and the exact lattice branches.

Functions take the run's record (:class:`granwave.params.RunParams`, or the
metadata mapping it is built from; a Hertz run's coefficients are linearised
at its static overlap, :mod:`granwave.law`) and return SI numbers for the
physics the run had: no tangential spring without friction (mus = 0), no
rotations when they were not integrated:
:func:`theory` (eq. 10 through :mod:`granwave.stiffness`, Bloch branches through
:mod:`granwave.lattice`), :func:`acoustic_branch` omega(k) of the excited
branch and :func:`group_velocity` on it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Mapping, Optional, Tuple, Union

import numpy as np

from . import dispersion as disp
from . import lattice, stiffness
from .params import RunParams

__all__ = [
    "Theory",
    "SINE_BRANCH_RTOL",
    "theory",
    "theory_of",
    "acoustic_branch",
    "acoustic_branch_of",
    "group_velocity",
    "group_velocity_of",
    "lattice_at",
    "sine_theory_reason",
    "PulseTheory",
    "pulse_at",
    "at_measured",
]


@dataclass(frozen=True)
class Theory:
    """Predictions for the run's parameters (all SI)."""

    mode: str
    rho: float
    v_continuum: float          # eq. 10 (literal, kt term with t t -> 1 - n n)
    v_continuum_sym: float      # minor-symmetrised C (= lattice limit with rotations)
    omega0: float               # frequency of the acoustic branch at k = pi/l0 (1/s)
    v_omega: float              # omega0 l0 / 2
    v_long: float               # long-wavelength slope of the lattice branch (m/s)
    k_axis: np.ndarray
    lattice_branches: np.ndarray   # (n_k, n_branch) branches for the map
    branch_labels: Tuple[str, ...]
    v_group_max: float = float("nan")  # largest |d omega/dk| of the branches on k_axis (m/s)
    sine_deviation: float = 0.0  # max |omega(k)/(omega0 sin(k l0/2)) - 1| of the acoustic branch on k_axis

    @property
    def is_sine(self) -> bool:
        """True when the acoustic branch is omega0 sin(k l0/2) (a nearest-layer chain),
        so that the sine fit's omega0 estimates the zone-edge frequency omega0."""
        return self.sine_deviation <= SINE_BRANCH_RTOL


#: The acoustic branch counts as a sine when it is omega0 sin(k l0/2) to this relative
#: accuracy: exact for a nearest-layer chain up to the eigensolver's round-off (~1e-15),
#: while next-nearest-layer springs or rotations make it differ by percents.
SINE_BRANCH_RTOL = 1e-6


Params = Union[RunParams, Mapping[str, object]]


def _record(params: Params) -> RunParams:
    return params if isinstance(params, RunParams) else RunParams.from_meta(params)


def _geometry(p: RunParams):
    """(kn, kt, m, a, l0, d, direction e, polarisation index, rotations) of a run.

    kn, kt: the linear stiffnesses the contacts had (kt = 0 without friction,
    :attr:`RunParams.kt_acting`), for a Hertz run the tangent ones at the static
    overlap; d from l0 (:attr:`RunParams.d`); a stays the lever arm of eq. 4."""
    axes = {"x": 0, "y": 1, "z": 2}
    e = np.zeros(3)
    e[axes[p.direction]] = 1.0
    return p.k, p.kt_acting, p.m, p.a, p.l0, p.d, e, axes[p.polarisation], p.rotations


def _excited(p: RunParams, k: np.ndarray) -> np.ndarray:
    """:func:`lattice.excited_branches` of the run at wavenumbers k (1/m), shape (n_k, n)."""
    kn, kt, m, a, l0, d, e, pol, rot = _geometry(p)
    return lattice.excited_branches(p.direction, p.polarisation, k, kn, kt, m, a, d=d, rotations=rot)


def acoustic_branch(meta: Params, k: np.ndarray) -> np.ndarray:
    """omega(k) (1/s) of the lattice branch the run's source excites, at wavenumbers k (1/m).

    Along z the S wave is the lower branch of the {u_x, theta_y} block
    (:func:`lattice.frictional_s_branches`); otherwise the branch whose
    eigenvector has the largest component along the polarisation
    (:func:`lattice.excited_branches`).
    """
    return acoustic_branch_of(_record(meta), k)


def acoustic_branch_of(p: RunParams, k: np.ndarray) -> np.ndarray:
    """:func:`acoustic_branch` of the run's record."""
    return _excited(p, k)[:, 0]


def group_velocity(meta: Params, omega: float) -> Tuple[float, float]:
    """:func:`group_velocity_of` the run's record (or of the metadata it is built from)."""
    return group_velocity_of(_record(meta), omega)


def group_velocity_of(p: RunParams, omega: float) -> Tuple[float, float]:
    """(k, d omega/dk) of the run's acoustic branch at frequency omega (1/s), in (1/m, m/s).

    k is the first wavenumber in (0, pi/l0] with omega(k) = omega (found
    on 128 intervals, refined by bisection to 1e-12 of the zone); the
    group velocity is a central difference over 1e-6 pi/l0 (truncation
    error ~1e-12 relative). Raises ValueError if the branch never reaches omega.
    """
    kn, kt, m, a, l0, d, e, pol, rot = _geometry(p)
    args, kw = (p.direction, p.polarisation), dict(kn=kn, kt=kt, m=m, a=a, d=d, rotations=rot)
    kmax = np.pi / l0
    grid = np.linspace(0.0, kmax, 129)
    w = lattice.excited_branches(*args, grid, **kw)[:, 0]
    above = np.nonzero(w >= omega)[0]
    if not omega > 0 or above.size == 0:
        raise ValueError(f"omega = {omega:.6g} 1/s is not on the acoustic branch (0, {w.max():.6g}] 1/s")
    hi = grid[above[0]]
    lo = grid[above[0] - 1] if above[0] > 0 else 0.0
    while hi - lo > 1e-12 * kmax:
        mid = 0.5 * (lo + hi)
        if lattice.excited_branches(*args, np.array([mid]), **kw)[0, 0] >= omega:
            hi = mid
        else:
            lo = mid
    kk = 0.5 * (lo + hi)
    h = 1e-6 * kmax
    pts = np.clip(np.array([kk - h, kk + h]), 0.0, kmax)
    wp = lattice.excited_branches(*args, pts, **kw)[:, 0]
    return float(kk), float((wp[1] - wp[0]) / (pts[1] - pts[0]))


def lattice_at(p: RunParams, omega: Optional[float], k: Optional[np.ndarray]):
    """The lattice at what a run's analysis measured, in one pass: ((k, d omega/dk) at the pulse's
    dominant frequency omega (:func:`group_velocity_of`), or None; why not (the ValueError's text),
    or None; omega(k) of the acoustic branch at the sine fit's wavenumbers k, or None). None asks
    for nothing."""
    kn, kt, m, a, l0, d, e, pol, rot = _geometry(p)
    at = why = None
    if omega is not None:
        try:
            at = group_velocity_of(p, omega)
        except ValueError as exc:
            why = str(exc)
    branch = None if k is None else lattice.excited_branches(p.direction, p.polarisation, k, kn, kt, m, a, d=d,
                                                              rotations=rot)[:, 0]
    return at, why, branch


def theory(meta: Params, n_k: int = 121) -> Theory:
    """:func:`theory_of` the run's record (or of the metadata it is built from)."""
    return theory_of(_record(meta), n_k)


def theory_of(p: RunParams, n_k: int = 121) -> Theory:
    """Continuum (eq. 10) and lattice predictions for the run's parameters.

    The lattice branches are computed along the run's direction for
    0 <= k <= pi/l0 (l0: the layer spacing of the run). Along z the layers
    form a nearest-neighbour chain and omega(k) = omega0 sin(k l0/2) exactly
    for kt = 0; along x or y (layers d/2 apart, also coupled to the
    next-nearest layer) the sine form is only approximate. The contact
    distance d is taken from l0 (d = sqrt(2) l0 along z, 2 l0 along x, y),
    so a pre-compressed packing (overlap delta) gets its own geometry.
    Without friction the tangential springs are left out; with rotations
    held the lattice has its 3 translational branches only, and an S wave
    along z is then the nearest-layer chain of stiffness kn + 3 kt per sphere.
    The branches on the k axis and the long-wave slope v_long (at k = 1e-4 pi/l0)
    come from one :func:`lattice.excited_branches` call (each k is solved on its own).
    """
    kn, kt, m, a, l0, d, e, pol, rot = _geometry(p)
    mode = p.mode
    fab = stiffness.fcc_fabric(d)
    rho = m / fab.volume
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume, kt=kt)
    G = stiffness.christoffel(C, rho, e)
    Gs = stiffness.christoffel(stiffness.symmetrize_minor(C), rho, e)
    k_axis = np.linspace(0, np.pi / l0, n_k)
    k_small = 1e-4 * np.pi / l0
    excited = lattice.excited_branches(p.direction, p.polarisation, np.append(k_axis, k_small), kn, kt, m, a,
                                       d=d, rotations=rot)
    if mode == "S" and e[2] == 1.0:
        labels = ("lattice S", "lattice rotational") if kt > 0 and rot else ("lattice S",)  # same for pol x and y
    else:
        labels = (f"lattice {mode}",)
    br = excited[:-1, :len(labels)]
    omega0 = float(br[-1, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        sine_dev = float(np.max(np.abs(br[1:, 0] / (omega0 * np.sin(k_axis[1:] * l0 / 2)) - 1.0))) if n_k > 1 else 0.0
    v_long = float(excited[-1, 0] / k_small)
    # fastest signal: the largest group velocity on the axis (chord slopes) or the long-wave speed
    slopes = np.abs(np.diff(br, axis=0)) / np.diff(k_axis)[:, None] if n_k > 1 else np.zeros((1, 1))
    v_gmax = max(v_long, float(np.max(slopes)))
    return Theory(mode=mode, rho=rho, v_continuum=float(np.sqrt(G[pol, pol])),
                  v_continuum_sym=float(np.sqrt(Gs[pol, pol])), omega0=omega0,
                  v_omega=omega0 * l0 / 2, v_long=v_long, k_axis=k_axis, lattice_branches=br,
                  branch_labels=labels, v_group_max=v_gmax, sine_deviation=sine_dev)



def sine_theory_reason(th: Theory) -> Optional[str]:
    """Why the sine-fit rows have no theory value (None when the branch is a sine).

    The sine fit omega0 sin(k l0/2) over the excited band measures the
    zone-edge frequency only if the branch is a sine. Along x or y the
    layers (d/2 apart) are also coupled to the next-nearest layer by the
    in-plane contacts: a P wave has omega^2 = (4/m) ((kn + 3 kt) sin^2(k l0/2)
    + kn sin^2(k l0)) (doc/theory.md), whose long-wave slope is 1.61 times
    that of the zone-edge sine for kt = kn/2, so the fit over a band below
    the zone edge returns an omega0 up to 61 % above omega(pi/l0), while
    the ridge lies on the branch. With
    rotations (S waves with kt > 0) the branch bends away from the sine
    too (section 3.5). The ridge-vs-lattice comparison is the test there.
    """
    if th.is_sine:
        return None
    return (f"the lattice {th.mode} branch is not omega0 sin(k l0/2) (up to {100 * th.sine_deviation:.3g} % "
            "from it): the fitted omega0 is a parameter of the sine, not the zone-edge frequency; "
            "see ridge vs lattice")


@dataclass(frozen=True)
class PulseTheory:
    """The lattice group velocity at the dominant frequency of a pulse.

    omega : dominant angular frequency (1/s), the peak of the power
        spectrum of the tracked stress at the first tracked layer;
    k : wavenumber of the acoustic branch at omega (1/m);
    v_group : d omega/dk there (m/s); layer : the layer whose signal was used.
    """

    omega: float
    k: float
    v_group: float
    layer: int


def pulse_at(dominant, at, th: Theory) -> PulseTheory:
    """:class:`PulseTheory` at the (omega, layer) of :func:`granwave.speed.dominant_frequency`, ``at`` the branch's
    (k, d omega/dk) there (None at omega = 0, where it is the long-wave speed)."""
    w, j = dominant
    if w == 0.0:
        return PulseTheory(omega=0.0, k=0.0, v_group=th.v_long, layer=j)
    return PulseTheory(omega=w, k=at[0], v_group=at[1], layer=j)


def at_measured(p: RunParams, th: Theory, dominant: Optional[Tuple[float, int]], fit, spec, packing: bool,
                m_pulse: List[Tuple[str, str]], m_ridge: List[Tuple[str, str]]):
    """(pulse theory, ridge vs lattice) of :func:`granwave.analysis.analyse_run`: the lattice branch at
    what was measured, the pulse's dominant (omega, layer) and the sine fit's wavenumbers (one
    :func:`lattice_at`); None for what is not measured, its reason appended to ``m_pulse`` or ``m_ridge``."""
    pulse = ridge_check = None
    omega = dominant[0] if dominant is not None and dominant[0] != 0.0 else None
    at, why, branch = lattice_at(p, omega, fit.k if fit is not None and not packing else None)
    if branch is not None:
        # the sine fit's ridge points against the exact branch at the same k: no fit, so
        # valid also where the branch is not a sine (along x or y, or with rotations)
        try:
            ridge_check = disp.compare_ridge(fit.k, fit.omega, branch, spec.d_omega, th.v_long)
        except ValueError as exc:
            m_ridge.append(("ridge vs lattice branch", str(exc)))
    if why is not None:
        m_pulse.append(("group velocity at the dominant frequency", why))
    elif dominant is not None:
        pulse = pulse_at(dominant, at, th)
    return pulse, ridge_check
