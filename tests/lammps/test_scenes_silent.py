"""The scene suite's drop-in decks (bench/scenes.py: LAMMPS' pour, granregion
box (as shipped and with a tangential spring), funnel and mixer decks made
linear, and bench/scenes/in.packing) run
silent with gran/hooke/stickslip: every WARNING line of our run is one the
stock style's run of the same deck prints too.  Diagnostics that depend on
the fixes are made when a run starts, so the funnel's and mixer's `balance`
command, which initialises the pair style before `fix nve/sphere` exists,
must not make one.  A few hundred steps per run (bench/scenes.py --smoke;
the box deck whole, its regions follow the step number): the warnings of
setup and of the first steps."""
import re
import sys

import pytest

from lammps_run import PLUGIN, REPO, lammps_version, run_lammps

sys.path.insert(0, str(REPO / "bench"))
import scenes  # noqa: E402

DROPIN = ["pour", "box", "box-spring", "funnel", "mixer", "packing"]


def warnings(out):
    """WARNING lines without numbers and source locations (the runs' values differ)."""
    lines = [l for l in out.splitlines() if l.startswith("WARNING")]
    return {re.sub(r"[-+]?\d[\d.eE+-]*", "#", re.sub(r"\s*\(src/[^)]*\)\s*$", "", l)) for l in lines}


@pytest.mark.parametrize("nprocs", [1, pytest.param(2, marks=pytest.mark.slow)])
@pytest.mark.parametrize("name", DROPIN)
def test_scene_deck_prints_no_warning_the_stock_style_does_not(tmp_path, name, nprocs):
    scene = next(s for s in scenes.SCENES if s.name == name)
    if name == "packing" and lammps_version() <= 20220106:
        pytest.skip("bench/scenes/in.packing inserts with 'create_atoms random ... overlap', which LAMMPS "
                    "29 Sep 2021 does not have")
    found = {}
    for style in scene.styles:
        text, variables = scenes.deck_text(scene, style, smoke=True)
        variables.update(plugin=PLUGIN, examples=REPO / "examples", outdir=tmp_path / style)
        out = run_lammps(text, tmp_path / style, nprocs=nprocs, variables=variables, plugin=False)
        assert "Loop time" in out
        found[style] = warnings(out)
    ours, stock = found[scene.styles[0]], set().union(*(found[s] for s in scene.styles[1:]))
    assert ours <= stock, "warnings of gran/hooke/stickslip only:\n" + "\n".join(sorted(ours - stock))
