"""Helpers for the LAMMPS-level tests of pair_style gran/hooke/stickslip.

- read_dump(): LAMMPS text dumps (custom or local) as numpy arrays per snapshot.
- ReferenceContact and PaperOrderContact: Python versions of the tangential law of
  Mouraille & Luding 2006, eqs. 2-8 (written from the paper, not from
  src/contact_law.h), stepped over the same kinematics as a LAMMPS run.
- ReferenceCluster: many spheres in a periodic cube with eqs. 1-8 per contact
  (one of the laws above each), integrated as fix nve/sphere does.
- thermo(): the thermo table of the last run in a LAMMPS log text.
"""
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


def read_dump(path):
    """Snapshots of a LAMMPS text dump: a list of (timestep, {column: array}).

    Works for `dump custom` (ITEM: ATOMS ...) and `dump local` (ITEM: ENTRIES ...);
    rows are kept in file order (use dump_modify sort id for atoms)."""
    text = Path(path).read_text()
    snaps = []
    for block in text.split("ITEM: TIMESTEP\n")[1:]:
        lines = block.splitlines()
        step = int(lines[0])
        count = int(lines[2])
        head = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS")
                    or l.startswith("ITEM: ENTRIES"))
        names = lines[head].split()[2:]
        rows = [l.split() for l in lines[head + 1:head + 1 + count]]
        data = np.array(rows, dtype=float).reshape(count, len(names))
        snaps.append((step, {name: data[:, k] for k, name in enumerate(names)}))
    return snaps


def thermo(log_text, run_index=-1):
    """Thermo table of one run in a LAMMPS log/screen text: {column: array} (granwave.logs)."""
    from granwave import logs

    return logs.thermo(log_text, run_index)


def _norm(v):
    return math.sqrt(float(np.dot(v, v)))


@dataclass
class _Contact:
    """Coefficients and stored history (spring, stick/slip state) of one
    contact of the Python references below."""

    kt: float
    gammat: float
    mus: float
    mud: float
    dt: float
    spring: np.ndarray = field(default_factory=lambda: np.zeros(3))
    sliding: bool = False

    def rotated_spring(self, n):
        """Eq. 2: the stored spring in the plane normal to n, its length kept."""
        xi = self.spring
        length = _norm(xi)
        if length > 0.0:
            star = xi - n * np.dot(n, xi)
            xi = star * (length / _norm(star)) if _norm(star) > 0 else np.zeros(3)
        return xi


@dataclass
class ReferenceContact(_Contact):
    """One contact stepped with the paper's tangential law (eqs. 2-8).

    The force and the spring refer to particle i of the pair (n from j to i).
    kt, gammat, mus, mud as in pair_coeff (gammat absolute, kg/s).

    One step at time t, with v_t the surface velocity LAMMPS has at that force
    evaluation (velocity Verlet: the half-step velocity v(t - dt/2), i.e. the
    velocity of the step that ends at t):
    rotate the stored spring into the tangential plane keeping its length
    (eq. 2) and move it on with the surfaces over that step (eq. 6), giving the
    spring xi at t; test force f_o = -kt xi - gammat v_t (eq. 5); static while
    |f_o| <= mus |f_n|, sliding while |f_o| > mud |f_n| (selection rules after
    eq. 5); static: f_t = f_o and xi is stored; sliding: f_t = mud |f_n| t with
    t = f_o/|f_o| (eq. 8) and xi' = -(mud |f_n| t + gammat v_t)/kt is stored
    (eq. 7).  Adding the eq. 6 increment before eq. 5, rather than after it for
    the next step, is what the half-step velocities require (the spring force is
    not one step late) and it settles the tie eq. 7 leaves after a sliding step.
    """

    margin: float = math.inf    # closest relative approach of |f_o| to its limit

    def step(self, n, vt, fn, update=True):
        """Force on i for unit normal n, tangential velocity vt, normal force fn.
        update=False is a LAMMPS setup (run 0, start of a run): the velocities
        are full-step ones, no step ends here, and the spring and state are
        left alone."""
        n = np.asarray(n, float)
        vt = np.asarray(vt, float)
        xi = self.rotated_spring(n)                           # eq. 2
        if update:
            xi = xi + vt * self.dt                            # eq. 6, the step ending at t
        f_o = -self.kt * xi - self.gammat * vt                # eq. 5
        limit = (self.mud if self.sliding else self.mus) * abs(fn)
        size = _norm(f_o)
        if limit > 0:
            self.margin = min(self.margin, abs(size - limit) / limit)
        if size <= limit:                                     # case (1), static
            force, sliding, nxt = f_o, False, xi
        else:                                                 # case (2), sliding
            fd = self.mud * abs(fn)
            t = f_o / size
            force, sliding = fd * t, True                     # eq. 8
            nxt = -(fd * t + self.gammat * vt) / self.kt if self.kt > 0 else np.zeros(3)  # eq. 7
        if update:
            self.spring, self.sliding = nxt, sliding
        return force, sliding


# the per-atom state of a run, by group, as dump custom columns
STATE_FIELDS = {"positions": ["xu", "yu", "zu"], "velocities": ["vx", "vy", "vz"],
                "spins": ["omegax", "omegay", "omegaz"]}


def atom_state(snapshot):
    """{group: (n, 3) array} of a read_dump snapshot's STATE_FIELDS columns."""
    return {name: np.stack([snapshot[c] for c in cols], axis=1) for name, cols in STATE_FIELDS.items()}


def write_sphere_data(path, x, diameter, density, box, v=None, omega=None, ntypes=1,
                      types=None):
    """A LAMMPS data file for atom_style sphere (orthogonal box [lo, hi] per
    axis), positions, diameters, and optionally velocities and angular
    velocities, written at full precision."""
    count = len(x)
    types = np.ones(count, int) if types is None else types
    lines = ["granwave test configuration", "", f"{count} atoms", f"{ntypes} atom types", ""]
    for k, name in enumerate("xyz"):
        lines.append(f"{box[k][0]!r} {box[k][1]!r} {name}lo {name}hi")
    lines += ["", "Atoms # sphere", ""]
    for i in range(count):
        lines.append(f"{i + 1} {types[i]} {diameter[i]!r} {density!r} "
                     f"{x[i, 0]!r} {x[i, 1]!r} {x[i, 2]!r}")
    if v is not None:
        lines += ["", "Velocities", ""]
        w = np.zeros_like(v) if omega is None else omega
        for i in range(count):
            lines.append(f"{i + 1} " + " ".join(repr(float(c)) for c in (*v[i], *w[i])))
    Path(path).write_text("\n".join(lines) + "\n")


def fcc_positions(cells, spacing):
    """FCC lattice with square x-y layers: cubic cells of side sqrt(2) spacing
    (nearest-neighbour distance `spacing`, layer distance spacing/sqrt(2)).
    Returns (positions, box) for a periodic block of cells = (nx, ny, nz)."""
    side = math.sqrt(2) * spacing
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array(cells)
    grid = np.array([(i, j, k) for i in range(cells[0]) for j in range(cells[1])
                     for k in range(cells[2])], float)
    x = ((grid[:, None, :] + basis[None, :, :]).reshape(-1, 3) + 0.25) * side
    box = [(0.0, float(c * side)) for c in cells]
    return x, box


def fcc_block_script(coeffs, eps=1e-3, radius=None, density=None):
    """Input lines of a fully periodic cubic FCC block (2x2x2 cells, 32 spheres)
    whose 12 neighbours touch at the contact distance d (1 - eps), with
    pair_style gran/hooke/stickslip and the given pair_coeff arguments."""
    from lammps_run import DENSITY, RADIUS
    radius = RADIUS if radius is None else radius
    density = DENSITY if density is None else density
    return f"""
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
lattice custom {math.sqrt(2) * 2 * radius * (1 - eps)!r} a1 1 0 0 a2 0 1 0 a3 0 0 1 &
    basis 0 0 0 basis 0.5 0.5 0 basis 0.5 0 0.5 basis 0 0.5 0.5
region box block 0 2 0 2 0 2
create_box 1 box
create_atoms 1 box
set atom * diameter {2 * radius} density {density}
pair_style gran/hooke/stickslip
pair_coeff * * {coeffs}
neighbor {0.2 * radius} bin
"""


def write_shuffled_data(path, out_path, count, rng):
    """The data file `path` with its `count` Atoms lines in the order of
    rng.permutation (ids kept): the same physics with other floating-point sum
    orders, the scale of round-off for a run."""
    lines = Path(path).read_text().splitlines()
    first = lines.index("Atoms # sphere") + 2
    order = rng.permutation(count)
    lines[first:first + count] = [lines[first + k] for k in order]
    Path(out_path).write_text("\n".join(lines) + "\n")


def assert_within_round_off(base, other, shuffled, label, floor=0.0):
    """`other` differs from `base` by at most 10x the difference of the shuffled
    run (the maximum over the atoms of a random growth scatters by ~2x), itself
    below 1e-8 of the scale; `floor` (relative to the scale) stands in for a
    shuffled difference below it."""
    reference = np.abs(shuffled - base).max()
    scale = np.abs(base).max()
    assert reference < 1e-8 * scale, f"{label}: the shuffled run differs by more than round-off"
    diff = np.abs(other - base).max()
    assert diff <= 10 * max(reference, floor * scale), f"{label}: {diff:.3g} vs round-off scale {reference:.3g}"


@dataclass
class PaperOrderContact(_Contact):
    """One contact stepped in the order the paper lists eqs. 2-8, read
    literally (section 2.1): rotate the spring xi' of the last step into the
    tangential plane (eq. 2); the test force f_o = -kt xi - gammat v_t (eq. 5);
    static while |f_o| <= mus f_n, then f_t = f_o and the spring is
    incremented for the next step, xi' = xi + v_t dt (eq. 6); sliding while
    |f_o| > mud f_n, then f_t = mud f_n t, t = f_o/|f_o| (eq. 8), and
    xi' = -(mud f_n t + gammat v_t)/kt (eq. 7); a sliding contact whose test
    force drops to |f_o| <= mud f_n is static again.

    Two choices of pair_style gran/hooke/stickslip differ from this reading
    (doc/pair_gran_hooke_stickslip.rst, "Time stepping"): it adds the eq. 6
    increment of the step before eq. 5, so its spring force is kt v_t dt
    ahead in a sticking contact; and a sliding contact that is driven on
    therefore stays sliding, where here the test force after eq. 7 equals
    mud f_n exactly, a tie that this reading resolves as static.  A third
    documented difference ("Coulomb limits" of the pair doc): the style's
    limits are mu |f_n|, the paper's mu f_n, which differ where a dashpot
    makes f_n attractive; this reading keeps the paper's f_n."""

    def step(self, n, vt, fn, update=True):
        n = np.asarray(n, float)
        vt = np.asarray(vt, float)
        xi = self.rotated_spring(n)                           # eq. 2
        f_o = -self.kt * xi - self.gammat * vt                # eq. 5
        size = _norm(f_o)
        fs, fd = self.mus * fn, self.mud * fn
        sliding = size > fd if self.sliding else size > fs    # the selection rules
        if not sliding:
            force, nxt = f_o, xi + vt * self.dt               # case (1), eq. 6
        else:
            t = f_o / size
            force = fd * t                                    # eq. 8
            nxt = -(fd * t + self.gammat * vt) / self.kt if self.kt > 0 else np.zeros(3)  # eq. 7
        if update:
            self.spring, self.sliding = nxt, sliding
        return force, sliding


def _cross(a, b):
    """Row-wise cross product of (M, 3) arrays (np.cross, spelled out)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


class ReferenceCluster:
    """Spheres in a periodic cube with the contact law of Mouraille & Luding 2006
    (eqs. 1-8), integrated as LAMMPS' fix nve/sphere does: a Python many-body
    reference for pair_style gran/hooke/stickslip, written from the paper and
    doc/pair_gran_hooke_stickslip.rst (not from src/contact_law.h).

    x, v, omega: (N, 3) positions (m), velocities (m/s), angular velocities
    (rad/s); radius: (N,) in m; density in kg/m^3, the mass m = 4/3 pi a^3 rho as
    read_data sets it; length: side of the periodic cube (m), more than twice the
    largest a_i + a_j, so that only the nearest image of a pair can touch;
    kn (N/m), gamman (kg/s): eq. 1; tangential(): a new contact's tangential
    law, e.g. functools.partial(ReferenceContact, kt=..., gammat=..., mus=...,
    mud=..., dt=dt), stepped once per evaluation (its step(n, v_t, f_n, update)).

    Every pair i < j (0-based indices) with delta = a_i + a_j - r > 0 is a
    contact, n = (r_i - r_j)/r (nearest image), f_n = kn delta + gamman
    delta_dot with delta_dot = -(v_i - v_j).n (eq. 1); the surface velocity
    v_ij = v_i - v_j + a_i n x omega_i + a_j n x omega_j and v_t its part
    normal to n (eqs. 4, 3: lever arms equal to the radii); the law returns f_t
    on i; i receives f_n n + f_t and torque -a_i n x f_t, j the opposite force
    and -a_j n x f_t.  A contact's history (the law object) is created static
    with zero spring and dropped when the pair separates.

    Time stepping (fix nve/sphere, units si, moment of inertia 0.4 m a^2):
    the constructor evaluates the forces as LAMMPS' setup does (full-step
    velocities, update=False: no history changes); each step() is
    v += dt/2 f/m, x += dt v, omega += dt/2 torque/(0.4 m a^2), forces with
    update=True (half-step velocities, as the law's documented order expects),
    v += dt/2 f/m, omega += dt/2 torque/(0.4 m a^2).

    After every evaluation: `touching` (pairs in contact), `sliding_pairs`
    (pairs whose stored state is sliding; after the setup that is the state
    before it, as the contact census of the pair doc counts it),
    `contact_count`; over the steps after the setup: `formed`, `broken` (pairs
    that touch and did not at the evaluation before, and the reverse),
    `restuck` (sliding -> static of a lasting contact), `ever_slid` (pairs
    that slid at least once), `margin` (closest approach of any test force
    to the Coulomb limit it was tested against, | |f_o| - mu |f_n| |, in N,
    from the `margin` of ReferenceContact; inf with a law that does not
    record one), `gap` (closest approach of any pair's |delta| to 0, m).
    Round-off decides neither a branch nor a contact while these stay far
    above the round-off of the forces and positions.
    """

    def __init__(self, x, v, omega, radius, density, length, kn, gamman, tangential, dt):
        self.x = np.array(x, float)
        self.v = np.array(v, float)
        self.omega = np.array(omega, float)
        self.radius = np.array(radius, float)
        self.mass = 4.0 * math.pi / 3.0 * self.radius**3 * density
        self.length = float(length)
        assert 2 * self.radius.max() < self.length / 2, "a pair could touch through two images"
        self.kn, self.gamman, self.tangential, self.dt = kn, gamman, tangential, dt
        self.i, self.j = np.triu_indices(len(self.x), 1)
        self.contacts = {}
        self.touching = set()
        self.formed = self.broken = self.restuck = 0
        self.ever_slid = set()
        self.margin = self.gap = math.inf
        self.force, self.torque = self._forces(update=False)    # LAMMPS' setup

    def _forces(self, update):
        i, j = self.i, self.j
        d = self.x[i] - self.x[j]
        d -= self.length * np.round(d / self.length)                     # nearest image
        r = np.sqrt(np.einsum("ck,ck->c", d, d))
        radsum = self.radius[i] + self.radius[j]
        self.gap = min(self.gap, float(np.abs(radsum - r).min()))
        touch = r < radsum
        keys = list(zip(i[touch].tolist(), j[touch].tolist()))
        now = set(keys)
        if update:
            for key in [key for key in self.contacts if key not in now]:
                del self.contacts[key]                                   # separated: history dropped
            self.formed += len(now - self.touching)
            self.broken += len(self.touching - now)
        self.touching = now
        ci, cj = i[touch], j[touch]
        n = d[touch] / r[touch, None]
        vrel = self.v[ci] - self.v[cj]
        fn = self.kn * (radsum[touch] - r[touch]) \
            - self.gamman * np.einsum("ck,ck->c", vrel, n)                # eq. 1
        vij = vrel + self.radius[ci, None] * _cross(n, self.omega[ci]) \
            + self.radius[cj, None] * _cross(n, self.omega[cj])           # eq. 4
        vt = vij - n * np.einsum("ck,ck->c", n, vij)[:, None]             # eq. 3
        ft = np.zeros_like(n)
        for c, key in enumerate(keys):
            law = self.contacts.get(key)
            if law is None:
                law = self.tangential()
                if update:
                    self.contacts[key] = law
            was = law.sliding
            limit = (law.mud if was else law.mus) * abs(fn[c])
            law.margin = math.inf     # ReferenceContact records this evaluation's |(|f_o| - limit)|/limit
            ft[c], _ = law.step(n[c], vt[c], fn[c], update=update)       # eqs. 2, 5-8
            if limit > 0:
                self.margin = min(self.margin, law.margin * limit)
            if update and law.sliding:
                self.ever_slid.add(key)
            if update and was and not law.sliding:
                self.restuck += 1
        stored = [self.contacts.get(key) for key in keys]
        self.sliding_pairs = {key for key, law in zip(keys, stored) if law is not None and law.sliding}
        self.contact_count = len(keys)
        pair = fn[:, None] * n + ft
        arm = -_cross(n, ft)
        f = np.zeros_like(self.x)
        t = np.zeros_like(self.x)
        np.add.at(f, ci, pair)
        np.add.at(f, cj, -pair)
        np.add.at(t, ci, self.radius[ci, None] * arm)
        np.add.at(t, cj, self.radius[cj, None] * arm)
        return f, t

    def step(self):
        """One velocity-Verlet step of fix nve/sphere (dtf = dt/2, inertia 0.4)."""
        dtf = 0.5 * self.dt
        dtfm = (dtf / self.mass)[:, None]
        dtirotate = (dtf / 0.4 / (self.radius**2 * self.mass))[:, None]
        self.v += dtfm * self.force
        self.x += self.dt * self.v
        self.omega += dtirotate * self.torque
        self.force, self.torque = self._forces(update=True)
        self.v += dtfm * self.force
        self.omega += dtirotate * self.torque

    def trajectory(self, steps):
        """Run `steps` steps; the setup and every step as a dump would show them:
        {x, v, omega, f, torque: (steps + 1, N, 3) arrays; sliding: list of sets
        of pairs; contacts: (steps + 1,) counts}."""
        names = {"x": "x", "v": "v", "omega": "omega", "f": "force", "torque": "torque"}
        out = {k: [getattr(self, a).copy()] for k, a in names.items()}
        out["sliding"], out["contacts"] = [set(self.sliding_pairs)], [self.contact_count]
        for _ in range(steps):
            self.step()
            for k, a in names.items():
                out[k].append(getattr(self, a).copy())
            out["sliding"].append(set(self.sliding_pairs))
            out["contacts"].append(self.contact_count)
        return {k: (v if k == "sliding" else np.array(v)) for k, v in out.items()}


def chain_at_samples(chain, steps_per_sample, nsamples):
    """A layer chain's displacements chain[step, layer] (granwave.chain, the run's MD
    step) at the run's samples 0 .. nsamples-1, read half a step later: fix
    wave/source shifts the source at the first position update, the chain before
    the first forces, so the packing's response lags by dt/2.  Linear interpolation
    between the chain's steps (error (dt/2)^2 |u''|/8, second order in dt)."""
    steps = chain.shape[0] - 1
    t = np.arange(nsamples) * steps_per_sample - 0.5    # in chain steps
    i = np.clip(np.floor(t).astype(int), 0, steps - 1)
    w = (t - i)[:, None]
    return np.where(t[:, None] < 0, 0.0, (1 - w) * chain[i] + w * chain[i + 1])


def lammps_tsuji_alpha(e):
    """alpha(e) of LAMMPS' tsuji damping (src/GRANULAR/gran_sub_mod_damping.cpp),
    its polynomial fit of Tsuji et al. 1992."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4 - 18.022 * e**5
            + 4.8218 * e**6)


def granular_restitution(alpha):
    """The e to give pair_style granular's tsuji damping for a given alpha (the
    polynomial falls monotonically from 1.2728 at e = 0 to 3e-4 at e = 1)."""
    from scipy.optimize import brentq
    return brentq(lambda e: lammps_tsuji_alpha(e) - alpha, 0.0, 1.0, xtol=1e-16, rtol=4 * np.finfo(float).eps)


def reported_tsuji_alpha(log):
    """The alpha of gran/hertz/stickslip's setup report, type-pair line (17 digits)."""
    found = re.findall(r"Tsuji alpha = ([-+0-9.eE]+)\)", log)
    assert found, "the setup report names no Tsuji alpha"
    return float(found[0])
