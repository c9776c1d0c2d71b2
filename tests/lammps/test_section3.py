"""Section 3 of Mouraille & Luding (2006) on real LAMMPS runs: the headline numbers.

One sweep of examples/section3.toml (every study, about 5 minutes on 2 cores)
runs into a temporary tree with the LAMMPS under test, and each study module
of granwave.studies analyses it, as `bash examples/run_all.sh` does.  Marked
slow: `bash tools/test.sh -m slow`.

The default suite runs a two-run sweep through the same runner and checks
its bookkeeping on real LAMMPS output (test_sweep_drives_lammps).
"""
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from helpers import chain_at_samples
from lammps_run import LMP, PLUGIN, REPO

SPEC = REPO / "examples" / "section3.toml"


def _sweep():
    from granwave import sweep

    return sweep


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    sweep = _sweep()
    out = tmp_path_factory.mktemp("section3")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    os.environ.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    res = sweep.run_sweep(sweep.load_spec(str(SPEC)), str(out), [LMP], PLUGIN, jobs=2, progress=False,
                          log=lambda s: None)
    assert not res.failed, [f"{r.study}/{r.name}" for r in res.failed]
    return str(out)


_RESULTS = {}


def result(tree, module):
    from granwave import reproduction

    if module not in _RESULTS:
        _RESULTS[module] = reproduction.analyse_tree(tree, only=[module])[module]
    return _RESULTS[module]


def pct(a, b):
    return 100.0 * (a - b) / b


def run_meta(run_dir):
    """run.txt of a run directory as {name: text}."""
    return dict(line.split(None, 1) for line in (Path(run_dir) / "run.txt").read_text().splitlines() if line.strip())


def front_and_chain_front(run_dir):
    """(front speed of a step run along z, the same fit of its pre-loaded layer chain) (m/s).

    The run's front is `granwave report`'s (RunAnalysis.front: the Airy-head
    fit of the tracked layers' arrivals at 5 % of the source shift).  The chain
    (granwave.chain, velocity Verlet with the run's MD step) has the springs of
    doc/theory.md with the pre-load: per particle 4 contacts to the next plane,
    K = 4 (k (n.e)^2 - (f0/d_c) (1 - (n.e)^2)), (n.e)^2 = 1/2 for P and 1/4 for S,
    f0 = k delta, delta = 2a - d_c, d_c = sqrt(2) l0.  It is read dt/2 later (linear
    interpolation between its steps): fix wave/source shifts the source at the
    first position update, the chain before the first forces, so the packing's
    response lags by half a step."""
    from granwave import analysis as ana, pulse, run as grun, speed
    from granwave.chain import simulate_chain

    run = grun.load_run(str(run_dir))
    res = ana.analyse_run(run)
    fit, why = res.front
    assert fit is not None, why
    meta = run.meta
    assert str(meta["direction"]) == "z"
    k, a, l0 = float(meta["k"]), float(meta["a"]), float(meta["l0"])
    d_c = math.sqrt(2.0) * l0
    soft = k * (2 * a - d_c) / d_c
    c2 = 0.5 if str(meta["polarisation"]) == "z" else 0.25
    spring = 4 * (k * c2 - soft * (1 - c2))
    dt, per, amp = float(meta["dt"]), int(meta["steps_per_sample"]), float(meta["amplitude"])
    layers = res.track.layers
    n = int(np.floor(float(np.min(res.t_end[layers])) / dt * (1 + 1e-12))) + 1
    nl, steps = int(meta["n_layers"]), (n - 1) * per
    chain = simulate_chain(nl - 2, spring, float(meta["m"]), dt / per, steps + 1, amplitude=amp)
    full = np.zeros((steps + 2, nl))
    full[:, 0] = amp    # the source layer; the last layer is held
    full[:, 1:nl - 1] = chain.displacement
    lagged = chain_at_samples(full, per, n)    # the run's samples, half a step later
    chain_fit = speed.front_speed(run.z[layers], lagged[:, layers], dt, amp, fraction=pulse.FRONT_ARRIVAL_FRACTION)
    return fit.velocity, chain_fit.velocity


# --- sections 3.3, 3.4: the frictionless P and S waves along z ---------------

@pytest.mark.slow
@pytest.mark.parametrize("mode", ["P", "S"])
def test_omega0_at_the_fit_resolution(tree, mode):
    # omega0 of the sine fit (FFT bin spacing 2 pi/(N dt); the paper's 2 pi/((N-1) dt)
    # shifts it by +1/(N-1) = +0.07 %) against the lattice of the pre-loaded packing
    # (the static contact force f0 = k delta softens the transverse plane springs
    # by f0/d: -0.15 % for S, -0.05 % for P; doc/theory.md).  Resolution: each
    # ridge point lies within 0.28 frequency bins (1.4 % of omega0 here) of the
    # branch; the fit averages ~250 of them: 0.28 x 1.4 % / sqrt(250) = 0.025 %;
    # 0.05 % is twice that.
    w = result(tree, "waves")[mode]
    measured = w["sine_fit"]["fft"]["omega0"]
    assert abs(pct(measured, w["theory"]["omega0_preload"])) < 0.05
    # the pre-load is resolved for S: the unloaded lattice is 3 resolutions away
    if mode == "S":
        assert pct(w["theory"]["omega0_preload"], w["theory"]["omega0"]) < -0.1
        assert abs(pct(measured, w["theory"]["omega0"])) > 0.1


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["P", "S"])
def test_front_speed_is_the_long_wave_speed(tree, mode):
    # the Airy-head fit of the front is biased against the long-wave speed (by
    # +0.04 % for P and +0.05 % for S on these runs); the same fit of the
    # pre-loaded layer chain of the same scene (front_and_chain_front) has the
    # same bias, so the two agree up to what the chain leaves out: the contacts'
    # geometric nonlinearity, (relative layer displacement)/d_c <= Delta/d_c = 1e-4
    # in the springs, 0.5e-4 in the speed (V ~ sqrt(K)), and the interpolation over
    # dt/2, second order in dt.  1e-4 is twice that (measured: 8e-6 and 3e-6).
    w = result(tree, "waves")[mode]
    front, chain = front_and_chain_front(w["run"])
    assert front == pytest.approx(w["front_speed"]["value"], rel=1e-12)    # the study's front, recomputed
    assert front == pytest.approx(chain, rel=1e-4)


# --- section 3.3: anisotropy from measured speeds ----------------------------

@pytest.mark.slow
def test_three_anisotropy_ratios_from_measured_speeds(tree):
    # rho V^2 ratios of front speeds against eq. 10's 1.25, 2, 2 (1 % was the target):
    # the Airy-head fit's bias against the long-wave speed is +0.04 ... +0.07 % on
    # the frictionless waves; taking 0.15 % (about twice that) for each front, a
    # ratio of squares is within 2 x 2 x 0.15 % = 0.6 %
    rows = result(tree, "anisotropy")["ratios"]
    by_name = {r["name"]: r for r in rows}
    assert len(rows) >= 3
    for r in rows:
        assert abs(pct(r["front"], r["eq10"])) < 0.6, r["name"]
    assert {round(r["eq10"], 6) for r in rows} >= {1.25, 2.0}
    assert "Cxxxx/Czzzz" in by_name


# --- section 3.6: polydispersity ----------------------------------------------

@pytest.mark.slow
def test_polydisperse_coordination(tree):
    # the paper's C = 9.975 at Da = 2 delta; ours over three seeds: the mean
    # must be within 1 % (the reproduction's target) and within 3 standard errors
    # of the seeds (std/sqrt(3): 0.046 here, 0.5 % of C)
    r = result(tree, "polydisperse")["by_poly"]["2"]["coordination_relax"]
    from granwave import paper

    assert r["n"] == 3
    assert abs(pct(r["mean"], paper.COORDINATION_2DELTA)) < 1.0
    standard_error = r["std"] / math.sqrt(r["n"])
    assert abs(r["mean"] - paper.COORDINATION_2DELTA) < 3 * standard_error, (r, standard_error)


@pytest.mark.slow
def test_polydisperse_front_is_the_static_modulus(tree):
    # the front speed against the static modulus of each relaxed packing's own
    # contact network (linear, non-affine): within 1.5 % per seed.  Not derived:
    # 3 x the seed-to-seed spread of the front seen when the test was written
    # (0.5 %; the standard deviation of front_vs_static is 0.51 % now, seeds at
    # -1.30, -0.60, -0.32 %), the fit's bias (< 0.1 %) aside.
    p = result(tree, "polydisperse")["by_poly"]["2"]
    assert len(p["runs"]) == 3
    for run in p["runs"]:
        assert abs(pct(run["wave"]["front"], run["packing"]["static"]["v_p"])) < 1.5, run["seed"]
    # eq. 10 (affine) fails: the paper's "discrepancies up to 9 %" (section 3.6);
    # each seed's front lies below it by at most that and this front's 1.5 %, and
    # by at least 4 % (the window's upper end when the test was written, not derived;
    # measured -8.06 ... -7.63 %)
    for run in p["runs"]:
        assert -(9.0 + 1.5) < pct(run["wave"]["front"], run["packing"]["eq10"]["v"]) < -4.0, run["seed"]


@pytest.mark.slow
def test_polydisperse_receiver_side_at_rest(tree):
    # relaxed to E_kin/E_pot < 1e-12: before the front can arrive the layer at
    # z/l0 = 150 drifts by less than 1 % of the source shift (at the paper's
    # 1e-7 the residual energy implies a drift of about the shift itself)
    for poly, p in result(tree, "polydisperse")["by_poly"].items():
        for run in p["runs"]:
            wave = run["wave"]
            for r in wave["rest"]:
                assert abs(r["drift"]) < 0.01 * wave["source_shift"], (poly, run.get("seed"), r["z_over_l0"])


# --- section 3.5: friction ---------------------------------------------------

@pytest.mark.slow
def test_p_speed_against_kt_is_the_lattice(tree):
    # figure 6, P: the front speed at each kt/k against the exact lattice with
    # rotations: the front (Airy-head) fit's bias is +0.04 ... +0.07 % on the
    # frictionless waves (test above), the Verlet phase error of the long waves
    # that make the front (omega dt)^2/24 < 1e-4: 0.15 % is twice the bias
    rows = [r for r in result(tree, "friction")["P"] if r["kt"] > 0]
    assert len(rows) >= 3
    for r in rows:
        assert abs(pct(r["speeds"]["front"], r["lattice"])) < 0.15, r["kt_over_k"]


@pytest.mark.slow
def test_s_speed_eq10_fails_by_the_held_rotations(tree):
    # figure 6, S: eq. 10 gives rho V^2 ~ k + 3 kt (rotations held), the
    # lattice with free rotations k + kt; at kt = 2k the ratio of speeds is
    # sqrt(7/3) = 1.528 exactly, measured through the front speed.  0.5 %: not
    # derived.  With rotations the S front is no Airy head of one chain (the study's
    # front fit leaves 0.16 l0 rms against 0.003 l0 without friction), so the
    # frictionless fit's resolution does not carry over; measured -0.12 % and +0.12 %
    rows = {r["kt_over_k"]: r for r in result(tree, "friction")["S"]}
    r = rows[2.0]
    assert abs(pct(r["speeds"]["front"], r["lattice"])) < 0.5
    assert abs(r["eq10"] / r["speeds"]["front"] - math.sqrt(7.0 / 3.0)) < 0.005 * math.sqrt(7.0 / 3.0)


@pytest.mark.slow
def test_sliding_contacts(tree):
    # section 3.5: no contact slides at mu = 0.5 at this amplitude, some do at
    # mu = 0.001 (counts are exact integers); with none sliding, mud cannot
    # matter: (0.5, 0.25) gives bitwise the signal of (0.5, 0.5)
    f = result(tree, "friction")
    for row in f["sliding_friction_study"]:
        assert row["max"] == 0, row["run"]
    runs = f["sliding"]["runs"]
    high = [r for r in runs if r["mus"] >= 0.5]
    low = [r for r in runs if r["mus"] <= 0.002]
    assert high and low
    assert all(r["max"] == 0 for r in high)
    assert all(r["share_max"] > 0.01 for r in low)
    same = [p for p in f["sliding"]["pairs"] if p["ref"] == [0.5, 0.5] and p["other"] == [0.5, 0.25]]
    assert same and all(p["max"] == 0.0 for p in same)


# --- sections 3.1, 3.2, 2.2: sources, damping, cross-section ------------------

@pytest.mark.slow
def test_first_peak_falls_with_damping(tree):
    # figure 3 right: at every position the first-peak amplitude decreases
    # monotonically with gamma0 (0 and ten log-spaced values to 1 kg/s); the
    # first peak's speed V1 changes by less than 2 % (the paper: "hardly")
    d = result(tree, "damping")
    g = np.array(d["gamma0"], dtype=float)
    order = np.argsort(g)
    assert len(g) >= 9 and g.max() >= 1.0
    for z, amps in d["first_peak"].items():
        a = np.array(amps, dtype=float)[order]
        assert np.all(np.isfinite(a)), z
        assert np.all(np.diff(a) < 0), (z, a)
    assert abs(d["speed"]["V1_max_change"]) < 2.0


@pytest.mark.slow
def test_velocity_kick_is_the_derivative_of_the_step(tree):
    # a linear lattice: the kicked layer's signal is C d/dt of the stepped one with
    # C = 4 v0/(omega0^2 Delta) (studies.velocity.kick_over_step_scale).  omega0 there
    # is the unloaded lattice's; the pre-load lowers omega0^2 by delta/d_c, so C is
    # that much larger (+0.100 %).  Around that, each bounded at the zone edge omega0
    # (the signals' spectra lie below it): the fit's lag expanded to first order,
    # C (s'(t) + tau s''(t)), misses (omega0 tau)^2/2 (0.14 % at the fitted lag tau
    # = 0.51 dt_MD); the five-point derivative (omega0 dt)^4/30 (0.03 %, dt = 1e-6 s);
    # Verlet's (omega0 dt_MD)^2/24 (0.04 %); the contacts' geometric nonlinearity,
    # Delta/d_c = 1e-4 (0.01 %).  Both the scale's offset and the fit's rms residual
    # (relative to the signal) must be within their sum, 0.22 % (measured +0.034 %,
    # i.e. -0.066 % from +0.100 %, and 0.05 %).
    dv = result(tree, "velocity")["derivative"]
    v = result(tree, "velocity")
    meta = run_meta(Path(tree) / "velocity" / "run")
    a, l0 = float(meta["a"]), float(meta["l0"])
    d_c = math.sqrt(2.0) * l0
    preload = (2 * a - d_c) / d_c
    omega0, dt, dt_md = v["omega0"], float(meta["dt"]), dv["dt_md"]
    allowance = ((omega0 * dv["shift"]) ** 2 / 2 + (omega0 * dt) ** 4 / 30 + (omega0 * dt_md) ** 2 / 24
                 + 1e-4)
    expected = 1.0 / (1.0 - preload)
    assert abs(dv["scale"] / dv["scale_theory"] - expected) < allowance, (dv, expected, allowance)
    assert dv["rms_residual"] < allowance, (dv, allowance)


@pytest.mark.slow
def test_monodisperse_cross_sections_agree_to_round_off(tree):
    # ordered packing: 4x4, 8x8 and 16x16 layers are the same chain; every run
    # starts identical (exactly 0 at t = 0) and their stresses differ by round-off
    # of z (one ulp of z in the overlap, relative to the first peak) growing over
    # the run.  At most 20 such units: not derived; the study's own estimate of a
    # reordered sum of a layer's 12 n^2 contact terms, sqrt(12 n^2) units
    # (studies.cross_section.roundoff_ulps: 28 for 8x8, 55 for 16x16), is wider,
    # so the 20 is kept (measured 3.05 units for both)
    mono = result(tree, "cross_section")["mono"]
    assert {d["ncell"] for d in mono["differences"]} >= {8, 16}
    for d in mono["differences"]:
        assert d["at_t0"] == 0, d
        assert d["value"] < 20 * mono["ulp_scale"], d


# --- the runner itself on real LAMMPS (default suite) -------------------------

@pytest.mark.parametrize("engine", ["lmp", "python"])
def test_sweep_drives_lammps(tmp_path, engine):
    # the executable, or LAMMPS' Python module in a process per run
    sweep = _sweep()
    lmp = [LMP] if engine == "lmp" else [sweep.PYTHON_ENGINE]
    spec = tmp_path / "spec.toml"
    spec.write_text(f'examples = "{REPO / "examples"}"\n'
                    '[[study]]\nname = "p"\ndeck = "p_wave/in.p_wave"\n'
                    'vars = { nlayers = 24, nsamples = 40, contacts = "yes" }\n'
                    'grid = { gamman = [0, 0.1] }\n')
    studies = sweep.load_spec(str(spec))
    out = tmp_path / "tree"
    res = sweep.run_sweep(studies, str(out), lmp, PLUGIN, jobs=2, progress=False, log=lambda s: None)
    assert len(res.done) == 2 and not res.failed
    for r in res.done:
        d = out / "p" / r.name
        meta = dict(l.split(None, 1) for l in (d / "run.txt").read_text().splitlines())
        assert float(meta["gamman"]) == float(r.vars["gamman"])
        rows = np.loadtxt(d / "contacts.dat", comments="#")
        assert rows.shape == (41, 4)
        # the frictionless packing: every particle keeps its 12 contacts, none slides
        assert np.all(rows[:, 1] == 0) and np.allclose(rows[:, 3], 12.0)
    res2 = sweep.run_sweep(studies, str(out), lmp, PLUGIN, jobs=2, progress=False, log=lambda s: None)
    assert len(res2.skipped) == 2 and not res2.done
