"""The report on runs it was not tuned for: a band-limited (Ricker) source, runs that
reflect at the held far end and runs too short for the pulse to cross (layer chain)."""

import csv

import numpy as np
import pytest

from granwave import chain, cli, dispersion as disp, report, speed
from granwave import analysis as ana, pulse, run as grun, theory as gth, windows

A, KN = 1e-3, 1e5                      # paper particle (section 2.2)
M = 2000 * 4 / 3 * np.pi * A**3
K = 2 * KN                             # P-wave layer coupling per particle
W = np.sqrt(K / M)
DT_MD = 0.02 / W
EVERY = 5
L0 = 2 * A / np.sqrt(2)
OMEGA0 = 2 * W                         # exact chain omega0 = 309019 1/s
F0 = 0.3 * OMEGA0 / (2 * np.pi)        # Ricker peak frequency: the zone edge is not excited
N = 120


def _run(path, n, n_steps, waveform="ricker"):
    r = chain.simulate_chain(n, K, M, DT_MD, n_steps, sample_every=EVERY, amplitude=2e-7,
                             waveform=waveform, param=F0)
    chain.write_run_dir(str(path), r, L0, KN, M, A, timestep=DT_MD,
                        extra={"waveform": waveform, "amplitude": 2e-7})
    return path


@pytest.fixture(scope="module")
def ricker_runs(tmp_path_factory):
    """A 120-layer run 1.6 crossing times long (reflects), the same source on a 240-layer
    chain over the same time (no reflection reaches layers < 120), and a run 0.6 crossing long."""
    d = tmp_path_factory.mktemp("ricker")
    n_steps = int(1.6 * N / W / DT_MD)
    return (_run(d / "reflected", N, n_steps), _run(d / "long", 2 * N, n_steps),
            _run(d / "short", N, int(0.6 * N / W / DT_MD)))


@pytest.fixture(scope="module")
def reflected(ricker_runs):
    """(RunData, RunAnalysis) of the reflected run with the defaults."""
    run = grun.load_run(str(ricker_runs[0]))
    return run, ana.analyse_run(run)


def test_report_defaults_on_a_reflected_and_a_short_run(ricker_runs, tmp_path, capsys):
    reflected_dir, long, short = ricker_runs
    for run_dir in (reflected_dir, short):
        out = tmp_path / run_dir.name
        assert cli.main(["--no-progress", "report", str(run_dir), "--out", str(out)]) == 0
        text = (out / "report.md").read_text()
        assert "| Vp1 linear fit of peak z(t) vs long-wave speed (m/s) | not measured" not in text
    capsys.readouterr()
    ref = grun.load_run(str(long))
    for run_dir in (reflected_dir, short):
        res = ana.analyse_run(grun.load_run(str(run_dir)))
        # the same layers of a chain twice as long: no reflection can reach them in the record
        tr, _ = pulse.track_stress_pulse(ref, layers=(int(res.layers[0]), int(res.layers[-1]) + 1))
        # the reflected front's head is cut at Ai(4)/Ai_max = 1.8e-3 (x2 at the held end) of its
        # height; such a ripple shifts a peak of rise time tau ~ 14 samples by <= 4e-3 tau = 0.05 dt
        np.testing.assert_allclose(res.peaks.time, tr.peaks.time, rtol=0, atol=0.05 * EVERY * DT_MD)
    # the reflected run tracks from the first candidate layer and drops only the last ones, whose
    # first peak the reflection reaches first; each is listed with its reason
    res = ana.analyse_run(grun.load_run(str(reflected_dir)))
    assert res.layers[0] == 2 and res.layers[-1] < N - 3
    assert [j for j, _ in res.track.dropped] == list(range(res.layers[-1] + 1, N - 2))


def test_t_max_limits_every_quantity(reflected):
    run = reflected[0]
    t_max = 0.5 * float(run.t[-1])
    res = ana.analyse_run(run, t_max=t_max)
    assert np.all(res.peaks.time <= t_max) and res.t_window <= t_max
    assert res.spectrum.omega.size == int(np.floor(t_max / run.meta["dt"] * (1 + 1e-12))) + 1
    with pytest.raises(ValueError, match="t_max must be positive"):
        windows.usable_record(run, t_max=-1.0)


def test_band_limited_fit(ricker_runs, reflected, capsys):
    run, res = reflected
    fit = res.fit
    # resolution: every ridge point within half a frequency bin of the branch bounds the
    # least-squares omega0 error by (d_omega/2) sum|s| / sum s^2 over the fitted points
    s = np.sin(fit.k * L0 / 2)
    bound = 0.5 * res.spectrum.d_omega * np.sum(np.abs(s)) / np.sum(s * s)
    assert abs(fit.omega0 - OMEGA0) < bound
    # the Ricker spectrum (w/ws)^2 exp(-(w/ws)^2) at omega0 = ws/0.3 is 1.8e-4 of its peak: the
    # zone edge is not excited, so the band must stop below it
    assert res.band.k_hi < 0.9 * np.pi / L0
    # over the whole zone the leakage at the source frequency pulls the fit far off (the failure fixed)
    whole = disp.fit_sine(res.spectrum.k, res.ridge, L0)
    assert abs(whole.omega0 - OMEGA0) > 10 * bound
    # granwave dispersion: the excited band by default, --k-range for the whole zone
    t_max = f"{res.t_window!r}"
    assert cli.main(["--no-progress", "dispersion", str(ricker_runs[0]), "--t-max", t_max]) == 0
    out = capsys.readouterr().out
    assert f"omega0           {fit.omega0:.8g} 1/s" in out and "excited band" in out
    k_hi = np.pi / L0
    assert cli.main(["--no-progress", "dispersion", str(ricker_runs[0]), "--t-max", t_max,
                     "--k-range", f"0:{k_hi!r}"]) == 0
    both = disp.fit_sine_both_ridges(res.spectrum, res.ridge, L0, (0.0, k_hi))
    assert f"omega0           {both.omega0:.8g} 1/s" in capsys.readouterr().out


def test_group_velocity_of_the_chain():
    # along z, omega = omega0 sin(k l0/2) exactly (kt = 0): d omega/dk = (omega0 l0/2) cos(k l0/2)
    for pol, w0 in (("z", OMEGA0), ("x", 2 * np.sqrt(KN / M))):
        meta = {"a": A, "k": KN, "m": M, "l0": L0, "direction": "z", "polarisation": pol}
        for frac in (0.1, 0.5, 0.9):
            k, vg = gth.group_velocity(meta, frac * w0)
            assert k == pytest.approx(2 / L0 * np.arcsin(frac), rel=1e-9)  # bisection to 1e-12 of the zone
            # central difference over 1e-6 of the zone: truncation ~1e-12, round-off 1e-16/1e-6
            assert vg == pytest.approx(w0 * L0 / 2 * np.sqrt(1 - frac**2), rel=1e-8)
    with pytest.raises(ValueError, match="not on the acoustic branch"):
        gth.group_velocity(meta, 1.01 * 2 * np.sqrt(KN / M))


def test_pulse_compared_with_group_velocity_at_its_dominant_frequency(reflected):
    run, res = reflected
    p = res.pulse
    # a semi-infinite chain driven at its end carries u_j(w) = U(w) exp(i k j l0), so the layer
    # force K (u_{j-1} - u_{j+1})/2 has |U(w)| |sin(k l0)|, with the Ricker's |U| ~ (w/ws)^2 exp(-(w/ws)^2)
    ws = 2 * np.pi * F0
    w = np.linspace(1, 0.99 * OMEGA0, 200001)
    kl = 2 * np.arcsin(w / OMEGA0)
    expect = w[np.argmax((w / ws) ** 2 * np.exp(-(w / ws) ** 2) * np.sin(kl))]
    n = int(np.floor(res.t_end[p.layer] / run.meta["dt"])) + 1
    resolution = 2 * np.pi / (16 * n * run.meta["dt"])  # zero-padded bin of pulse_theory
    assert p.omega == pytest.approx(expect, abs=resolution)
    assert p.v_group == pytest.approx(OMEGA0 * L0 / 2 * np.sqrt(1 - (p.omega / OMEGA0) ** 2), rel=1e-8)
    # the report's row, as report.json stores it and report.md prints it
    data = report.report_data(run, res)
    rows = {q["label"]: (q["measured"], q["theory"]) for q in data["quantities"]}
    name = f"Vp1 vs group velocity at the dominant frequency {p.omega:.6g} 1/s (m/s)"
    assert rows[name] == (res.linear.velocity, p.v_group)
    assert f"| {name} | {res.linear.velocity:.6g} | {p.v_group:.6g} |" in report.report_markdown(data)
    # a step has no dominant frequency: the long-wave comparison only
    step = dict(run.meta, waveform="step")
    assert ana.analyse_run(grun.RunData(run.t, run.z, run.fields, step)).pulse is None


def test_speed_and_report_tell_one_story(ricker_runs, reflected, tmp_path, capsys):
    run_dir = ricker_runs[0]
    res = reflected[1]
    assert cli.main(["--no-progress", "speed", str(run_dir), "--csv", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"V1 (linear fit)  {res.linear.velocity:.8g} m/s" in out
    assert res.track.sign_reason in out and "first peak (s)" in out
    with open(tmp_path / "arrivals.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["layer"]) for r in rows] == res.layers.tolist()
    # repr round-trips floats: the CSV holds exactly the tracked times
    assert [float(r["t_first_peak_s"]) for r in rows] == res.peaks.time.tolist()
    with open(tmp_path / "speed.csv", newline="") as fh:
        assert [float(r["v_m_per_s"]) for r in csv.DictReader(fh)] == res.profile.speed.tolist()
    # --sign -1 follows the other lobe in both commands
    neg = ana.analyse_run(grun.load_run(str(run_dir)), sign=-1)
    assert cli.main(["--no-progress", "speed", str(run_dir), "--negative"]) == 0
    assert f"V1 (linear fit)  {neg.linear.velocity:.8g} m/s" in capsys.readouterr().out


def test_leading_lobe_sets_the_sign():
    # bipolar pulse whose trailing (negative) lobe is the larger one (1.5x): the leading
    # positive lobe is the pulse
    t = np.arange(400)[:, None] * 1e-7
    tp = 1e-5 + np.arange(8)[None, :] * 2e-6
    lead = np.exp(-((t - tp) ** 2) / (2 * (1e-6) ** 2))
    trail = -1.5 * np.exp(-((t - tp - 6e-6) ** 2) / (2 * (1e-6) ** 2))
    tr = speed.track_pulse(lead + trail, 1e-7)
    assert tr.sign == 1.0 and tr.layers.tolist() == list(range(8))
    # parabolic peak of a 10-sample Gaussian: <= 1e-3 sample off (test_speed); the trailing lobe,
    # 6 sigma away, tilts the peak by 1.5 * 6 exp(-18) sigma = 1e-7 sigma
    np.testing.assert_allclose(tr.peaks.time, tp[0], atol=2e-3 * 1e-7)


def test_track_pulse_keeps_the_longest_run_and_says_why():
    t = np.arange(400)[:, None] * 1e-7
    tp = 1e-5 + np.arange(10)[None, :] * 2e-6
    s = np.exp(-((t - tp) ** 2) / (2 * (1e-6) ** 2))
    s[:, 3] = 0.0                        # a dead layer
    tr = speed.track_pulse(s, 1e-7, t_end=np.full(10, 3.0e-5))  # layers 8, 9 peak after 3e-5 s... 9 at 2.8e-5
    assert tr.layers.tolist() == list(range(4, 10))
    reasons = dict(tr.dropped)
    assert set(reasons) == {0, 1, 2, 3} and "no first maximum" in reasons[3]
    assert "longest run" in reasons[0]
    with pytest.raises(ValueError, match="two consecutive layers"):
        speed.track_pulse(np.zeros((50, 4)) + np.eye(50, 4), 1e-7, t_end=np.zeros(4))
