"""Sweeps: many LAMMPS runs of the example decks from one spec file.

A spec (TOML) names studies; each study is a deck of examples/ and the
``-var`` values it varies::

    examples = "."                  # decks are relative to this (relative to the spec)
    [[study]]
    name = "damping"
    deck = "damping/in.damping"
    vars = { nsamples = 1200 }      # every run of the study
    grid = { gamman = [0, 0.01, 0.1] }   # cartesian product of these
    runs = [{ label = "x" }]        # optional: explicit -var sets, each x the grid
    ranks = 1                       # MPI ranks per run (mpirun -np when > 1)

Every run gets its own directory ``OUT/<study>/<name>/`` (name from the
varied values), is run by ``lmp -in DECK -var ...`` (``mpirun -np N lmp``
for N > 1 ranks), or with ``lmp = ["python"]`` through LAMMPS' Python
module (``lammps.lammps``, in a Python process of its own), in that directory, and is marked finished by ``done.json``
(its -var set, return code, wall time). Run again, a sweep skips every run
whose ``done.json`` has the same -var set: an interrupted sweep resumes.
Independent runs go side by side, up to the number of cores.
``OUT/sweep.json`` records the studies, the LAMMPS command and the plugin;
``granwave report OUT`` reads that tree.

Runs are separate processes (not the LAMMPS Python module in this process):
a run that stops with an error, or is killed, cannot take the sweep down,
and two runs can use two cores.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import shlex
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Mapping, Optional, Sequence

__all__ = ["RunSpec", "Study", "load_spec", "expand", "run_sweep", "read_tree", "SweepError"]

SWEEP_SCHEMA = "granwave-sweep/1"


class SweepError(ValueError):
    """A spec that cannot be run (the message names the key and the study)."""


@dataclass(frozen=True)
class Study:
    name: str
    deck: str                      # absolute path
    vars: Mapping[str, object]
    grid: Mapping[str, Sequence[object]]
    runs: Sequence[Mapping[str, object]]
    ranks: int = 1
    description: str = ""


@dataclass(frozen=True)
class RunSpec:
    study: str
    name: str
    deck: str
    vars: Mapping[str, str]        # every -var of the run, as given to LAMMPS
    varied: Mapping[str, str]      # the grid/run part only
    ranks: int = 1


_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
_VAR = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = ("plugin", "examples", "outdir")


def _value(x: object, where: str) -> str:
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float, str)):
        text = f"{x:.15g}" if isinstance(x, float) else str(x)
        if text == "" or any(c.isspace() for c in text):
            raise SweepError(f"{where}: value {x!r} is empty or has white space (one LAMMPS -var word)")
        return text
    raise SweepError(f"{where}: value {x!r} must be a number, a string or a boolean")


def _vars(table: object, where: str) -> Dict[str, str]:
    if not isinstance(table, Mapping):
        raise SweepError(f"{where} must be a table of -var NAME = value, got {table!r}")
    out = {}
    for k, v in table.items():
        if not _VAR.match(str(k)):
            raise SweepError(f"{where}: {k!r} is not a LAMMPS variable name")
        if k in _RESERVED:
            raise SweepError(f"{where}: {k!r} is set by the sweep itself")
        out[str(k)] = _value(v, f"{where}.{k}")
    return out


def load_spec(path: str) -> List[Study]:
    """Read and check a sweep spec; every error names the study and the key."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise SweepError(f"cannot read sweep spec {path!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(f"sweep spec {path!r} is not valid TOML: {exc}") from None
    unknown = set(data) - {"examples", "study", "description"}
    if unknown:
        raise SweepError(f"{path}: unknown top-level key(s) {sorted(unknown)} (known: examples, study, description)")
    base = os.path.join(os.path.dirname(os.path.abspath(path)), str(data.get("examples", ".")))
    studies = data.get("study")
    if not isinstance(studies, list) or not studies:
        raise SweepError(f"{path}: no [[study]] tables")
    out, seen = [], set()
    for i, s in enumerate(studies):
        where = f"{path}: study {i + 1}"
        if not isinstance(s, Mapping):
            raise SweepError(f"{where} is not a table")
        unknown = set(s) - {"name", "deck", "vars", "grid", "runs", "ranks", "description"}
        if unknown:
            raise SweepError(f"{where}: unknown key(s) {sorted(unknown)}")
        name = s.get("name")
        if not isinstance(name, str) or not _NAME.match(name):
            raise SweepError(f"{where}: 'name' must be a word of letters, digits, '_', '-' or '.', got {name!r}")
        if name in seen:
            raise SweepError(f"{where}: study name {name!r} used twice")
        seen.add(name)
        where = f"{path}: study {name!r}"
        deck = s.get("deck")
        if not isinstance(deck, str):
            raise SweepError(f"{where}: 'deck' (a LAMMPS input relative to {base}) is missing")
        deck_path = os.path.normpath(os.path.join(base, deck))
        if not os.path.isfile(deck_path):
            raise SweepError(f"{where}: deck {deck_path} does not exist")
        grid = s.get("grid", {})
        if not isinstance(grid, Mapping):
            raise SweepError(f"{where}: 'grid' must be a table of NAME = [values]")
        gridv = {}
        for k, vals in grid.items():
            if not isinstance(vals, list) or not vals:
                raise SweepError(f"{where}: grid.{k} must be a non-empty list, got {vals!r}")
            gridv[k] = [_value(v, f"{where}: grid.{k}") for v in vals]
        _vars({k: "0" for k in gridv}, f"{where}: grid")
        runs = s.get("runs", [{}])
        if not isinstance(runs, list) or not runs:
            raise SweepError(f"{where}: 'runs' must be a non-empty list of tables")
        runsv = [_vars(r, f"{where}: runs[{j}]") for j, r in enumerate(runs)]
        ranks = s.get("ranks", 1)
        if not isinstance(ranks, int) or isinstance(ranks, bool) or ranks < 1:
            raise SweepError(f"{where}: 'ranks' must be a positive integer, got {ranks!r}")
        out.append(Study(name, deck_path, _vars(s.get("vars", {}), f"{where}: vars"), gridv, runsv, ranks,
                         str(s.get("description", ""))))
    return out


def _run_name(varied: Mapping[str, str]) -> str:
    if not varied:
        return "run"
    parts = [f"{k}-{v}" for k, v in varied.items()]
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", "_".join(parts))


def expand(studies: Sequence[Study]) -> List[RunSpec]:
    """Every run of every study: vars, then grid product, then each explicit run."""
    out = []
    for s in studies:
        keys = list(s.grid)
        names = set()
        for combo in itertools.product(*(s.grid[k] for k in keys)):
            for extra in s.runs:
                varied = dict(zip(keys, combo))
                varied.update(extra)
                allv = dict(s.vars)
                allv.update(varied)
                name = _run_name(varied)
                if name in names:
                    raise SweepError(f"study {s.name!r}: two runs with the same -var set {varied}")
                names.add(name)
                out.append(RunSpec(s.name, name, s.deck, allv, varied, s.ranks))
    return out


#: ``lmp`` value that runs each run through LAMMPS' Python module (``lammps.lammps``)
#: in its own Python process (``python -m granwave.sweep_run``), with ``mpirun`` as well.
PYTHON_ENGINE = "python"


def _command(run: RunSpec, lmp: Sequence[str], plugin: str, examples: str, mpirun: Sequence[str]) -> List[str]:
    engine = [sys.executable, "-m", "granwave.sweep_run"] if list(lmp) == [PYTHON_ENGINE] else list(lmp)
    cmd = engine + ["-in", run.deck, "-log", "log.lammps", "-var", "plugin", plugin,
                    "-var", "examples", examples, "-var", "outdir", "."]
    for k, v in run.vars.items():
        cmd += ["-var", k, v]
    if run.ranks > 1:
        cmd = list(mpirun) + ["-np", str(run.ranks)] + cmd
    return cmd


def _is_done(run_dir: str, run: RunSpec) -> bool:
    try:
        with open(os.path.join(run_dir, "done.json")) as fh:
            done = json.load(fh)
    except (OSError, ValueError):
        return False
    return done.get("vars") == dict(run.vars) and done.get("returncode") == 0 and done.get("deck") == run.deck


def _tail(path: str, n: int = 15) -> str:
    try:
        with open(path, errors="replace") as fh:
            return "".join(fh.readlines()[-n:])
    except OSError:
        return ""


@dataclass
class SweepResult:
    out: str
    done: List[RunSpec] = field(default_factory=list)
    skipped: List[RunSpec] = field(default_factory=list)
    failed: List[RunSpec] = field(default_factory=list)
    wall_s: float = 0.0


def run_sweep(studies: Sequence[Study], out: str, lmp: Sequence[str], plugin: str, jobs: Optional[int] = None,
              mpirun: Sequence[str] = ("mpirun",), progress: bool = True, only: Optional[Sequence[str]] = None,
              log: Callable[[str], None] = lambda s: print(s, file=sys.stderr)) -> SweepResult:
    """Run every study's runs below ``out``; skip runs already done with the same -var set."""
    if only:
        unknown = set(only) - {s.name for s in studies}
        if unknown:
            raise SweepError(f"no study named {sorted(unknown)}; studies: {[s.name for s in studies]}")
        studies = [s for s in studies if s.name in only]
    runs = expand(studies)
    os.makedirs(out, exist_ok=True)
    examples = os.path.dirname(os.path.dirname(studies[0].deck)) if studies else ""
    cores = os.cpu_count() or 1
    jobs = jobs or cores
    res = SweepResult(out=os.path.abspath(out))
    todo = []
    for r in runs:
        d = os.path.join(out, r.study, r.name)
        (res.skipped if _is_done(d, r) else todo).append(r)
    _write_tree(out, studies, runs, lmp, plugin)
    if res.skipped:
        log(f"granwave sweep: {len(res.skipped)} of {len(runs)} runs already done, skipped")
    t0 = time.monotonic()
    lock = threading.Lock()
    finished = [0]
    bar = None
    if progress and todo:
        try:
            from tqdm import tqdm
            bar = tqdm(total=len(todo), unit="run", desc="granwave sweep", file=sys.stderr)
        except ImportError:
            bar = None

    def one(r: RunSpec) -> bool:
        d = os.path.join(out, r.study, r.name)
        os.makedirs(d, exist_ok=True)
        for stale in ("done.json", "failed.json"):
            try:
                os.remove(os.path.join(d, stale))
            except OSError:
                pass
        cmd = _command(r, lmp, plugin, examples, mpirun)
        with open(os.path.join(d, "command.sh"), "w") as fh:
            fh.write("cd " + shlex.quote(os.path.abspath(d)) + " && " + " ".join(shlex.quote(c) for c in cmd) + "\n")
        t = time.monotonic()
        with open(os.path.join(d, "lmp.out"), "w") as fh:
            try:
                rc = subprocess.call(cmd, cwd=d, stdout=fh, stderr=subprocess.STDOUT,
                                     env=dict(os.environ, OMP_NUM_THREADS="1"))
            except OSError as exc:
                fh.write(f"granwave sweep: cannot start {cmd[0]!r}: {exc.strerror}\n")
                rc = 127
        wall = time.monotonic() - t
        with open(os.path.join(d, "done.json" if rc == 0 else "failed.json"), "w") as fh:
            json.dump({"vars": dict(r.vars), "varied": dict(r.varied), "deck": r.deck, "ranks": r.ranks,
                       "returncode": rc, "wall_s": round(wall, 3)}, fh, indent=1)
        with lock:
            finished[0] += 1
            if bar is not None:
                bar.set_postfix_str(f"{r.study}/{r.name}", refresh=False)
                bar.update(1)
            else:    # no terminal: one line per run, with elapsed and remaining time
                el = time.monotonic() - t0
                left = el / finished[0] * (len(todo) - finished[0])
                log(f"granwave sweep: [{finished[0]}/{len(todo)}] {r.study}/{r.name} "
                    f"{'done' if rc == 0 else 'FAILED'} in {wall:.1f} s; elapsed {el:.0f} s, about {left:.0f} s left")
        return rc == 0

    # a run with several ranks takes that many of the jobs slots, all at once
    slots = max(1, jobs)
    free = [slots]
    cond = threading.Condition()
    with ThreadPoolExecutor(max_workers=slots) as pool:
        def gated(r: RunSpec) -> bool:
            n = min(r.ranks, slots)
            with cond:
                cond.wait_for(lambda: free[0] >= n)
                free[0] -= n
            try:
                return one(r)
            finally:
                with cond:
                    free[0] += n
                    cond.notify_all()

        futures = {pool.submit(gated, r): r for r in todo}
        for f in as_completed(futures):
            (res.done if f.result() else res.failed).append(futures[f])
    if bar is not None:
        bar.close()
    res.wall_s = time.monotonic() - t0
    for r in res.failed:
        d = os.path.join(out, r.study, r.name)
        log(f"granwave sweep: run {r.study}/{r.name} failed; see {d}/lmp.out:\n{_tail(os.path.join(d, 'lmp.out'))}")
    log(f"granwave sweep: {len(res.done)} runs done, {len(res.failed)} failed, {len(res.skipped)} skipped "
        f"in {res.wall_s:.1f} s")
    return res


def _write_tree(out: str, studies: Sequence[Study], runs: Sequence[RunSpec], lmp: Sequence[str], plugin: str) -> None:
    tree = {
        "schema": SWEEP_SCHEMA,
        "lmp": list(lmp),
        "plugin": plugin,
        "studies": [{"name": s.name, "deck": s.deck, "description": s.description, "ranks": s.ranks,
                     "runs": [{"name": r.name, "vars": dict(r.vars), "varied": dict(r.varied)}
                              for r in runs if r.study == s.name]}
                    for s in studies],
    }
    path = os.path.join(out, "sweep.json")
    old = read_tree(out) if os.path.isfile(path) else None
    if old is not None:
        # keep studies of earlier invocations (e.g. --only) in the tree
        have = {s["name"] for s in tree["studies"]}
        tree["studies"] = [s for s in old.get("studies", []) if s["name"] not in have] + tree["studies"]
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(tree, fh, indent=1)
    os.replace(tmp, path)


def read_tree(out: str) -> Dict[str, object]:
    """sweep.json of a sweep output tree."""
    path = os.path.join(out, "sweep.json")
    with open(path) as fh:
        tree = json.load(fh)
    if tree.get("schema") != SWEEP_SCHEMA:
        raise SweepError(f"{path}: not a granwave sweep tree (schema {tree.get('schema')!r})")
    return tree


def is_tree(path: str) -> bool:
    return os.path.isfile(os.path.join(path, "sweep.json"))


def study_runs(out: str, study: str) -> List[Dict[str, object]]:
    """The finished runs of one study: name, dir, vars, varied (in spec order)."""
    tree = read_tree(out)
    for s in tree["studies"]:
        if s["name"] == study:
            res = []
            for r in s["runs"]:
                d = os.path.join(out, study, r["name"])
                if os.path.isfile(os.path.join(d, "done.json")):
                    res.append(dict(r, dir=d))
            return res
    return []


def add_parser(sub) -> None:
    """The ``granwave sweep`` subcommand."""
    w = sub.add_parser("sweep", help="run the studies of a sweep spec (TOML), resumable",
                       description="Run every study of SPEC (e.g. examples/section3.toml) into OUT, side by side "
                                   "up to the number of cores; runs already done with the same -var set are skipped. "
                                   "Then 'granwave report OUT' writes the reproduction report.")
    w.add_argument("spec")
    w.add_argument("--out", required=True, help="output tree (one directory per run)")
    w.add_argument("--lmp", default=os.environ.get("GRANWAVE_LMP", "lmp"),
                   help="LAMMPS executable, may include arguments (default $GRANWAVE_LMP or lmp); 'python': "
                        "LAMMPS' Python module (lammps.lammps) in a process of its own per run")
    w.add_argument("--plugin", default=os.environ.get("GRANWAVE_PLUGIN"),
                   help="granwaveplugin.so (default $GRANWAVE_PLUGIN)")
    w.add_argument("--mpirun", default="mpirun", help="MPI launcher for studies with ranks > 1 (default mpirun)")
    w.add_argument("--jobs", type=int, default=None, help="runs side by side (default: the number of cores)")
    w.add_argument("--only", action="append", help="run this study only (repeatable)")
    w.add_argument("--list", action="store_true", help="list the runs and exit")


def command(args, progress: bool) -> int:
    try:
        studies = load_spec(args.spec)
        if args.list:
            for r in expand([s for s in studies if not args.only or s.name in args.only]):
                print(f"{r.study}/{r.name}: " + " ".join(f"{k}={v}" for k, v in r.vars.items()))
            return 0
        if not args.plugin or not os.path.isfile(args.plugin):
            raise SweepError(f"plugin {args.plugin!r} not found: give --plugin or set GRANWAVE_PLUGIN")
        if args.jobs is not None and args.jobs < 1:
            raise SweepError(f"--jobs must be >= 1, got {args.jobs}")
        res = run_sweep(studies, args.out, shlex.split(args.lmp), os.path.abspath(args.plugin), jobs=args.jobs,
                        mpirun=shlex.split(args.mpirun), progress=progress, only=args.only)
    except SweepError as exc:
        print(f"granwave sweep: error: {exc}", file=sys.stderr)
        return 2
    return 1 if res.failed else 0
