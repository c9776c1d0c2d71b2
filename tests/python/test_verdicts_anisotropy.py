"""The verdicts of the anisotropy section (granwave.studies.anisotropy), and its writer on the
five axis waves recorded as pre-loaded plane chains."""

import copy

import pytest

from granwave import analysis as ana
from granwave.studies import anisotropy, waves
from test_study_waves import chain_run


def test_preload_residual_verdict_is_nearer_the_chain_than_the_ideal_lattice():
    # Cxxxx/Czzzz: ideal 1.25, pre-loaded chain 1.2505; a front ratio at 1.2509 lies nearer the chain
    rows = [("Cxxxx/Czzzz", 1.25, 1.2505, 1.2509), ("Czzzz/Czxzx", 2.0, 2.004, 2.0034)]
    assert anisotropy.verdict_preload_residuals(rows).holds
    v = anisotropy.verdict_preload_residuals(rows + [("Czxzx/Cyxyx", 2.0, 2.0081, 2.0030)])
    assert not v.holds and "2 of 3 ratios" in v.text


@pytest.fixture(scope="module")
def result():
    by_wave = {}
    for wave in anisotropy.WAVES:
        run = chain_run(*wave, n_layers=140 if wave[0] == "x" else 120)
        by_wave[wave] = anisotropy.analyse_wave(run, ana.analyse_run(run))
    d = waves.contact_geometry(run.meta)[1]
    C = anisotropy.eq10_tensor(float(run.meta["k"]), d)
    speeds = {}
    for wave, w in by_wave.items():
        s = dict(w["measured"])
        s.update({f"theory_{k}": w["theory"][k] for k in ("eq10", "lattice", "preload", "V1_chain")})
        speeds[wave] = s
    return waves._clean({"waves": [by_wave[w] for w in anisotropy.WAVES], "missing": [],
                         "ratios": anisotropy.analyse_ratios(speeds, C)})


def test_markdown_of_the_lattice_states_its_verdicts(result):
    md = anisotropy.markdown(result, [])
    # eq. 10 and the lattice are exact for the FCC lattice: the paper's ratios to the slopes' precision
    assert "give the paper's ratios to" in md and "exactly (round-off" in md
    assert "ratios lie nearer the pre-loaded chain's than the ideal lattice's in" in md
    r = copy.deepcopy(result)
    r["ratios"][0]["eq10"] = r["ratios"][0]["paper"] * (1 + 2e-6)
    assert "not exactly (threshold" in anisotropy.markdown(r, [])
