"""A long run survives kill -9: the example decks' checkpoints (restart files
every N samples, kept two deep) and resume (examples/common/record.lmp).

A frictional Ricker run is killed mid-way, after its second checkpoint and
some samples beyond it, then resumed from the newer checkpoint.  The record
it leaves (the killed run's complete samples, then the resumed run's file)
read as one must equal an uninterrupted run's: no sample missing or
duplicated, the values equal to round-off.  The round-off scale is that of
the same uninterrupted run on 2 ranks (other summation orders); the resumed
record may differ from the 1-rank run by at most 10 times it (a random
growth of the maximum scatters by ~2x).  The stick/slip states and the
source clock continue: a lost state or clock would change the signal at
the seam by far more.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from lammps_run import LMP, PLUGIN, REPO

SCENE = dict(nlayers=60, kt=2e4, mus=0.5, waveform="ricker", wave_param=5e4, nsamples=2000,
             checkpoint=150)


def command(outdir, **extra):
    cmd = [LMP, "-in", str(REPO / "examples" / "p_wave" / "in.p_wave"), "-log", "log.lammps",
           "-nocite", "-var", "plugin", PLUGIN, "-var", "examples", str(REPO / "examples"),
           "-var", "outdir", str(outdir)]
    for k, v in dict(SCENE, **extra).items():
        cmd += ["-var", k, str(v)]
    return cmd


def run(outdir, nprocs=1, **extra):
    outdir.mkdir(parents=True, exist_ok=True)
    cmd = command(outdir, **extra)
    if nprocs > 1:
        cmd = ["mpirun", "-np", str(nprocs), "--oversubscribe"] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    proc = subprocess.run(cmd, cwd=outdir, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-2000:]
    return proc.stdout


def samples_in(path):
    text = path.read_text(errors="replace") if path.exists() else ""
    return sum(1 for line in text.splitlines() if line.strip().endswith(f" {SCENE['nlayers']}")
               and len(line.split()) == 2)


def kill_mid_way(outdir):
    """Start the run, kill -9 it once checkpoint.b exists and the record has
    grown by about 10 samples past it (judged by the file size, cheap to poll);
    returns the number of complete samples then on disk."""
    outdir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.Popen(command(outdir), cwd=outdir, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    second = 2 * SCENE["checkpoint"]
    record = outdir / "layers.dat"
    deadline = time.time() + 300
    size_b = None
    while time.time() < deadline and proc.poll() is None:
        if size_b is None and (outdir / "checkpoint.b").exists():
            size_b = record.stat().st_size
        if size_b is not None and record.stat().st_size >= size_b * (second + 10) / second:
            break
        time.sleep(0.002)
    assert proc.poll() is None, "the run ended before it could be killed: make SCENE longer"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    return samples_in(record)


def test_a_killed_run_resumes_and_records_as_an_uninterrupted_one(tmp_path):
    from granwave.io import read_ave_time_record, read_ave_time_vector
    from granwave.report import load_run

    run(tmp_path / "one")
    run(tmp_path / "two", nprocs=2)
    cut = kill_mid_way(tmp_path / "killed")
    second = 2 * SCENE["checkpoint"]
    # killed after checkpoint.b and before checkpoint.a is written again (at 3 x
    # checkpoint samples): the newer file is then complete
    assert second < cut < 3 * SCENE["checkpoint"], f"killed at {cut} samples: too late to test"
    # the newer checkpoint: b (written at 2 x checkpoint samples) unless a was rewritten since
    killed = tmp_path / "killed"
    newest = max(("checkpoint.a", "checkpoint.b"), key=lambda f: (killed / f).stat().st_mtime)
    out = run(killed, resume=killed / newest)
    assert f"resumed from {killed / newest}" in out

    # columns (Row dropped): index, centre, count, 6 stress, 3 displacement, 3 velocity;
    # a seam compares a column of round-off noise on the scale of its unit
    units = [list(range(3, 9)), list(range(9, 12)), list(range(12, 15))]
    record = read_ave_time_record(killed / "layers.dat", seam_groups=units)
    whole = read_ave_time_vector(tmp_path / "one" / "layers.dat")
    split = read_ave_time_vector(tmp_path / "two" / "layers.dat")
    # every sample once, none missing: steps 0, 3, ..., 3 nsamples
    np.testing.assert_array_equal(record.timesteps, whole.timesteps)
    assert len(record.timesteps) == SCENE["nsamples"] + 1
    # the resumed samples overlap the killed run's from the checkpoint on: read once
    assert any("read once" in str(n) for n in record.notes), record.notes
    np.testing.assert_array_equal(record.data[:, :, :3], whole.data[:, :, :3])
    # equal to round-off, per unit
    for cols in units:
        base, other, shuffled = (a.data[:, :, cols] for a in (whole, record, split))
        reference = np.abs(shuffled - base).max()
        scale = np.abs(base).max()
        assert reference < 1e-8 * scale, f"{cols}: 2 ranks differ by {reference:.3g} (scale {scale:.3g})"
        # a floor of 1e-15 of the scale stands in for a 2-rank run equal bitwise
        diff = np.abs(other - base).max()
        assert diff <= 10 * max(reference, 1e-15 * scale), f"{cols}: resumed {diff:.3g} vs round-off {reference:.3g}"
    # the report reads the two files as one run and says so
    proc = subprocess.run([sys.executable, "-m", "granwave", "report", str(killed), "--out",
                           str(killed / "report")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "layers.dat." in (killed / "report" / "report.md").read_text()
