"""The verdicts of the waves section (granwave.studies.waves): each flips when its numbers
cross its threshold; the writer runs on the pre-loaded layer chain recorded as a run."""

import copy

import numpy as np
import pytest

from granwave import paper
from granwave import analysis as ana
from granwave.studies import waves
from test_study_waves import chain_run


@pytest.fixture(scope="module")
def p_and_s():
    p, s = chain_run("z", "z", n_layers=200, n_samples=1000), chain_run("z", "x", n_layers=200, n_samples=1000)
    rp, rs = ana.analyse_run(p), ana.analyse_run(s)
    P, S = waves.analyse_mode(p, rp), waves.analyse_mode(s, rs)
    return P, S, waves.analyse_mode_wavelengths(p, rp)


def test_signal_trend_of_the_chain_holds_and_flips_when_z_is_reversed(p_and_s):
    # the lattice's step response at z/l0 = 10, 80: later, smaller and slower with distance
    # (section 3.1); the same two signals in the reverse order come earlier, larger and faster
    P = p_and_s[0]
    sig = P["signals"]
    assert len(sig) >= 2
    assert waves.verdict_signal_trend(sig, P["dt"]).holds
    v = waves.verdict_signal_trend(sig[::-1], P["dt"])
    assert not v.holds and "no delay beyond dt" in v.text
    # one signal twice: no delay, no drop, no longer rise
    same = waves.verdict_signal_trend([sig[0], dict(sig[0], z_over_l0=sig[0]["z_over_l0"] + 1)], P["dt"])
    assert not same.holds and "no smaller peak" in same.text and "no slower rise" in same.text


def test_structure_verdict_flips_on_one_contact():
    census = {"sliding_max": 0, "contacts_min": 24896, "contacts_max": 24896}
    assert waves.verdict_structure(census).holds
    assert not waves.verdict_structure(dict(census, contacts_max=24897)).holds
    assert not waves.verdict_structure(dict(census, sliding_max=1)).holds


def test_paper_speed_precision_is_the_printed_digit_carried_through_the_inversion():
    # V = V0 cos(pi/lambda): moving lambda by +-0.05 l0 (its printed digit) moves V by the
    # precision to first order; the second-order term is (0.05/lambda)^2 ~ 4e-5 of it
    lam = np.array(paper.WAVELENGTH_K_L0)
    h = waves.WAVELENGTH_K_HALF_UNIT
    v = lambda x: paper.V_OMEGA_PZ * np.cos(np.pi / x)  # noqa: E731
    num = (v(lam + h) - v(lam - h)) / 2
    np.testing.assert_allclose(waves.paper_speed_precision(lam, paper.V_OMEGA_PZ), num, rtol=1e-3)


def test_positions_verdict_counts_within_the_tolerance():
    z, ref = paper.WAVELENGTH_POSITIONS, paper.WAVELENGTH_VT_L0
    tol = [paper.WAVELENGTH_VT_MARGIN_L0] * 5
    assert waves.verdict_positions([r + 0.9 for r in ref], ref, tol, z).holds
    v = waves.verdict_positions([r + 0.9 for r in ref[:4]] + [ref[4] + 1.1], ref, tol, z)
    assert not v.holds and "4 of 5" in v.text and "z/l0 = 10, 15, 20 and 80" in v.text
    missing = waves.verdict_positions([r for r in ref[:4]] + [None], ref, tol, z)
    assert missing.holds and "not measured at z/l0 = 150" in missing.text


def test_dispersion_summary_flips_at_the_papers_own_fit_vs_theory_gap(p_and_s):
    # the paper calls V_omega = 218.59 against Vpz = 218.50 m/s perfect agreement: a fit within half
    # that of every reference agrees with each, one twice as far from the paper's does not
    P, S = copy.deepcopy(p_and_s[0]), {}
    thr = waves.PAPER_FIT_VS_THEORY_PERCENT["P"]
    assert thr == pytest.approx(100 * (218.59 / 218.50 - 1), rel=1e-12)
    for f in P["sine_fit"].values():
        if isinstance(f, dict):
            f["omega0"], f["v_omega"] = paper.OMEGA0_PZ, paper.V_OMEGA_PZ
    th = P["theory"]
    th.update(omega0=paper.OMEGA0_PZ, omega0_preload=paper.OMEGA0_PZ, v_omega=paper.V_OMEGA_PZ,
              v_long_preload=paper.V_OMEGA_PZ)
    P["sine_fit"]["n_window_samples"] = None
    P["front_speed"]["value"] = paper.V_OMEGA_PZ * (1 + 0.5 * thr / 100)
    text = waves.dispersion_summary(P, S)
    assert text.count("every row agrees") == 3 and "beyond" not in text
    P["sine_fit"]["fft"]["v_omega"] = paper.V_OMEGA_PZ * (1 - 2 * thr / 100)
    text = waves.dispersion_summary(P, S)
    assert "the largest (V_omega, exact spacing) differs by" in text and "beyond the 0.041 % threshold" in text


def test_wavelength_section_names_what_reproduces_and_does_not_dress_up_the_time_shift(p_and_s):
    P, S, wl = p_and_s
    md = waves.markdown({"P": P, "S": S, "wavelengths": wl}, [])
    # the lattice's local V is 1.4 .. 2.8 % above the V behind the paper's lambda (their precision is
    # 0.02 .. 0.18 m/s): the paper's V and its 2 pi/k do not reproduce; its V T with T the full
    # oscillation does within +-1
    assert "its V(z) does not" in md and "its lambda = 2 pi/k does not" in md
    assert "lambda = V T does with T = the first full oscillation" in md
    assert "no method the paper states" in md and "What reproduces the paper's V" not in md
    assert "our local V is the lattice's, the paper's is not" in md
    # fed the V behind the paper's lambda, the same writer says its V(z) reproduces
    wl2 = copy.deepcopy(wl)
    wl2["speeds"]["five_layer"] = list(wl["paper_v_implied"])
    md2 = waves.markdown({"P": P, "S": S, "wavelengths": wl2}, [])
    assert "its V(z) does (" in md2
