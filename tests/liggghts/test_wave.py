"""The wave experiment in LIGGGHTS 3.8 against the LAMMPS plugin: the P wave of
figure 2 (examples/p_wave/in.p_wave.liggghts beside examples/p_wave/in.p_wave,
the same packing), on 1 and 2 MPI ranks, and a frictional run resumed from a
restart file.

The two engines share the law (src/contact_law.h), the source's clock
(src/wave_source.h) and the layer record (src/stress_layer.h); what differs is
the order in which forces are summed and LIGGGHTS' own normal model
(hooke/stiffness with absolute damping, eq. 1).  So the records must agree to
round-off, far below 1e-6 of the first peak, while a
different tangential law moves the frictional signal by > 1e-2 of it.
"""
import numpy as np
import pytest

from granwave import io
from granwave.speed import first_peaks
from liggghts_helpers import REPO

EXAMPLES = REPO / "examples"
LIGGGHTS_DECK = EXAMPLES / "p_wave" / "in.p_wave.liggghts"
LAMMPS_DECK = EXAMPLES / "p_wave" / "in.p_wave"
SZZ = 5        # column of sigma_zz in the layer record (granwave.columns)
LAYER = 80     # z/l0 = 80 (layer 0 at z = 0, the source)
NLAYERS = 120
NSAMPLES = 900
STEPS_PER_SAMPLE = 3
SAMPLE = 1e-6
# Round-off between two runs that sum in another order: a position is known to
# an ulp of the largest coordinate (z up to NLAYERS l0 = 0.17 m: 2.8e-17 m), and
# a contact force k delta to that ulp over the overlap delta = 1e-3 d = 2 um
# (1.4e-11 of it); in this stable linear scene we take independent roundings
# of the steps to add as a random walk (sqrt(steps)): an assumption, not a
# strict bound (a strict linear sum would be 52x wider here).  The record
# prints 12 significant digits: a value is known to half a unit of its 12th
# digit, at most 5e-12 of itself (sigma_zz carries the pre-stress sigma0,
# about 1.4e5 Pa).
PRINT_REL = 5e-12
L0 = 2e-3 * (1 - 1e-3) / np.sqrt(2.0)
OVERLAP = 1e-3 * 2e-3
OMEGA_MAX = 2 * np.sqrt(2 * 1e5 / (2000 * 4 / 3 * np.pi * 1e-9))
SCENES = {
    "frictionless": {},
    "frictional": {"kt": 2e4, "mus": 0.5},    # kt = 0.2 k, mu = 0.5 (paper section 3.5)
}


def _scene(extra=None):
    v = {"nlayers": NLAYERS, "nsamples": NSAMPLES, "examples": EXAMPLES}
    v.update(extra or {})
    return v


def _liggghts(run, liggghts, name, variables, nprocs=1):
    out = run.keywords["cwd"] / name    # run: run_engine bound to this test's workdir
    out.mkdir()
    run(liggghts, LIGGGHTS_DECK, name, nprocs=nprocs, variables=dict(variables, outdir=out))
    return out


def _lammps(run, lammps, name, variables):
    out = run.keywords["cwd"] / name
    out.mkdir()
    run(lammps.lmp, LAMMPS_DECK, name, variables=dict(variables, outdir=out, plugin=lammps.plugin))
    return out


def _record(path):
    return io.read_ave_time_record(str(path), truncated="error")


def _roundoff(values, steps, kind="stress"):
    """Bound of the round-off difference of two records of `values` over
    `steps` steps (see above): print resolution of both plus the position
    ulp over the overlap, random-walked; a displacement also carries the
    position ulp itself, random-walked, and a velocity that ulp times the
    highest lattice frequency 2 sqrt(2k/m) (the P branch at k = pi/l0)."""
    scale = np.max(np.abs(values))
    ulp = np.spacing(NLAYERS * L0) * np.sqrt(steps)
    bound = (2 * PRINT_REL + ulp / OVERLAP) * scale
    if kind == "displacement":
        bound += ulp
    elif kind == "velocity":
        bound += ulp * OMEGA_MAX
    return bound


def _first_peak(signal):
    """Height of the first peak of the signal at LAYER (before the far-end
    reflection: it returns to LAYER after 2 (NLAYERS - 1) - LAYER layer
    distances at the fastest lattice speed 218.3 m/s)."""
    t_back = (2 * (NLAYERS - 1) - LAYER) * L0 / 218.3
    peaks = first_peaks(signal[:, None], SAMPLE, t_end=t_back)
    return float(peaks.amplitude[0])


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_signal_at_z80_equals_lammps(scene, liggghts, lammps, run):
    variables = _scene(SCENES[scene])
    lig = _record(_liggghts(run, liggghts, "liggghts", variables) / "layers.dat")
    lmp = _record(_lammps(run, lammps, "lammps", variables) / "layers.dat")
    assert np.array_equal(lig.timesteps, lmp.timesteps)
    s_lig = lig.data[:, LAYER, SZZ] - lig.data[0, LAYER, SZZ]
    s_lmp = lmp.data[:, LAYER, SZZ] - lmp.data[0, LAYER, SZZ]
    peak = _first_peak(s_lmp)
    # the wave has arrived: a pulse, not round-off (sigma0 is 1.4e5 Pa)
    assert abs(peak) > 1.0
    worst = np.max(np.abs(s_lig - s_lmp))
    print(f"{scene}: first peak {peak:.6g} Pa at z/l0 = {LAYER}; largest difference "
          f"{worst:.3g} Pa = {worst / abs(peak):.3g} of it")
    assert worst <= 1e-6 * abs(peak)
    # and every layer's static stress and the whole record to round-off
    bound = _roundoff(lmp.data[:, :, SZZ], NSAMPLES * STEPS_PER_SAMPLE)
    assert np.max(np.abs(lig.data[:, :, SZZ] - lmp.data[:, :, SZZ])) <= bound


# kt = 0.2 k, mu = 0.5 (nothing slides), and the sliding scene of the restart
# test (mu_s 0.001, mu_d = mu_s/2): with newton off LIGGGHTS computes a contact
# across the rank boundary on both ranks, each copy with its own history and
# stick/slip state
TWO_RANK_SCENES = {"frictional": SCENES["frictional"], "sliding": {"kt": 2e4, "mus": 0.001, "mud": 0.0005}}


@pytest.mark.parametrize("scene", sorted(TWO_RANK_SCENES))
def test_two_ranks_equal_one_rank(scene, liggghts, run):
    variables = _scene(TWO_RANK_SCENES[scene])
    one = _record(_liggghts(run, liggghts, "np1", variables) / "layers.dat")
    two = _record(_liggghts(run, liggghts, "np2", variables, nprocs=2) / "layers.dat")
    out = (run.keywords["cwd"] / "out.np2").read_text()
    assert "1 by 1 by 2 MPI processor grid" in out    # the packing is split across the wave
    assert np.array_equal(one.timesteps, two.timesteps)
    bound = _roundoff(one.data[:, :, SZZ], NSAMPLES * STEPS_PER_SAMPLE)
    worst = np.max(np.abs(one.data[:, :, SZZ] - two.data[:, :, SZZ]))
    print(f"{scene}, 1 vs 2 ranks: largest sigma_zz difference {worst:.3g} Pa (bound {bound:.3g})")
    assert worst <= bound
    for col, kind in ((11, "displacement"), (14, "velocity")):    # u_z, v_z
        bound = _roundoff(one.data[:, :, col], NSAMPLES * STEPS_PER_SAMPLE, kind)
        worst = np.max(np.abs(one.data[:, :, col] - two.data[:, :, col]))
        print(f"{scene}, 1 vs 2 ranks: column {col}: largest difference {worst:.3g} (bound {bound:.3g})")
        assert worst <= bound


def test_restart_keeps_stick_slip_states(liggghts, run):
    """A frictional run with sliding contacts (mu_s = 0.001, mu_d = mu_s/2: the
    wave makes a fifth of the contacts slide, doc/reproduction.md), written to a
    restart file half-way and resumed, records what the uninterrupted run records."""
    friction = {"kt": 2e4, "mus": 0.001, "mud": 0.0005}
    variables = _scene(friction)
    half = NSAMPLES // 2
    full_dir = _liggghts(run, liggghts, "full", dict(variables, checkpoint=half))
    full = _record(full_dir / "layers.dat")
    resumed_dir = _liggghts(run, liggghts, "resumed", dict(variables, resuming=1,
                                                           resume=full_dir / "checkpoint.a"))
    step = half * STEPS_PER_SAMPLE
    resumed = io.read_ave_time_vector(str(resumed_dir / f"layers.dat.{step}"))
    first = list(full.timesteps).index(resumed.timesteps[0])
    assert resumed.timesteps[0] == step and len(resumed.timesteps) == len(full.timesteps) - first
    after = full.data[first:]
    bound = _roundoff(after[:, :, SZZ], NSAMPLES * STEPS_PER_SAMPLE)
    worst = np.max(np.abs(resumed.data[:, :, SZZ] - after[:, :, SZZ]))
    # the states matter here: mu_d = mu_s (no stick/slip distinction) moves the
    # second half by far more than the bound, so a lost or reset state would show
    same = _record(_liggghts(run, liggghts, "mud_eq_mus", dict(variables, mud=0.001)) / "layers.dat")
    effect = np.max(np.abs(same.data[first:, :, SZZ] - after[:, :, SZZ]))
    print(f"restart: largest sigma_zz difference {worst:.3g} Pa (bound {bound:.3g}); "
          f"mud = mus instead moves it by {effect:.3g} Pa")
    assert effect > 100 * bound
    assert worst <= bound


def test_granwave_report_reads_the_liggghts_run(liggghts, lammps, run):
    """The LIGGGHTS deck's output (run.txt, layers.dat of fix write/array) goes
    through `granwave report` unchanged and gives the report of the LAMMPS run:
    the same lattice theory from run.txt (the same parameters, to the last
    digit) and the same front speed (a fit to records equal to ~1e-9, so to
    far better than the 1e-6 asked here)."""
    import json
    import subprocess
    import sys

    variables = _scene({"nsamples": 400})
    reports = {}
    for name, out in (("liggghts", _liggghts(run, liggghts, "report_liggghts", variables)),
                      ("lammps", _lammps(run, lammps, "report_lammps", variables))):
        proc = subprocess.run([sys.executable, "-m", "granwave", "report", str(out)], capture_output=True,
                              text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        reports[name] = json.loads((out / "report" / "report.json").read_text())
    lig, lmp = reports["liggghts"], reports["lammps"]
    for key in ("v_long", "omega0"):
        assert lig["theory"][key]["value"] == pytest.approx(lmp["theory"][key]["value"], rel=1e-12)
    v_lig, v_lmp = lig["front_speed"]["velocity"]["value"], lmp["front_speed"]["velocity"]["value"]
    print(f"front speed: LIGGGHTS {v_lig:.9g} m/s, LAMMPS {v_lmp:.9g} m/s")
    assert v_lig == pytest.approx(v_lmp, rel=1e-6)
