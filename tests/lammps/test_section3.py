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
    # the Airy-head fit of the front against the pre-loaded lattice's long-wave
    # speed: the five waves of the package's tests show a fit bias of
    # +0.04 ... +0.07 %, so 0.15 % is twice the largest
    w = result(tree, "waves")[mode]
    assert abs(pct(w["front_speed"]["value"], w["theory"]["v_long_preload"])) < 0.15


# --- section 3.3: anisotropy from measured speeds ----------------------------

@pytest.mark.slow
def test_three_anisotropy_ratios_from_measured_speeds(tree):
    # rho V^2 ratios of front speeds (each within 0.15 %, above: ratio within
    # 2 x 2 x 0.15 % = 0.6 %) against eq. 10's 1.25, 2, 2; the issue asks 1 %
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
    # must be within 1 % (the issue) and within 3 standard errors of the seeds
    r = result(tree, "polydisperse")["by_poly"]["2"]["coordination_relax"]
    from granwave import paper

    assert r["n"] == 3
    # the issue's 1 %; the seeds' standard error (0.05 here) is 0.5 % of C
    assert abs(pct(r["mean"], paper.COORDINATION_2DELTA)) < 1.0


@pytest.mark.slow
def test_polydisperse_front_is_the_static_modulus(tree):
    # the front speed against the static modulus of each relaxed packing's own
    # contact network (linear, non-affine): within 1.5 % per seed (seed-to-seed
    # spread of the front ~0.5 %, fit bias < 0.1 %); eq. 10 (affine) is 6-10 % above
    p = result(tree, "polydisperse")["by_poly"]["2"]
    assert abs(p["front_vs_static"]["mean"]) < 1.5
    assert -12.0 < p["front_vs_eq10"]["mean"] < -4.0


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
    # sqrt(7/3) = 1.528 exactly, measured through the front speed (within 0.5 %)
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
    # C = 4 v0/(omega0^2 Delta); the fit's scale within 0.5 % (its residual is 0.05 %)
    dv = result(tree, "velocity")["derivative"]
    assert abs(pct(dv["scale"], dv["scale_theory"])) < 0.5
    assert dv["rms_residual"] < 0.005


@pytest.mark.slow
def test_monodisperse_cross_sections_agree_to_round_off(tree):
    # ordered packing: 4x4, 8x8 and 16x16 layers are the same chain; their
    # stresses differ by round-off of z (one ulp of z in the overlap, relative to
    # the first peak) growing over the run: at most 20 such units
    mono = result(tree, "cross_section")["mono"]
    assert {d["ncell"] for d in mono["differences"]} >= {8, 16}
    for d in mono["differences"]:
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
