"""The verdicts of the polydisperse section (granwave.studies.polydisperse): each flips when its
numbers cross its threshold; the writer runs on a result shaped as analyse() returns it."""

import copy

import numpy as np
import pytest

from granwave import paper
from granwave.studies import polydisperse as pd


def test_within_seeds_is_one_standard_deviation():
    # three packings of C = 9.876, 9.99, 10.02 (the spread of the 2 delta seeds): the paper's single
    # packing at 9.975 is inside their scatter, one at 9.975 + 2 sd is not
    c = np.array([9.876, 9.99, 10.02])
    m, sd = c.mean(), c.std(ddof=1)
    assert pd.verdict_within_seeds(m, sd, 9.975, "C").holds
    v = pd.verdict_within_seeds(m, sd, m + 2 * sd, "C")
    assert not v.holds and "outside the spread" in v.text
    assert not pd.verdict_within_seeds(m, 0.0, m, "C").holds      # one seed: no spread to judge by


def test_height_change_against_the_seed_scatter():
    h = np.array([0.0283, 0.0284, 0.0284])
    scatter = h.std(ddof=1) / h.mean()
    assert pd.verdict_height_change(1 + 0.5 * scatter, scatter).holds
    assert not pd.verdict_height_change(1 - 2 * scatter, scatter).holds


def test_discrepancy_matches_the_paper_to_its_digit():
    # "up to 9 %" is 8.5 .. 9.5 %: a V1 range 9.23 .. 9.73 % meets it, a front range 7.63 .. 8.06 % does not
    v = pd.verdict_discrepancy({"V1": (9.23, 9.73), "front": (7.63, 8.06)}, 9.0)
    assert v.holds and "matches our V1 discrepancy" in v.text and "not the front's" in v.text
    assert not pd.verdict_discrepancy({"V1": (9.6, 9.8), "front": (7.6, 8.4)}, 9.0).holds


def test_static_modulus_explains_only_within_the_residuals_scatter():
    assert pd.verdict_static_explains(-7.85, {"mean": -0.3, "std": 0.5}).holds
    v = pd.verdict_static_explains(-7.85, {"mean": -0.74, "std": 0.5})
    assert not v.holds and "not explained" in v.text and "accounts for 90.6 %" in v.text


def test_at_risk_counts_every_changed_contact():
    # lost 17 with 22 at risk of opening, gained 2 with 16 at risk of closing: accounted for;
    # one run with 20 lost and 19 at risk: not every one
    assert pd.verdict_at_risk([(17, 22, 2, 16), (13, 25, 2, 7)]).holds
    v = pd.verdict_at_risk([(20, 19, 1, 16), (17, 22, 2, 16)])
    assert not v.holds and "1 of 2 runs" in v.text


def test_relaxation_cost_in_steps_and_loop_time():
    # 10600 and 22700 steps against a 4200-step wave run are 2.5 and 5.4 times: longer, not an order of
    # magnitude; 2.13 s and 4.6 s of loop time against its 12.3 s are shorter
    v = pd.verdict_relaxation_cost([("to 1e-7", 10600), ("to 1e-12", 22700)], 4200,
                                   [("to 1e-7", 2.13), ("to 1e-12", 4.6)], 12.3)
    assert not v.holds
    assert "to 1e-7 2.5 times the wave run's, longer" in v.text and "to 1e-12 0.37 times the wave run's, shorter" in v.text
    assert "holds in neither" in v.text
    w = pd.verdict_relaxation_cost([("to 1e-7", 42000)], 4200, [("to 1e-7", 123.0)], 12.3)
    assert w.holds and "holds in steps and in loop time" in w.text


def test_at_rest_below_the_first_arrival_level():
    assert pd.verdict_at_rest(0.0023, 0.00067).holds
    assert not pd.verdict_at_rest(0.02, 0.00067).holds
    assert not pd.verdict_at_rest(0.0023, 0.011).holds


def _stats(v):
    return pd._stats(v)


def _entry(seed, da, c, v1, front, lost, risk_open, height):
    eq10 = 218.29 * np.sqrt(c / 12)
    static = front * 1.0074
    peaks = [{"z_over_l0": z, "time": 1e-4 * z / 80, "height": height * f, "pulse_end": 1e-4 * z / 70,
              "t_end": 1.4e-3, "t_end_is_record": True} for z, f in zip(paper.FIG2_POSITIONS, (1.0, 0.4, 0.33))]
    return {"seed": seed,
            "relax": {"coordination": c},
            "wave": {"peaks": peaks, "t_record": 1.4e-3, "v1": v1, "front": front, "v_lattice": 218.29,
                     "source_shift": 2e-7,
                     "dispersion": {"width": 1354 * (1 + 3 * da), "d_omega": 5710, "ridge_rms_percent": 2.7 * (1 + da),
                                    "v_long_ridge": front, "backscatter": 0.0056 * (1 + 4 * da)},
                     "rest": [{"z_over_l0": 150, "t_cut": 7.8e-4, "drift": 4e-10, "max_velocity": 1.4e-6,
                               "wave_velocity": 6e-3, "accel": None}]},
            "packing": {"small_overlaps": {"0.005": int(20 * da)},
                        "coordination": {"contacts": 16000, "members": c, "all": c - 0.036},
                        "at_risk": {"opening": risk_open, "closing": 16, "largest_stretch": 4e-8},
                        "eq10": {"v": eq10}, "static": {"v_p": static, "v_s": static / 1.41, "v_p_prestress": static * 0.998},
                        "radius_spread": da * 2e-6},
            "oscillation": {"contacts": {"first": 16000, "lost": lost, "gained": 2, "relative_range": (lost + 2) / 16000},
                            "coordination_t0": c, "coordination": {"relative_range": (lost + 2) / 16000},
                            "sliding_max": 0}}


def _summary(entries):
    s = pd._summary(entries)
    return s


def _result():
    by = {}
    for da, c0, v0 in (("0.5", 11.99, 215.8), ("1", 11.24, 203.4), ("2", 9.967, 180.75)):
        x = float(da)
        es = [_entry(4711 + i, x, c0 + d, v0 + 2 * d, (v0 + 2 * d) * 1.0178, 20 - 3 * i, 19 + 3 * i, 0.028 * (1 - 0.3 * x) + 1e-5 * i)
              for i, d in enumerate((-0.08, 0.0, 0.05))]
        by[da] = _summary(es)
    mono = {"name": "ncell-4", "peaks": [{"z_over_l0": z, "time": 1e-4 * z / 80, "height": 0.028 * f, "pulse_end": 1e-4,
                                          "t_end": 1.2e-3, "t_end_is_record": True}
                                         for z, f in zip(paper.FIG2_POSITIONS, (1.0, 0.4, 0.33))],
            "v1": 215.87, "front": 218.29, "v_lattice": 218.29, "source_shift": 2e-7, "t_record": 1.2e-3,
            "rest": [{"z_over_l0": 150, "t_cut": 7.8e-4, "drift": 1e-17, "max_velocity": 4e-11, "wave_velocity": 6e-3}],
            "dispersion": {"width": 1354, "d_omega": 5710, "ridge_rms_percent": 2.74, "v_long_ridge": 218.2,
                           "backscatter": 0.0056}}
    cost = {"reached_paper": True, "stage1_steps": 10600, "stage1_time": 2.13, "total_steps": 22700, "total_time": 4.6,
            "stage2_time": 2.46, "final_ratio": 8.3e-13, "final_epot": 0.01081, "initial_epot": 0.01302, "mean_ekin": 0.00109}
    und = {"reached_paper": False, "stage1_steps": 60000, "stage1_time": 19.4, "total_steps": 60000, "total_time": 19.4,
           "stage2_time": 0.0, "final_ratio": 0.0919, "initial_epot": 0.01302, "final_epot": 0.012, "mean_ekin": 0.00109}
    rel = {"methods": [{"gamma": 0.0, "drag": 0.0, "cost": und, "late_rate": None, "late_window": None,
                        "predicted_late_rate": 0.0, "reset_accel": None},
                       {"gamma": 0.05, "drag": 0.024, "cost": cost, "late_rate": 2410.0,
                        "late_window": {"rows": 3, "steps": 2700.0}, "predicted_late_rate": 2866.0,
                        "reset_accel": None}],
           "dt_md": 1 / 3 * 1e-6, "modes": None,
           "wave": {"steps": 4200, "time": 12.3, "relax_steps": 22700, "stage1_steps": 10600, "wave_modify_share": 0.5}}
    return {"by_poly": by, "monodisperse": mono, "delta": 2e-6, "relaxation": rel, "notes": []}


def test_markdown_of_a_result_states_each_verdict():
    md = pd.markdown(_result(), [])
    assert "Against the wave run, in steps (exact counts): to the paper's 1e-7 2.5 times the wave run's, longer" in md
    assert "shorter" in md and "holds in neither" in md
    assert "does not reach 1e-7 in its 60000 steps" in md
    assert "inside the spread between seeds" in md
    assert "lost <= at risk of opening and gained <= at risk of closing in 2 of 3 runs" in md
    assert "receiver side is at rest on the scale of the wave" in md
    assert "the change grows with Da at both positions" in md.replace("Here the change grows", "the change grows")
    # the 2 delta speeds 9.3 % below eq. 10 instead: the writer follows the numbers
    r = _result()
    for e in r["by_poly"]["2"]["runs"]:
        e["wave"]["front"] = e["packing"]["eq10"]["v"] * 0.91
    r["by_poly"]["2"] = pd._summary(r["by_poly"]["2"]["runs"])
    assert "matches our V1 discrepancy" not in pd.markdown(r, []) or "front discrepancy" in pd.markdown(r, [])
