"""The verdicts of the friction section (granwave.studies.friction): each flips when its numbers
cross its threshold; the writer runs on a result shaped as analyse() returns it."""

import copy

import numpy as np
import pytest

from granwave import paper
from granwave.studies import friction as fr
from granwave.studies import waves

KTS = list(paper.FRICTION_KT_OVER_K)


def test_preload_threshold_is_the_s_plane_springs_shift():
    # S along z without friction: plane spring K = kn - 3 f/l per particle, so the speed goes as
    # sqrt(1 - 3 f/(l kn)); the pre-loaded chain of studies.waves gives the same shift
    a, kn = paper.RADIUS, paper.NORMAL_STIFFNESS
    d = 2 * a * (1 - paper.OVERLAP_OVER_DIAMETER)
    m, l0 = paper.PARTICLE_MASS, d / np.sqrt(2)
    f_over_l = kn * (2 * a - d) / d
    shift = 100 * (1 - waves.long_wave_speed(waves.plane_springs("z", "x", kn, d, 2 * a - d), m, l0)
                   / waves.long_wave_speed(waves.plane_springs("z", "x", kn, d, 0.0), m, l0))
    assert fr.preload_speed_percent(f_over_l / kn) == pytest.approx(shift, rel=1e-9)


def test_identical_only_at_zero():
    assert fr.verdict_identical([0.0, 0.0], 0).holds
    assert not fr.verdict_identical([0.0, 1e-16], 0).holds
    assert not fr.verdict_identical([0.0, 0.0], 3).holds


def test_matches_at_its_threshold():
    assert fr.verdict_matches([-0.004, 0.03], 0.15, "front").holds
    v = fr.verdict_matches([-0.004, 0.3], 0.15, "front")
    assert not v.holds and "beyond the 0.15 % threshold" in v.text


def test_ratio_to_chain_within_twice_the_residual():
    assert fr.verdict_ratio_to_chain([(3.012, 3.011), (5.790, 5.790)], 7e-4).holds
    assert not fr.verdict_ratio_to_chain([(3.012, 3.012 * (1 + 1.5e-3))], 7e-4).holds


def test_coda_to_chain_within_twice_the_residual():
    assert fr.verdict_coda_to_chain([(0.352, 0.352), (0.26, 0.26 + 1e-3)], 7e-4).holds
    assert not fr.verdict_coda_to_chain([(0.26, 0.26 + 2e-3)], 7e-4).holds


def test_same_coda_within_the_rescaled_shape_difference():
    assert fr.verdict_same_coda(0.315, 0.315, 0.0273).holds
    v = fr.verdict_same_coda(0.315, 0.256, 0.0273)
    assert not v.holds and "changes in the time of the wave" in v.text


def test_precursor_coefficient_by_the_larger_change():
    # S plateaus: 109 Pa at (0.001, 0.001), 170 Pa with mus doubled, 86.3 Pa with mud halved
    assert fr.verdict_precursor({(0.001, 0.001): 109.0, (0.002, 0.001): 170.0, (0.001, 0.0005): 86.3}).holds
    assert not fr.verdict_precursor({(0.001, 0.001): 109.0, (0.002, 0.001): 120.0, (0.001, 0.0005): 60.0}).holds


def _pulse(ratio, kt, src_ratio, coda_scaled):
    return {"peak": 4000 * ratio, "peak_ratio": ratio, "chain_peak_ratio": ratio * (1 + 1e-4), "sigma0_zz": 141.7e3,
            "peak_over_rho_v2_ratio": ratio / (1 + kt), "peak_over_source_ratio": src_ratio, "coda": 0.3,
            "coda_windows": [coda_scaled], "coda_rms": 700 * ratio, "coda_above_shear_top": 0.1,
            "shear_part_ratio": ratio, "t_head": 1e-4, "t_peak": 1e-4 + 1e-6, "peak_half_rule": 4000 * ratio}


def _row(mode, kt, v0):
    v = v0 * np.sqrt(1 + kt)
    ratio = 1 + kt if mode == "P" else 1 + 2.4 * kt
    src = 1 + 0.001 * kt if mode == "P" else 0.8 - 0.05 * kt
    pulse = {z: _pulse(ratio if kt else 1.0, kt, src if kt else 1.0, 0.315) for z in ("10", "80", "150")}
    return {"kt": kt * 1e5, "kt_over_k": kt, "lattice": v, "eq10": v if mode == "P" else v0 * np.sqrt(1 + 3 * kt),
            "frozen": v0 * np.sqrt(1 + 3 * kt),
            "speeds": {"front": v * (1 + 1e-4), "V1": v * 0.989, "V1_airy": v * 0.99, "V1_layers": [2, 190, 189],
                       "V1_rms_l0": 0.17},
            "omega0_fit": 309019 * np.sqrt(1 + kt) * (1 + 2e-4), "omega0_lattice": 309019 * np.sqrt(1 + kt),
            "pulse": pulse, "chain_pulse": {z: {"coda": 0.3} for z in pulse},
            "chain_difference": {"10": 1e-4, "80": 7e-4, "150": 5e-4}, "stress_scales": {"rho_v2": 1 + kt},
            "c3_over_sine": 1.0, "airy_peak_ratio": ratio, "sine_deviation": None, "ridge": None}


def _result():
    P = [_row("P", kt, 218.29) for kt in KTS]
    S = [_row("S", kt, 154.36) for kt in KTS]
    ps = [{"kt_over_k": kt, "factor": 1 + kt, "peak_ratio": {"10": 1 + kt, "80": 1 + kt, "150": 1 + kt},
           "shape_max": {"10": 0.003 * (1 + kt), "80": 0.009 * (1 + kt), "150": 0.014 * (1 + kt)}}
          for kt in KTS[1:]]
    ps[-1]["chain"] = {"shape_max": {"10": 0.004, "80": 0.02, "150": 0.023}, "peak_ratio": {"10": 3.0, "80": 3.0, "150": 3.0}}
    ps[-1]["chain_faithful"] = {"shape_max": {"10": 0.0104, "80": 0.0272, "150": 0.0418},
                                "peak_ratio": {"10": 3.01, "80": 3.011, "150": 3.011}}
    runs = [{"pol": pol, "mus": mus, "mud": mud, "max": mx, "share_max": mx / 19136, "t_max": 6e-4, "t_first": None if not mx else 1e-6,
             "contacts": [19136]}
            for pol in ("z", "x") for mus, mud, mx in ((0.5, 0.5, 0), (0.5, 0.25, 0), (0.001, 0.001, 4160),
                                                       (0.002, 0.001, 704), (0.001, 0.0005, 1024))]
    pairs = [{"pol": pol, "ref": ref, "other": other, "max": mx, "before": mx, "after": mx / 2, "peak_ref": 4480.0}
             for pol in ("z", "x") for ref, other, mx in (((0.5, 0.5), (0.5, 0.25), 0.0), ((0.5, 0.5), (0.001, 0.001), 1.49),
                                                          ((0.001, 0.001), (0.001, 0.0005), 1.37),
                                                          ((0.001, 0.001), (0.002, 0.001), 0.5))]
    pre = [{"pol": pol, "mus": mus, "mud": mud, "level": lvl}
           for pol in ("x", "z") for (mus, mud), lvl in (((0.001, 0.001), 109.0), ((0.002, 0.001), 170.0),
                                                         ((0.001, 0.0005), 86.3))]
    return {"P": P, "S": S, "kt_over_k": KTS, "p_scaling": ps, "prestress_over_k": 0.001001,
            "sliding": {"runs": runs, "pairs": pairs, "position": 80, "precursor": pre},
            "sliding_friction_study": [{"max": 0, "contacts": [19136]}]}


def test_markdown_of_a_result_states_each_verdict():
    md = fr.markdown(_result(), [])
    assert "the runs are identical to the last bit (threshold: zero difference)" in md
    assert "front against it: the largest agrees within" in md
    assert "| increases: at z/l0 = 80" in md
    assert "the rise is the linear lattice's" in md
    assert "the P coda is the same in the time of the wave" in md
    assert "residual from their chains): the lattice's too" in md
    assert "mus sets its height, mud moves it less" in md
    assert "a first peak decreases at kt/k = 2 only over the source stress (S)" in md
    assert "the shape difference grows with the distance travelled and with kt." in md
    assert "is below the smallest difference this section explains with the chains" in md
    r = _result()
    r["p_scaling"][0]["shape_max"]["10"] = 1e-4           # a residual of 7e-4 is then above it
    assert "there the chains do not explain the records" in fr.markdown(r, [])
    r = _result()
    for row in r["P"]:
        row["speeds"]["front"] = row["lattice"] * 1.003
    assert "front against it: the largest differs by" in fr.markdown(r, [])
