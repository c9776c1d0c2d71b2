"""The benchmark decks (examples/benchmark, run by bench/run.sh and
bench/accuracy.sh, which CI does not run) still run, and give every pair style
the same physics.

in.bench sets the stock styles to the coefficients of gran/hooke/stickslip
(same kn, kt, mu, no damping: examples/benchmark/pair_style.lmp).  In the
P-wave scene the springs stay tangential and far below the Coulomb limit, so
the laws agree: after 60 steps of the step source the kinetic energies agree
to 1e-9 relative (measured: gran/hooke/history 2e-11, granular 1.4e-10, whose
lever arm a - delta/2 differs from ours).  A 1 % error in kt changes it by
1.3e-3.
"""
import re

import pytest

from lammps_run import PLUGIN, REPO, run_lammps

BENCH = REPO / "examples" / "benchmark" / "in.bench"
ACCURACY = REPO / "examples" / "benchmark" / "in.accuracy"
EXAMPLES = REPO / "examples"


def run_deck(deck, tmp_path, name, **variables):
    script = (f"variable examples index {EXAMPLES}\nvariable outdir index {tmp_path / name}\n"
              + "\n".join(f"variable {k} index {v}" for k, v in variables.items())
              + f"\ninclude {deck}\n")
    # the decks load the plugin themselves (variable plugin)
    return run_lammps(f"variable plugin index {PLUGIN}\n" + script, tmp_path / name, plugin=False)


def bench_value(text, key):
    return float(re.findall(rf"BENCH .*?\b{key} ([0-9.eE+-]+)", text)[-1])


@pytest.mark.parametrize("model", ["frictionless", "frictional"])
def test_bench_deck_gives_all_styles_the_same_physics(tmp_path, model):
    friction = {"kt": 2e4, "mus": 0.5} if model == "frictional" else {}
    styles = ["stickslip", "hooke_history", "granular"] + (["hooke"] if model == "frictionless" else [])
    ke = {}
    for style in styles:
        out = run_deck(BENCH, tmp_path, f"{model}-{style}", style=style, nsteps=60, **friction)
        assert bench_value(out, "contacts") == 19136    # 4x4x200 FCC, 6 per particle less the ends
        ke[style] = bench_value(out, "ke")
    assert ke["stickslip"] > 0
    for style, value in ke.items():
        assert value == pytest.approx(ke["stickslip"], rel=1e-9), style


@pytest.mark.parametrize("style", ["stickslip", "hooke_history"])
def test_accuracy_deck_runs(tmp_path, style):
    # 5 samples of 3 steps: the sweep's layer file and thermo, for ours and a stock style
    out = run_deck(ACCURACY, tmp_path, style, style=style, nsamples=5,
                   steps_per_sample=3, kt=2e4, mus=0.5)
    assert "Loop time" in out
    rows = [l for l in (tmp_path / style / "layers.dat").read_text().splitlines()
            if l and not l.startswith("#") and len(l.split()) == 2]
    assert len(rows) == 6    # samples 0..5, one header line "step nlayers" each
