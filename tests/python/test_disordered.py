"""granwave.disordered on synthetic numbers: the exponent fits, the EMT exponent, the arrival
levels of an Airy front, the coherent-S criterion and every verdict flipping at its
threshold."""
import math

import numpy as np
import pytest

from granwave import disordered as dis


def test_power_fit_recovers_an_exponent_and_its_error():
    p = np.logspace(4, 6, 5)
    exact = dis.power_fit(p, 3.0 * p ** (1 / 6))
    # an exact power law: the slope to round-off of ln over two decades, no residual
    assert exact.exponent == pytest.approx(1 / 6, abs=1e-12) and exact.stderr < 1e-12
    assert exact.prefactor == pytest.approx(3.0, rel=1e-10)
    # scatter: the standard error is sqrt(s^2 / sum (X - mean X)^2), s^2 the residual variance
    rng = np.random.default_rng(1)
    pp = np.repeat(p, 3)
    y = pp ** 0.25 * np.exp(rng.normal(0, 0.01, pp.size))
    fit = dis.power_fit(pp, y)
    X, Y = np.log(pp), np.log(y)
    slope, icpt = np.polyfit(X, Y, 1)
    s2 = np.sum((Y - slope * X - icpt) ** 2) / (pp.size - 2)
    assert fit.exponent == pytest.approx(slope, rel=1e-12)
    assert fit.stderr == pytest.approx(math.sqrt(s2 / np.sum((X - X.mean()) ** 2)), rel=1e-9)
    with pytest.raises(ValueError):
        dis.power_fit([1, 2], [1, 2])


def test_emt_exponent_fixed_and_rising_coordination():
    p = np.logspace(4, 6, 5)
    const = np.full(5, 6.5)
    # at fixed Z and phi: Hertz 1/6, linear 0 (module docstring)
    assert dis.emt_exponent("hertz", p, const, np.full(5, 0.64)).exponent == pytest.approx(1 / 6, abs=1e-12)
    assert abs(dis.emt_exponent("linear", p, const, np.full(5, 0.64)).exponent) < 1e-12
    # Z ~ p^0.1: linear V ~ Z^(1/2) gives 0.05; Hertz (Z phi)^(1/3) at fixed phi adds 0.1/3
    z = 6.0 * (p / 1e4) ** 0.1
    assert dis.emt_exponent("linear", p, z, np.full(5, 0.64)).exponent == pytest.approx(0.05, abs=1e-12)
    assert dis.emt_exponent("hertz", p, z, np.full(5, 0.64)).exponent == pytest.approx(1 / 6 + 0.1 / 3, abs=1e-12)
    with pytest.raises(ValueError):
        dis.emt_exponent("coulomb", p, z, z)


def test_the_third_of_an_airy_front_travels_at_its_speed():
    # u/Delta = integral_x^inf Ai, x = (z - V t)/(c t^(1/3)) (module docstring): the crossings of
    # 1/3 travel at V, those of 1/2 lag by a distance growing as t^(1/3) (slower), those of 5 % lead
    from scipy.special import airy
    from scipy.integrate import cumulative_trapezoid

    # up to Ai's first zero (-2.338) the integral is monotonic: integral_s^inf Ai = integral_s^12 Ai
    # (the rest is below 1e-16)
    s = np.linspace(-2.3, 12, 14301)
    tail = cumulative_trapezoid(airy(s)[0][::-1], -s[::-1], initial=0)[::-1]
    V, c = 100.0, 2e-3
    t = np.linspace(1e-4, 1e-3, 10)
    for level, faster in ((1 / 3, None), (0.5, False), (0.05, True)):
        x = float(np.interp(level, tail[::-1], s[::-1]))   # tail decreases with s
        z = V * t + x * c * np.cbrt(t)
        v_fit = np.polyfit(t, z, 1)[0]
        if faster is None:
            assert abs(x) < 2e-3  # the 1/3 crossing at x = 0, to the grid's ds = 1e-3
        else:
            assert (v_fit > V) == faster


def test_bracket_finds_the_levels_around_the_reference():
    levels = dis.LEVELS
    assert dis.bracket(levels, [0.07, 0.03, 0.01, -0.01, -0.03, -0.05]) == (1 / 3, 0.5)
    assert dis.bracket(levels, [0.07, 0.03, -0.01, -0.02, -0.03, -0.05]) == (0.2, 1 / 3)
    assert dis.bracket(levels, [0.07, 0.03, 0.02, 0.01, 0.005, 0.001]) is None  # every level faster
    assert dis.bracket(levels, [0.07, None, 0.01, -0.01, None, None]) == (1 / 3, 0.5)


def test_s_front_coherent_flips_at_its_thresholds():
    n_layers = 56
    layers_ok = math.ceil(dis.S_COHERENT_MIN_LAYERS * n_layers)
    ok, _ = dis.s_front_coherent((50.0, 0.9 * dis.S_COHERENT_MAX_RSE * 50.0, layers_ok), n_layers)
    assert ok
    few, why = dis.s_front_coherent((50.0, 0.01, layers_ok - 1), n_layers)
    assert not few and "layers" in why
    noisy, why = dis.s_front_coherent((50.0, 1.1 * dis.S_COHERENT_MAX_RSE * 50.0, n_layers), n_layers)
    assert not noisy and "standard error" in why
    assert not dis.s_front_coherent(None, n_layers)[0]


def test_verdict_within_flips_at_the_bound():
    b = dis.LONG_WAVE_RTOL
    assert "all 3 within 2 %" in dis.verdict_within([-0.9 * b, 0.0, 0.5 * b], b, "P")
    assert "1 of 3 outside 2 %" in dis.verdict_within([-1.1 * b, 0.0, 0.5 * b], b, "P")
    assert "no run" in dis.verdict_within([None], b, "P")


def test_verdict_exponent_flips_at_two_standard_errors():
    s = dis.EXPONENT_SIGMAS
    inside = dis.PowerFit(1 / 6 + 0.9 * s * 0.01, 0.01, 1.0, 15)
    outside = dis.PowerFit(1 / 6 + 1.1 * s * 0.01, 0.01, 1.0, 15)
    assert "agrees with" in dis.verdict_exponent(inside, 1 / 6, "1/6")
    assert "lies above" in dis.verdict_exponent(outside, 1 / 6, "1/6")


def test_verdict_steepening_flips():
    mid = np.array([2e4, 6e4, 2e5, 6e5])
    se = np.full(4, 0.01)
    gap = dis.EXPONENT_SIGMAS * math.hypot(0.01, 0.01)
    rising = dis.verdict_steepening(mid, np.array([0.2 + 1.1 * gap, 0.2, 0.2, 0.2]), se)
    flat = dis.verdict_steepening(mid, np.array([0.2 + 0.9 * gap, 0.2, 0.2, 0.2]), se)
    assert "rises towards low pressure" in rising and "does not change" in flat
    near = dis.verdict_steepening(mid, np.array([0.25 + 0.5 * dis.EXPONENT_SIGMAS * 0.01, 0.2, 0.2, 0.2]), se)
    assert "within 2 standard errors of 1/4" in near
    assert "not within" in dis.verdict_steepening(mid, np.array([0.3, 0.2, 0.2, 0.2]), se)


def _rows(law, exponent, seeds=3, z_exp=0.0):
    rows = []
    rng = np.random.default_rng(2)
    for p in np.logspace(4, 6, 5):
        for s in range(1, seeds + 1):
            v = 50.0 * (p / 1e4) ** exponent * (1 + rng.normal(0, 1e-3))
            rows.append(dict(law=law, pressure=p, pressure_target=p, seed=s, phi=0.64, z_all=6.0 * (p / 1e4) ** z_exp,
                             z_nr=6.0, M_zz=1e6, G_xz=4e5, p_half=(v, 0.05, 50), p_third=(v, 0.05, 50), p_bracket=(1 / 3, 0.5),
                             v_p_relaxed=v, v_p_affine=1.1 * v, v_s_relaxed=0.6 * v, v_s_affine=0.7 * v,
                             s_half=None, s_coherent=False, p_half_dev=0.0, p_third_dev=0.0, static_over_shift=0.5))
    return rows


def test_summarise_hertz_exponent_verdict_flips_between_one_sixth_and_one_quarter():
    sixth = dis.summarise(_rows("hertz", 1 / 6), "hertz")
    quarter = dis.summarise(_rows("hertz", 1 / 4), "hertz")
    assert sixth["fits"]["p_half"][1].exponent == pytest.approx(1 / 6, abs=3e-3)  # 1e-3 noise over 2 decades
    for i in (0, 1):  # sqrt(M/rho) and the 50 % arrivals
        assert "agrees with EMT at fixed Z, 1/6" in sixth["verdicts"][i]
        assert "lies above EMT at fixed Z, 1/6" in quarter["verdicts"][i]
    # the EMT exponent with the (constant) measured Z and phi is 1/6 as well
    assert "agrees with that EMT exponent" in sixth["verdicts"][2]
    assert "coherent front" in sixth["verdicts"][-1] and "in 0 of 15" in sixth["verdicts"][-1]


def test_summarise_linear_z_dependence():
    # V ~ Z^(1/2) with Z ~ p^0.1: the EMT exponent 0.05 agrees, fixed Z (0) does not
    rows = _rows("linear", 0.05, z_exp=0.1)
    out = dis.summarise(rows, "linear")
    assert "lies above EMT at fixed Z, 0" in out["verdicts"][1]
    assert "agrees with that EMT exponent" in out["verdicts"][2]


def test_summarise_lag_and_bracket_verdicts_flip():
    rows = _rows("hertz", 1 / 6)
    same = dis.summarise(rows, "hertz")
    assert any("by more than 2 combined standard errors in 0 of 15" in v for v in same["verdicts"])
    for r in rows:  # the third faster than the half by 3 combined standard errors (0.05 each)
        r["p_third"] = (r["p_half"][0] + 3 * math.hypot(0.05, 0.05), 0.05, 50)
    lagging = dis.summarise(rows, "hertz")
    assert any("by more than 2 combined standard errors in 15 of 15" in v for v in lagging["verdicts"])
    assert any("between the speeds of two neighbouring arrival levels in 15 of 15" in v for v in lagging["verdicts"])
    for r in rows:
        r["p_bracket"] = None
    assert any("levels in 0 of 15 columns (levels none)" in v for v in dis.summarise(rows, "hertz")["verdicts"])


def test_summarise_s_bracket_verdict_counts_the_coherent_fronts_and_flips():
    rows = _rows("hertz", 1 / 6)
    assert not any("S: sqrt(G_xz/rho_bulk) lies between" in v for v in dis.summarise(rows, "hertz")["verdicts"])
    for r in rows:   # coherent S fronts whose 1/3 and 50 % arrivals bracket sqrt(G/rho), then in 5 of them not
        r.update(s_coherent=True, s_third_dev=0.01, s_half_dev=-0.01, s_bracket=(1 / 3, 0.5))
    text = "S: sqrt(G_xz/rho_bulk) lies between the speeds of two neighbouring arrival levels in {} of 15 columns " \
           "with a coherent front"
    assert any(text.format(15) + " (levels 33.3-50 %)" in v for v in dis.summarise(rows, "hertz")["verdicts"])
    for r in rows[:5]:
        r["s_bracket"] = None
    assert any(text.format(10) in v for v in dis.summarise(rows, "hertz")["verdicts"])
    rows[5]["s_coherent"] = False     # a column without a coherent front is not counted
    assert any("levels in 9 of 14 columns with a coherent front" in v for v in dis.summarise(rows, "hertz")["verdicts"])


def test_summarise_static_motion_verdict_flips():
    rows = _rows("linear", 0.05, z_exp=0.1)
    assert any("below 1 times the source shift in 15 of 15" in v for v in dis.summarise(rows, "linear")["verdicts"])
    rows[0]["static_over_shift"] = 1.0 * dis.STATIC_OVER_SHIFT_MAX
    assert any("below 1 times the source shift in 14 of 15" in v for v in dis.summarise(rows, "linear")["verdicts"])


def test_subtract_reference_leaves_the_wave():
    from granwave.run import RunData

    t = np.arange(5) * 1e-6
    z = np.arange(3) * 2e-3
    drift = np.outer(t, [1.0, -2.0, 3.0])             # the column's own motion, in both runs
    wave = np.outer(t ** 2, [1.0, 1.0, 1.0])          # the source's response, in the wave run only
    static = np.full((5, 3), 7.0)                     # a static stress, kept
    meta = {"dt": 1e-6}
    run = RunData(t=t, z=z, fields={"uz": drift + wave, "szz": static + wave, "z": np.tile(z, (5, 1))}, meta=meta)
    ref = RunData(t=t, z=z, fields={"uz": drift, "szz": static + 0 * wave, "z": np.tile(z, (5, 1))}, meta=meta)
    out = dis.subtract_reference(run, ref)
    # (drift + wave) - drift: the round-off of the sum, a few ulps of |drift| <= 1.2e-5 (2e-21 each)
    np.testing.assert_allclose(out.fields["uz"], wave, rtol=0, atol=1e-20)
    np.testing.assert_array_equal(out.fields["szz"], static + wave)
    np.testing.assert_array_equal(out.fields["z"], run.fields["z"])
    short = RunData(t=t[:4], z=z, fields={k: v[:4] for k, v in ref.fields.items()}, meta=meta)
    with pytest.raises(ValueError):
        dis.subtract_reference(run, short)


def test_summarise_modulus_and_shear_verdicts_flip():
    rows = _rows("hertz", 1 / 6)
    for r in rows:
        r["M_zz"] = 1e6 * (r["pressure"] / 1e4) ** (1 / 3)
    out = dis.summarise(rows, "hertz")
    assert any("M_zz(p) exponent" in v and "agrees with EMT at fixed Z, 1/3" in v for v in out["verdicts"])
    # _rows: affine/relaxed 1.1 for P and 0.7/0.6 for S: larger for G in every packing
    assert any("larger for G_xz than for M_zz in 15 of 15" in v for v in out["verdicts"])
    for r in rows:
        r["M_zz"] = 1e6 * (r["pressure"] / 1e4) ** 0.5
        r["v_s_affine"] = 0.6 * r["v_s_relaxed"] / 0.6 * 1.05
    out = dis.summarise(rows, "hertz")
    assert any("M_zz(p) exponent" in v and "lies above EMT at fixed Z, 1/3" in v for v in out["verdicts"])
    assert any("larger for G_xz than for M_zz in 0 of 15" in v for v in out["verdicts"])
