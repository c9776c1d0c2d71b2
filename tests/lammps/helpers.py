"""Helpers for the LAMMPS-level tests of pair_style gran/hooke/stickslip.

- read_dump(): LAMMPS text dumps (custom or local) as numpy arrays per snapshot.
- ReferenceContact and PaperOrderContact: Python versions of the tangential law of
  Mouraille & Luding 2006, eqs. 2-8 (written from the paper, not from
  src/contact_law.h), stepped over the same kinematics as a LAMMPS run.
- thermo(): the thermo table of the last run in a LAMMPS log text.
"""
import math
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
    """Thermo table of one run in a LAMMPS log/screen text: {column: array}."""
    tables = []
    lines = log_text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].split()[:1] == ["Step"]:
            names = lines[i].split()
            rows = []
            i += 1
            while i < len(lines) and not lines[i].startswith("Loop time"):
                parts = lines[i].split()
                if len(parts) == len(names):
                    try:
                        rows.append([float(p) for p in parts])
                    except ValueError:
                        pass    # a warning line inside the table
                i += 1
            arr = np.array(rows)
            tables.append({name: arr[:, k] for k, name in enumerate(names)})
        i += 1
    return tables[run_index]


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
    mud f_n exactly, a tie that this reading resolves as static."""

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
