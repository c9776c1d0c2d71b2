"""``granwave pack``: a random packing under isotropic pressure, made wave-ready.

Runs examples/packing/in.pack (the deck documents its stages and criteria) through
LAMMPS' Python module in a process of its own (granwave.sweep_run: the deck's one
pair style is then instance 0, whose contact history a later reader of the restart
file finds), then adds to the deck's metadata file ``packing.txt`` what needs the
contact network as a whole: rattlers and the coordination without them, the
measured size distribution, and the pair style's critical time step estimate.
doc/packing.md describes inputs, outputs and errors.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Dict, Optional, Sequence

import numpy as np

# a rattler has fewer contacts than can hold it: d + 1 = 4 normal forces without friction,
# 2 with friction (two forces along the chord through both contacts, inside the friction
# cones, balance a sphere); removing one lowers its neighbours' counts, so the rule is
# applied until no particle changes.  The d + 1 rule applied to a frictional packing
# (Z about 4.7 at mu = 0.4) removes every particle.
RATTLER_MIN_CONTACTS = 4
RATTLER_MIN_CONTACTS_FRICTION = 2

# -var names of the deck and the command-line options that set them
_DECK_VARS = ("law", "n", "dist", "spread", "diameter", "density", "kn", "kt", "mus", "mud", "mu_prep",
              "gamman", "gammat", "e", "xgammat", "e_prep", "pressure", "aspect", "slab", "seed", "phi0",
              "dt", "dt_fraction", "rate_fraction", "tau_cross", "p_tol", "f_tol", "ke_tol", "max_steps",
              "check_every", "static_steps", "max_overlap")


class PackError(RuntimeError):
    """A packing that could not be made; the message says why (and how far it got)."""


def default_deck() -> Path:
    return Path(__file__).resolve().parents[2] / "examples" / "packing" / "in.pack"


def read_metadata(path) -> Dict[str, str]:
    """``key value`` lines (record.lmp's run.txt style) as a dict of strings."""
    meta: Dict[str, str] = {}
    for line in Path(path).read_text().splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2:
            meta[parts[0]] = parts[1].strip()
    return meta


def write_metadata(path, values, mode: str = "w") -> None:
    """``key value`` lines of read_metadata (floats to 10 digits); mode "a" appends."""
    with open(path, mode) as fh:
        for key, value in values.items():
            fh.write(f"{key} {value:.10g}\n" if isinstance(value, float) else f"{key} {value}\n")


def read_dump(path):
    """(column names, array) of a one-snapshot LAMMPS text dump (custom or local)."""
    lines = Path(path).read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("ITEM: ATOMS") or line.startswith("ITEM: ENTRIES"):
            names = line.split()[2:]
            rows = [r.split() for r in lines[i + 1:] if r.strip()]
            data = np.array(rows, dtype=float).reshape(len(rows), len(names))
            return names, data
    raise PackError(f"{path}: no ATOMS or ENTRIES section")


def rattlers(ids: np.ndarray, pairs: np.ndarray, min_contacts: int = RATTLER_MIN_CONTACTS) -> np.ndarray:
    """Boolean mask over ``ids``: particles left with fewer than min_contacts contacts
    after rattlers' contacts are removed, repeatedly."""
    index = {int(t): k for k, t in enumerate(ids)}
    a = np.array([index[int(t)] for t in pairs[:, 0]], dtype=int)
    b = np.array([index[int(t)] for t in pairs[:, 1]], dtype=int)
    rattler = np.zeros(len(ids), dtype=bool)
    while True:
        alive = ~(rattler[a] | rattler[b])
        count = np.bincount(a[alive], minlength=len(ids)) + np.bincount(b[alive], minlength=len(ids))
        new = (count < min_contacts) & ~rattler
        if not new.any():
            return rattler
        rattler |= new


def network(outdir, friction: bool) -> Dict[str, float]:
    """Coordination with and without rattlers and the size distribution of a packing
    directory (atoms.dump and contacts.dump of in.pack)."""
    min_contacts = RATTLER_MIN_CONTACTS_FRICTION if friction else RATTLER_MIN_CONTACTS
    an, atoms = read_dump(Path(outdir) / "atoms.dump")
    cn, contacts = read_dump(Path(outdir) / "contacts.dump")
    ids = atoms[:, an.index("id")]
    pairs = contacts[:, :2]
    r = rattlers(ids, pairs, min_contacts)
    keep = ~r
    index = {int(t): k for k, t in enumerate(ids)}
    a = np.array([index[int(t)] for t in pairs[:, 0]], dtype=int)
    b = np.array([index[int(t)] for t in pairs[:, 1]], dtype=int)
    live = keep[a] & keep[b]
    d = 2.0 * atoms[:, an.index("radius")]
    n_keep = int(keep.sum())
    return {
        "rattler_rule": f"fewer than {min_contacts} contacts, removed repeatedly",
        "rattler_min_contacts": min_contacts,
        "rattlers": int(r.sum()),
        "rattler_fraction": float(r.mean()),
        "coordination_nonrattler": 2.0 * int(live.sum()) / n_keep if n_keep else 0.0,
        "d_mean": float(d.mean()),
        "d_std": float(d.std()),
        "d_min": float(d.min()),
        "d_max": float(d.max()),
    }


_REPORT = re.compile(r"critical time step estimate 2/omega_max = ([0-9.eE+-]+).*?; dt = ([0-9.eE+-]+) = "
                     r"([0-9.eE+-]+) dt_crit")


def dt_reports(log_text: str):
    """(dt_crit, dt/dt_crit) of every setup report of the pair style in a log."""
    return [(float(m.group(1)), float(m.group(3))) for m in _REPORT.finditer(log_text)]


def _reduce_inputs(python=None) -> str:
    """'local' where compute reduce takes 'inputs local' (LAMMPS 2 Aug 2023 on), else 'none'."""
    code = ("import lammps; l = lammps.lammps(cmdargs=['-screen', 'none', '-log', 'none', '-nocite']); "
            "print(l.version()); l.close()")
    out = subprocess.run([python or sys.executable, "-c", code], capture_output=True, text=True)
    try:
        version = int(out.stdout.split()[-1])
    except (IndexError, ValueError):
        raise PackError(f"LAMMPS' Python module did not start: {out.stderr.strip()[-400:]}")
    return "local" if version >= 20230802 else "none"


def _deck_error(text: str) -> Optional[str]:
    for line in text.splitlines():
        if line.startswith("granwave pack: error:"):
            return line[len("granwave pack: "):]
    for line in text.splitlines():
        if line.startswith("ERROR"):
            return "LAMMPS " + line
    return None


def pack(outdir, deck=None, plugin=None, python=None, **params) -> Dict[str, str]:
    """Run the deck into ``outdir`` with ``params`` (deck variable names) and return the
    completed metadata.  Raises PackError with the deck's message on failure."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    deck = Path(deck) if deck else default_deck()
    if not deck.is_file():
        raise PackError(f"deck {deck} not found: give --deck examples/packing/in.pack")
    plugin = plugin or os.environ.get("GRANWAVE_PLUGIN")
    if not plugin or not os.path.isfile(plugin):
        raise PackError(f"plugin {plugin!r} not found: give --plugin or set GRANWAVE_PLUGIN")
    for name in params:
        if name not in _DECK_VARS:
            raise PackError(f"unknown packing parameter {name!r}")
    log = outdir / "log.lammps"
    cmd = [python or sys.executable, "-m", "granwave.sweep_run", "-in", str(deck), "-log", str(log),
           "-screen", "none", "-nocite", "-var", "plugin", os.path.abspath(plugin),
           "-var", "outdir", str(outdir)]
    for name, value in params.items():
        if value is not None:
            cmd += ["-var", name, str(value)]
    cmd += ["-var", "reduce_inputs", _reduce_inputs(python)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    log_text = log.read_text() if log.exists() else ""
    if proc.returncode != 0 or not (outdir / "packing.restart").exists():
        why = _deck_error(log_text) or _deck_error(proc.stdout + proc.stderr) or \
            f"LAMMPS exited with status {proc.returncode}: {proc.stderr.strip()[-400:]}"
        if "integration went unstable" in why:
            why = "dt above dt_crit: " + why
        raise PackError(why)
    reports = dt_reports(log_text)
    worst = max(reports, key=lambda t: t[1]) if reports else (0.0, 0.0)
    if worst[1] >= 1.0:
        raise PackError(f"dt above dt_crit: the pair style's setup report gives dt = {worst[1]:.4g} dt_crit "
                        f"(dt_crit = {worst[0]:.6g} s); lower dt or dt_fraction")
    meta = read_metadata(outdir / "packing.txt")
    # friction: the packing's mus above the deck's stand-in 1e-9 for mu = 0, with kt > 0
    friction = float(meta["mus"]) > 1e-9 and float(meta["kt"]) > 0
    extra = network(outdir, friction)
    extra["dt_crit"] = reports[-1][0] if reports else float("nan")
    extra["dt_over_dtcrit_max"] = worst[1]
    write_metadata(outdir / "packing.txt", extra, mode="a")
    return read_metadata(outdir / "packing.txt")


def add_parser(sub) -> None:
    """The ``granwave pack`` subcommand."""
    p = sub.add_parser("pack", help="random packing under isotropic pressure, made wave-ready (LAMMPS)",
                       description="Run examples/packing/in.pack through LAMMPS' Python module: random "
                                   "insertion, compression, servo to the target pressure, relaxation to "
                                   "a static state, held slabs at both z ends and z made non-periodic. "
                                   "Writes OUT/packing.restart, packing.data, packing.txt (metadata), "
                                   "atoms.dump, contacts.dump, log.lammps (doc/packing.md).")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--deck", help="the deck (default examples/packing/in.pack of this source tree)")
    p.add_argument("--plugin", default=os.environ.get("GRANWAVE_PLUGIN"),
                   help="granwaveplugin.so (default $GRANWAVE_PLUGIN)")
    p.add_argument("--law", choices=("linear", "hertz"))
    p.add_argument("--n", type=int, help="number of spheres (default 5000)")
    p.add_argument("--dist", choices=("mono", "uniform", "lognormal"), help="size distribution (default mono)")
    p.add_argument("--spread", type=float, help="uniform: d0 (1 +- spread); lognormal: sigma of ln d")
    p.add_argument("--diameter", type=float, help="d0 (m), default 2e-3")
    p.add_argument("--density", type=float, help="material density (kg/m^3), default 2000")
    p.add_argument("--kn", type=float, help="normal stiffness (linear N/m, hertz N/m^2), default 1e5")
    p.add_argument("--kt", type=float, help="tangential stiffness, default 0")
    p.add_argument("--mus", type=float, help="static friction of the packing, default 0")
    p.add_argument("--mud", type=float, help="dynamic friction, default mus")
    p.add_argument("--mu-prep", type=float, help="friction during preparation, default mus")
    p.add_argument("--gamman", type=float, help="linear: normal damping of the law (kg/s), default 0")
    p.add_argument("--gammat", type=float, help="linear: tangential damping of the law (kg/s), default 0")
    p.add_argument("--e", type=float, help="hertz: restitution of the law, default 1")
    p.add_argument("--xgammat", type=float, help="hertz: tangential damping prefactor, default 0")
    p.add_argument("--e-prep", type=float, help="restitution during preparation, default 0.5")
    p.add_argument("--pressure", type=float, help="target pressure (Pa), default 1e5")
    p.add_argument("--aspect", type=float, help="Lz/Lx, default 10")
    p.add_argument("--slab", type=float, help="held slab thickness at each z end (d0), default 2")
    p.add_argument("--seed", type=int, help="random seed, default 4711")
    p.add_argument("--dt", type=float, help="time step (s); default dt_fraction of the deck's bound")
    p.add_argument("--dt-fraction", type=float, help="default 0.2")
    p.add_argument("--p-tol", type=float, help="|p/p_target - 1| accepted, default 1e-3")
    p.add_argument("--f-tol", type=float, help="mean unbalanced force / mean normal contact force, default 1e-4")
    p.add_argument("--ke-tol", type=float, help="E_kin / E_el, default 1e-8")
    p.add_argument("--max-steps", type=int, help="step budget of compression and relaxation, default 2e6")
    p.add_argument("--static-steps", type=int, help="steps of the static check, default 2000")


def command(args) -> int:
    params = {name: getattr(args, name, None) for name in _DECK_VARS}
    try:
        meta = pack(args.out, deck=args.deck, plugin=args.plugin, **params)
    except PackError as exc:
        print(f"granwave pack: error: {str(exc).removeprefix('error: ')}", file=sys.stderr)
        return 1
    keys = ("n", "phi", "pressure", "coordination_all", "coordination_nonrattler", "rattler_fraction",
            "sliding_fraction", "unbalanced", "ke_ratio", "lz_over_d0", "dt_over_dtcrit_max")
    print(" ".join(f"{k}={meta.get(k)}" for k in keys))
    print(os.path.join(args.out, "packing.txt"))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:  # pragma: no cover
    from .cli import main as cli_main

    return cli_main(["pack", *(argv if argv is not None else sys.argv[1:])])
