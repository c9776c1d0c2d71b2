"""Section 3.6: slightly polydisperse, ordered packings (figures 8 and 9).

Studies of the sweep (examples/section3.toml):

* ``polydisperse``: radii uniform in [a - Da, a + Da], Da/delta = 0.5, 1, 2
  (delta = the overlap of the ordered packing, delta/d = 1e-3), three seeds
  each, 4 x 4 cross-section, 200 layers, relaxed to E_kin/E_pot < 1e-7 and on
  to 1e-12, then the P wave of figure 2 (step, Delta/d = 1e-4);
* ``relaxation``: the Da = 2 delta packing of seed 4711 relaxed four ways
  (undamped, contact damping, background drag, both);
* ``cross_section``: its 4 x 4 run is the monodisperse reference (the same
  200-layer column without polydispersity).

Measured: the coordination number (relax.txt, contacts.dat and the contacts
of relaxed.dump), the signals of figure 8, the P speeds of figure 9 left
(linear fit V1 and front speed) against eq. 10 with the relaxed packing's own
fabric, against the static (non-affine) modulus of the same contact network
and against the ordered lattice, the (k, omega) map of figure 9 right, the
oscillation of the contact number during the wave, the rest of the receiver
side before the front, and the cost of the relaxation with the damped modes
that set it.

The analysis is in the ``analyse_*`` functions over arrays; :func:`analyse`
only reads the run directories and calls them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import dispersion as disp
from .. import figures as gfig
from . import _common
from .. import io as gio
from .. import logs, paper, speed, stiffness
from .. import analysis as ana, run as grun
from ..params import RunParams

__all__ = [
    "STUDIES",
    "Contacts",
    "find_contacts",
    "layer_index",
    "analyse_coordination",
    "region_fabric",
    "analyse_eq10",
    "static_modulus",
    "analyse_static",
    "analyse_oscillation",
    "analyse_contacts_at_risk",
    "analyse_rest",
    "analyse_first_peaks",
    "analyse_ridge_width",
    "analyse_backscatter",
    "RelaxationStage",
    "analyse_relaxation_log",
    "decay_rate",
    "local_decay_rates",
    "mode_decay_rate",
    "network_modes",
    "reset_acceleration",
    "analyse_pulse_ends",
    "analyse",
    "plot",
    "markdown",
]

STUDIES = ("polydisperse", "relaxation", "cross_section")

# --- numbers of this analysis (not the paper's) --------------------------------
#: The receiver side is checked at rest before t = REST_FRONT_FRACTION z/V_max:
#: the front's Airy head, centred at z = V t with width X = (V l0^2 t/8)^(1/3),
#: is there 0.2 z/(0.8 X) ~ 12 head widths away (z/l0 = 150), Ai ~ 1e-12.
REST_FRONT_FRACTION = 0.8
#: Positions of the receiver-side check (z/l0): figure 8's farthest layer; the
#: last free layer is added per run (n_layers - 2).
REST_POSITIONS = (150,)
#: The late relaxation rate is fitted over the samples within this factor above
#: the last E_kin/E_pot of the relaxation.
LATE_DECADE = 10.0
#: Shift of the static-modulus source (m): the problem is linear, any value works.
_UNIT_SHIFT = 1.0
#: The acceleration a layer starts with after the deck's ``velocity all set 0 0 0``:
#: the slope of v = a t over the first samples, up to this time (s), long before any
#: wave reaches the layers checked (z/l0 >= 20: 28 mm, 0.1 ms at the fastest group velocity).
RESET_FIT_TIME = 1e-5
#: Layers from this z/l0 on enter the relaxation study's post-reset accelerations
#: (its records are RESET_FIT_TIME long: the wave is within the first 3 layers).
RESET_FIRST_LAYER = 20
#: Slowest modes of the relaxed contact network computed (shift-invert Lanczos).
N_NETWORK_MODES = 6
#: A network mode is the column's (extended) fundamental when its participation ratio is at
#: least this: a sin^2 profile over the layers has 2/3, a single loose particle ~1/N.
EXTENDED_PARTICIPATION = 0.5
# --- thresholds of the verdicts in doc/reproduction.md ---------------------------------------

#: A packing's value is "inside the spread between seeds" when it lies within one standard
#: deviation over our seeds of the mean: the scatter of a single packing, which the paper's one
#: packing (section 3.6 reports one value) shares.
SEED_SPREAD_SIGMAS = 1.0
#: Precision of the paper's "discrepancies up to 9 %" (section 3.6): half a unit of its digit, percent.
SPEED_DISCREPANCY_HALF_UNIT = _common.half_unit("9")
#: The paper's "a relaxation typically takes much longer than a typical wave propagation simulation"
#: (section 2.2 A) gives no number; "much longer" is read here as at least an order of magnitude.
MUCH_LONGER_FACTOR = 10.0
#: The receiver side counts as at rest on the scale of the wave when its drift (over the source
#: shift) and its velocity (over the wave's) stay below the paper's first-arrival level, 1 % of the
#: peak (section 3.4): below it no wave has arrived by the paper's own criterion.
REST_LEVEL = 0.01

#: Figure 8's time axis (s): the paper's 1.4 ms, or the record if shorter.
FIG8_T_MAX = 1.4e-3


# =============================================================================
# contacts of a relaxed packing
# =============================================================================


@dataclass(frozen=True)
class Contacts:
    """Pairs of a packing with |r_ij| < a_i + a_j + margin.

    i, j : ndarray (n,), int, atom indices (rows of the positions), i < j;
    branch : ndarray (n, 3), r_i - r_j (m), minimum image along the periodic axes;
    distance : ndarray (n,), |r_i - r_j| (m);
    overlap : ndarray (n,), a_i + a_j - |r_i - r_j| (m), > 0 for a contact,
        negative (a gap) for the near pairs of a margin > 0.
    """

    i: np.ndarray
    j: np.ndarray
    branch: np.ndarray
    distance: np.ndarray
    overlap: np.ndarray

    def touching(self) -> "Contacts":
        """The pairs with overlap > 0 (the contacts LAMMPS' contact/atom counts)."""
        s = self.overlap > 0
        return Contacts(self.i[s], self.j[s], self.branch[s], self.distance[s], self.overlap[s])

    @property
    def normals(self) -> np.ndarray:
        return self.branch / self.distance[:, None]


def find_contacts(positions: np.ndarray, radii: np.ndarray, box: np.ndarray,
                  periodic: Sequence[bool] = (True, True, False), margin: float = 0.0) -> Contacts:
    """All pairs closer than a_i + a_j + margin (m) of a packing in an orthogonal box.

    positions : (n, 3) (m); radii : (n,) (m); box : (3, 2) lo, hi (m);
    periodic : per axis (the wave column: x and y periodic, z fixed).
    Neighbours are found with scipy's cKDTree (periodic box along the
    periodic axes; along the others the box is made long enough that no pair
    wraps).
    """
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    r = np.asarray(radii, dtype=float)
    box = np.asarray(box, dtype=float)
    per = np.asarray(periodic, dtype=bool)
    length = box[:, 1] - box[:, 0]
    cut = 2.0 * float(r.max()) + margin
    y = x - box[:, 0]
    y[:, per] = np.mod(y[:, per], length[per])
    y[:, per] = np.where(y[:, per] >= length[per], y[:, per] - length[per], y[:, per])
    size = length.copy()
    shift = y[:, ~per].min(axis=0) - cut
    y[:, ~per] -= shift
    size[~per] = y[:, ~per].max(axis=0) + 2.0 * cut
    if np.any(length[per] <= 2.0 * cut):
        raise ValueError(f"periodic box {length[per]} m not longer than twice the cutoff {cut:.4g} m")
    pairs = cKDTree(y, boxsize=size).query_pairs(cut, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    swap = i > j
    i, j = np.where(swap, j, i), np.where(swap, i, j)
    b = x[i] - x[j]
    b[:, per] -= length[per] * np.rint(b[:, per] / length[per])
    dist = np.linalg.norm(b, axis=1)
    ov = r[i] + r[j] - dist
    keep = ov > -margin
    order = np.lexsort((j[keep], i[keep]))
    return Contacts(i[keep][order], j[keep][order], b[keep][order], dist[keep][order], ov[keep][order])


def layer_index(z: np.ndarray, z_lo: float, l0: float) -> np.ndarray:
    """Layer of each particle: floor((z - z_lo)/l0), z_lo the lower box bound (half a layer below layer 0)."""
    return np.floor((np.asarray(z, dtype=float) - z_lo) / l0).astype(np.int64)


def analyse_coordination(contacts: Contacts, n_atoms: int, members: np.ndarray) -> Dict[str, float]:
    """Coordination of a packing: mean contacts per particle of ``members``
    (a boolean mask, e.g. the mobile particles) and 2 N_c / N over all particles."""
    c = contacts.touching()
    per_atom = np.bincount(c.i, minlength=n_atoms) + np.bincount(c.j, minlength=n_atoms)
    mem = np.asarray(members, dtype=bool)
    return {"members": float(per_atom[mem].mean()), "all": 2.0 * c.i.size / n_atoms, "contacts": int(c.i.size),
            "min_members": int(per_atom[mem].min()), "without_contact": int(np.sum(per_atom[mem] == 0))}


# =============================================================================
# eq. 10 with the packing's own fabric, and the static modulus of the network
# =============================================================================


def region_fabric(contacts: Contacts, members: np.ndarray, volume: float) -> stiffness.Fabric:
    """Fabric of a region for eq. 10: the contacts of each particle of the region,
    each listed once per member particle (the particle sum of eq. 10: a contact
    between two members counts twice with l^2/2, one with an outside particle
    once), use ``pairs_listed="twice"``."""
    c = contacts.touching()
    mem = np.asarray(members, dtype=bool)
    sel = np.concatenate([np.nonzero(mem[c.i])[0], np.nonzero(mem[c.j])[0]])
    return stiffness.Fabric(normals=c.normals[sel], lengths=c.distance[sel], volume=float(volume))


def analyse_eq10(contacts: Contacts, layer: np.ndarray, n_layers: int, l0: float, area: float,
                 masses: np.ndarray, kn: float) -> Dict[str, float]:
    """Eq. 10 for the P wave along z from the packing's own contacts.

    Region: the mobile layers 1 .. n_layers - 2 (the held source and receiver
    layers excluded: they do not move with the wave; their contacts with the
    mobile layers count half, as eq. 10's particle sum gives); volume
    (n_layers - 2) l0 area; bulk density the mobile particles' mass over it.
    For the ordered column this is exactly the one-particle FCC fabric.
    Returns C_zzzz (Pa), rho (kg/m^3), V = sqrt(C_zzzz/rho) (m/s), the
    Christoffel eigen-speed of the quasi-P wave along z (m/s) and the
    number of contacts used.
    """
    mobile = (layer >= 1) & (layer <= n_layers - 2)
    volume = (n_layers - 2) * l0 * area
    fab = region_fabric(contacts, mobile, volume)
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume, pairs_listed="twice")
    rho = float(np.sum(np.asarray(masses)[mobile]) / volume)
    ws = stiffness.wave_speeds(C, rho, (0.0, 0.0, 1.0))
    return {"C_zzzz": float(C[2, 2, 2, 2]), "rho": rho, "v": float(np.sqrt(C[2, 2, 2, 2] / rho)),
            "v_quasi_p": float(ws.speeds[0]), "C_zxzx": float(C[2, 0, 2, 0]),
            "n_contacts": int(fab.lengths.size)}


def static_modulus(contacts: Contacts, n_atoms: int, source: np.ndarray, receiver: np.ndarray, kn: float,
                   span: float, area: float, axis: int = 2, prestress: bool = False) -> float:
    """Static modulus (Pa) of the contact network between a shifted source and a held receiver.

    The linear spring network of the contacts (frictionless: stiffness
    kn n n^T per contact; with ``prestress`` also the geometric term
    -(f/l)(1 - n n^T) of the static force f = kn overlap) is solved for the
    equilibrium of the free particles when the ``source`` particles are
    shifted along ``axis`` and the ``receiver`` ones held: the non-affine
    response of the packing, exact for small amplitudes while no contact
    opens or closes. Returns (force on the source per area) / (shift / span):
    M = C_zzzz for axis 2 and C_zxzx for axis 0 in the ordered lattice.
    Particles without stiffness in some direction (too few contacts) get a
    1e-12 kn regularisation, which leaves the force unchanged (the load is
    orthogonal to such modes).
    """
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl

    c = contacts.touching()
    n = c.normals
    blocks = kn * np.einsum("ca,cb->cab", n, n)
    if prestress:
        f = kn * c.overlap
        blocks -= (f / c.distance)[:, None, None] * (np.eye(3)[None] - np.einsum("ca,cb->cab", n, n))
    rows, cols, vals = [], [], []
    for p, q, s in ((c.i, c.i, 1.0), (c.j, c.j, 1.0), (c.i, c.j, -1.0), (c.j, c.i, -1.0)):
        for a in range(3):
            for b in range(3):
                rows.append(3 * p + a)
                cols.append(3 * q + b)
                vals.append(s * blocks[:, a, b])
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(3 * n_atoms, 3 * n_atoms))
    src = np.asarray(source, dtype=bool)
    free = ~(src | np.asarray(receiver, dtype=bool))
    dof = np.nonzero(np.repeat(free, 3))[0]
    u = np.zeros(3 * n_atoms)
    u[3 * np.nonzero(src)[0] + axis] = _UNIT_SHIFT
    Kff = (K[dof][:, dof] + sp.identity(dof.size) * 1e-12 * kn).tocsc()
    u[dof] = spl.spsolve(Kff, -(K[dof] @ u))
    force = float(np.sum((K @ u)[3 * np.nonzero(src)[0] + axis]))
    return force / area * span / _UNIT_SHIFT


def analyse_static(contacts: Contacts, layer: np.ndarray, n_layers: int, l0: float, area: float,
                   rho: float, kn: float) -> Dict[str, float]:
    """Static P (axis z) and S (axis x) moduli of the column and their speeds sqrt(M/rho) (m/s);
    span = (n_layers - 1) l0 between the source and receiver planes; also the P speed with the
    pre-load's geometric stiffness."""
    n_atoms = int(layer.size)
    src, rec = layer == 0, layer == n_layers - 1
    span = (n_layers - 1) * l0
    mp = static_modulus(contacts, n_atoms, src, rec, kn, span, area, axis=2)
    ms = static_modulus(contacts, n_atoms, src, rec, kn, span, area, axis=0)
    mpp = static_modulus(contacts, n_atoms, src, rec, kn, span, area, axis=2, prestress=True)
    return {"M_p": mp, "M_s": ms, "v_p": float(np.sqrt(mp / rho)), "v_s": float(np.sqrt(ms / rho)),
            "v_p_prestress": float(np.sqrt(mpp / rho)), "span": span}


# =============================================================================
# during the wave
# =============================================================================


def analyse_oscillation(counts: np.ndarray) -> Dict[str, float]:
    """(max - min)/mean of a record (contact number or coordination), and the
    largest loss and gain against its first sample."""
    x = np.asarray(counts, dtype=float)
    return {"relative_range": float(np.ptp(x) / np.mean(x)), "first": float(x[0]),
            "lost": float(x[0] - x.min()), "gained": float(x.max() - x[0]), "mean": float(np.mean(x))}


def analyse_contacts_at_risk(contacts: Contacts, layer: np.ndarray, uz: np.ndarray) -> Dict[str, int]:
    """Contacts between neighbouring layers that the wave's layer-mean motion can open or close.

    uz : (n_t, n_layers) mean z displacement of the layers (m). The gap
    between layers g and g + 1 stretches by s_g(t) = uz[:, g+1] - uz[:, g];
    along a contact normal that is |n_z| s_g. A contact opens if its
    overlap < |n_z| max_t s_g, a near pair (overlap < 0) closes if its gap
    < |n_z| max_t(-s_g). Particles move around their layer mean too, so this
    is an estimate of the order, not a bound.
    """
    u = np.asarray(uz, dtype=float)
    s = np.diff(u, axis=1)
    li, lj = layer[contacts.i], layer[contacts.j]
    inter = np.abs(li - lj) == 1
    g = np.minimum(li, lj)[inter]
    nz = np.abs(contacts.normals[inter, 2])
    ov = contacts.overlap[inter]
    opening = (ov > 0) & (ov < nz * np.max(s, axis=0)[g])
    closing = (ov <= 0) & (-ov < nz * np.max(-s, axis=0)[g])
    return {"opening": int(np.sum(opening)), "closing": int(np.sum(closing)),
            "largest_stretch": float(np.max(s)), "largest_compression": float(np.max(-s))}


def analyse_rest(t: np.ndarray, u: np.ndarray, v: np.ndarray, t_cut: float) -> Dict[str, float]:
    """Motion of one layer before t_cut (s): drift u(t_last) - u(0) and the largest |u - u(0)| (m),
    the largest |v| (m/s), over the samples t <= t_cut."""
    sel = np.asarray(t) <= t_cut
    if np.count_nonzero(sel) < 2:
        raise ValueError(f"fewer than two samples before t = {t_cut:.4g} s")
    uu = np.asarray(u, dtype=float)[sel]
    return {"t_cut": float(t_cut), "drift": float(uu[-1] - uu[0]), "max_displacement": float(np.max(np.abs(uu - uu[0]))),
            "max_velocity": float(np.max(np.abs(np.asarray(v, dtype=float)[sel])))}


def analyse_first_peaks(stress: np.ndarray, dt: float, t_end: np.ndarray) -> List[Optional[Tuple[float, float]]]:
    """(time (s), height sigma/sigma0 - 1) of the first peak of each column of
    stress[t, j] (Pa) before its t_end (s), or None when it is not inside."""
    out: List[Optional[Tuple[float, float]]] = []
    for j in range(stress.shape[1]):
        x = stress[:, j] / stress[0, j] - 1.0
        try:
            p = speed.first_peaks(x[:, None], dt, t_end=float(t_end[j]))
            out.append((float(p.time[0]), float(p.amplitude[0])))
        except ValueError:
            out.append(None)
    return out


def analyse_ridge_width(spec: disp.Spectrum, k_range: Tuple[float, float], phi: float = 4.0) -> float:
    """Mean over the k columns in k_range (1/m, k > 0) of the spread of the
    amplitude^phi around the ridge, sqrt(sum F^phi (omega - omega_max)^2 / sum F^phi)
    over omega > 0 (1/s): the width of the dispersion relation."""
    pos = spec.omega > 0
    w = spec.omega[pos]
    cols = (spec.k > k_range[0]) & (spec.k <= k_range[1])
    F = spec.amplitude[pos][:, cols] ** phi
    mean = (F * w[:, None]).sum(axis=0) / F.sum(axis=0)
    width = np.sqrt((F * (w[:, None] - mean) ** 2).sum(axis=0) / F.sum(axis=0))
    return float(np.mean(width))


def analyse_backscatter(spec: disp.Spectrum) -> float:
    """Fraction of the spectral energy |F|^2 at omega > 0 that lies at k < 0 (waves
    travelling towards the source), k = 0 left out."""
    pos = spec.omega > 0
    F2 = spec.amplitude[pos] ** 2
    back = float(F2[:, spec.k < 0].sum())
    return back / (back + float(F2[:, spec.k > 0].sum()))


# =============================================================================
# relaxation
# =============================================================================


@dataclass(frozen=True)
class RelaxationStage:
    """One ``run`` of a LAMMPS log: its thermo table, steps and loop time (s)."""

    table: Mapping[str, np.ndarray]
    steps: int
    loop_time: float

    @property
    def first_step(self) -> int:
        return int(self.table["Step"][0])


def read_log_stages(path: str) -> Tuple[List[RelaxationStage], Optional[float]]:
    """The runs of a LAMMPS log closed by their 'Loop time' line (:func:`granwave.logs.read_log`:
    ``fix halt``'s "Fix halt condition ... met" inside a table ends every halted relaxation
    stage) and the MD time step (s)."""
    log = logs.read_log(path)
    stages = [RelaxationStage(r.table, r.steps, r.loop_time) for r in log.runs if r.loop_time is not None]
    if not stages:
        raise ValueError(f"{path}: no thermo table closed by 'Loop time'")
    return stages, log.timestep


def analyse_relaxation_log(stages: Sequence[RelaxationStage], ratio_key: str = "v_ekin_epot",
                           paper_ratio: float = paper.MAX_EKIN_OVER_EPOT) -> Dict[str, object]:
    """Cost of a relaxation from the runs of its log.

    The relaxation runs are the tables with ``ratio_key`` (E_kin/E_pot);
    the first one with steps is stage 1 (halted at E_kin/E_pot <
    ``paper_ratio`` or capped), the later ones with steps stage 2 (on to
    the deck's relax_ratio). The E_kin/E_pot at a stage's end is the first
    row of the next table (a halted run does not print its last step).
    The wave run is the table with a ``Time`` column. Returns steps and
    loop times (s) of each, the ratio series (step, ratio) and whether
    stage 1 reached ``paper_ratio``.
    """
    relax = [s for s in stages if ratio_key in s.table]
    wave = next((s for s in stages if "Time" in s.table), None)
    moving = [s for s in relax if s.steps > 0]
    if not moving:
        raise ValueError("no relaxation run with steps in the log")

    def end_row(stage: RelaxationStage, key: str) -> float:
        end = stage.first_step + stage.steps
        for s in relax:
            if s.first_step == end and s is not stage:
                return float(s.table[key][0])
        return float(stage.table[key][-1])

    def end_ratio(stage: RelaxationStage) -> float:
        return end_row(stage, ratio_key)

    s1, rest = moving[0], moving[1:]
    steps_series = np.concatenate([s.table["Step"] for s in relax])
    ratio_series = np.concatenate([s.table[ratio_key] for s in relax])
    order = np.argsort(steps_series, kind="stable")
    r1 = end_ratio(s1)
    out: Dict[str, object] = {
        "stage1_steps": int(s1.steps), "stage1_time": float(s1.loop_time), "stage1_ratio": r1,
        "reached_paper": bool(r1 < paper_ratio),
        "total_steps": int(sum(s.steps for s in moving)), "total_time": float(sum(s.loop_time for s in moving)),
        "final_ratio": end_ratio(moving[-1]), "stage2_steps": int(sum(s.steps for s in rest)),
        "stage2_time": float(sum(s.loop_time for s in rest)),
        "series_step": steps_series[order].tolist(), "series_ratio": ratio_series[order].tolist(),
        "stage1_ekin": end_row(s1, "KinEng") if "KinEng" in s1.table else None,
        "final_ekin": end_row(moving[-1], "KinEng") if "KinEng" in s1.table else None,
        "initial_epot": float(s1.table["PotEng"][0]) if "PotEng" in s1.table else None,
        "final_epot": end_row(moving[-1], "PotEng") if "PotEng" in s1.table else None,
        "mean_ekin": float(np.mean(np.concatenate([s.table["KinEng"][1:] for s in moving])))
        if "KinEng" in s1.table else None,
        "wave_steps": int(wave.steps) if wave is not None else None,
        "wave_time": float(wave.loop_time) if wave is not None else None,
    }
    return out


def decay_rate(t: np.ndarray, ratio: np.ndarray, decade: float = LATE_DECADE) -> Optional[float]:
    """Late decay rate (1/s) of E_kin/E_pot: least-squares slope of -ln(ratio)
    against t (s) over the samples within ``decade`` of the last one (at
    least 3 samples, else None)."""
    t = np.asarray(t, dtype=float)
    r = np.asarray(ratio, dtype=float)
    ok = r > 0
    t, r = t[ok], r[ok]
    if r.size < 3:
        return None
    sel = r <= decade * r[-1]
    first = int(np.nonzero(~sel)[0][-1]) + 1 if np.any(~sel) else 0
    tt, rr = t[first:], r[first:]
    if tt.size < 3:
        return None
    slope = np.polyfit(tt, np.log(rr), 1)[0]
    return float(-slope)


def mode_decay_rate(omega: float, drag: float, mass: float, gamma_contact: float = 0.0,
                    kn: float = 1.0) -> float:
    """Decay rate (1/s) of the kinetic energy of a column mode of frequency omega (1/s).

    A layer chain with per-particle drag gamma_d (``drag``, kg/s, fix
    viscous) and contact dashpots gamma_c (kg/s, in parallel with kn, N/m):
    m u'' = -K lambda u - (G lambda + gamma_d) u' for a mode of -Laplacian
    eigenvalue lambda, with G/K = gamma_c/kn for both polarisations (P: 4
    contacts with n_z^2 = 1/2; S: n_x^2 = 1/4) and omega^2 = K lambda/m, so
    the damping rate is beta = gamma_d/(2 m) + gamma_c omega^2/(2 kn).
    Underdamped (beta < omega) the energy decays at 2 beta; overdamped at
    2 (beta - sqrt(beta^2 - omega^2)), the slow root.
    """
    beta = drag / (2.0 * mass) + gamma_contact * omega * omega / (2.0 * kn)
    if beta <= omega:
        return 2.0 * beta
    return 2.0 * (beta - np.sqrt(beta * beta - omega * omega))


def local_decay_rates(step: np.ndarray, ratio: np.ndarray, dt: float, from_step: float = 0.0) -> np.ndarray:
    """-d ln(E_kin/E_pot)/dt (1/s) between consecutive distinct thermo rows at or after
    ``from_step`` (step and ratio as :func:`analyse_relaxation_log`'s series; dt the MD step, s)."""
    st = np.asarray(step, dtype=float)
    r = np.asarray(ratio, dtype=float)
    sel = (st >= from_step) & (r > 0)
    st, idx = np.unique(st[sel], return_index=True)
    r = r[sel][idx]
    if st.size < 2:
        return np.array([])
    return -np.diff(np.log(r)) / (np.diff(st) * dt)


def network_modes(contacts: Contacts, n_atoms: int, held: np.ndarray, masses: np.ndarray, kn: float,
                  n_modes: int = N_NETWORK_MODES) -> Dict[str, List[float]]:
    """The slowest vibration modes of a contact network with the ``held`` particles fixed.

    The frictionless linear spring network (kn n n^T per contact, as :func:`static_modulus`)
    with the particle masses: the lowest ``n_modes`` eigenvalues omega^2 of M^-1/2 K M^-1/2 over
    the free degrees of freedom (scipy's eigsh, shift-invert about omega^2 = 1 1/s^2, below
    every elastic mode of the column; a mode without stiffness, a particle without contacts,
    would come out at ~0 and is reported as it is). Returns omega (1/s, ascending), the axis
    that carries most of each mode's kinetic energy ('x', 'y', 'z') and its participation
    ratio (1 for a mode over every free particle alike, small for a localised one).
    """
    import scipy.sparse as sp
    import scipy.sparse.linalg as spl

    c = contacts.touching()
    n = c.normals
    blocks = kn * np.einsum("ca,cb->cab", n, n)
    rows, cols, vals = [], [], []
    for p, q, sg in ((c.i, c.i, 1.0), (c.j, c.j, 1.0), (c.i, c.j, -1.0), (c.j, c.i, -1.0)):
        for a in range(3):
            for b in range(3):
                rows.append(3 * p + a)
                cols.append(3 * q + b)
                vals.append(sg * blocks[:, a, b])
    K = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(3 * n_atoms, 3 * n_atoms))
    free = ~np.asarray(held, dtype=bool)
    dof = np.nonzero(np.repeat(free, 3))[0]
    w = 1.0 / np.sqrt(np.repeat(np.asarray(masses, dtype=float), 3)[dof])
    A = (sp.diags(w) @ K[dof][:, dof] @ sp.diags(w)).tocsc()
    w2, vec = spl.eigsh(A, k=n_modes, sigma=1.0, which="LM")
    order = np.argsort(w2)
    omega, axes, part = [], [], []
    for k in order:
        v = (vec[:, k].reshape(-1, 3)) ** 2
        omega.append(float(np.sqrt(max(w2[k], 0.0))))
        axes.append("xyz"[int(np.argmax(v.sum(axis=0)))])
        e = v.sum(axis=1)
        part.append(float(e.sum() ** 2 / np.sum(e**2) / e.size))
    return {"omega": omega, "axis": axes, "participation": part}


def reset_acceleration(t: np.ndarray, v: np.ndarray, t_fit: float = RESET_FIT_TIME) -> Dict[str, float]:
    """The acceleration (m/s^2) a layer starts with from rest (v(0) = 0, the deck's velocity
    reset): least-squares slope of v = a t (through the origin) over the samples t <= t_fit,
    and how far v is from that line there (largest |v - a t| over the largest |v|)."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    sel = t <= t_fit * (1 + 1e-12)
    tt, vv = t[sel], v[sel]
    if tt.size < 3 or not np.any(tt > 0):
        raise ValueError(f"fewer than three samples before t = {t_fit:.3g} s")
    a = float(np.sum(vv * tt) / np.sum(tt * tt))
    top = float(np.max(np.abs(vv)))
    return {"accel": a, "nonlinear": float(np.max(np.abs(vv - a * tt)) / top) if top > 0 else 0.0,
            "t_fit": float(tt[-1])}


def analyse_pulse_ends(stress: np.ndarray, dt: float, t_end: np.ndarray, level: float = 0.01) -> List[Optional[float]]:
    """End (s) of the first pulse of each column of stress[t, j] (Pa): the down-crossing of
    ``level`` of its first peak after the peak (speed.pulse_duration on sigma/sigma0 - 1),
    before its t_end (s); None where the record ends first (the pulse is cut) or has no peak."""
    out: List[Optional[float]] = []
    for j in range(stress.shape[1]):
        x = stress[:, j] / stress[0, j] - 1.0
        try:
            out.append(float(speed.pulse_duration(x[:, None], dt, level=level, t_end=float(t_end[j])).end[0]))
        except ValueError:
            out.append(None)
    return out


# =============================================================================
# reading the tree
# =============================================================================


def _dump(run_dir: str):
    snap = next(gio.iter_dump_custom(os.path.join(run_dir, "relaxed.dump")))
    x = np.column_stack([snap.column("x"), snap.column("y"), snap.column("z")])
    return x, snap.column("radius").copy(), snap.box.copy(), snap.periodic


def _stats(values: Sequence[Optional[float]]) -> Dict[str, Optional[float]]:
    v = np.array([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return {"mean": None, "std": None, "min": None, "max": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


_pct = _common.percent


def _analyse_wave_run(run_dir: str, run=None) -> Dict[str, object]:
    """Speeds, first peaks and receiver-side rest of one wave run (polydisperse or monodisperse)."""
    run = grun.load_run(run_dir) if run is None else run
    res = ana.analyse_run(run)
    th = res.theory
    dt = run.params.dt
    l0 = run.params.l0
    n_layers = run.params.n_layers
    out: Dict[str, object] = {"run": os.path.basename(os.path.normpath(run_dir)), "v_lattice": th.v_long, "v_group_max": th.v_group_max,
                              "rho_lattice": th.rho, "missing": [list(m) for m in res.missing]}
    out["v1"] = res.linear.velocity if res.linear is not None else None
    out["tracked"] = [int(res.layers[0]), int(res.layers[-1])] if res.track is not None else None
    fr = res.front
    out["front"] = fr[0].velocity if fr is not None and fr[0] is not None else None
    out["front_reason"] = fr[1] if fr is not None else "not a step source"
    layers = grun.signal_layers(run)
    szz = run.fields["szz"][:, layers]
    peaks = analyse_first_peaks(szz, dt, res.t_end[layers])
    ends = analyse_pulse_ends(szz, dt, res.t_end[layers])
    t_record = float(run.t[-1])
    out["t_record"] = t_record
    out["peaks"] = [{"z_over_l0": float((run.z[j] - run.z[0]) / l0), "time": None if p is None else p[0],
                     "height": None if p is None else p[1], "pulse_end": e, "t_end": float(res.t_end[j]),
                     "t_end_is_record": bool(res.t_end[j] >= t_record - 0.5 * dt)}
                    for j, p, e in zip(layers, peaks, ends)]
    rest = []
    z_src = run.params.source_z(run.z[0])
    wave_v = float(np.max(np.abs(run.fields["vz"][:, layers[-1]])))
    for j in [int(np.argmin(np.abs(run.z - z_src - zl * l0))) for zl in REST_POSITIONS] + [n_layers - 2]:
        t_cut = REST_FRONT_FRACTION * (run.z[j] - z_src) / th.v_group_max
        r = analyse_rest(run.t, run.fields["uz"][:, j], run.fields["vz"][:, j], t_cut)
        # the deck zeroes every velocity before the wave: what moves the layer is the residual
        # force of the relaxed packing, i.e. the acceleration it starts with
        acc = reset_acceleration(run.t, run.fields["vz"][:, j])
        r.update({"accel": acc["accel"], "accel_nonlinear": acc["nonlinear"],
                  "accel_bound": 0.5 * abs(acc["accel"]) * t_cut**2})
        r.update({"z_over_l0": float((run.z[j] - z_src) / l0),
                  "wave_velocity_at": float((run.z[layers[-1]] - z_src) / l0), "wave_velocity": wave_v,
                  "wave_velocity_here": float(np.max(np.abs(run.fields["vz"][:, j])))})
        rest.append(r)
    out["rest"] = rest
    out["source_shift"] = run.params.amplitude
    out["l0"], out["dt"], out["n_layers"] = l0, dt, n_layers
    if res.spectrum is not None and res.fit is not None:
        k_range = (float(res.fit.k.min()) * (1 - 1e-9), float(res.fit.k.max()))
        out["dispersion"] = {"width": analyse_ridge_width(res.spectrum, k_range), "d_omega": res.spectrum.d_omega,
                             "backscatter": analyse_backscatter(res.spectrum),
                             "k_range": list(k_range), "t_window": res.t_window,
                             "ridge_rms_percent": res.ridge_check.rms_percent if res.ridge_check else None,
                             "ridge_max_percent": res.ridge_check.max_percent if res.ridge_check else None,
                             "v_long_ridge": res.ridge_check.v_long_ridge if res.ridge_check else None,
                             "omega0_lattice": th.omega0}
    else:
        out["dispersion"] = None
    return out


def _analyse_packing(run_dir: str, params: RunParams, uz: np.ndarray) -> Dict[str, object]:
    """Contacts, coordination, eq. 10, static moduli and contacts at risk of a relaxed packing."""
    x, radii, box, periodic = _dump(run_dir)
    l0 = params.l0
    n_layers = int(params.n_layers)
    kn = params.k
    layer = layer_index(x[:, 2], box[2, 0], l0)
    if layer.min() != 0 or layer.max() != n_layers - 1:
        raise ValueError(f"{run_dir}/relaxed.dump: layers {layer.min()}..{layer.max()}, expected 0..{n_layers - 1}")
    area = float((box[0, 1] - box[0, 0]) * (box[1, 1] - box[1, 0]))
    m0 = params.m
    masses = m0 * (radii / params.a) ** 3
    delta = float(paper.OVERLAP_OVER_DIAMETER) * 2.0 * params.a
    # near pairs up to a gap of delta/2, far beyond the wave's compression of a gap (~1e-7 m)
    near = find_contacts(x, radii, box, periodic=periodic, margin=0.5 * delta)
    contacts = near.touching()
    mobile = (layer >= 1) & (layer <= n_layers - 2)
    coord = analyse_coordination(contacts, radii.size, mobile)
    eq10 = analyse_eq10(contacts, layer, n_layers, l0, area, masses, kn)
    static = analyse_static(contacts, layer, n_layers, l0, area, eq10["rho"], kn)
    small = {f"{f:g}": int(np.sum(contacts.overlap < f * delta)) for f in (0.001, 0.005, 0.05)}
    risk = analyse_contacts_at_risk(near, layer, uz)
    return {"coordination": coord, "eq10": eq10, "static": static, "small_overlaps": small, "at_risk": risk,
            "radius_spread": float((radii.max() - radii.min()) / 2.0), "mean_overlap": float(contacts.overlap.mean()),
            "mobile_mass": float(np.sum(masses[mobile]))}


def _poly_key(run: Mapping[str, object]) -> str:
    """Da/delta of the run's packing as its relaxation recorded it (relax.txt), '%g'."""
    return f"{float(_common.relax_record(run)['poly']):g}"


def _seed(run: Mapping[str, object]) -> str:
    """The seed of the run's radii as its relaxation recorded it (relax.txt)."""
    return _common.relax_record(run).get("seed", "")


def analyse(runs: Mapping[str, Sequence[Mapping[str, object]]]) -> Dict[str, object]:
    """Every measurement of section 3.6 from the runs of STUDIES (see the module docstring)."""
    result: Dict[str, object] = {"by_poly": {}, "monodisperse": None, "relaxation": None, "notes": []}
    per_poly: Dict[str, List[Dict[str, object]]] = {}
    for r in runs.get("polydisperse", []):
        d = str(r["dir"])
        rl = grun.load_run(d)
        wave = _analyse_wave_run(d, rl)
        pack = _analyse_packing(d, rl.params, rl.fields["uz"])
        relax = _common.relax_record(r)
        cpath = os.path.join(d, "contacts.dat")
        osc = None
        if os.path.isfile(cpath):
            cd = np.loadtxt(cpath, comments="#", ndmin=2)
            osc = {"contacts": analyse_oscillation(cd[:, 2]), "coordination": analyse_oscillation(cd[:, 3]),
                   "sliding_max": float(cd[:, 1].max()), "coordination_t0": float(cd[0, 3]),
                   "contacts_t0": float(cd[0, 2]), "n_atoms": int(rl.fields["count"][0].sum())}
        cost = analyse_relaxation_log(read_log_stages(os.path.join(d, "log.lammps"))[0])
        cost["wave_modify_share"] = _modify_share(os.path.join(d, "log.lammps"), cost["wave_steps"])
        t_cut = wave["rest"][0]["t_cut"]
        est = {}
        for stage in ("stage1", "final"):
            ek = cost[f"{stage}_ekin"]
            if ek is not None:
                v = float(np.sqrt(2.0 * ek / pack["mobile_mass"]))
                est[stage] = {"ekin": ek, "velocity": v, "drift": v * t_cut, "ratio": cost[f"{stage}_ratio"]}
        wave["rest_estimate"] = est
        entry = {"seed": _seed(r), "wave": wave, "packing": pack, "oscillation": osc,
                 "relax": {k: relax[k] for k in relax}, "cost": {k: v for k, v in cost.items()
                                                                  if not k.startswith("series")}}
        per_poly.setdefault(_poly_key(r), []).append(entry)
    delta = float(paper.OVERLAP_OVER_DIAMETER) * 2.0 * float(paper.RADIUS)
    result["delta"] = delta
    for key in sorted(per_poly, key=float):
        entries = sorted(per_poly[key], key=lambda e: e["seed"])
        result["by_poly"][key] = _summary(entries)
    mono = [r for r in runs.get("cross_section", []) if int(_common.recorded(r, "ncell", 4)) == 4]
    if mono:
        result["monodisperse"] = _analyse_wave_run(str(mono[0]["dir"]))
        result["monodisperse"]["name"] = str(mono[0].get("name", ""))
    else:
        result["notes"].append("no cross_section ncell-4 run in the tree: no monodisperse overlay")
    rel = runs.get("relaxation", [])
    if rel:
        result["relaxation"] = _relaxation(rel, result)
    return result


def _summary(entries: Sequence[Mapping[str, object]]) -> Dict[str, object]:
    """Per-seed values and their statistics for one polydispersity."""
    def col(f):
        return [f(e) for e in entries]

    s: Dict[str, object] = {"seeds": col(lambda e: e["seed"]), "runs": list(entries)}
    s["coordination_relax"] = _stats(col(lambda e: float(e["relax"]["coordination"])))
    s["coordination_t0"] = _stats(col(lambda e: e["oscillation"]["coordination_t0"] if e["oscillation"] else None))
    s["coordination_dump"] = _stats(col(lambda e: e["packing"]["coordination"]["members"]))
    s["coordination_all"] = _stats(col(lambda e: e["packing"]["coordination"]["all"]))
    s["v1"] = _stats(col(lambda e: e["wave"]["v1"]))
    s["front"] = _stats(col(lambda e: e["wave"]["front"]))
    s["eq10"] = _stats(col(lambda e: e["packing"]["eq10"]["v"]))
    s["static_p"] = _stats(col(lambda e: e["packing"]["static"]["v_p"]))
    s["static_s"] = _stats(col(lambda e: e["packing"]["static"]["v_s"]))
    s["v1_vs_eq10"] = _stats(col(lambda e: _pct(e["wave"]["v1"], e["packing"]["eq10"]["v"])))
    s["front_vs_eq10"] = _stats(col(lambda e: _pct(e["wave"]["front"], e["packing"]["eq10"]["v"])))
    s["front_vs_static"] = _stats(col(lambda e: _pct(e["wave"]["front"], e["packing"]["static"]["v_p"])))
    s["v1_vs_static"] = _stats(col(lambda e: _pct(e["wave"]["v1"], e["packing"]["static"]["v_p"])))
    s["static_vs_eq10"] = _stats(col(lambda e: _pct(e["packing"]["static"]["v_p"], e["packing"]["eq10"]["v"])))
    s["prestress_effect"] = _stats(col(lambda e: _pct(e["packing"]["static"]["v_p_prestress"],
                                                      e["packing"]["static"]["v_p"])))
    s["v1_vs_lattice"] = _stats(col(lambda e: _pct(e["wave"]["v1"], e["wave"]["v_lattice"])))
    s["front_vs_lattice"] = _stats(col(lambda e: _pct(e["wave"]["front"], e["wave"]["v_lattice"])))
    s["oscillation_contacts"] = _stats(col(lambda e: e["oscillation"]["contacts"]["relative_range"]
                                           if e["oscillation"] else None))
    s["oscillation_coordination"] = _stats(col(lambda e: e["oscillation"]["coordination"]["relative_range"]
                                               if e["oscillation"] else None))
    s["radius_spread"] = _stats(col(lambda e: e["packing"]["radius_spread"]))
    return s


def _modify_share(path: str, steps: Optional[int]) -> Optional[float]:
    """Share of a run's loop time in fixes and computes: the 'Modify' %total of the timing
    breakdown of the log's run of <steps> steps (None if absent)."""
    if not steps or not os.path.isfile(path):
        return None
    run = next((r for r in logs.read_log(path).runs if r.steps == int(steps)), None)
    return None if run is None else run.timing.get("Modify")


def _relaxation_method(r: Mapping[str, object]) -> Tuple[Dict[str, object], Optional[float]]:
    """(cost, decay and reset acceleration of one relaxation run, its MD time step (s) or None)."""
    d = str(r["dir"])
    stages, dt = read_log_stages(os.path.join(d, "log.lammps"))
    cost = analyse_relaxation_log(stages)
    relax = _common.relax_record(r)
    late = None if dt is None else decay_rate(np.asarray(cost["series_step"]) * dt,
                                               np.asarray(cost["series_ratio"]))
    mth = {"gamma": float(relax.get("relax_gamma", "nan")), "drag": float(relax.get("relax_drag", "nan")),
           "run": str(r.get("name", os.path.basename(d))), "cost": cost, "late_rate": late,
           "coordination": float(relax["coordination"]) if "coordination" in relax else None}
    if dt is not None:
        st, ra = np.asarray(cost["series_step"], dtype=float), np.asarray(cost["series_ratio"], dtype=float)
        ok = ra > 0
        rows = ok & (ra <= LATE_DECADE * ra[ok][-1]) if np.any(ok) else ok
        first = int(np.nonzero(~rows & ok)[0][-1]) + 1 if np.any(~rows & ok) else 0
        win = np.unique(st[first:][ok[first:]])
        mth["late_window"] = {"rows": int(win.size), "steps": float(win[-1] - win[0]) if win.size else 0.0}
        if cost["stage2_steps"] > 0:
            loc = local_decay_rates(st, ra, dt, from_step=cost["stage1_steps"])
            mth["stage2_local_rates"] = [float(x) for x in loc]
            mth["stage2_rate"] = float(np.log(cost["stage1_ratio"] / cost["final_ratio"])
                                       / (cost["stage2_steps"] * dt))
    # the acceleration every layer starts the wave with (its record: RESET_FIT_TIME after the reset)
    try:
        rr = grun.load_run(d)
        l0_ = rr.params.l0
        js = [j for j in range(rr.z.size) if (rr.z[j] - rr.z[0]) / l0_ >= RESET_FIRST_LAYER and j <= rr.z.size - 2]
        acc = np.array([reset_acceleration(rr.t, rr.fields["vz"][:, j])["accel"] for j in js])
        j150 = grun.layer_at(rr, REST_POSITIONS[0])
        mth["reset_accel"] = {"rms": float(np.sqrt(np.mean(acc**2))), "max": float(np.max(np.abs(acc))),
                              "at_150": reset_acceleration(rr.t, rr.fields["vz"][:, j150])["accel"],
                              "layers": [int(js[0]), int(js[-1])]}
        if os.path.isfile(os.path.join(d, "relaxed.dump")):
            x, radii, box, periodic = _dump(d)
            layer = layer_index(x[:, 2], box[2, 0], l0_)
            nl = rr.params.n_layers
            masses = rr.params.m * (radii / rr.params.a) ** 3
            c = find_contacts(x, radii, box, periodic=periodic)
            mth["network_modes"] = network_modes(c, radii.size, (layer == 0) | (layer == nl - 1), masses,
                                                 rr.params.k)
    except (OSError, ValueError) as exc:
        mth["reset_accel"] = None
        mth["modes_reason"] = str(exc)
    return mth, dt


def _column_modes(meta: Mapping[str, object], methods: List[Dict[str, object]],
                  packing: Optional[Mapping[str, object]]) -> Dict[str, object]:
    """The column's slowest modes (ordered chain, relaxed packing, the default method's network)
    and, into each method, the decay rates they predict."""
    from .. import lattice

    rp = RunParams.from_meta(meta)
    kn, m = rp.k, rp.m
    n_gaps = rp.n_layers - 1
    modes: Dict[str, float] = {"n_gaps": n_gaps, "mass": m, "kn": kn,
                               "omega0_P": float(lattice.layer_chain_omega0(kn, m, "P"))}
    for pol in ("P", "S"):
        modes[f"omega1_{pol}_ordered"] = float(lattice.layer_chain_omega0(kn, m, pol) * np.sin(np.pi / (2 * n_gaps)))
    if packing is not None:
        span = packing["static"]["span"]
        modes["omega1_P_relaxed"] = float(packing["static"]["v_p"] * np.pi / span)
        modes["omega1_S_relaxed"] = float(packing["static"]["v_s"] * np.pi / span)
    slow = "omega1_S_relaxed" if "omega1_S_relaxed" in modes else "omega1_S_ordered"
    default = next((x for x in methods if x["drag"] > 0 and x["gamma"] > 0 and x.get("network_modes")), None)
    if default is not None:
        nm = default["network_modes"]
        # the slowest elastic mode (above 1 1/s: a particle without stiffness would sit at 0) and the first P one
        el = [(w, ax) for w, ax, pr in zip(nm["omega"], nm["axis"], nm["participation"])
              if w > 1.0 and pr >= EXTENDED_PARTICIPATION]
        if el:
            modes["omega1_network"] = float(el[0][0])
            modes["omega1_network_axis"] = el[0][1]
            zs = [w for w, ax in el if ax == "z"]
            if zs:
                modes["omega1_P_network"] = float(zs[0])
    for mth in methods:
        pred = {key: mode_decay_rate(modes[key], mth["drag"], m, mth["gamma"], kn)
                for key in ("omega1_P_ordered", "omega1_S_ordered", "omega1_P_relaxed", "omega1_S_relaxed")
                if key in modes}
        pred["zone_edge_P"] = mode_decay_rate(modes["omega0_P"], mth["drag"], m, mth["gamma"], kn)
        # the slowest mode of the method's own relaxed network (the eigenmodes), else the static estimate
        nm = mth.get("network_modes") or {}
        own = [w for w, pr in zip(nm.get("omega", []), nm.get("participation", []))
               if w > 1.0 and pr >= EXTENDED_PARTICIPATION]
        w1 = own[0] if own else modes[slow]
        mth["omega1_from"] = "network" if own else "static modulus"
        pred["network"] = mode_decay_rate(w1, mth["drag"], m, mth["gamma"], kn)
        mth["omega1"] = float(w1)
        mth["predicted_energy_rate"] = pred
        mth["predicted_late_rate"] = pred["network"]
        mth["damping_ratio_slowest"] = (mth["drag"] / (2 * m) + mth["gamma"] * w1 ** 2 / (2 * kn)) / w1
    for pol in ("P", "S"):
        modes[f"critical_drag_{pol}_ordered"] = 2 * m * modes[f"omega1_{pol}_ordered"]
        modes[f"critical_drag_{pol}"] = 2 * m * modes.get(f"omega1_{pol}_relaxed", modes[f"omega1_{pol}_ordered"])
    if "omega1_network" in modes:
        modes["critical_drag_network"] = 2 * m * modes["omega1_network"]
    return modes


def _relaxation(rel: Sequence[Mapping[str, object]], result: Mapping[str, object]) -> Dict[str, object]:
    """Cost of each relaxation method and the damped column modes that explain it."""
    methods = []
    dt_md = None
    meta = None
    for r in rel:
        mth, dt = _relaxation_method(r)
        dt_md = dt_md or dt
        if meta is None and os.path.isfile(os.path.join(str(r["dir"]), "run.txt")):
            meta = grun.read_run_metadata(str(r["dir"]))[0]
        methods.append(mth)
    methods.sort(key=lambda m: (m["drag"], m["gamma"]))
    out: Dict[str, object] = {"methods": methods, "dt_md": dt_md, "wave": None, "modes": None}
    # the wave run for scale: the polydisperse run of the same packing (Da = 2 delta, seed 4711)
    same = [e for e in result["by_poly"].get("2", {}).get("runs", []) if e["seed"] == "4711"]
    packing = same[0]["packing"] if same else None
    if same:
        c = same[0]["cost"]
        out["wave"] = {"steps": c["wave_steps"], "time": c["wave_time"], "relax_steps": c["total_steps"],
                       "relax_time": c["total_time"], "stage1_steps": c["stage1_steps"],
                       "stage1_time": c["stage1_time"],
                       "wave_modify_share": c.get("wave_modify_share")}
    if meta is None:
        return out
    out["modes"] = _column_modes(meta, methods, packing)
    return out


# =============================================================================
# figures
# =============================================================================



def _runs_of(runs, poly: str) -> List[Mapping[str, object]]:
    return sorted([r for r in runs.get("polydisperse", []) if _poly_key(r) == poly],
                  key=_seed)


def _mono_run(runs):
    mono = [r for r in runs.get("cross_section", []) if int(_common.recorded(r, "ncell", 4)) == 4]
    return mono[0] if mono else None


def plot_signals(runs, poly: str, delta_label: str, ax=None):
    """sigma_zz/sigma0_zz against t (ms) at z/l0 = 10, 80, 150 for every seed of one
    polydispersity (solid) with the monodisperse column (dashed): figure 8 for 2 delta. The
    time axis ends at min(record, FIG8_T_MAX), the paper's 1.4 ms."""
    ax = gfig.axes(ax, (6.5, 4.2))
    colours = ("tab:blue", "tab:orange", "tab:green")
    layers = [int(round(z)) for z in paper.FIG2_POSITIONS]
    t_max = 0.0
    for n, r in enumerate(_runs_of(runs, poly)):
        run = grun.load_run(str(r["dir"]))
        t_max = max(t_max, float(run.t[-1]))
        s = run.fields["szz"]
        for c, j, z in zip(colours, layers, paper.FIG2_POSITIONS):
            ax.plot(run.t * 1e3, s[:, j] / s[0, j], color=c, lw=0.9,
                    label=f"Da = {delta_label}, z = {z:g} l0" if n == 0 else None)
    m = _mono_run(runs)
    if m is not None:
        run = grun.load_run(str(m["dir"]))
        s = run.fields["szz"]
        for c, j, z in zip(colours, layers, paper.FIG2_POSITIONS):
            ax.plot(run.t * 1e3, s[:, j] / s[0, j], color=c, lw=0.9, ls="--", alpha=0.8,
                    label=f"monodisperse, z = {z:g} l0")
    # the paper's figure 8 runs to 1.4 ms; the records may be shorter
    if t_max > 0:
        ax.set_xlim(0.0, 1e3 * min(t_max, FIG8_T_MAX))
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("sigma_zz / sigma0_zz")
    ax.legend(fontsize=6.5, ncol=2, loc="upper right")
    return ax


def plot_speeds(result: Mapping[str, object], ax=None):
    """P speeds against Da/delta (figure 9 left): V1 and the front speed of every seed,
    eq. 10 with each packing's own fabric, the static modulus of its contact network
    and the ordered lattice."""
    ax = gfig.axes(ax, (6.5, 4.2))
    bp = result["by_poly"]
    keys = sorted(bp, key=float)
    mono = result.get("monodisperse")
    xs_all = [0.0] + [float(k) for k in keys]
    series = (("v1", "o", "tab:blue", "simulation V1 (linear fit of the peak's z(t))", lambda e: e["wave"]["v1"]),
              ("front", "s", "tab:red", "simulation front speed (Airy-head fit)", lambda e: e["wave"]["front"]),
              ("eq10", "^", "tab:green", "eq. 10, the packing's own contacts", lambda e: e["packing"]["eq10"]["v"]),
              ("static", "D", "tab:purple", "static modulus of the same contact network",
               lambda e: e["packing"]["static"]["v_p"]))
    for n, (key, marker, colour, label, get) in enumerate(series):
        off = (n - 1.5) * 0.03
        xs, ys = [], []
        for k in keys:
            for e in bp[k]["runs"]:
                v = get(e)
                if v is not None:
                    xs.append(float(k) + off)
                    ys.append(v)
        if mono is not None and key in ("v1", "front") and mono.get(key) is not None:
            xs.insert(0, off)
            ys.insert(0, mono[key])
        ax.plot(xs, ys, marker, color=colour, ms=4, mfc="none", label=label)
        means = [(float(k), np.mean([get(e) for e in bp[k]["runs"] if get(e) is not None])) for k in keys]
        if mono is not None and key in ("v1", "front") and mono.get(key) is not None:
            means.insert(0, (0.0, mono[key]))
        if key in ("eq10", "static") and mono is not None:
            means.insert(0, (0.0, mono["v_lattice"]))
        ax.plot([p[0] for p in means], [p[1] for p in means], "-", color=colour, lw=0.8)
    if mono is not None:
        ax.axhline(mono["v_lattice"], color="k", lw=0.8, ls=":",
                   label=f"ordered lattice (eq. 10 = long-wave branch) {mono['v_lattice']:.5g} m/s")
    ax.set_xlabel("Da / delta")
    ax.set_ylabel("P-wave speed along z (m/s)")
    ax.set_xticks(xs_all)
    ax.legend(fontsize=7, loc="lower left")
    return ax


def plot_dispersion(run_dir: str, label: str, ax=None, decades: float = 2.0):
    """(k, omega) map of the P wave (velocity field) of one run with the monodisperse
    lattice P branch (figures 5 left and 9 right); grey scale over ``decades``."""
    ax = gfig.axes(ax, (6.5, 4.6))
    run = grun.load_run(run_dir)
    res = ana.analyse_run(run)
    th = res.theory
    kk = np.concatenate([-th.k_axis[::-1], th.k_axis])
    branch = np.concatenate([th.lattice_branches[::-1, 0], th.lattice_branches[:, 0]])
    top = 1.3 * float(np.max(th.lattice_branches))
    k = res.spectrum.k
    ridge = np.where(k > 0, res.ridge, np.nan)
    res.spectrum.plot(ax=ax, theory=[(kk, branch, "monodisperse lattice P branch")], ridge_omega=ridge,
                      omega_range=(0, min(top, float(res.spectrum.omega[-1]))), decades=decades)
    l0 = run.params.l0
    ax.set_xlim(-np.pi / l0, np.pi / l0)
    ax.set_title(label, fontsize=9)
    return ax


def plot_coordination(runs, ax=None):
    """Contact number during the wave minus its value at t = 0, every run (section 3.6:
    the coordination number oscillates by opening and closing contacts)."""
    ax = gfig.axes(ax, (6.5, 3.8))
    colours = {"0.5": "tab:blue", "1": "tab:orange", "2": "tab:red"}
    for r in sorted(runs.get("polydisperse", []), key=lambda r: (float(_poly_key(r)), _seed(r))):
        path = os.path.join(str(r["dir"]), "contacts.dat")
        if not os.path.isfile(path):
            continue
        c = np.loadtxt(path, comments="#", ndmin=2)
        p = _common.run_params(r)
        t = c[:, 0] * p.dt / p.steps_per_sample
        key = _poly_key(r)
        seed = _seed(r)
        ax.step(t * 1e3, c[:, 2] - c[0, 2], where="post", lw=0.8, color=colours.get(key, "k"),
                alpha={"4711": 1.0, "4712": 0.7, "4713": 0.45}.get(seed, 1.0), label=f"Da = {key} delta, seed {seed}")
    ax.set_xlabel("t (ms)")
    ax.set_ylabel("contacts - contacts(t = 0)")
    ax.legend(fontsize=6, ncol=3)
    return ax


def plot_relaxation(result: Mapping[str, object], ax=None):
    """E_kin/E_pot against the step for the four relaxation methods, the paper's 1e-7,
    the deck's 1e-12 and the predicted late decay of the default (drag on the slowest,
    overdamped shear mode of the column)."""
    ax = gfig.axes(ax, (6.5, 4.2))
    rel = result["relaxation"]
    for mth in rel["methods"]:
        st = np.asarray(mth["cost"]["series_step"])
        rr = np.asarray(mth["cost"]["series_ratio"])
        ok = rr > 0
        ax.semilogy(st[ok], rr[ok], "-", lw=1.0, marker=".", ms=3,
                    label=f"contact damping {mth['gamma']:g} kg/s, drag {mth['drag']:g} kg/s")
    ax.axhline(paper.MAX_EKIN_OVER_EPOT, color="k", ls="--", lw=0.8, label="paper's static criterion 1e-7")
    ax.axhline(1e-12, color="grey", ls=":", lw=0.8, label="the deck's relax_ratio 1e-12")
    dt = rel.get("dt_md")
    for mth in rel["methods"]:
        if mth["drag"] > 0 and mth["gamma"] > 0 and dt and mth.get("predicted_late_rate"):
            st = np.asarray(mth["cost"]["series_step"], dtype=float)
            rr = np.asarray(mth["cost"]["series_ratio"], dtype=float)
            s_end = st[-1]
            s0 = st[len(st) // 3]
            xs = np.array([s0, s_end])
            ax.semilogy(xs, rr[-1] * np.exp(-mth["predicted_late_rate"] * (xs - s_end) * dt), "k-", lw=2, alpha=0.35,
                        label=f"predicted late slope: slowest shear mode under drag, {mth['predicted_late_rate']:.0f} 1/s")
    ax.set_xlabel("MD step (dt = %.3g s)" % (dt or float("nan")))
    ax.set_ylabel("E_kin / E_pot")
    ax.legend(fontsize=6.5, loc="center right")
    return ax


def plot(result: Mapping[str, object], runs, out_dir: str) -> List[str]:
    """Write the section's figures into out_dir; returns their file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import figures

    files = []
    keys = sorted(result["by_poly"], key=float)
    if keys:
        fig, axes = plt.subplots(1, len(keys), figsize=(5.2 * len(keys), 4.4), sharey=True)
        axes = np.atleast_1d(axes)
        for ax, key in zip(axes, keys):
            label = {"0.5": "delta/2", "1": "delta", "2": "2 delta"}.get(key, f"{key} delta")
            plot_signals(runs, key, label, ax=ax)
            ax.set_title(("Figure 8: " if key == "2" else "") + f"Da = {label} vs monodisperse", fontsize=9)
        axes[0].set_ylim(0.985, 1.035)
        files.append(figures.save(fig, os.path.join(out_dir, "polydisperse_signals.png")))
        ax = plot_speeds(result)
        ax.set_title("Figure 9 left: P-wave speed against polydispersity", fontsize=9)
        files.append(figures.save(ax, os.path.join(out_dir, "polydisperse_speed.png")))
        if "2" in result["by_poly"]:
            mono = _mono_run(runs)
            fig, axes = plt.subplots(1, 2 if mono else 1, figsize=(12 if mono else 6.5, 4.6), squeeze=False)
            if mono:
                plot_dispersion(str(mono["dir"]), "Section 3.4 (figure 5 left): monodisperse, for comparison",
                                ax=axes[0, 0])
            r = _runs_of(runs, "2")[0]
            plot_dispersion(str(r["dir"]), "Figure 9 right: Da = 2 delta (seed %s), the monodisperse branch"
                            % _seed(r), ax=axes[0, -1])
            files.append(figures.save(fig, os.path.join(out_dir, "polydisperse_dispersion.png")))
        ax = plot_coordination(runs)
        ax.set_title("Section 3.6: contacts opening and closing during the wave", fontsize=9)
        files.append(figures.save(ax, os.path.join(out_dir, "polydisperse_contacts.png")))
    if result.get("relaxation"):
        ax = plot_relaxation(result)
        ax.set_title(f"Section 2.2 (A): relaxation of the Da = 2 delta packing, "
                     f"{len(result['relaxation']['methods'])} methods", fontsize=9)
        files.append(figures.save(ax, os.path.join(out_dir, "polydisperse_relaxation.png")))
    return [os.path.basename(f) for f in files]


# =============================================================================
# markdown
# =============================================================================


Verdict = _common.Verdict


def verdict_within_seeds(mean: float, std: float, value: float, what: str, sigmas: float = SEED_SPREAD_SIGMAS) -> Verdict:
    """Is ``value`` (the paper's) within ``sigmas`` seed standard deviations of our mean?"""
    if not std or std <= 0:
        return Verdict(False, f"not judged: no spread between seeds for {what}")
    k = abs(value - mean) / std
    basis = f"threshold: {sigmas:g} standard deviation over the seeds, the scatter of one packing"
    if k <= sigmas:
        return Verdict(True, f"{k:.2g} standard deviations from our mean ({std:.2g}), inside the spread between "
                             f"seeds ({basis})")
    return Verdict(False, f"{k:.2g} standard deviations from our mean ({std:.2g}), outside the spread between seeds "
                          f"({basis})")


def verdict_height_change(ratio: Optional[float], scatter: Optional[float]) -> Verdict:
    """First-peak height over the monodisperse one: changed beyond the seed scatter (the relative
    standard deviation of the height over the seeds), or not?"""
    if ratio is None or scatter is None:
        return Verdict(False, "not measured")
    if scatter <= 0:
        return Verdict(False, f"{ratio:.3g} (no seed scatter to judge it)")
    if abs(ratio - 1) <= scatter:
        return Verdict(True, f"{ratio:.3g}, unchanged within the seed scatter ({100 * scatter:.2g} %)")
    return Verdict(False, f"{ratio:.3g}, changed by {100 * (ratio - 1):+.2g} %, beyond the seed scatter "
                          f"({100 * scatter:.2g} %)")


def verdict_discrepancy(ranges: Mapping[str, Tuple[float, float]], paper_percent: float,
                        half_unit: float = SPEED_DISCREPANCY_HALF_UNIT) -> Verdict:
    """Which of our speed discrepancies against eq. 10 (name -> (smallest, largest) |percent|)
    meets the paper's "up to 9 %" read to its digit (9 +- 0.5)?"""
    lo, hi = paper_percent - half_unit, paper_percent + half_unit
    match = [n for n, (a, b) in ranges.items() if a <= hi and b >= lo]
    rest = [n for n in ranges if n not in match]
    spans = {n: f"{a:.3g} .. {b:.3g} %" for n, (a, b) in ranges.items()}
    basis = f"{paper_percent:g} +- {half_unit:g} %, half a unit of its printed digit"
    if match:
        return Verdict(True, f"the paper's {paper_percent:g} % ({basis}) matches our "
                             + _common.listing(f"{n} discrepancy ({spans[n]})" for n in match)
                             + ("" if not rest else ", not the " + _common.listing(f"{n}'s ({spans[n]})" for n in rest)))
    return Verdict(False, f"the paper's {paper_percent:g} % ({basis}) matches none of ours: "
                          + _common.listing(f"{n} {spans[n]}" for n in ranges))


def verdict_static_explains(front_vs_eq10: float, front_vs_static: Mapping[str, float]) -> Verdict:
    """Does the static modulus of the network explain the front speed's discrepancy from eq. 10?
    front_vs_static: stats (mean, std) of the per-packing residual (percent); explained when the
    mean residual is within its own scatter over the seeds."""
    m, sd = front_vs_static["mean"], front_vs_static["std"]
    share = 100 * (1 - m / front_vs_eq10) if front_vs_eq10 else None
    head = (f"the static modulus accounts for {share:.3g} % of the front's {front_vs_eq10:+.3g} % against eq. 10"
            if share is not None else "")
    if sd and abs(m) <= sd:
        return Verdict(True, f"{head}; the residual {m:+.3g} % is within its scatter over the seeds ({sd:.2g} %, the "
                             "threshold): explained")
    return Verdict(False, f"{head}; the residual {m:+.3g} % is beyond its scatter over the seeds ({sd or 0:.2g} %, the "
                          "threshold) and is not explained here")


def verdict_at_risk(runs: Sequence[Tuple[float, float, float, float]]) -> Verdict:
    """Do the contacts at risk account for those that open and close? runs: (lost, opening at
    risk, gained, closing at risk) per run. A contact can only open if its overlap is below the
    stretch of its gap, so every lost contact must be at risk (and every gained one)."""
    ok = [lost <= op and gained <= cl for lost, op, gained, cl in runs]
    n = len(ok)
    text = (f"lost <= at risk of opening and gained <= at risk of closing in {sum(ok)} of {n} runs (threshold: "
            "every changed contact at risk)")
    return Verdict(all(ok) and n > 0, text)


def verdict_relaxation_cost(relax_steps: Sequence[Tuple[str, int]], wave_steps: int,
                            relax_time: Sequence[Tuple[str, float]], wave_time: float,
                            factor: float = MUCH_LONGER_FACTOR) -> Verdict:
    """The paper's "a relaxation typically takes much longer than a typical wave propagation
    simulation", in steps (exact counts) and in loop time (a plain comparison: the runs were
    timed under different loads, their timing noise is not measured). ``holds`` when the
    relaxation is at least ``factor`` times longer in both."""
    st = [(what, n / wave_steps) for what, n in relax_steps]
    lt = [(what, t / wave_time) for what, t in relax_time]

    def word(r):
        return (f"at least {factor:g} times longer" if r >= factor else "longer" if r > 1 else
                "as long" if r == 1 else "shorter")

    steps = "; ".join(f"{what} {r:.2g} times the wave run's, {word(r)}" for what, r in st)
    loop = "; ".join(f"{what} {r:.2g} times the wave run's, {word(r)}" for what, r in lt)
    holds = all(r >= factor for _, r in st + lt)
    much = (f"'much longer' (read as at least {factor:g} times, the paper gives no number) "
            + ("holds in steps and in loop time" if holds else
               "holds in steps only" if all(r >= factor for _, r in st) else
               "holds in loop time only" if lt and all(r >= factor for _, r in lt) else
               "holds in neither"))
    return Verdict(holds, f"in steps (exact counts): {steps}; in loop time: {loop}; {much}")


def verdict_at_rest(drift: float, velocity: float, level: float = REST_LEVEL) -> Verdict:
    """Receiver side at rest: largest drift over the source shift and largest velocity over the
    wave's, both against the paper's 1 % first-arrival level."""
    if drift <= level and velocity <= level:
        return Verdict(True, f"below the {100 * level:g} % first-arrival level of section 3.4 (the threshold): "
                             "the receiver side is at rest on the scale of the wave")
    return Verdict(False, f"not below the {100 * level:g} % first-arrival level of section 3.4 (the threshold): the "
                          "receiver side moves on the scale of the wave")


def _f(x: Optional[float], digits: int = 4) -> str:
    return "n/a" if x is None else f"{x:.{digits}g}"


def _p(x: Optional[float], digits: int = 3) -> str:
    return "n/a" if x is None else f"{x:+.{digits}g} %"


def _ms(s: Mapping[str, Optional[float]], digits: int = 4) -> str:
    if s["mean"] is None:
        return "n/a"
    return f"{s['mean']:.{digits}g} ± {s['std']:.2g}"


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    """The section of doc/reproduction.md (section 3.6)."""
    fig = {os.path.basename(f): f for f in figures}
    bp = result["by_poly"]
    mono = result.get("monodisperse")
    delta = result["delta"]
    L = ["## Slightly polydisperse, ordered packings (section 3.6)", ""]
    keys = sorted(bp, key=float)
    nseeds = {k: bp[k]["v1"]["n"] for k in keys}
    L.append(f"Runs: Da/delta = {', '.join(keys)} with {', '.join(str(nseeds[k]) for k in keys)} seeds "
             f"(delta = {delta:.3g} m, the overlap of the ordered packing, delta/d = "
             f"{paper.OVERLAP_OVER_DIAMETER:g}), 4 x 4 cross-section, 200 layers, relaxed with contact damping and "
             "a background drag to E_kin/E_pot < 1e-7 (the paper's criterion) and on to 1e-12, then the P wave "
             f"(step, Delta/d = {paper.SOURCE_SHIFT_OVER_DIAMETER:g}). Monodisperse reference: "
             + (f"the cross_section study's {mono.get('name')} run (the same column, Da = 0)." if mono else "none in the tree."))
    L.append("Values with ± are the mean and the standard deviation over the seeds.")
    L.append("")
    # ---- the comparison table
    L += ["| quantity | paper | ours | ours vs paper |", "| --- | --- | --- | --- |"]
    two = bp.get("2")
    if two:
        c = two["coordination_relax"]
        L.append(f"| coordination number C at Da = 2 delta (mobile particles, overlap > 0) | "
                 f"{paper.COORDINATION_2DELTA} | {_ms(c)} | {_p(_pct(c['mean'], paper.COORDINATION_2DELTA))} |")
        loss = 1.0 - c["mean"] / paper.COORDINATION_FCC
        L.append(f"| contacts lost against C = 12 at 2 delta | {100 * paper.CONTACT_LOSS_2DELTA:.0f} % "
                 f"(1 - 9.975/12 = {100 * (1 - paper.COORDINATION_2DELTA / paper.COORDINATION_FCC):.2f} %) | "
                 f"{100 * loss:.2f} % | {_p(_pct(loss, 1 - paper.COORDINATION_2DELTA / paper.COORDINATION_FCC))} |")
        o = two["oscillation_contacts"]
        L.append(f"| oscillation of the coordination during the wave at 2 delta, (max - min)/mean | "
                 f"< {100 * paper.MAX_COORDINATION_OSCILLATION:g} % | {100 * o['min']:.3g} .. {100 * o['max']:.3g} % "
                 f"(contact number; coordination of the mobile particles "
                 f"{100 * two['oscillation_coordination']['min']:.3g} .. {100 * two['oscillation_coordination']['max']:.3g} %) | "
                 f"{o['min'] / paper.MAX_COORDINATION_OSCILLATION:.3g} .. {o['max'] / paper.MAX_COORDINATION_OSCILLATION:.3g} "
                 "times the bound |")
        d1 = two["v1_vs_eq10"]
        df = two["front_vs_eq10"]
        top = 100 * paper.MAX_SPEED_DISCREPANCY_2DELTA
        L.append(f"| linear theory (eq. 10) vs simulated P speed at 2 delta | up to {top:.0f} % | "
                 f"V1 {d1['min']:+.3g} .. {d1['max']:+.3g} %, front {df['min']:+.3g} .. {df['max']:+.3g} % "
                 f"(eq. 10 with each packing's own contacts) | largest: V1 {_p(_pct(abs(d1['min']), top))}, "
                 f"front {_p(_pct(abs(df['min']), top))} |")
        rs = two["radius_spread"]["mean"]
        L.append(f"| size variation Da/a at 2 delta | {100 * paper.POLYDISPERSITY_SIZE_VARIATION:.1f} % | "
                 f"{100 * rs / paper.RADIUS:.3g} % (measured half-range of the radii) | "
                 f"{_p(_pct(rs / paper.RADIUS, paper.POLYDISPERSITY_SIZE_VARIATION))} |")
        osc_runs = [e for e in two["runs"] if e["oscillation"]]
        risk = verdict_at_risk([(e["oscillation"]["contacts"]["lost"], e["packing"]["at_risk"]["opening"],
                                 e["oscillation"]["contacts"]["gained"], e["packing"]["at_risk"]["closing"])
                                for e in osc_runs])
        disc = verdict_discrepancy({"V1": (abs(d1["max"]), abs(d1["min"])), "front": (abs(df["max"]), abs(df["min"]))},
                                   top)
        static = verdict_static_explains(two["front_vs_eq10"]["mean"], two["front_vs_static"])
        L += ["", f"Differences above {_common.REASON_THRESHOLD_PERCENT:g} %, with their reasons (details in the "
                  "subsections):", "",
              f"- Oscillation of the coordination: about {min(e['oscillation']['contacts']['first'] for e in osc_runs):.0f} "
              f"contacts, so one contact is {100 / min(e['oscillation']['contacts']['first'] for e in osc_runs):.2g} % and "
              f"the paper's bound allows {paper.MAX_COORDINATION_OSCILLATION * min(e['oscillation']['contacts']['first'] for e in osc_runs):.2g}; "
              f"ours lose up to {max(e['oscillation']['contacts']['lost'] for e in osc_runs):.0f}; the contacts whose "
              f"overlap is below the wave's own stretch of their layer gap: {risk}.",
              f"- Speed discrepancy: the paper does not say which simulated speed; {disc}. The V1 lies "
              f"{_p(_pct(two['v1']['mean'], two['front']['mean']))} from the front speed (the peak's lag behind the "
              f"front). Against the static modulus of the same network (below): {static}.",
              "- Size variation: the paper's two definitions of delta (delta/d = 1e-3 in section 2.2, delta/a = 1e-3 "
              "in 3.6); we use delta/d (below, 'Which delta')."]
    L.append("")
    L += _coordination_text(result)
    L += _signals_text(result, fig)
    L += _speed_text(result, fig)
    L += _dispersion_text(result, fig)
    L += _oscillation_text(result, fig)
    L += _rest_text(result)
    L += _relaxation_text(result, fig)
    if result.get("notes"):
        L += ["", "Notes: " + "; ".join(result["notes"]) + "."]
    return "\n".join(L) + "\n"


def _coordination_text(result) -> List[str]:
    bp = result["by_poly"]
    L = ["### Coordination number", "",
         "| Da/delta | C, relax.txt (mobile) | C, contacts.dat at t = 0 (mobile) | C, our count from relaxed.dump (mobile) "
         "| 2 N_c / N, all particles | contacts with overlap < 0.005 delta |",
         "| --- | --- | --- | --- | --- | --- |"]
    L.append("| 0 (ordered) | 12 | 12 | 12 | "
             f"{(12 * 198 + 8 * 2) / 200:.4g} (the end layers have 8) | 0 (all overlaps delta) |")
    for k in sorted(bp, key=float):
        s = bp[k]
        small = [e["packing"]["small_overlaps"]["0.005"] for e in s["runs"]]
        L.append(f"| {k} | {_ms(s['coordination_relax'])} | {_ms(s['coordination_t0'])} | "
                 f"{_ms(s['coordination_dump'])} | {_ms(s['coordination_all'])} | {', '.join(str(x) for x in small)} |")
    two = bp.get("2")
    L.append("")
    if two:
        c = two["coordination_relax"]
        L.append(f"At Da = 2 delta the mean over the seeds, {c['mean']:.4g} (seeds {c['min']:.4g} .. {c['max']:.4g}), "
                 f"is {_p(_pct(c['mean'], paper.COORDINATION_2DELTA), 2)} from the paper's {paper.COORDINATION_2DELTA}: "
                 f"{verdict_within_seeds(c['mean'], c['std'], paper.COORDINATION_2DELTA, 'C at 2 delta')}.")
    L.append("Our definition: the contacts with overlap > 0 (|r_ij| < a_i + a_j, LAMMPS' contact/atom) averaged "
             "over the mobile particles, i.e. without the held source and receiver layers. It gives exactly 12 for "
             "the ordered column, the paper's C = 12, which an average over all particles would not (the end layers "
             f"have 8 contacts: {(12 * 198 + 8 * 2) / 200:.4g} over 200 layers); the paper does not state its "
             "definition, and this is the one that reproduces its ordered value.")
    if two:
        ca = two["coordination_all"]["mean"]
        L.append(f"Over all particles (2 N_c/N) the 2 delta packings give {ca:.4g}, "
                 f"{_p(_pct(ca, paper.COORDINATION_2DELTA), 2)} from the paper. "
                 "A force threshold would hardly matter: the contacts with an overlap below 0.005 delta (force "
                 "below 0.5 % of the ordered contact force) are listed in the last column, at most "
                 f"{max(e['packing']['small_overlaps']['0.005'] for e in two['runs'])} of "
                 f"{int(min(e['packing']['coordination']['contacts'] for e in two['runs']))}, i.e. at most "
                 f"{100 * max(e['packing']['small_overlaps']['0.005'] / e['packing']['coordination']['contacts'] for e in two['runs']):.2g} % of C.")
        L.append("Our count of the dump's overlaps equals LAMMPS' (relax.txt and contacts.dat) in every run "
                 "(columns 2 to 4).")
        one = bp.get("1")
        if one:
            c2, c1 = two["coordination_relax"], one["coordination_relax"]
            v2 = verdict_within_seeds(c2["mean"], c2["std"], paper.COORDINATION_2DELTA, "C at 2 delta")
            v1 = verdict_within_seeds(c1["mean"], c1["std"], paper.COORDINATION_2DELTA, "C at delta")
            if v2.holds and not v1.holds:
                which = "the coordination supports delta/d = 1e-3, and the 0.2 % of the text is the slip"
            elif v1.holds and not v2.holds:
                which = "the coordination supports delta/a = 1e-3, the text's 0.2 %"
            else:
                which = "the coordination does not decide between the two"
            L.append(f"Which delta: section 2.2 has delta/d = 1e-3, section 3.6 says 2 delta is \"0.2 % of the radius\" "
                     f"(delta/a = 1e-3, half ours). With delta/d = 1e-3 our Da = 2 delta "
                     f"({100 * two['radius_spread']['mean'] / paper.RADIUS:.2g} % of a) gives C = {c2['mean']:.4g}, "
                     f"{v2}; Da = 0.2 % of a is our Da = delta, where C = {c1['mean']:.4g} "
                     f"({_p(_pct(c1['mean'], paper.COORDINATION_2DELTA), 3)}), {v1}: {which}.")
    L.append("")
    return L


def _signals_text(result, fig) -> List[str]:
    bp = result["by_poly"]
    mono = result.get("monodisperse")
    L = ["### Signals (figure 8)", ""]
    if "polydisperse_signals.png" in fig:
        L += [f"![Figure 8: sigma_zz/sigma0_zz at z/l0 = 10, 80, 150, polydisperse vs monodisperse]"
              f"({fig['polydisperse_signals.png']})", ""]
    head = "| Da/delta | " + " | ".join(f"first peak at z/l0 = {z:g}: time (ms), sigma/sigma0 - 1" for z in
                                         paper.FIG2_POSITIONS) + " |"
    L += [head, "| --- |" + " --- |" * len(paper.FIG2_POSITIONS)]

    def cells(peaks_list):
        out = []
        for n in range(len(paper.FIG2_POSITIONS)):
            ts = [p[n]["time"] for p in peaks_list if p[n]["time"] is not None]
            hs = [p[n]["height"] for p in peaks_list if p[n]["height"] is not None]
            if not ts:
                out.append("not inside the record")
            else:
                out.append(f"{1e3 * np.mean(ts):.4g}, {np.mean(hs):.4g}"
                           + (f" ({len(ts)} of {len(peaks_list)} seeds)" if len(ts) < len(peaks_list) else ""))
        return out

    mono_peaks = None
    if mono:
        mono_peaks = mono["peaks"]
        L.append("| 0 (monodisperse) | " + " | ".join(cells([mono["peaks"]])) + " |")
    for k in sorted(bp, key=float):
        L.append(f"| {k} | " + " | ".join(cells([e["wave"]["peaks"] for e in bp[k]["runs"]])) + " |")
    L.append("")
    if mono_peaks:
        rows, changes = [], {}
        for k in sorted(bp, key=float):
            vs = []
            for n in range(2):
                hs = [e["wave"]["peaks"][n]["height"] for e in bp[k]["runs"] if e["wave"]["peaks"][n]["height"]]
                ratio = np.mean(hs) / mono_peaks[n]["height"] if hs and mono_peaks[n]["height"] else None
                scatter = float(np.std(hs, ddof=1) / np.mean(hs)) if len(hs) > 1 else None
                vs.append(verdict_height_change(ratio, scatter))
                changes.setdefault(k, []).append(None if ratio is None else abs(ratio - 1))
            rows.append(f"Da = {k} delta: {vs[0]} (z/l0 = {paper.FIG2_POSITIONS[0]:g}) and {vs[1]} "
                        f"(z/l0 = {paper.FIG2_POSITIONS[1]:g})")
        order = [k for k in sorted(bp, key=float)]
        ordered = all(all(changes[a][n] is not None and changes[b][n] is not None and changes[a][n] < changes[b][n]
                          for n in range(2)) for a, b in zip(order[:-1], order[1:]))
        L.append("First-peak height against the monodisperse one (threshold: the relative standard deviation of "
                 "the height over the seeds, the scatter of one packing): " + "; ".join(rows) + ". "
                 "The paper: practically unchanged at delta/2, strongly affected at 2 delta, in between at delta "
                 "(data not shown there). Here the change "
                 + ("grows with Da at both positions, so delta lies in between" if ordered else
                    "does not grow with Da at both positions")
                 + "; the first peak arrives later as the speed falls (table: times). The paper prints no number "
                 "for figure 8; the first-peak times and heights are read before the far-end reflection can arrive "
                 "(granwave.windows.usable_record).")
    L += _fig8_axis_text(result)
    L.append("")
    return L


def _fig8_axis_text(result) -> List[str]:
    """Figure 8's time axis and whether the pulse at the farthest signal layer is whole."""
    bp = result["by_poly"]
    runs = [(k, e) for k in sorted(bp, key=float) for e in bp[k]["runs"]]
    if not runs:
        return []
    rec = min(e["wave"]["t_record"] for _, e in runs if e["wave"].get("t_record") is not None)
    zl = paper.FIG2_POSITIONS[-1]
    whole, cut = [], []
    for k in sorted(bp, key=float):
        ends = [e["wave"]["peaks"][-1] for e in bp[k]["runs"] if e["wave"]["peaks"]]
        if not ends:
            continue
        if all(p["pulse_end"] is not None for p in ends):
            whole.append(f"Da = {k} delta: {1e3 * min(p['pulse_end'] for p in ends):.4g} .. "
                         f"{1e3 * max(p['pulse_end'] for p in ends):.4g} ms")
        else:
            why = ("the end of the record" if all(p["t_end_is_record"] for p in ends)
                   else "the end of its usable record (the far-end reflection)")
            n_cut = sum(p["pulse_end"] is None for p in ends)
            first = [p["time"] for p in ends if p["time"] is not None]
            cut.append(f"Da = {k} delta ({n_cut} of {len(ends)} seeds): cut by {why} at "
                       f"{1e3 * min(p['t_end'] for p in ends):.4g} ms"
                       + (f", after its first peak at {1e3 * min(first):.4g} .. {1e3 * max(first):.4g} ms" if first
                          else ", before its first peak"))
    axis = (f"the paper's {1e3 * FIG8_T_MAX:g} ms (the records are {1e3 * rec:.3g} ms long)" if rec >= FIG8_T_MAX
            else f"the end of the records, {1e3 * rec:.3g} ms (the paper's axis: {1e3 * FIG8_T_MAX:g} ms)")
    text = (f"Figure 8's time axis runs to {axis}. The first pulse at z/l0 = {zl:g} "
            f"(its first peak until sigma/sigma0 - 1 falls to 1 % of it) ")
    if whole:
        text += "ends inside the record: " + "; ".join(whole)
    if cut:
        text += ("; " if whole else "is ") + "; ".join(cut)
    mono = result.get("monodisperse")
    if mono and mono.get("t_record") is not None and mono["t_record"] < rec - 1e-9:
        text += (f". The monodisperse reference (dashed) is the cross_section run, whose record ends at "
                 f"{1e3 * mono['t_record']:.3g} ms")
    return [text + "."]


def _speed_text(result, fig) -> List[str]:
    bp = result["by_poly"]
    mono = result.get("monodisperse")
    L = ["### P-wave speed (figure 9 left)", ""]
    if "polydisperse_speed.png" in fig:
        L += [f"![Figure 9 left: P-wave speed against Da/delta]({fig['polydisperse_speed.png']})", ""]
    L += ["| Da/delta | V1 (m/s) | front speed (m/s) | eq. 10, own contacts (m/s) | static modulus of the network (m/s) "
          "| V1 vs eq. 10 | front vs eq. 10 | front vs static | V1 vs ordered lattice | front vs ordered lattice |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    if mono:
        vl = mono["v_lattice"]
        L.append(f"| 0 | {_f(mono['v1'], 5)} | {_f(mono['front'], 5)} | {vl:.5g} | {vl:.5g} | "
                 f"{_p(_pct(mono['v1'], vl))} | {_p(_pct(mono['front'], vl))} | {_p(_pct(mono['front'], vl))} | "
                 f"{_p(_pct(mono['v1'], vl))} | {_p(_pct(mono['front'], vl))} |")
    for k in sorted(bp, key=float):
        s = bp[k]
        L.append(f"| {k} | {_ms(s['v1'], 5)} | {_ms(s['front'], 5)} | {_ms(s['eq10'], 5)} | {_ms(s['static_p'], 5)} | "
                 f"{_p(s['v1_vs_eq10']['mean'])} | {_p(s['front_vs_eq10']['mean'])} | {_p(s['front_vs_static']['mean'])} | "
                 f"{_p(s['v1_vs_lattice']['mean'])} | {_p(s['front_vs_lattice']['mean'])} |")
    L.append("")
    L.append("V1 is the linear fit of the first peak's z(t) (section 3.3), the front speed the fit "
             "z = z0 + V t + b t^(1/3) of the arrivals at 5 % of the source shift (the long-wave speed of a "
             "dispersive front). Eq. 10 uses each relaxed packing's own contacts from relaxed.dump "
             "(|r_ij| < a_i + a_j, x and y periodic, with their branch vectors) over the region of the mobile "
             "layers 1 .. 198: the held end layers do not move with the wave, their contacts with the mobile "
             "layers count half as eq. 10's particle sum gives, the volume is 198 l0 times the cross-section and "
             "the bulk density is the mobile particles' mass over it; for the ordered column this is exactly the "
             "one-particle FCC fabric (tested). C_zzzz/rho is the P speed (the quasi-P eigen-speed along z differs "
             "by < 1e-4).")
    two = bp.get("2")
    if two and mono:
        L.append(f"At 2 delta eq. 10 with the packing's contacts predicts {two['eq10']['mean']:.4g} m/s, "
                 f"{_p(_pct(two['eq10']['mean'], mono['v_lattice']))} below the ordered lattice ({mono['v_lattice']:.5g} m/s): "
                 f"about sqrt of the fraction of contacts kept, sqrt({two['coordination_relax']['mean']:.4g}/12) = "
                 f"{np.sqrt(two['coordination_relax']['mean'] / 12):.4f}. The simulation is slower still: V1 "
                 f"{_p(two['v1_vs_eq10']['min'])} .. {_p(two['v1_vs_eq10']['max'])} and the front "
                 f"{_p(two['front_vs_eq10']['min'])} .. {_p(two['front_vs_eq10']['max'])} against eq. 10; "
                 + str(verdict_discrepancy({"V1": (abs(two["v1_vs_eq10"]["max"]), abs(two["v1_vs_eq10"]["min"])),
                                            "front": (abs(two["front_vs_eq10"]["max"]), abs(two["front_vs_eq10"]["min"]))},
                                           100 * paper.MAX_SPEED_DISCREPANCY_2DELTA))
                 + ". Eq. 10 assumes an affine deformation. The static "
                 f"modulus of the same contact network under the source shift with the receiver held "
                 f"(every free particle in equilibrium, still linear springs and no contact opening) gives "
                 f"{two['static_p']['mean']:.4g} m/s, {_p(two['static_vs_eq10']['mean'])} from eq. 10, and the "
                 f"front speed is {_p(two['front_vs_static']['min'])} .. {_p(two['front_vs_static']['max'])} from it "
                 f"(per packing): {verdict_static_explains(two['front_vs_eq10']['mean'], two['front_vs_static'])}. The "
                 "static modulus is the non-affine relaxation of the disordered contact network, which a linear "
                 "theory with the exact network already has, without any contact opening or closing. The V1 fit lies "
                 f"another {_p(_pct(two['v1']['mean'], two['front']['mean']))} from the front speed (monodisperse: "
                 f"{_p(_pct(mono['v1'], mono['front']))}): the peak of a dispersive pulse lags its front"
                 + (", more in the polydisperse packing" if abs(_pct(two['v1']['mean'], two['front']['mean']))
                    > abs(_pct(mono['v1'], mono['front'])) else ", not more in the polydisperse packing") + ".")
        L.append(f"Against the ordered lattice ({mono['v_lattice']:.5g} m/s, eq. 10 = the lattice's long-wave "
                 f"speed) V1 is {_p(two['v1_vs_lattice']['mean'])} and the front {_p(two['front_vs_lattice']['mean'])} "
                 "at 2 delta (the earlier doc's -16.8 % was V1 of one seed against the ordered lattice). "
                 f"The pre-load's geometric stiffness -(f/l)(1 - n n), left out of eq. 10 and of the static modulus, "
                 f"changes the static speed by {_p(two['prestress_effect']['mean'])}.")
    L.append("")
    return L


def _dispersion_text(result, fig) -> List[str]:
    bp = result["by_poly"]
    mono = result.get("monodisperse")
    L = ["### Dispersion relation (figure 9 right)", ""]
    if "polydisperse_dispersion.png" in fig:
        L += [f"![Figure 9 right: dispersion map at Da = 2 delta with the monodisperse branch]"
              f"({fig['polydisperse_dispersion.png']})", ""]
    rows = []
    if mono and mono.get("dispersion"):
        rows.append(("0", [mono["dispersion"]]))
    for k in sorted(bp, key=float):
        ds = [e["wave"]["dispersion"] for e in bp[k]["runs"] if e["wave"]["dispersion"]]
        if ds:
            rows.append((k, ds))
    if rows:
        L += ["| Da/delta | width of the ridge (1/s) | in frequency bins | ridge vs monodisperse branch, rms | "
              "long-wave slope of the ridge (m/s) | energy at k < 0 |", "| --- | --- | --- | --- | --- | --- |"]
        backs = {}
        for k, ds in rows:
            w = np.mean([d["width"] for d in ds])
            dw = ds[0]["d_omega"]
            rms = np.mean([d["ridge_rms_percent"] for d in ds if d["ridge_rms_percent"] is not None])
            vl = np.mean([d["v_long_ridge"] for d in ds if d["v_long_ridge"] is not None])
            back = np.mean([d["backscatter"] for d in ds])
            backs[k] = [d["backscatter"] for d in ds]
            L.append(f"| {k} | {w:.4g} | {w / dw:.3g} | {rms:.3g} % | {vl:.4g} | {100 * back:.3g} % |")
        L.append("")
        L.append("The paper gives no number for figure 9 right: \"much broader, more noisy, random gaps ... although "
                 "the sine shape is still visible\". The width is the spread of |F|^4 around the ridge, averaged "
                 "over the excited band (the monodisperse value is the resolution of the window); the ridge is "
                 "compared point by point with the monodisperse lattice branch over the same band; the long-wave "
                 "slope of the ridge is a third measure of the long-wave speed (cf. the front speeds above); the "
                 "last column is the share of the spectral energy (omega > 0) at negative k, waves running back to "
                 "the source (the mirror branch at k < 0 in the map): "
                 + _backscatter_text(backs) + " "
                 "No sine fit is given as a result: the paper gives none for figure 9 and compares with the "
                 "monodisperse branch, as the figure does here.")
    L.append("")
    return L


def _backscatter_text(backs: Mapping[str, Sequence[float]]) -> str:
    """Whether the share of energy at k < 0 rises above the monodisperse one (the window's
    leakage, threshold: every seed of the packing above it)."""
    ref = backs.get("0")
    if not ref:
        return "no monodisperse reference to compare it with."
    above = [k for k, v in backs.items() if k != "0" and v and min(v) > max(ref)]
    not_above = [k for k, v in backs.items() if k != "0" and k not in above]
    text = (f"every seed above the monodisperse {100 * max(ref):.3g} % (the window's leakage, the threshold) at "
            f"Da = {_common.listing(above)} delta, where the disorder scatters the wave backwards" if above else
            f"no packing above the monodisperse {100 * max(ref):.3g} % (the window's leakage) in every seed")
    if above and not_above:
        text += f"; not at Da = {_common.listing(not_above)} delta"
    return text + "."


def _oscillation_text(result, fig) -> List[str]:
    bp = result["by_poly"]
    L = ["### Coordination number during the wave", ""]
    if "polydisperse_contacts.png" in fig:
        L += [f"![contacts during the wave]({fig['polydisperse_contacts.png']})", ""]
    L += ["| Da/delta | seed | contacts at t = 0 | lost / gained at most | (max - min)/mean | one contact is "
          "| contacts at risk: opening / closing | largest gap stretch (m) |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for k in sorted(bp, key=float):
        for e in bp[k]["runs"]:
            o = e["oscillation"]
            if o is None:
                continue
            c = o["contacts"]
            risk = e["packing"]["at_risk"]
            L.append(f"| {k} | {e['seed']} | {c['first']:.0f} | {c['lost']:.0f} / {c['gained']:.0f} | "
                     f"{100 * c['relative_range']:.3g} % | {100 / c['first']:.2g} % | {risk['opening']} / "
                     f"{risk['closing']} | {risk['largest_stretch']:.3g} |")
    L.append("")
    two = bp.get("2")
    if two:
        o = two["oscillation_contacts"]
        bound = paper.MAX_COORDINATION_OSCILLATION
        others = []
        for k in sorted(bp, key=float):
            ok = bp[k]["oscillation_contacts"]
            if k == "2" or ok["max"] is None:
                continue
            others.append(f"{'within' if ok['max'] <= bound else 'beyond'} it at Da = {k} delta "
                          f"(up to {100 * ok['max']:.3g} %)")
        osc_runs = [e for e in two["runs"] if e["oscillation"]]
        risk = verdict_at_risk([(e["oscillation"]["contacts"]["lost"], e["packing"]["at_risk"]["opening"],
                                 e["oscillation"]["contacts"]["gained"], e["packing"]["at_risk"]["closing"])
                                for e in osc_runs])
        n_c = min(e["oscillation"]["contacts"]["first"] for e in osc_runs)
        L.append(f"The paper bounds the oscillation by {100 * bound:g} %; ours is "
                 f"{100 * o['min']:.3g} .. {100 * o['max']:.3g} % at 2 delta, {o['min'] / bound:.3g} .. "
                 f"{o['max'] / bound:.3g} times the bound ({'within' if o['max'] <= bound else 'beyond'} it)"
                 + (", " + ", ".join(others) if others else "") + ". "
                 f"With about {n_c:.0f} contacts one contact is {100 / n_c:.2g} %, so the paper's bound means that "
                 f"at most {bound * n_c:.2g} contacts opened or closed; ours open by up to the numbers in the table. "
                 "The contacts at risk are those whose overlap is below the wave's own stretch of their layer gap "
                 "(column 'at risk', counted from relaxed.dump and the layer displacements: interlayer contacts with "
                 f"overlap < |n_z| times the largest stretch of their gap in the record): {risk}; "
                 "the stretch is largest next to the source (a few 1e-8 m, the source shift is "
                 f"{two['runs'][0]['wave']['source_shift']:.2g} m), where the held source layer makes the first "
                 "layers oscillate. The number follows the relaxed packing's overlaps near zero (the table of the "
                 "coordination: tens of contacts below 0.005 delta), which the paper does not give; no sliding "
                 f"contact (frictionless; census column 1 = {max(e['oscillation']['sliding_max'] for e in two['runs']):g}).")
    L.append("")
    return L


def _rest_text(result) -> List[str]:
    bp = result["by_poly"]
    mono = result.get("monodisperse")
    L = ["### Receiver side at rest before the front", "",
         f"Mean displacement and velocity of a layer before t = {REST_FRONT_FRACTION} z/V_max (V_max = the "
         "ordered lattice's largest group velocity, faster than any of these packings), at z/l0 = 150 and "
         "at the last free layer; the drift against the source shift Delta, the velocity against the wave's own "
         "peak velocity at z/l0 = 150 (the wave does not reach the last free layer in the record).", "",
         "| Da/delta | seed | z/l0 | t_cut (ms) | drift (m) | drift / Delta | max abs velocity (m/s) | / wave velocity |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    worst = 0.0
    worst_v = 0.0
    for k in sorted(bp, key=float):
        for e in bp[k]["runs"]:
            w = e["wave"]
            for r in w["rest"]:
                a = abs(r["drift"]) / w["source_shift"]
                b = r["max_velocity"] / r["wave_velocity"]
                worst, worst_v = max(worst, a), max(worst_v, b)
                L.append(f"| {k} | {e['seed']} | {r['z_over_l0']:g} | {1e3 * r['t_cut']:.4g} | {r['drift']:.3g} | "
                         f"{a:.2g} | {r['max_velocity']:.3g} | {b:.2g} |")
    if mono:
        for r in mono["rest"]:
            L.append(f"| 0 | - | {r['z_over_l0']:g} | {1e3 * r['t_cut']:.4g} | {r['drift']:.3g} | "
                     f"{abs(r['drift']) / mono['source_shift']:.2g} | {r['max_velocity']:.3g} | "
                     f"{r['max_velocity'] / r['wave_velocity']:.2g} |")
    L.append("")
    L.append(f"Largest over the polydisperse runs: drift {worst:.2g} Delta, velocity {worst_v:.2g} of the wave's, "
             f"{verdict_at_rest(worst, worst_v)}.")
    rows = [(k, e, r) for k in sorted(bp, key=float) for e in bp[k]["runs"] for r in e["wave"]["rest"]
            if r.get("accel") is not None]
    if rows:
        sh = rows[0][1]["wave"]["source_shift"]
        at150 = [(k, e, r) for k, e, r in rows if r["z_over_l0"] == rows[0][2]["z_over_l0"]]
        acc = [abs(r["accel"]) for _, _, r in at150]
        bound = [r["accel_bound"] / sh for _, _, r in at150]
        meas = [r["max_displacement"] / sh for _, _, r in at150]
        within = all(r["max_displacement"] <= r["accel_bound"] for _, _, r in rows)
        ratio = [r["max_displacement"] / r["accel_bound"] for _, _, r in rows if r["accel_bound"] > 0]
        nonlin = max(r["accel_nonlinear"] for _, _, r in at150)
        st1 = [e["cost"]["stage1_ratio"] for k, e, _ in at150 if e.get("cost")]
        L.append(f"What moves the receiver side: the deck zeroes every velocity before the wave (`velocity all set 0 0 0` "
                 "in examples/polydisperse/in.polydisperse, after the relaxation), so the relaxation's residual kinetic "
                 "energy does not carry over into the wave run. What does is its residual force imbalance, the "
                 "potential energy not yet relaxed: every layer starts from rest with an acceleration. Measured from the "
                 f"first {1e6 * RESET_FIT_TIME:g} us of each record, long before any wave can arrive: at z/l0 = "
                 f"{at150[0][2]['z_over_l0']:g} v = a t to {nonlin:.2g} of v, |a| = {min(acc):.2g} .. "
                 f"{max(acc):.2g} m/s^2. Its scale over the time before the front is a t_cut^2/2 (a mode starting "
                 "from rest with acceleration a moves by a (1 - cos omega t)/omega^2 <= a t^2/2): "
                 f"{min(bound):.2g} .. {max(bound):.2g} Delta there, and the largest measured displacement before "
                 f"t_cut is {min(meas):.2g} .. {max(meas):.2g} Delta, "
                 + ("below it in every run, at z/l0 = 150 and at the last free layer" if within
                    else "not below it in every run")
                 + f" ({min(ratio):.2g} .. {max(ratio):.2g} of it).")
        rel = result.get("relaxation")
        if rel and any(m.get("reset_accel") for m in rel["methods"]):
            parts = []
            for m in rel["methods"]:
                ra = m.get("reset_accel")
                if ra:
                    parts.append(f"{ra['rms']:.2g} m/s^2 (contact damping {m['gamma']:g}, drag {m['drag']:g} kg/s; "
                                 f"E_kin/E_pot {m['cost']['final_ratio']:.2g} at the end)")
            L.append("The relaxation study shows that the relaxation sets this imbalance: the same packing relaxed five "
                     f"ways, each run then records {1e6 * RESET_FIT_TIME:g} us of the wave, which reach no layer beyond "
                     f"z/l0 = {RESET_FIRST_LAYER:g}; the rms acceleration of layers {RESET_FIRST_LAYER:g} .. 198 after "
                     "the reset is " + "; ".join(parts) + ". The three runs that reach 1e-12 differ by a factor "
                     + f"{_ratio_spread([m for m in rel['methods'] if m.get('reset_accel') and m['cost']['final_ratio'] < 1e-11]):.3g}"
                     + " in it at the same E_kin/E_pot, so E_kin/E_pot is a proxy of the imbalance, not its measure; "
                     "relaxing further lowers both. No run stops at the paper's 1e-7 (the polydisperse runs reach "
                     + (f"{min(st1):.2g} .. {max(st1):.2g} there and relax on" if st1 else "it and relax on")
                     + "), so the drift a wave started there would have is not measured here.")
    L.append("")
    return L


def _late_rate_text(default, drag_only, beta, w_s, m, kn) -> str:
    """Why the default's late-decade fit is below its prediction: the fit window and the
    oscillating local rate, against the rate over the whole of stage 2."""
    win = default.get("late_window") or {}
    loc = default.get("stage2_local_rates") or []
    st2 = default.get("stage2_rate")
    pred = default.get("predicted_late_rate")
    if not (win and loc and st2 and pred):
        return ""
    out = (f"The measured value is the fit over the last decade, which here is {win['rows']} thermo rows over "
           f"{win['steps']:.0f} steps, while the local rate between consecutive rows of stage 2 oscillates between "
           f"{min(loc):.3g} and {max(loc):.3g} 1/s (" + ", ".join(f"{x:.3g}" for x in loc) + "); over the whole of "
           f"stage 2 (from the 1e-7 halt at step {default['cost']['stage1_steps']} to step "
           f"{default['cost']['total_steps']}, ln of the two halts' E_kin/E_pot over the time) it is "
           f"{st2:.4g} 1/s, the prediction to {_p(_pct(st2, pred), 2)}. So the -"
           f"{abs(_pct(default['late_rate'], pred)):.2g} % of the last-decade fit is its short window on an "
           "oscillating decay, not the mode: with beta/omega_1 = "
           f"{beta / w_s:.4g} the shear fundamental is underdamped and decays at 2 beta whatever omega_1 is; the "
           "fit would give the measured value only for an overdamped omega_1 of "
           f"{_omega_for_rate(default['late_rate'], beta):.5g} 1/s, "
           f"{_p(_pct(_omega_for_rate(default['late_rate'], beta), w_s), 2)} from the network's.")
    if drag_only and drag_only.get("stage2_local_rates"):
        dl = drag_only["stage2_local_rates"]
        out += (f" With drag alone the local rates are steady, {min(dl):.4g} .. {max(dl):.4g} 1/s, and its "
                f"last-decade fit ({_f(drag_only.get('late_rate'), 4)}) and stage-2 rate "
                f"({_f(drag_only.get('stage2_rate'), 4)}) agree with its prediction "
                f"({_f(drag_only.get('predicted_late_rate'), 4)}).")
    return out


def _omega_for_rate(rate: Optional[float], beta: float) -> Optional[float]:
    """omega_1 (1/s) of an overdamped mode whose energy decays at ``rate`` under the damping
    rate beta: 2 (beta - sqrt(beta^2 - omega^2)) = rate."""
    if rate is None or not 0 < rate < 2 * beta:
        return None
    r = rate / 2
    return float(np.sqrt(beta**2 - (beta - r) ** 2))


def _ratio_spread(methods) -> float:
    """Largest over smallest rms post-reset acceleration of the given relaxation methods."""
    v = [m["reset_accel"]["rms"] for m in methods if m.get("reset_accel")]
    return max(v) / min(v) if v and min(v) > 0 else float("nan")


def _relaxation_rates_text(result: Mapping[str, object]) -> List[str]:
    """The late decay rates and the energy the relaxation removes."""
    rel = result.get("relaxation")
    L: List[str] = []
    L.append("Late decay rate: the slope of -ln(E_kin/E_pot) against time over the last decade of the relaxation "
             "(the thermo rows within a factor 10 of the last, every 2000 steps and at each halt); predicted: the "
             "energy decay rate of the slowest mode of the method's relaxed column (the slowest extended eigenmode "
             "of its contact network, below; the static-modulus estimate for a capped run, whose network at the cap "
             "has loose particles as its slowest modes), which a capped run has not reached. Loop time: the "
             "'Loop time' of the relaxation's halted `run`s (stage 1 to 1e-7, stage 2 on to 1e-12), without the "
             "setup and the `run 0` after each. Layer acceleration: the slope of the layers' v_z over the first "
             f"{1e6 * RESET_FIT_TIME:g} us of the run's wave record, layers {RESET_FIRST_LAYER:g} .. 198 (the wave is "
             "not there yet), after the deck's velocity reset: the residual force imbalance the relaxation leaves.")
    cd = next((x for x in rel["methods"] if x["drag"] == 0 and x["gamma"] > 0), None)
    if cd and cd.get("predicted_late_rate") and rel.get("dt_md"):
        need = np.log(cd["cost"]["final_ratio"] / 1e-12) / cd["predicted_late_rate"] / rel["dt_md"]
        L.append(f"With contact damping only, the slowest mode decays at {cd['predicted_late_rate']:.3g} 1/s: from "
                 f"its {cd['cost']['final_ratio']:.2g} at the cap to 1e-12 would take another {need:.2g} steps "
                 "(derived).")
    und = next((x for x in rel["methods"] if x["drag"] == 0 and x["gamma"] == 0), None)
    default = next((x for x in rel["methods"] if x["drag"] > 0 and x["gamma"] > 0), None)
    if und and default and und["cost"].get("initial_epot") is not None and default["cost"].get("final_epot"):
        released = und["cost"]["initial_epot"] - default["cost"]["final_epot"]
        L.append(f"Undamped, the energy released by the sizing (E_pot at the start {und['cost']['initial_epot']:.4g} J "
                 f"minus the relaxed {default['cost']['final_epot']:.4g} J = {released:.3g} J) stays in the "
                 f"vibrations, shared evenly between kinetic and potential energy in a harmonic network: "
                 f"E_kin = {released / 2:.3g} J expected, {und['cost']['mean_ekin']:.3g} J measured (mean over "
                 "the run), hence the plateau of E_kin/E_pot; it never relaxes.")
    return L


def _relaxation_wave_text(result: Mapping[str, object]) -> List[str]:
    """The relaxed packing against the wave it carries."""
    rel = result.get("relaxation")
    und = next((x for x in rel["methods"] if x["drag"] == 0 and x["gamma"] == 0), None)
    default = next((x for x in rel["methods"] if x["drag"] > 0 and x["gamma"] > 0), None)
    L: List[str] = []
    w = rel.get("wave")
    if w and default:
        dc = default["cost"]
        same = "the same" if (w["relax_steps"] == dc["total_steps"] and w["stage1_steps"] == dc["stage1_steps"]) \
            else f"other ({w['stage1_steps']} and {w['relax_steps']})"
        L.append("")
        mod = w.get("wave_modify_share")
        cost = verdict_relaxation_cost(
            [("to the paper's 1e-7", dc["stage1_steps"]), ("to 1e-12", dc["total_steps"])], w["steps"],
            [("to the paper's 1e-7", dc["stage1_time"]), ("to 1e-12", dc["total_time"])], w["time"])
        und_text = ""
        if und is not None:
            uc = und["cost"]
            und_text = (" Undamped, the relaxation "
                        + (f"reaches 1e-7 in {uc['stage1_steps']} steps." if uc["reached_paper"] else
                           f"does not reach 1e-7 in its {uc['stage1_steps']} steps (capped; E_kin/E_pot "
                           f"{uc['final_ratio']:.2g} at the end)."))
        L.append(f"The wave run itself (Da = 2 delta, seed 4711, polydisperse study, the same packing as the default "
                 f"method, relaxed in {same} numbers of steps): {w['steps']} steps and {w['time']:.3g} s of loop time. "
                 f"The default relaxation (table) takes {dc['stage1_steps']} steps and {dc['stage1_time']:.3g} s to the "
                 f"paper's 1e-7, {dc['total_steps']} steps and {dc['total_time']:.3g} s to 1e-12 (stages 1 and 2: "
                 f"{dc['stage1_time']:.3g} s + {dc['stage2_time']:.3g} s). Against the wave run, {cost}." + und_text
                 + f" Per step, the wave run's loop time is {w['time'] / w['steps'] * 1e3:.3g} ms against the "
                 f"relaxation's {dc['total_time'] / dc['total_steps'] * 1e3:.3g} ms "
                 f"({w['time'] / w['steps'] / (dc['total_time'] / dc['total_steps']):.2g} times; the wave run records "
                 "the layers and the contact census every sample"
                 + (f", {100 * mod:.0f} % of its loop time in fixes and computes (Modify)" if mod is not None else "")
                 + "), and loop times of different runs on the 2 shared cores differ with the load.")
    return L


def _relaxation_modes_text(result: Mapping[str, object]) -> List[str]:
    """The slow modes of the relaxation."""
    rel = result.get("relaxation")
    L: List[str] = []
    md = rel.get("modes")
    default = next((x for x in rel["methods"] if x["drag"] > 0 and x["gamma"] > 0), None)
    if md and default:
        m, kn = md["mass"], md["kn"]
        gd, gc = default["drag"], default["gamma"]
        drag_only = next((x for x in rel["methods"] if x["drag"] > 0 and x["gamma"] == 0), None)
        contact_only = next((x for x in rel["methods"] if x["drag"] == 0 and x["gamma"] > 0), None)
        w_s = md.get("omega1_network") or md.get("omega1_S_relaxed", md["omega1_S_ordered"])
        L.append("")
        beta = gd / (2 * m)

        def regime(omega1):
            q = beta / omega1
            word = "near critical" if 0.8 <= q <= 1.25 else ("overdamped" if q > 1.25 else "underdamped")
            return f"{word}, beta/omega_1 = {q:.2f}"

        w_p = md.get("omega1_P_network") or md.get("omega1_P_relaxed") or md["omega1_P_ordered"]
        text = (f"What makes the default fast. The column with both ends held is a chain of {md['n_gaps']} layer "
                f"gaps; its slowest modes are the fundamentals omega_1 = omega0 sin(pi/(2 x {md['n_gaps']})): "
                f"{md['omega1_P_ordered']:.4g} 1/s (P) and {md['omega1_S_ordered']:.4g} 1/s (shear) in the ordered "
                f"packing; in the relaxed 2 delta packing, from its static moduli (omega_1 = V pi/span), "
                f"{_f(md.get('omega1_P_relaxed'))} and {_f(md.get('omega1_S_relaxed'))} 1/s, and as the slowest "
                f"eigenmodes of its contact network with the ends held "
                + (", ".join(f"{w_:.5g} ({ax})" for w_, ax in zip(default["network_modes"]["omega"][:3],
                                                                 default["network_modes"]["axis"][:3]))
                   if default.get("network_modes") else "n/a")
                + " 1/s (axis of the motion; extended over the column, participation "
                + (f"{min(default['network_modes']['participation'][:3]):.2f}" if default.get("network_modes") else "n/a")
                + "). A drag gamma_d damps "
                f"every mode at beta = gamma_d/(2 m); the default {gd:g} kg/s (m/gamma_d = {m / gd:.3g} s) gives "
                f"beta = {beta:.4g} 1/s: for the P fundamental {regime(w_p)} (critical drag 2 m omega_1 = "
                f"{2 * m * w_p:.3g} kg/s), for the shear fundamental {regime(w_s)} (critical "
                f"{2 * m * w_s:.3g} kg/s). The slowest root, beta - sqrt(beta^2 - omega_1^2) when "
                f"overdamped and beta otherwise, sets the late decay of E_kin: predicted "
                f"{default['predicted_late_rate']:.4g} 1/s, measured {_f(default['late_rate'], 3)} 1/s (table). "
                + _late_rate_text(default, drag_only, beta, w_s, m, kn)
                + " "
                f"A contact dashpot gamma_c adds gamma_c omega^2/(2 kn) "
                f"to beta: {gc:g} kg/s gives {gc * md['omega0_P'] ** 2 / (2 * kn):.3g} 1/s at the P zone edge "
                f"(omega0 = {md['omega0_P']:.4g} 1/s) but {gc * w_s ** 2 / (2 * kn):.2g} 1/s on the shear "
                "fundamental, so alone it leaves the long modes ringing")
        if contact_only:
            text += f" (E_kin/E_pot still {contact_only['cost']['final_ratio']:.2g} at the cap)"
        text += ", and with the drag it only speeds up the fast modes, which are not the bottleneck"
        if drag_only:
            text += (f": drag alone needs {drag_only['cost']['total_steps']} steps to 1e-12, with the contact "
                     f"damping {default['cost']['total_steps']} "
                     f"({_p(_pct(default['cost']['total_steps'], drag_only['cost']['total_steps']))})")
        text += "."
        stronger = [x for x in rel["methods"] if x["drag"] > gd and x["gamma"] > 0]
        for x in stronger:
            text += (f" A stronger drag, {x['drag']:g} kg/s (beta/omega_1 = {x['drag'] / (2 * m) / w_s:.2f} for "
                     f"the shear fundamental), overdamps it and needs {x['cost']['total_steps']} steps "
                     f"({_p(_pct(x['cost']['total_steps'], default['cost']['total_steps']))} against the default); "
                     f"its late rate, {_f(x.get('late_rate'), 4)} 1/s, is the overdamped slow root "
                     f"{_f(x.get('predicted_late_rate'), 4)} 1/s to {_p(_pct(x.get('late_rate'), x.get('predicted_late_rate')), 2)}.")
        L.append(text)
    return L


def _relaxation_text(result, fig) -> List[str]:
    rel = result.get("relaxation")
    if not rel:
        return []
    L = ["### Relaxation cost (section 2.2 A)", ""]
    if "polydisperse_relaxation.png" in fig:
        L += [f"![E_kin/E_pot during the relaxation]({fig['polydisperse_relaxation.png']})", ""]
    L += ["| contact damping (kg/s) | drag (kg/s) | steps to 1e-7 | loop time (s) | steps to 1e-12 | loop time (s), "
          "stages 1 + 2 | E_kin/E_pot at the end | late decay rate (1/s) | its fit: thermo rows, steps | predicted | "
          "layer acceleration after the velocity reset, rms (m/s^2) |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in rel["methods"]:
        c = m["cost"]
        if c["reached_paper"]:
            s1 = f"{c['stage1_steps']}"
            t1 = f"{c['stage1_time']:.3g}"
        else:
            s1 = f"not reached in {c['stage1_steps']}"
            t1 = f"{c['stage1_time']:.3g}"
        reached2 = c["final_ratio"] < 1e-12 * 1.0001
        s2 = f"{c['total_steps']}" if reached2 else "-"
        t2 = f"{c['total_time']:.3g}" if reached2 else "-"
        late = m.get("late_rate")
        win = m.get("late_window") or {}
        ra = m.get("reset_accel")
        L.append(f"| {m['gamma']:g} | {m['drag']:g} | {s1} | {t1} | {s2} | {t2} | {c['final_ratio']:.3g} | "
                 f"{_f(late, 3) if reached2 else 'n/a (capped)'} | "
                 + (f"{win['rows']}, {win['steps']:.0f}" if win and reached2 else "-") + " | "
                 f"{_f(m.get('predicted_late_rate'), 3)} | {'-' if not ra else format(ra['rms'], '.3g')} |")
    L.append("")
    L += _relaxation_rates_text(result)
    L += _relaxation_wave_text(result)
    L += _relaxation_modes_text(result)
    L.append("")
    return L
