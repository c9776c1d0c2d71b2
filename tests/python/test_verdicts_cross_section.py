"""The verdicts of the cross-section section (granwave.studies.cross_section): each flips when
its numbers cross its threshold."""

import numpy as np
import pytest

from granwave.studies import cross_section as cs


def test_reordered_sum_differs_by_about_sqrt_n_ulps():
    # the threshold's premise: summing N = 12 n^2 numbers of one sign and magnitude in two random
    # orders differs by a few units of the sum's last place times sqrt(N), not by N
    rng = np.random.default_rng(7)
    for n in (8, 16):
        N = cs.CONTACTS_PER_PARTICLE * n * n
        worst = 0.0
        for _ in range(20):
            x = 1.0 + 1e-3 * rng.standard_normal(N)
            a = b = 0.0
            for u, v in zip(rng.permutation(x), rng.permutation(x)):
                a += u
                b += v
            worst = max(worst, abs(a - b) / np.spacing(a))
        assert worst < 3 * cs.roundoff_ulps(n)
        assert cs.roundoff_ulps(n) == pytest.approx(np.sqrt(N))


def _diff(n, ulps, at_t0=0.0):
    scale = 9.8e-10
    return {"ncell": n, "value": ulps * scale, "at_t0": at_t0, "over_time": list(np.linspace(0, ulps * scale, 10)),
            "t": 1.185e-3, "z_over_l0": 194.0}


def test_roundoff_verdict_flips_above_the_reordered_sum_or_at_t0():
    scale = 9.8e-10
    assert cs.verdict_roundoff([_diff(8, 3.1), _diff(16, 3.6)], scale).holds
    v = cs.verdict_roundoff([_diff(8, 3.1), _diff(16, 1.01 * cs.roundoff_ulps(16))], scale)
    assert not v.holds and "beyond" in v.text and "changes the signal" in v.text
    assert not cs.verdict_roundoff([_diff(8, 3.1, at_t0=1e-12)], scale).holds
    assert "grows with time" in cs.verdict_roundoff([_diff(8, 3.1)], scale).text


def test_noise_model_verdict_uses_the_seed_scatter_at_each_z():
    pairs = {"10": [0.246, 0.255, 0.244], "80": [0.407, 0.217, 0.208]}
    s10 = 0.255 / 0.244
    assert cs.verdict_noise_model({"10": [0.99, 1.02], "80": [0.59, 1.49]}, pairs).holds
    v = cs.verdict_noise_model({"10": [0.99, 1.01 * s10], "80": [1.0]}, pairs)
    assert not v.holds and "z/l0 = 10" in v.text and "outside" in v.text


def test_speed_trend_needs_to_exceed_the_seed_range():
    seeds = [179.32, 181.75, 180.4]
    assert not cs.verdict_speed_trend([181.65, 180.55, 179.81], seeds).holds
    assert cs.verdict_speed_trend([184.0, 181.0, 178.0], seeds).holds
    assert not cs.verdict_speed_trend([184.0, 178.0, 181.0], seeds).holds   # not monotonic


def _result():
    zs = ("10", "80", "150")
    mono = {"ncell": [4, 8, 16], "reference_ncell": 4, "peak_Pa": 4013.6, "peak_z_over_l0": 10, "sigma0_Pa": 141700.0,
            "ulp_scale": 9.8e-10, "print_scale": 2.5e-10, "differences": [_diff(8, 3.1), _diff(16, 3.6)],
            "V1": {"4": 215.87, "8": 215.87, "16": 215.87}, "front": {}, "not_measured": [], "dt": 1e-6}
    pairs = {"10": [0.246, 0.255, 0.244], "80": [0.407, 0.217, 0.208], "150": [0.479, 0.148, 0.387]}
    model = {z: {"seed_rms": 0.3, "pairs": {"4-8": 0.2, "8-16": 0.1, "4-16": 0.18},
                 "single_run_noise": {"4": 0.18, "8": 0.09, "16": 0.045}} for z in zs}
    diffs = [{"a": 4, "b": 8, "by_z": {"10": 0.194, "80": 0.25, "150": 0.153}},
             {"a": 8, "b": 16, "by_z": {"10": 0.1, "80": 0.068, "150": 0.094}},
             {"a": 4, "b": 16, "by_z": {"10": 0.175, "80": 0.317, "150": 0.248}}]
    poly = {"ncell": [4, 8, 16], "first_peak": {str(n): {z: 0.01 for z in zs} for n in (4, 8, 16)},
            "coordination": {"4": 10.0, "8": 10.05, "16": 10.0}, "seed_coordination": {"4711": 10.0, "4712": 9.9},
            "V1": {"4": 181.65, "8": 180.55, "16": 179.81}, "front": {"4": 184.7, "8": 185.3, "16": 183.2},
            "differences": diffs, "not_measured": [], "model": model,
            "seeds": {"seeds": ["4711", "4712", "4713"], "pairs": pairs,
                      "V1": {"4711": 181.75, "4712": 179.32, "4713": 180.4}, "front": {"4711": 184.7, "4712": 183.0}}}
    return {"mono": mono, "poly": poly}


def test_markdown_of_a_result_states_each_verdict():
    md = cs.markdown(_result(), [])
    assert "round-off only, no dependence on the cross-section" in md
    assert "The cross-sections differ by what the sample noise of a layer average predicts" in md
    assert "less than the seed range" in md
    r = _result()
    r["poly"]["differences"][0]["by_z"]["10"] = 0.6       # 3 x the model at z/l0 = 10, where the seeds agree to 5 %
    assert "not those of the 1/n sample noise alone" in cs.markdown(r, [])
