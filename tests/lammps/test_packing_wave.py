"""A wave through a packing of granwave pack (examples/packing/in.wave), reported with the
packing's own theory: windows from its speeds, density and theory values from its records,
no FCC or paper value.

The references are recomputed here from the packing's files (packing.txt, modulus.txt,
eq. 10 over contacts.dump) and from the record (the 5 % arrivals), not read from the report.
"""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from lammps_run import PLUGIN, REPO

from granwave import analysis, network, report
from granwave.pack import read_metadata
from granwave.run import load_run

DECKS = REPO / "examples" / "packing"


def _granwave(*args):
    return subprocess.run([sys.executable, "-m", "granwave", *map(str, args)], capture_output=True, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS="1"))


@pytest.fixture(scope="module")
def wave(tmp_path_factory):
    return _packing_wave(tmp_path_factory.mktemp("packing_wave"), n=300, aspect=3)


def _packing_wave(tmp, n, aspect, seed=4711):
    """pack (linear, frictional, dense), granwave modulus --mode zz, in.wave: (pack dir, wave dir)."""
    pk, out = tmp / "pack", tmp / "wave"
    proc = _granwave("pack", "--out", pk, "--deck", DECKS / "in.pack", "--plugin", PLUGIN, "--n", n, "--aspect", aspect,
                     "--kn", "1e5", "--kt", "2e4", "--mus", 0.4, "--mud", 0.3, "--mu-prep", 0, "--dist", "uniform",
                     "--spread", 0.1, "--seed", seed)
    assert proc.returncode == 0, proc.stderr
    proc = _granwave("modulus", pk, "--deck", DECKS / "in.modulus", "--plugin", PLUGIN, "--mode", "zz")
    assert proc.returncode == 0, proc.stderr
    out.mkdir()
    cmd = [sys.executable, "-m", "granwave.sweep_run", "-in", str(DECKS / "in.wave"), "-log", str(out / "log.lammps"),
           "-screen", "none", "-var", "plugin", PLUGIN, "-var", "packing", str(pk), "-var", "outdir", str(out),
           "-var", "record", str(REPO / "examples" / "common" / "record.lmp"), "-var", "crossings", "2"]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert proc.returncode == 0, proc.stderr
    return pk, out


def test_theory_from_the_packing(wave):
    pk, out = wave
    run = load_run(str(out))
    res = analysis.analyse_run(run)
    meta, mod = read_metadata(pk / "packing.txt"), read_metadata(pk / "modulus.txt")
    rho = float(meta["rho_bulk"])
    assert res.packing is not None
    assert res.theory.rho == rho  # the packing's mass over its box volume, as recorded
    assert res.theory.v_long == pytest.approx(math.sqrt(float(mod["M_zz"]) / rho), rel=1e-9)  # 10 digits written
    aff = network.affine(network.read_packing(pk), "linear", 1e5, 2e4, rho=rho)
    assert res.theory.v_continuum_sym == pytest.approx(aff.v_p, rel=1e-12)
    # no lattice: every lattice value absent, named as not measured
    assert math.isnan(res.theory.omega0) and res.ridge_check is None and res.pulse is None
    data = report.report_data(run, res)
    assert data["paper"] is None and data["ridge_vs_lattice"] is None
    text = report.report_markdown(data)
    assert "FCC fabric" not in text and "Theory from the packing itself" in text
    row = next(q for q in data["quantities"] if q["name"] == "V1_vs_long_wave")
    assert row["theory"] == pytest.approx(res.theory.v_long, rel=1e-12) and row["paper"] is None


def test_windows_from_the_packings_speed(wave):
    _, out = wave
    run = load_run(str(out))
    res = analysis.analyse_run(run)
    p = run.params
    # v_max: the larger of the affine speed and the linear fit of the first crossings of 5 % of the
    # shift (interpolated between samples), layers 2 .. n - 3
    u = (run.fields["uz"] - run.fields["uz"][0]) / p.amplitude
    t5 = []
    for j in range(2, run.z.size - 2):
        i = np.nonzero(u[:, j] > 0.05)[0][0]
        t5.append((i - 1 + (0.05 - u[i - 1, j]) / (u[i, j] - u[i - 1, j])) * p.dt)
    v5 = np.polyfit(t5, run.z[2:run.z.size - 2], 1)[0]
    v_max = max(v5, res.packing.v_affine_sym)
    assert res.theory.v_group_max == pytest.approx(v_max, rel=1e-12)
    # the FFT window: 0.85 of the crossing of all layers at v_max (or the record), to one sample
    crossing = (np.ptp(run.z) + p.l0) / v_max
    assert abs(res.t_window - min(float(run.t[-1]), 0.85 * crossing)) <= p.dt
    # a given v sets every layer's record end: the reflection t_r = (2 L - z_j)/v less four widths
    # (v l0^2 t_r/8)^(1/3) of its Airy head, travelled at v; at most the record's end
    v = 2 * v_max
    given = analysis.analyse_run(run, v_max=v)
    dist = np.abs(run.z - p.z_source)
    t_r = (2 * dist.max() - dist) / v
    expect = np.minimum(t_r - 4 * np.cbrt(v * p.l0**2 * t_r / 8) / v, float(run.t[-1]))
    np.testing.assert_allclose(given.t_end, expect, rtol=1e-12)
    assert np.all(given.t_end <= res.t_end)


@pytest.mark.slow
def test_long_wave_speed_against_the_relaxed_modulus(tmp_path):
    # a 60-d0 column of 1,200 spheres (doc/packing.md, seed 1): the step's half-shift arrivals
    # against sqrt(M_zz/rho_bulk) within 2 %, the bound the long-wave check is held to; the fit's
    # own standard error (0.2 %, doc/packing.md) is far below it
    _, out = _packing_wave(tmp_path, n=1200, aspect=15, seed=1)
    res = analysis.analyse_run(load_run(str(out)))
    half = dict((f, fit) for f, fit, _ in res.arrival_speeds)[0.5]
    assert half is not None and half[2] >= 40  # layers 2 .. ~47 of 56 reached inside their record
    assert abs(half[0] / res.theory.v_long - 1) < 0.02
