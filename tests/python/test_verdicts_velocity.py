"""The verdicts of the velocity-source section (granwave.studies.velocity): each flips when its
numbers cross its threshold; the writer runs on a result shaped as analyse() returns it."""

import numpy as np
import pytest

from granwave import lattice, paper
from granwave.studies import velocity as vs
from granwave.studies import waves


def test_same_speed_threshold_is_the_printed_precision_of_vp1():
    thr = vs.SAME_SPEED_PERCENT
    assert thr == pytest.approx(100 * 0.5 / 216)
    assert vs.verdict_same_speed(216.0 * (1 + 0.9 * thr / 100), 216.0).holds
    v = vs.verdict_same_speed(217.87, 215.87)          # +0.93 %: beyond
    assert not v.holds and "beyond the 0.23 % threshold" in v.text


def test_ringing_threshold_is_the_preloads_shift_of_omega0():
    # the pre-loaded P chain's zone edge 2 sqrt(K1/m), K1 = 2 kn (1 - delta/d), lies exactly at the
    # threshold below the unloaded omega0; the ringing measured there agrees, 2x farther does not
    m, kn, a = paper.PARTICLE_MASS, paper.NORMAL_STIFFNESS, paper.RADIUS
    d = 2 * a * (1 - paper.OVERLAP_OVER_DIAMETER)
    w0 = lattice.layer_chain_omega0(kn, m)
    w_pre = waves.chain_omega0(waves.plane_springs("z", "z", kn, d, 2 * a - d), m)
    assert 100 * (1 - w_pre / w0) == pytest.approx(vs.RINGING_PERCENT, rel=1e-9)
    assert vs.verdict_ringing(w_pre * (1 + 1e-6), w0).holds
    assert not vs.verdict_ringing(w0 * (1 - 2 * vs.RINGING_PERCENT / 100), w0).holds


def test_weaker_primary_needs_more_than_the_floor():
    assert vs.verdict_weaker_primary([1.92, 2.48, 2.69], [0.47, 0.69, 0.72]).holds
    v = vs.verdict_weaker_primary([1.92, 0.69 + 0.5 * vs.PULSE_END_LEVEL, 2.69], [0.47, 0.69, 0.72])
    assert not v.holds and "1 of 3 positions" in v.text


def _result(v1_kick=217.87):
    sig = lambda peak, coda, imp: [{"z_over_l0": z, "first_peak": peak / (1 + i), "coda_ratio": coda + 0.1 * i,  # noqa: E731
                                    "net_impulse_ratio": imp, "reason": None} for i, z in enumerate(paper.FIG2_POSITIONS)]
    w0 = lattice.layer_chain_omega0(paper.NORMAL_STIFFNESS, paper.PARTICLE_MASS)
    return {"v0": 0.01, "omega0": w0, "v_long": 218.29, "not_measured": [],
            "velocity": {"signals": sig(0.0039, 1.92, 1e-4), "V1": v1_kick, "front": 219.02, "ringing_omega": w0 * 0.9997},
            "step": {"signals": sig(0.028, 0.47, 0.4), "V1": 215.87, "front": 218.74, "ringing_omega": w0 * 0.9998,
                     "amplitude": 2e-7},
            "derivative": {"scale": 2.0951e-6, "scale_theory": 2.0944e-6, "shift": 1.687e-7, "dt_md": 1 / 3 * 1e-6,
                           "rms_residual": 5e-4, "rms_residual_no_shift": 0.0319, "t_window": 1.2e-3, "layers": [2, 197]}}


def test_markdown_follows_the_speeds():
    md = vs.markdown(_result(), [])
    assert "not explained: the kicked signal is the step's derivative" in md
    assert "the speeds differ beyond the threshold" in md
    assert "That is the zone-edge frequency omega0" in md
    md2 = vs.markdown(_result(v1_kick=215.87 * 1.001), [])
    assert "at the same speeds" in md2 and "not explained" not in md2
