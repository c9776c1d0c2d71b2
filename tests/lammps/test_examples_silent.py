"""Every example deck runs (shortened) without a warning or error from the
granwave styles: the guards (energy balance, damping limit, friction
settings, rotations, layer fit, source amplitude and Ricker resolution) stay
silent on the scenes they were written for."""
import re

import pytest

from lammps_run import PLUGIN, REPO, run_lammps

OURS = re.compile(r"^(WARNING|ERROR).*(gran/hooke/stickslip|wave/source|stress/layer)", re.M)
SHORT = {"nlayers": 40, "nsamples": 100}
DECKS = {
    "p_wave/in.p_wave": {},
    "s_wave/in.s_wave": {},
    "damping/in.damping": {},
    "friction/in.friction": {},
    "anisotropy/in.anisotropy": {"nlayers": 60},
    "polydisperse/in.polydisperse": {},    # relaxes to E_kin/E_pot < 1e-7 (6,500 steps)
    "benchmark/in.bench": {"nsteps": 300},
    "benchmark/in.accuracy": {"thermo_every": 10},
}


@pytest.mark.parametrize("deck", sorted(DECKS))
def test_example_runs_without_granwave_warnings(tmp_path, deck):
    variables = dict(SHORT, plugin=PLUGIN, examples=REPO / "examples", outdir=tmp_path, **DECKS[deck])
    script = (REPO / "examples" / deck).read_text()
    out = run_lammps(script, tmp_path, variables=variables, plugin=False)
    found = OURS.findall(out)
    assert not found, "\n".join(l for l in out.splitlines() if OURS.match(l))
