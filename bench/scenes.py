#!/usr/bin/env python3
"""granwave scene suite: Pair time of gran/hooke/stickslip against the stock
linear styles at equal physics, per run phase, on scenes other than the
paper's crystal.  Run through bench/scenes.sh:

    bash bench/scenes.sh                     # all scenes, 1 and 2 ranks, writes doc/performance.md
    bash bench/scenes.sh --scenes pour,funnel --ranks 1 --no-doc
    bash bench/scenes.sh --smoke             # a few hundred steps of each phase, no doc

Scenes (each `run` command of a deck is a phase):
- LAMMPS' own example decks, read from the source tree of the LAMMPS under
  test (examples/pour/in.pour, examples/granregion/in.granregion.{box,
  funnel,mixer}) and changed here as SCENES says; the stock side keeps the
  deck's style where it is linear, ours replaces it at equal physics;
- the paper's wave scene (examples/benchmark/in.bench, 3,200 particles,
  frictional and frictionless);
- bench/scenes/in.packing: 4,000 polydisperse frictional spheres, a gas
  compressed, a packing servoed to a pressure, a wave through it.

Equal physics.  The stock Hookean styles damp with m_eff gamma (gamma in
1/time, m_eff = m_i m_j/(m_i + m_j) of each pair), ours with an absolute
gamma0: gamma0 = gamma m_eff, with m_eff of two spheres of the decks' mean
radius (exact for pour and box, whose spheres are all alike; within the
polydispersity elsewhere).  kt NULL = 2/7 kn, gammat NULL = gamma/2,
dampflag 0: gammat = 0; gran/hooke has no spring (our kt = 0 against it in
the box deck: gran/hooke/history divides by kt when a contact slides, so it
cannot run kt = 0; box-spring runs the deck with gran/hooke/history of its
arguments, kt NULL = 2/7 kn, against ours at kt = 2/7 kn).  The Hertz decks (funnel,
mixer) become linear on both sides (their fix wall/gran/region stays Hertz
as shipped, the same in both runs; made linear, the mixer's blade edges
throw particles out within 30,000 steps): LAMMPS' Hertz styles
scale spring and dashpot by sqrt(delta R); taken at delta = 1e-3 R_mean with
R_mean the mean radius that factor is R_mean 0.0316, so kn_lin = kn R_mean
0.0316, gamma_lin = gamma R_mean 0.0316 (same restitution), kt_lin = 2/7
kn_lin, mu_s = mu_d = mu.

Per phase: LAMMPS' Loop time and Pair row (avg over ranks), the neighbour
pairs ("Total # of neighbors") and the pairs in contact (stock compute
contact/atom, summed, halved), both at the end of the phase.  The styles run
one after the other for each (scene, ranks, repeat); the ratio of a repeat is
taken between those runs; median (min-max) over repeats.

Writes bench/results/<tag>.json and .csv and, unless --no-doc, the tables of
doc/performance.md between the SCENES-TABLES markers.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import re
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List, Optional

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lmprun import EXAMPLES, REPO, cpu_model, git_state, read_env, run_deck, write_marked_block  # noqa: E402
from granwave import logs  # noqa: E402  (the tree's, on the path lmprun sets)

HERE = Path(__file__).resolve().parent
SMOKE_STEPS = 300
GOAL = 1.5    # stock Pair time / ours, every phase (doc/performance.md, "Scenes")
# a run whose loop had less CPU time than this fraction of its wall time was off its core for
# more than a tenth of it (waiting for a core, or blocked in MPI): its times may hold such waits
CPU_USE_OFF_CORE = 0.9
LINEARISE = 0.0316    # sqrt(delta/R) at delta = 1e-3 R
LABEL = {"stickslip": "gran/hooke/stickslip", "hooke_history": "gran/hooke/history",
         "hooke": "gran/hooke", "zero": "zero"}

# what every deck gets for the census: contacts at each thermo output (a variable: not normalised)
CENSUS = ("compute gw_cpa all contact/atom\n"
          "compute gw_csum all reduce sum c_gw_cpa\n"
          "variable gw_contacts equal 0.5*c_gw_csum\n")


def lammps_deck(relpath: str) -> str:
    prefix = os.environ.get("GRANWAVE_LAMMPS_PREFIX")
    path = Path(prefix or "") / "source" / "examples" / relpath
    if not prefix or not path.exists():
        raise SystemExit(f"bench/scenes.py: LAMMPS example {relpath} not found (GRANWAVE_LAMMPS_PREFIX={prefix})")
    return path.read_text()


def sub1(pattern: str, repl: str, text: str, count: int = 1) -> str:
    """re.sub that must match exactly `count` times (0: at least once)."""
    new, n = re.subn(pattern, repl, text, flags=re.M)
    if n == 0 or (count and n != count):
        raise RuntimeError(f"bench/scenes.py: pattern {pattern!r} matched {n} times, expected {count or '>= 1'}")
    return new


def with_census(text: str) -> str:
    """The census computes before the first thermo_style, v_gw_contacts appended to every thermo_style
    custom.  Every deck runs with LAMMPS' default timer, as a user's deck does (in.bench's ``timer
    full`` made ``timer normal``): ``timer full`` adds a getrusage call to every section of every
    step, 1.4-1.6 us of Pair per step on this machine for any style, more than the box deck's
    whole force loop takes."""
    m = re.search(r"^thermo_style\s", text, flags=re.M)
    text = text[:m.start()] + CENSUS + text[m.start():]
    text = re.sub(r"^timer\s+full\s*$", "timer normal", text, flags=re.M)
    return sub1(r"^(thermo_style\s+custom\s+.*?)\s*$", r"\1 v_gw_contacts", text, count=0)


def with_runs(text: str, steps: Optional[List[int]]) -> str:
    """Replace the numbers of steps of the deck's run commands, in order."""
    if steps is None:
        return text
    runs = list(re.finditer(r"^(run\s+)(\S+)(.*)$", text, flags=re.M))
    if len(runs) != len(steps):
        raise RuntimeError(f"bench/scenes.py: {len(runs)} run commands, {len(steps)} lengths given")
    out, last = [], 0
    for m, n in zip(runs, steps):
        out += [text[last:m.start()], f"{m.group(1)}{n}{m.group(3)}"]
        last = m.end()
    return "".join(out) + text[last:]


# --- the LAMMPS decks ---------------------------------------------------------

POUR_MEFF = math.pi / 12.0    # fix pour defaults: d = 1, density 1 -> m = pi/6


def pour(style: str) -> str:
    text = lammps_deck("pour/in.pour")
    if style == "stickslip":
        # gran/hooke/history 2000.0 NULL 50.0 NULL 0.5 0: kt 2/7 kn, dampflag 0
        text = sub1(r"^pair_style\s+gran/hooke/history\s+2000\.0 NULL 50\.0 NULL 0\.5 0\s*$",
                    "plugin load ${plugin}\npair_style gran/hooke/stickslip", text)
        text = sub1(r"^pair_coeff\s+\*\s+\*\s*$",
                    f"pair_coeff * * kn 2000.0 gamman {50.0 * POUR_MEFF!r} kt {2000.0 * 2 / 7!r} gammat 0 mu 0.5", text)
    elif style != "hooke_history":
        raise ValueError(style)
    return text


def box_deck(style: str, spring: bool) -> str:
    """The box deck as shipped (gran/hooke: a tangential dashpot, no history; ours kt = 0) or,
    spring, with gran/hooke/history of the same arguments on the stock side (kt NULL = 2/7 kn)."""
    text = lammps_deck("granregion/in.granregion.box")
    pat = r"^pair_style\s+hybrid gran/hooke 4000\.0 NULL 100\.0 NULL 0\.5 1\s*$"
    coeff = r"^pair_coeff\s+\*\s+\*\s+gran/hooke\s*$"
    if style == "stickslip":
        text = sub1(pat, "plugin load ${plugin}\npair_style hybrid gran/hooke/stickslip", text)
        text = sub1(coeff, f"pair_coeff * * gran/hooke/stickslip kn 4000.0 gamman {100.0 * POUR_MEFF!r} "
                           f"kt {4000.0 * 2 / 7 if spring else 0.0!r} gammat {50.0 * POUR_MEFF!r} mu 0.5", text)
    elif style == "hooke_history" and spring:
        text = sub1(pat, "pair_style hybrid gran/hooke/history 4000.0 NULL 100.0 NULL 0.5 1", text)
        text = sub1(coeff, "pair_coeff * * gran/hooke/history", text)
    elif style == "zero" and not spring:    # the floor: no forces, the cutoff of the spheres' diameter 1
        text = sub1(pat, "pair_style hybrid zero 1.0", text)
        text = sub1(coeff, "pair_coeff * * zero", text)
    elif style != "hooke" or spring:
        raise ValueError(style)
    return text


def box(style: str) -> str:
    return box_deck(style, spring=False)


def box_spring(style: str) -> str:
    return box_deck(style, spring=True)


def hertz_to_linear(text: str, style: str) -> str:
    """funnel, mixer: gran/hertz/history made linear (module docstring); the walls as shipped."""
    defs = ("variable gw_rmean equal 0.5*(${rlo}+${rhi})\n"
            "variable gw_meff equal 0.5*${density}*4.0/3.0*PI*${gw_rmean}^3\n"
            f"variable gw_kn equal ${{kn}}*${{gw_rmean}}*{LINEARISE}\n"
            "variable gw_kt equal 2.0/7.0*${gw_kn}\n"
            f"variable gw_gn equal ${{gamma_n}}*${{gw_rmean}}*{LINEARISE}\n"
            "variable gw_gt equal 0.5*${gw_gn}\n"
            "variable gw_g0n equal ${gw_gn}*${gw_meff}\n"
            "variable gw_g0t equal ${gw_gt}*${gw_meff}\n")
    linear = "${gw_kn} ${gw_kt} ${gw_gn} ${gw_gt} ${coeffFric} 1"
    pat = r"^pair_style\s+gran/hertz/history\s*&\s*\n\s*\$\{kn\} \$\{kt\} \$\{gamma_n\} \$\{gamma_t\} \$\{coeffFric\} 1\s*$"
    if style == "stickslip":
        text = sub1(pat, defs + "plugin load ${plugin}\npair_style gran/hooke/stickslip", text)
        text = sub1(r"^pair_coeff\s+\*\s+\*\s*$",
                    "pair_coeff * * kn ${gw_kn} gamman ${gw_g0n} kt ${gw_kt} gammat ${gw_g0t} mu ${coeffFric}", text)
    elif style == "hooke_history":
        text = sub1(pat, defs + f"pair_style gran/hooke/history {linear}", text)
    elif style == "zero":    # the floor: no forces, the cutoff of the largest diameter
        text = sub1(pat, defs + "pair_style zero ${dhi}", text)
    else:
        raise ValueError(style)
    return text


def funnel(style: str) -> str:
    return hertz_to_linear(lammps_deck("granregion/in.granregion.funnel"), style)


def mixer(style: str) -> str:
    return hertz_to_linear(lammps_deck("granregion/in.granregion.mixer"), style)


# --- our decks ------------------------------------------------------------------

def wave(style: str) -> str:
    return (EXAMPLES / "benchmark" / "in.bench").read_text()


def packing(style: str) -> str:
    return (HERE / "scenes" / "in.packing").read_text()


# The box deck's phases take 3-20 ms of Pair time (100 spheres, 5,000 steps each), and one
# deterministic run of such a phase took 4.5-7.8 ms from one process to the next on this
# machine: each repeat of the suite runs the box decks this many times (about a second each).
BOX_RUNS_PER_REPEAT = 5


@dataclass
class Scene:
    name: str
    title: str
    deck: Callable[[str], str]
    styles: List[str]                  # ours first
    phases: List[str]                  # one name per run command with steps > 0
    steps: Optional[List[int]] = None  # the run lengths used (None: the deck's)
    shipped: Optional[List[int]] = None
    variables: Dict[str, object] = field(default_factory=dict)
    smoke: bool = True                 # --smoke shortens every run (box: its regions follow the step number)
    floor: bool = False                # also run with pair_style zero: the Pair time every style pays
    runs_per_repeat: int = 1           # a deck of a few ms of Pair per phase: its runs scatter, so more of them
    note: str = ""                     # for the doc: what the runs leave out and why


SCENES = [
    Scene("pour", "examples/pour/in.pour: fix pour into a box, then a chute flow (newton off)", pour,
          ["stickslip", "hooke_history"], ["pour", "chute flow"]),
    Scene("box", "examples/granregion/in.granregion.box: 100 spheres poured into a box that turns (hybrid, 2 types)",
          box, ["stickslip", "hooke"],
          ["pour", "turn about z", "rest", "turn about (1,1,1)", "rest again"], smoke=False, floor=True, runs_per_repeat=BOX_RUNS_PER_REPEAT),
    Scene("box-spring", "examples/granregion/in.granregion.box with a tangential spring: gran/hooke/history of the "
          "deck's arguments (kt NULL = 2/7 kn), ours kt = 2/7 kn", box_spring, ["stickslip", "hooke_history"],
          ["pour", "turn about z", "rest", "turn about (1,1,1)", "rest again"], smoke=False, runs_per_repeat=BOX_RUNS_PER_REPEAT),
    Scene("funnel", "examples/granregion/in.granregion.funnel: pour into a cone, settle, discharge (neighbor multi, fix balance)",
          funnel, ["stickslip", "hooke_history"], ["pour", "settle", "discharge"],
          steps=[20000, 40000, 30000], shipped=[20000, 150000, 100000]),
    Scene("mixer", "examples/granregion/in.granregion.mixer: pour into a mixer whose blades turn (newton on)", mixer,
          ["stickslip", "hooke_history"], ["pour"],
          steps=[25000, 0], shipped=[200000, 200000], floor=True,
          note="Near step 27,300 of the pour the turning blades' fix wall/gran/region throws a particle "
               "(in LAMMPS' own Hertz deck too: atom 143 at 89 length/time at step 27,900) into another, "
               "which gran/hooke/stickslip stops at (an overlap of 0.79 of the smaller radius, past its "
               "instability guard of 0.5) and the stock styles run through: the pour is measured up to step "
               "25,000 and the mixing phase not at all."),
    Scene("wave-frictional", "examples/benchmark/in.bench: the paper's P-wave scene, 3,200 particles, kt 0.2 k, mu 0.5",
          wave, ["stickslip", "hooke_history"], ["wave"],
          variables={"ncell": 4, "nlayers": 200, "nsteps": 2000, "kt": 2e4, "mus": 0.5}),
    Scene("wave-frictionless", "examples/benchmark/in.bench: the paper's P-wave scene, 3,200 particles, frictionless",
          wave, ["stickslip", "hooke_history", "hooke"], ["wave"],
          variables={"ncell": 4, "nlayers": 200, "nsteps": 2000}),
    Scene("packing", "bench/scenes/in.packing: 4,000 polydisperse frictional spheres: gas compressed, servo to 5e4 Pa, wave",
          packing, ["stickslip", "hooke_history"], ["gas", "press", "wave"]),
]

def parse_phases(text: str) -> List[dict]:
    """Each run of a LAMMPS screen text (:func:`granwave.logs.parse_log`): loop time, steps, atoms,
    Pair (avg), neighbour pairs and contacts at its end (the last thermo row's v_gw_contacts)."""
    out = []
    for run in logs.parse_log(text).runs:
        if run.loop_time is None or not run.steps:
            continue
        rec = {"loop": run.loop_time, "procs": run.procs, "steps": run.steps, "atoms": run.atoms}
        if run.table["Step"].size:
            rec["contacts"] = float(run.table["v_gw_contacts"][-1]) if "v_gw_contacts" in run.table else None
        if "Pair" in run.seconds:
            rec["Pair"] = run.seconds["Pair"]
        rec["cpu_use"] = run.cpu_use    # the loop's CPU time / its wall time (per rank)
        rec["neighbours"] = run.neighbours
        out.append(rec)
    return out


def deck_text(scene: Scene, style: str, smoke: bool = False):
    """The deck run for `style` and its -var variables (smoke: SMOKE_STEPS per run)."""
    text = scene.deck(style)
    steps = scene.steps
    if smoke and scene.smoke:
        runs = [r.group(0) for r in re.finditer(r"^run\s+\S+.*$", text, flags=re.M)]
        steps = [0 if re.search(r"^run\s+0\s*$", r) or (steps and steps[k] == 0) else SMOKE_STEPS
                 for k, r in enumerate(runs)]
    variables = dict(scene.variables, style=style)
    if smoke and "nsteps" in variables:
        variables["nsteps"] = SMOKE_STEPS
    return with_census(with_runs(text, steps)), variables


def run_scene(env, scene: Scene, style: str, ranks: int, work: Path, smoke: bool) -> List[dict]:
    text, variables = deck_text(scene, style, smoke)
    work.mkdir(parents=True, exist_ok=True)
    deck = work / "in.scene"
    deck.write_text(text)
    t0 = time.time()
    out = run_deck(env, deck, work, variables, nprocs=ranks)
    phases = parse_phases(out)
    if len(phases) != len(scene.phases):
        raise RuntimeError(f"{scene.name}: {len(phases)} timed runs in the output, expected {len(scene.phases)}")
    for k, (name, p) in enumerate(zip(scene.phases, phases)):
        p["phase"], p["phase_index"] = name, k
    warnings = [l for l in out.splitlines() if l.startswith("WARNING")]
    return [dict(p, scene=scene.name, style=style, ranks=ranks, wall=time.time() - t0, warnings=warnings)
            for p in phases]


def med(values):
    values = [v for v in values if v is not None]
    return (statistics.median(values), min(values), max(values)) if values else None


def summarise(records: List[dict]) -> List[dict]:
    rows = []
    keys = sorted({(r["scene"], r["ranks"]) for r in records},
                  key=lambda k: ([s.name for s in SCENES].index(k[0]), k[1]))
    for scene_name, ranks in keys:
        scene = next(s for s in SCENES if s.name == scene_name)
        recs = [r for r in records if r["scene"] == scene_name and r["ranks"] == ranks]
        for k, phase in enumerate(scene.phases):
            ours = {r["repeat"]: r for r in recs if r["phase_index"] == k and r["style"] == "stickslip"}
            zero = {r["repeat"]: r for r in recs if r["phase_index"] == k and r["style"] == "zero"}
            for style in scene.styles[1:]:
                stock = {r["repeat"]: r for r in recs if r["phase_index"] == k and r["style"] == style}
                reps = sorted(set(ours) & set(stock))
                floor_reps = [k for k in reps if k in zero]
                if not reps:
                    continue
                o, s = ours[reps[0]], stock[reps[0]]
                nb = s.get("neighbours")
                rows.append({
                    "scene": scene_name, "phase": phase, "ranks": ranks, "stock": style, "repeats": len(reps),
                    "steps": o["steps"], "atoms": o["atoms"], "neighbours": nb,
                    "contacts": s.get("contacts"),
                    "contact_fraction": s["contacts"] / nb if nb and s.get("contacts") is not None else None,
                    "pair_ours": med([ours[k]["Pair"] for k in reps]),
                    "pair_stock": med([stock[k]["Pair"] for k in reps]),
                    "loop_ours": med([ours[k]["loop"] for k in reps]),
                    "loop_stock": med([stock[k]["loop"] for k in reps]),
                    "ratio_pair": med([stock[k]["Pair"] / ours[k]["Pair"] for k in reps if ours[k]["Pair"] > 0]),
                    "ratio_loop": med([stock[k]["loop"] / ours[k]["loop"] for k in reps]),
                    # the lowest CPU use of the runs compared (CPU_USE_OFF_CORE)
                    "cpu_use_min": min((r["cpu_use"] for r in [ours[k] for k in reps] + [stock[k] for k in reps]
                                        if r.get("cpu_use") is not None), default=None),
                    "us_per_step_ours": statistics.median(ours[k]["Pair"] / ours[k]["steps"] * 1e6 for k in reps),
                    "us_per_step_stock": statistics.median(stock[k]["Pair"] / stock[k]["steps"] * 1e6 for k in reps),
                    # pair_style zero in the same repeat: the floor, and the ratios of the time above it
                    "pair_floor": med([zero[k]["Pair"] for k in floor_reps]),
                    "ratio_above_floor": med([(stock[k]["Pair"] - zero[k]["Pair"]) /
                                              (ours[k]["Pair"] - zero[k]["Pair"]) for k in floor_reps
                                              if ours[k]["Pair"] > zero[k]["Pair"]]),
                    "stock_over_floor": med([stock[k]["Pair"] / zero[k]["Pair"] for k in floor_reps
                                             if zero[k]["Pair"] > 0]),
                })
    return rows


def fmt_ms(ms, digits=3):
    if ms is None:
        return "-"
    if ms[1] == ms[2]:
        return f"{ms[0]:.{digits}g}"
    return f"{ms[0]:.{digits}g} ({ms[1]:.{digits}g}-{ms[2]:.{digits}g})"


def floor_bound(row) -> bool:
    """The goal not met where the stock style's Pair time is less than GOAL times the floor's
    (pair_style zero in the same repeat): not even a loop of no cost could meet it."""
    ratio, over = row.get("ratio_pair"), row.get("stock_over_floor")
    return bool(ratio and ratio[0] < GOAL and over and over[0] < GOAL)


def off_core(row) -> bool:
    """A run compared spent more than 1 - CPU_USE_OFF_CORE of its loop off its core (LAMMPS'
    "% CPU use"; waiting for a core or blocked in MPI)."""
    return row.get("cpu_use_min") is not None and row["cpu_use_min"] < CPU_USE_OFF_CORE


def verdict(row) -> str:
    """A row's ratio (median of the paired ratios) against GOAL, with floor_bound and off_core."""
    ratio = row.get("ratio_pair")
    if ratio is None:
        return "-"
    text = "yes" if ratio[0] >= GOAL else ("no, faster" if ratio[0] >= 1.0 else "no, slower")
    if floor_bound(row):
        text += f"; floor-bound (at most {row['stock_over_floor'][0]:.2f}x)"
    if off_core(row):
        text += f"; a run off its core (CPU use {100 * row['cpu_use_min']:.0f} %)"
    return text


def tables_markdown(rows: List[dict], meta: dict) -> str:
    lines = [f"Measured {meta['date']} on `{meta['host']}` ({meta['cpu']}), LAMMPS {meta['version']}, "
             f"plugin built from {meta['git']}, {meta['repeats']} repeat(s): median (min-max) of the "
             f"ratios of each repeat.  Ratio = stock Pair time / gran/hooke/stickslip Pair time "
             f"(> 1: ours faster); goal >= {GOAL}x in every phase, judged on the Pair section's time "
             f"with LAMMPS' default timer, as a user's log gives it.  CPU use: the lowest of the runs "
             f"compared (LAMMPS' \"% CPU use\"; below {100 * CPU_USE_OFF_CORE:.0f} % a run was off its core, waiting "
             f"for a core or blocked in MPI, for more than a tenth of its loop).  "
             f"Contacts and neighbour pairs at the end of the phase (stock run).", ""]
    for scene in SCENES:
        sub = [r for r in rows if r["scene"] == scene.name]
        if not sub:
            continue
        lines += [f"#### {scene.name}: {scene.title}", ""]
        runs = meta.get("runs_per_repeat", {}).get(scene.name, 1)
        if runs > 1:
            ours = [r["pair_ours"][0] for r in sub]
            lines += [f"Run {runs} times in each repeat ({runs * meta['repeats']} runs of each style): its phases "
                      f"take {1e3 * min(ours):.1f}-{1e3 * max(ours):.1f} ms of our Pair time, and the ratio "
                      "column's ranges show how far single runs scatter.", ""]
        if scene.steps and scene.shipped:
            lines += [f"Run lengths {', '.join(map(str, scene.steps))} steps (the deck: "
                      f"{', '.join(map(str, scene.shipped))})." + (f" {scene.note}" if scene.note else ""), ""]
        floor = any(r.get("pair_floor") for r in sub)
        if floor:
            lines += ["The floor: the same deck with `pair_style zero` (no forces), in the same repeat; "
                      "above it: (stock - zero) / (ours - zero); a phase is floor-bound where the stock "
                      f"Pair time is less than {GOAL}x the floor's.", ""]
        lines += ["| phase | ranks | stock style | steps | atoms | neighbour pairs | in contact | "
                  "stock Pair (s) | ours Pair (s) | " + ("zero Pair (s) | " if floor else "") +
                  "stock / ours, Pair | " + ("above the floor | " if floor else "") +
                  "stock / ours, loop | CPU use | >= 1.5x? |",
                  "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | " + ("---: | " if floor else "") +
                  "---: | " + ("---: | " if floor else "") + "---: | ---: | --- |"]
        for r in sub:
            frac = "-" if r["contact_fraction"] is None else f"{100 * r['contact_fraction']:.1f} %"
            use = "-" if r.get("cpu_use_min") is None else f"{100 * r['cpu_use_min']:.0f} %"
            lines.append(f"| {r['phase']} | {r['ranks']} | {LABEL[r['stock']]} | {r['steps']} | {r['atoms']} | "
                         f"{r['neighbours'] if r['neighbours'] is not None else '-'} | {frac} | "
                         f"{fmt_ms(r['pair_stock'])} | {fmt_ms(r['pair_ours'])} | " +
                         (f"{fmt_ms(r.get('pair_floor'))} | " if floor else "") +
                         f"{fmt_ms(r['ratio_pair'])} | " +
                         (f"{fmt_ms(r.get('ratio_above_floor'))} | " if floor else "") +
                         f"{fmt_ms(r['ratio_loop'])} | {use} | {verdict(r)} |")
        lines.append("")
    judged = [r for r in rows if r.get("ratio_pair")]
    met = [r for r in judged if r["ratio_pair"][0] >= GOAL]
    slower = [r for r in judged if r["ratio_pair"][0] < 1.0]
    bound = [r for r in judged if floor_bound(r)]
    off = [r for r in judged if off_core(r)]
    worst = min(judged, key=lambda r: r["ratio_pair"][0], default=None)
    lines.append(f"Goal met in {len(met)} of {len(rows)} (scene, phase, ranks, stock style) rows; "
                 f"ours slower in {len(slower)}; floor-bound (stock Pair time below {GOAL}x pair_style "
                 f"zero's) in {len(bound)} of those not met; a run off its core in {len(off)}" +
                 (f"; lowest ratio {worst['ratio_pair'][0]:.2f}x ({worst['scene']}, {worst['phase']}, "
                  f"{worst['ranks']} rank(s), against {LABEL[worst['stock']]})." if worst else "."))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", required=True, help="NAME=path of a tools/build.sh env file")
    ap.add_argument("--plugin", default=None, help="measure this plugin instead of the env file's")
    ap.add_argument("--scenes", default=None, help="comma list among " + ",".join(s.name for s in SCENES))
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--smoke", action="store_true", help="300 steps per phase, no doc")
    ap.add_argument("--tag", default="scenes")
    ap.add_argument("--no-doc", action="store_true")
    ap.add_argument("--work", default=str(Path(os.environ.get("TMPDIR", "/tmp")) / "granwave-scenes"))
    ap.add_argument("--tables-from", default=None, help="no runs: write the doc tables of this results file")
    args = ap.parse_args(argv)
    if args.tables_from:
        data = json.loads(Path(args.tables_from).read_text())
        tables = tables_markdown(data["summary"], data["meta"])
        write_marked_block(REPO / "doc" / "performance.md", "SCENES", "bench/scenes.sh", "Performance", tables)
        print(tables)
        return

    env = read_env(*args.env.split("=", 1))
    if args.plugin:
        from lmprun import snapshot_plugin
        env.plugin = snapshot_plugin("scenes", args.plugin)
    os.environ["GRANWAVE_LAMMPS_PREFIX"] = env.environ.get("GRANWAVE_LAMMPS_PREFIX", os.environ.get("GRANWAVE_LAMMPS_PREFIX", ""))
    chosen = [s for s in SCENES if not args.scenes or s.name in args.scenes.split(",")]
    ranks = [int(r) for r in args.ranks.split(",")]
    git_at_start = git_state() + (" (plugin given with --plugin)" if args.plugin else "")
    records = []
    work = Path(args.work)
    runs_per_repeat = {s.name: 1 if args.smoke else s.runs_per_repeat for s in chosen}
    for rep in range(args.repeats * max(runs_per_repeat.values(), default=1)):
        for scene in chosen:
            if rep >= args.repeats * runs_per_repeat[scene.name]:
                continue
            for r in ranks:
                for style in scene.styles + (["zero"] if scene.floor else []):
                    phases = run_scene(env, scene, style, r, work / f"{scene.name}-{style}-np{r}", args.smoke)
                    for p in phases:
                        p["repeat"] = rep
                    records += phases
                    print(f"[scenes {rep}] {scene.name:18s} np{r} {style:14s} " +
                          "  ".join(f"{p['phase']}: Pair {p['Pair']:.3f} s / loop {p['loop']:.3f} s"
                                    for p in phases), flush=True)
    meta = {"date": time.strftime("%Y-%m-%d %H:%M"), "host": platform.node(), "cpu": cpu_model(),
            "version": env.version, "repeats": args.repeats, "runs_per_repeat": runs_per_repeat,
            "git": git_at_start, "smoke": args.smoke,
            "argv": [a.replace(os.path.expanduser("~"), "~") for a in (argv or sys.argv[1:])]}
    rows = summarise(records)
    tables = tables_markdown(rows, meta)
    print(tables)
    if args.smoke:
        return
    outdir = REPO / "bench" / "results"
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / f"{args.tag}.json").write_text(json.dumps({"meta": meta, "runs": records, "summary": rows}, indent=1))
    with open(outdir / f"{args.tag}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["scene", "phase", "ranks", "stock", "steps", "atoms", "neighbours", "contacts",
                    "pair_stock_s", "pair_ours_s", "ratio_pair", "ratio_loop"])
        for r in rows:
            w.writerow([r["scene"], r["phase"], r["ranks"], r["stock"], r["steps"], r["atoms"], r["neighbours"],
                        r["contacts"], r["pair_stock"][0], r["pair_ours"][0],
                        r["ratio_pair"][0] if r["ratio_pair"] else None, r["ratio_loop"][0]])
    if not args.no_doc:
        write_marked_block(REPO / "doc" / "performance.md", "SCENES", "bench/scenes.sh", "Performance", tables)
        print(f"wrote doc/performance.md (SCENES-TABLES), bench/results/{args.tag}.json")


if __name__ == "__main__":
    main()
