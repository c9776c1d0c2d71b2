"""The verdicts of the damping section (granwave.studies.damping): each is fed numbers on
both sides of its threshold and must flip; the writer is run on a result built from the
section-2.1 contact scales, no LAMMPS and no sweep tree."""

import numpy as np
import pytest

from granwave import paper
from granwave.studies import damping as dm

K = paper.NORMAL_STIFFNESS
M = paper.PARTICLE_MASS
GRID = [0.0, 0.001, 0.00215, 0.00464, 0.01, 0.0215, 0.0464, 0.1, 0.215, 0.464, 1.0]  # the sweep's gamma0 (kg/s)


def _ratio_range(gamma0):
    """t_gamma/tc at gamma0 x 10^(-+resolution), as analyse() records it."""
    out = []
    for e in (1, -1):
        sc = dm.contact_scales(K, M, M, gamma0 * 10 ** (e * dm.STRONGEST_DECAY_RESOLUTION_DECADES))
        out.append(sc.t_gamma / sc.tc)
    return out


def test_strongest_decay_verdict_flips_at_the_papers_printed_digit():
    # the paper's "t_gamma ~ 2 tc" read to its digit is 1.5 .. 2.5; our value carries the grid's
    # 0.05 decade. A strongest decay where t_gamma/tc = 2 meets it; one where the whole resolved
    # interval lies above 2.5 (ratio 2.5 x 10^0.05 x 1.01, i.e. 1 % beyond the widened edge) does not
    m_ij = M / 2
    widen = 10 ** dm.STRONGEST_DECAY_RESOLUTION_DECADES
    at_two = dm.gamma_for_tgamma_over_tc(K, m_ij, 2.0)
    assert dm.verdict_strongest_decay(*sorted(_ratio_range(at_two))).holds
    far = dm.gamma_for_tgamma_over_tc(K, m_ij, 2.5 * widen * 1.01)
    v = dm.verdict_strongest_decay(*sorted(_ratio_range(far)))
    assert not v.holds and "2 +- 0.5" in v.text
    near = dm.gamma_for_tgamma_over_tc(K, m_ij, 2.5 * widen * 0.99)
    assert dm.verdict_strongest_decay(*sorted(_ratio_range(near))).holds


def _rows(ratios):
    m_ij = M / 2
    rows = []
    for z, r in zip(paper.FIG3_RIGHT_POSITIONS, ratios):
        g = dm.gamma_for_tgamma_over_tc(K, m_ij, r)
        rows.append({"z_over_l0": z, "t_gamma_over_tc": r, "t_gamma_over_tc_range": sorted(_ratio_range(g))})
    return rows


def test_strongest_decay_range_says_where_it_holds():
    # t_gamma/tc rising with distance from 2 to 4.5: it holds near the source only, and the
    # verdict names the positions; all at 2: it holds everywhere; all at 5: nowhere
    v = dm.verdict_strongest_decay_range(_rows([2.0, 2.4, 3.5, 4.0, 4.5]))
    assert not v.holds and "only near the source, z/l0 = 10 .. 45" in v.text and "not at z/l0 = 80, 115 and 150" in v.text
    assert dm.verdict_strongest_decay_range(_rows([2.0] * 5)).holds
    none = dm.verdict_strongest_decay_range(_rows([5.0] * 5))
    assert not none.holds and "at no position" in none.text


def test_direction_is_relative_to_the_lattice_speed():
    # undamped 215.95 m/s below the lattice's 218.29: a rise goes toward it, a fall away, and a rise
    # that overshoots by more than the undamped deficit goes away again
    assert dm.direction_to_lattice(215.95, 217.94, 218.29) == "toward"
    assert dm.direction_to_lattice(215.95, 213.7, 218.29) == "away from"
    assert dm.direction_to_lattice(215.95, 218.29 + 2.5, 218.29) == "away from"


def test_speed_change_verdict_flips_at_the_printed_precision_of_vp1():
    thr = 100 * dm.VP1_HALF_UNIT / paper.VP1          # 0.5 m/s of 216 m/s
    assert thr == pytest.approx(0.2315, abs=1e-4)
    assert dm.verdict_speed_change(0.99 * thr, thr).holds
    v = dm.verdict_speed_change(1.01 * thr, thr)
    assert not v.holds and "beyond the 0.23 % threshold" in v.text


def test_width_explains_a_change_only_in_its_own_direction():
    # a longer pulse (higher group velocity at its wavelength) predicts a faster peak
    assert dm.verdict_width_explains(+0.9, 210.6, 217.2).holds
    v = dm.verdict_width_explains(-1.05, 210.6, 217.5)
    assert not v.holds and "not explained" in v.text


def test_coda_floor_is_the_level_where_the_first_lobe_ends():
    level = dm.PULSE_END_LEVEL
    # a lobe followed by nothing: the measure returns the signal at the crossing, <= level
    t = np.arange(400) * 1e-6
    s = np.exp(-0.5 * ((t - 100e-6) / 10e-6) ** 2)
    pc = dm.pulse_and_coda(s, 1e-6)
    assert dm.coda_at_floor(pc.coda_ratio, level)
    assert dm.verdict_coda_gone([pc.coda_ratio]).holds
    # a burst of twice the level after it is above the floor
    s2 = s + np.where(t > 200e-6, 2 * level * np.sin(3e5 * (t - 200e-6)), 0.0)
    pc2 = dm.pulse_and_coda(s2, 1e-6)
    assert not dm.coda_at_floor(pc2.coda_ratio, level)
    assert not dm.verdict_coda_gone([pc.coda_ratio, pc2.coda_ratio]).holds


def test_pulse_vs_coda_needs_more_than_the_sampling_error():
    err = 1 - np.cos(np.sqrt(2 * K / M) * 1e-6)       # the zone-edge ringing sampled every 1 us
    assert 0.01 < err < 0.013
    assert dm.verdict_pulse_vs_coda(0.68, 0.101, err).holds
    assert not dm.verdict_pulse_vs_coda(0.68, 0.68 / (1 + err) * 1.001, err).holds
    assert not dm.verdict_pulse_vs_coda(0.5, 0.9, err).holds


def test_exponent_bound_is_a_bound_on_the_fit():
    # every log10 y moved by +-e at random signs: the fitted slope never moves by more than the bound
    z = np.array(paper.FIG3_RIGHT_POSITIONS, dtype=float)
    e = 0.05
    b = dm.exponent_bound(z, e)
    rng = np.random.default_rng(4)
    base = dm.power_law_exponent(z, z ** -0.4)
    worst = max(abs(dm.power_law_exponent(z, z ** -0.4 * 10 ** (e * rng.choice([-1, 1], z.size))) - base)
                for _ in range(300))
    assert worst <= b * (1 + 1e-9)
    # and the bound is reached by the sign pattern of dx
    lx = np.log10(z)
    assert abs(dm.power_law_exponent(z, z ** -0.4 * 10 ** (e * np.sign(lx - lx.mean()))) - base) == pytest.approx(b)
    assert dm.verdict_exponent(-0.37, -0.40, b).holds
    assert not dm.verdict_exponent(-0.37 + 2 * b, -0.40, b).holds


def _result(v1, width_T=None):
    """A damping result as analyse() returns it, from the contact scales and the given V1 (m/s)
    per gamma0 of GRID; first peaks and codas decay with gamma0 as exp(-gamma0/0.1)."""
    sc = dm.contact_scales(K, M, M, paper.DAMPING_GAMMA0)
    un = dm.contact_scales(K, M, M, 0.0)
    m_ij = M / 2
    by = []
    for z, r in zip(paper.FIG3_RIGHT_POSITIONS, (1.36, 2.62, 3.2, 3.65, 4.07)):
        g = dm.gamma_for_tgamma_over_tc(K, m_ij, r)
        by.append({"z_over_l0": z, "gamma0": g, "slope": -0.3, "at_edge": False, "t_gamma_over_tc": r,
                   "t_gamma_over_tc_range": sorted(_ratio_range(g)), "gamma0_estimate": 0.9 * g, "reason": None})
    T = width_T or [77.2e-6 * (1 + 2 * g) for g in GRID]
    l0 = paper.RADIUS * np.sqrt(2)
    width = [{"T": t, "lambda_over_l0": v * t / l0, "k": 2 * np.pi / (v * t), "v_group": 218.29 * np.cos(np.pi * l0 / (v * t))}
             for t, v in zip(T, v1)]

    def coda(g):
        return {"coda_ratio": 0.47 * np.exp(-g / 0.02) + 0.005, "peak": 0.028 * np.exp(-g / 0.3),
                "coda": 0.028 * np.exp(-g / 0.3) * (0.47 * np.exp(-g / 0.02) + 0.005)}

    return {"gamma0": GRID, "positions_z_over_l0": list(paper.FIG3_RIGHT_POSITIONS),
            "contact": {"gamma0": sc.gamma0, "m_ij": sc.m_ij, "tc": sc.tc, "r": sc.r, "t_gamma": sc.t_gamma,
                        "t_gamma_over_tc": sc.t_gamma / sc.tc, "tc_undamped": un.tc},
            "strongest_decay": {"gamma0_t_gamma_2tc": dm.gamma_for_tgamma_over_tc(K, m_ij, 2.0), "by_position": by,
                                "exponent_T_undamped": 0.314, "exponent_gamma0": -0.401,
                                "exponent_gamma0_bound": dm.exponent_bound(paper.FIG3_RIGHT_POSITIONS, 0.05)},
            "coda_sampling_error": 0.012,
            "speed": {"V1": v1, "front": [218.28 + 8 * g for g in GRID], "v_long": 218.29,
                      "V1_max_change": dm.relative_change(v1, v1[0]), "front_max_change": 0.04,
                      "width_z_over_l0": 80, "width": width},
            "coda": {"10": [coda(g) for g in GRID], "80": [coda(g) for g in GRID]},
            "coda_gamma0": 0.1, "not_measured": []}


def test_markdown_says_the_direction_of_each_speed_change():
    # the sweep's shape: V1 rises toward the lattice up to 0.215 kg/s and falls below the
    # undamped value at 1 kg/s, while the pulse keeps lengthening
    v1 = [215.95, 215.96, 215.97, 216.0, 216.1, 216.3, 216.8, 217.5, 217.94, 216.5, 213.7]
    md = dm.markdown(_result(v1), [])
    assert "largest rise, +0.92 % to 217.94 m/s at gamma0 = 0.215 kg/s, is toward the lattice" in md
    fall = 100 * (213.7 / 215.95 - 1)
    assert f"largest fall, {fall:+.2f} % to 213.7 m/s at gamma0 = 1 kg/s, is away from the lattice" in md
    assert "does not explain this change, which is not explained here" in md
    assert "beyond the 0.23 % threshold" in md
    assert "holds only near the source, z/l0 = 10 .. 45" in md
    # speeds within 0.2 % of the undamped one and only rising: 'hardly changes' holds, no fall is named
    calm = [215.95 * (1 + 0.002 * g) for g in GRID]
    md2 = dm.markdown(_result(calm), [])
    assert "it hardly changes, as the paper says" in md2 and "largest fall" not in md2
