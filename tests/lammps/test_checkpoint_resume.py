"""A long run survives kill -9: the example decks' checkpoints (restart files
every N samples, kept two deep) and resume (examples/common/record.lmp).

A frictional Ricker run with sliding contacts (mus = 0.001, mud = 0.0005:
the paper's "artificially low" friction of section 3.5, at which sliding
occurs; the census of compute pair gran/hooke/stickslip counts them) is
killed mid-way, after its second checkpoint, then resumed from the newer
checkpoint.  The record it leaves (the killed run's complete samples, then
the resumed run's file) read as one must equal an uninterrupted run's: no
sample missing or duplicated, the values equal to round-off.  The round-off
scale is that of the same uninterrupted run on 2 ranks (other summation
orders); the resumed record may differ from the 1-rank run by at most 10
times it (a random growth of the maximum scatters by ~2x).

The kill point is an event, not a time: the deck gets (through -var extra)
a dump that writes one file per write, `block.<step>`, and at KILL_STEP that
file is a FIFO made beforehand, which the test opens to read but never
reads.  LAMMPS blocks writing into it once the pipe's buffer is full (the
dump is larger than the buffer); the test sees the FIFO among LAMMPS' open
files and kills it there: every sample up to KILL_STEP is on disk, none
after it.

The stick/slip states continue: the same resume with every state read as
sticking (the test hook GRANWAVE_TEST_HISTORY_MUTATION=drop_state of
src/fix_neigh_history_granwave.h) records other values in the samples the
killed and the resumed run both wrote, which the record reader refuses.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lammps_run import LMP, PLUGIN, REPO

STEPS_PER_SAMPLE = 3
SCENE = dict(nlayers=60, kt=2e4, mus=0.001, mud=0.0005, waveform="ricker", wave_param=5e4,
             nsamples=1200, checkpoint=150, steps_per_sample=STEPS_PER_SAMPLE, contacts="yes")
# 10 samples past the second checkpoint (written at 2 x checkpoint samples), before
# the first is written again (3 x checkpoint): checkpoint.b is then the newer one
KILL_SAMPLE = 2 * SCENE["checkpoint"] + 10
KILL_STEP = KILL_SAMPLE * STEPS_PER_SAMPLE
# a dump of the 960 particles, 10 columns at full precision (~230 kB): more
# than a pipe holds (64 kB on Linux unless a program enlarges it)
BLOCKING_DUMP = f"""
dump block all custom {KILL_STEP} block.* id x y z vx vy vz omegax omegay omegaz
dump_modify block format float %.17g
"""


def command(outdir, **extra):
    cmd = [LMP, "-in", str(REPO / "examples" / "p_wave" / "in.p_wave"), "-log", "log.lammps",
           "-nocite", "-var", "plugin", PLUGIN, "-var", "examples", str(REPO / "examples"),
           "-var", "outdir", str(outdir)]
    for k, v in dict(SCENE, **extra).items():
        cmd += ["-var", k, str(v)]
    return cmd


def environment(**extra):
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                OMP_NUM_THREADS="1", **extra)


def run(outdir, nprocs=1, env=None, **extra):
    outdir.mkdir(parents=True, exist_ok=True)
    cmd = command(outdir, **extra)
    if nprocs > 1:
        cmd = ["mpirun", "-np", str(nprocs), "--oversubscribe"] + cmd
    proc = subprocess.run(cmd, cwd=outdir, env=environment(**(env or {})), capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-2000:]
    return proc.stdout


def holds_open(pid, path):
    """Whether process pid has the file path open (its /proc fd links)."""
    fds = Path(f"/proc/{pid}/fd")
    try:
        return any(os.path.realpath(fd) == str(path) for fd in fds.iterdir())
    except OSError:    # the process ended, or an fd closed while listed
        return False


def kill_at_the_fifo(outdir):
    """Start the run with the blocking dump; once LAMMPS holds the FIFO of
    KILL_STEP open it cannot get past that step (nothing drains the pipe):
    kill -9 it there."""
    outdir.mkdir(parents=True, exist_ok=True)
    (outdir / "extra.lmp").write_text(BLOCKING_DUMP)
    fifo = (outdir / f"block.{KILL_STEP}").resolve()
    os.mkfifo(fifo)
    # a reader that never reads, so that LAMMPS' open does not wait for one
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    proc = subprocess.Popen(command(outdir, extra=outdir / "extra.lmp"), cwd=outdir,
                            env=environment(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        # the deadline only detects a hang (the run takes seconds)
        deadline = time.monotonic() + 600
        while proc.poll() is None and not holds_open(proc.pid, fifo):
            if time.monotonic() > deadline:
                pytest.fail("the run never reached the FIFO")
            time.sleep(0.01)
        assert proc.poll() is None, "the run ended before it reached the FIFO"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(reader)


def read_record(killed):
    from granwave.io import read_ave_time_record
    # columns (Row dropped): index, centre, count, 6 stress, 3 displacement, 3 velocity;
    # a seam compares a column of round-off noise on the scale of its unit
    units = [list(range(3, 9)), list(range(9, 12)), list(range(12, 15))]
    return read_ave_time_record(killed / "layers.dat", seam_groups=units), units


def census(directory):
    """Sliding contacts and contacts of every sample (contacts.dat of record.lmp)."""
    rows = [line.split() for line in (directory / "contacts.dat").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    return np.array([[float(r[1]), float(r[2])] for r in rows])


def resumed_from_checkpoint(tmp_path, name, env=None):
    killed = tmp_path / name
    kill_at_the_fifo(killed)
    newest = max(("checkpoint.a", "checkpoint.b"), key=lambda f: (killed / f).stat().st_mtime)
    assert newest == "checkpoint.b"    # written at 2 x checkpoint samples, before the kill
    out = run(killed, env=env, resume=killed / newest)
    assert f"resumed from {killed / newest}" in out
    return killed


def deviation(whole, split, record, units):
    """Largest difference of the resumed record from the uninterrupted one,
    in units of the 2-rank round-off scale, per column group."""
    ratios = []
    for cols in units:
        base, other, shuffled = (a.data[:, :, cols] for a in (whole, record, split))
        reference = np.abs(shuffled - base).max()
        scale = np.abs(base).max()
        assert reference < 1e-8 * scale, f"{cols}: 2 ranks differ by {reference:.3g} (scale {scale:.3g})"
        # a floor of 1e-15 of the scale stands in for a 2-rank run equal bitwise
        ratios.append(np.abs(other - base).max() / max(reference, 1e-15 * scale))
    return ratios


def test_a_killed_run_resumes_and_records_as_an_uninterrupted_one(tmp_path):
    from granwave.io import read_ave_time_vector

    run(tmp_path / "one")
    run(tmp_path / "two", nprocs=2)
    whole = read_ave_time_vector(tmp_path / "one" / "layers.dat")
    split = read_ave_time_vector(tmp_path / "two" / "layers.dat")
    # the scene slides: contacts slide at the checkpoint the run resumes from and after it
    sliding = census(tmp_path / "one")[:, 0]
    assert sliding[2 * SCENE["checkpoint"]] > 0 and sliding[KILL_SAMPLE:].max() > 0, sliding

    killed = resumed_from_checkpoint(tmp_path, "killed")
    # the kill point: every sample up to KILL_STEP (samples 0 ... KILL_SAMPLE), none
    # after (the resumed run records into layers.dat.<its first step>)
    cut = read_ave_time_vector(killed / "layers.dat")
    np.testing.assert_array_equal(cut.timesteps, np.arange(KILL_SAMPLE + 1) * STEPS_PER_SAMPLE)

    record, units = read_record(killed)
    # every sample once, none missing: steps 0, 3, ..., 3 nsamples
    np.testing.assert_array_equal(record.timesteps, whole.timesteps)
    assert len(record.timesteps) == SCENE["nsamples"] + 1
    # the resumed samples overlap the killed run's from the checkpoint on: read once
    assert any("read once" in str(n) for n in record.notes), record.notes
    np.testing.assert_array_equal(record.data[:, :, :3], whole.data[:, :, :3])
    # equal to round-off, per unit
    for cols, ratio in zip(units, deviation(whole, split, record, units)):
        assert ratio <= 10, f"{cols}: resumed {ratio:.3g} x the round-off scale"
    # the report reads the two files as one run and says so
    proc = subprocess.run([sys.executable, "-m", "granwave", "report", str(killed), "--out",
                           str(killed / "report")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "layers.dat." in (killed / "report" / "report.md").read_text()

    # the same resume with the states lost: the reader's seam check already sees
    # it, in the samples both runs recorded (steps 900 to KILL_STEP)
    lost = resumed_from_checkpoint(tmp_path, "lost", env={"GRANWAVE_TEST_HISTORY_MUTATION": "drop_state"})
    with pytest.raises(ValueError, match="was recorded before with other values"):
        read_record(lost)


def test_a_missing_extra_file_is_named(tmp_path):
    """record.lmp's -var extra FILE: a file that is not there stops the run
    with a message naming it (not LAMMPS' unflushed abort of a failed include)."""
    missing = tmp_path / "no_such_commands.lmp"
    proc = subprocess.run(command(tmp_path, nsamples=5, nlayers=10, extra=missing), cwd=tmp_path,
                          env=environment(), capture_output=True, text=True, timeout=600)
    assert proc.returncode != 0
    assert f"granwave record: -var extra {missing}: no such file" in proc.stdout
