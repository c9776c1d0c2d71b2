"""Layer records of killed and resumed runs: the complete samples, a note on the cut, joined continuations."""

import json
import re
import shutil
import warnings

import numpy as np
import pytest

from granwave import chain, cli, columns, io as gio
from granwave import analysis as ana, run as grun

STEP = 100  # time steps between samples


def _record(steps, values, header=True):
    """fix ave/time mode vector text: values[i] is the (rows, cols) block of steps[i]."""
    out = ["# Time-averaged data for fix record", "# TimeStep Number-of-rows",
           "# Row " + " ".join(f"c_l[{c + 1}]" for c in range(values.shape[2]))] if header else []
    for s, block in zip(steps, values):
        out.append(f"{s} {block.shape[0]}")
        out += [f"{r + 1} " + " ".join(f"{x:.12g}" for x in row) for r, row in enumerate(block)]
    return "\n".join(out) + "\n"


def _full(n_samples=10, rows=3, cols=2, seed=1):
    rng = np.random.default_rng(seed)
    steps = np.arange(n_samples) * STEP
    # values printed with 12 digits are read back exactly as printed
    values = np.array([[[float(f"{x:.12g}") for x in row] for row in block]
                       for block in rng.normal(size=(n_samples, rows, cols))])
    return steps, values


def _block_ends(text):
    """Byte offsets just after each complete block (after its last row's line end)."""
    lines = text.splitlines(keepends=True)
    ends, pos, i = [], 0, 0
    while i < len(lines):
        pos += len(lines[i])
        fields = lines[i].split()
        if lines[i].startswith("#") or len(fields) != 2:
            i += 1
            continue
        n = int(fields[1])
        pos += sum(len(x) for x in lines[i + 1: i + 1 + n])
        ends.append(pos)
        i += 1 + n
    return ends


def test_every_cut_point_keeps_the_complete_samples(tmp_path):
    steps, values = _full(n_samples=3)
    text = _record(steps, values)
    ends = _block_ends(text)
    p = tmp_path / "layers.dat"
    for cut in range(len(text) + 1):
        p.write_bytes(text[:cut].encode())
        n_complete = sum(e <= cut for e in ends)
        if n_complete == 0:
            with pytest.raises(ValueError, match=re.escape(str(p))):
                gio.read_ave_time_vector(p, truncated="keep")
            continue
        r = gio.read_ave_time_vector(p, truncated="keep")
        np.testing.assert_array_equal(r.timesteps, steps[:n_complete])
        np.testing.assert_array_equal(r.data, values[:n_complete])
        if cut in ends:
            # a cut at a block end leaves a whole file: nothing to tell
            assert r.notes == ()
            continue
        (note,) = r.notes
        line = text[:cut].count("\n") + 1  # the line the cut falls in (the next one at a line end)
        assert (note.kind, note.path, note.n_samples) == ("cut", str(p), n_complete)
        sample = "sample" if n_complete == 1 else "samples"
        assert f"{p}: cut at byte {cut} (line {line})" in note.text and f"{n_complete} complete {sample}" in note.text


@pytest.mark.parametrize("where, tail, n_complete", [
    ("mid-row", "1 0.5 1", 2),           # a row cut inside a number
    ("row boundary", "1 0.5 11\n", 2),   # one of three rows, then the kill
    ("after block header", "", 2),       # the block header line and no row
    ("mid-header", "20", 2),             # the block header "200 3" cut
])
def test_named_cut_points_warn_with_samples_line_and_byte(tmp_path, where, tail, n_complete):
    steps, values = _full(n_samples=2)
    text = _record(steps, values) + ("" if where == "mid-header" else "200 3\n") + tail
    p = tmp_path / "layers.dat"
    p.write_bytes(text.encode())
    with pytest.warns(gio.RecordCutWarning, match=rf"{re.escape(str(p))}: cut at byte {len(text)} "
                                                  rf"\(line \d+\).*{n_complete} complete samples read"):
        r = gio.read_ave_time_vector(p)
    assert r.timesteps.tolist() == [0, 100]
    assert r.notes[0].byte == (len(text) - len(tail) if where == "mid-header" else len(text) - len(tail) - 6)


def test_cut_at_a_block_boundary_is_a_whole_file(tmp_path):
    steps, values = _full(n_samples=4)
    p = tmp_path / "layers.dat"
    p.write_text(_record(steps, values))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = gio.read_ave_time_vector(p)
    assert r.timesteps.tolist() == [0, 100, 200, 300] and r.notes == ()


def test_corrupt_line_before_the_end_is_an_error(tmp_path):
    steps, values = _full(n_samples=3)
    lines = _record(steps, values).splitlines()
    lines[5] = "2 0.5 abc"  # second row of the first block
    text = "\n".join(lines) + "\n" + "300 3\n1 0.5"  # and a cut at the end
    p = tmp_path / "layers.dat"
    p.write_text(text)
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line 6: non-numeric"):
        gio.read_ave_time_vector(p)
    lines[5] = "2 0.5"  # a short row that has its line end is no cut
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line 6: expected 3 fields, got 2"):
        gio.read_ave_time_vector(p)


def _write_resumed(tmp_path, parts, steps, values, noise=0.0):
    """layers.dat and continuations: parts = [(name, first, stop, cut_tail)] over sample indices;
    a restart's re-written samples differ by `noise` (relative) from the first run's."""
    rng = np.random.default_rng(7)
    done = 0
    for name, first, stop, tail in parts:
        v = values[first:stop].copy()
        rep = max(0, min(done, stop) - first)  # samples written before
        v[:rep] *= 1 + noise * rng.uniform(-1, 1, size=v[:rep].shape)
        (tmp_path / name).write_text(_record(steps[first:stop], v) + tail)
        done = stop


def test_continuation_files_join_without_missing_or_repeated_samples(tmp_path):
    steps, values = _full(n_samples=16)
    # killed at sample 6 (cut mid-row), resumed from the checkpoint at step 300: samples 3..5 re-written;
    # killed again after sample 10, resumed at step 1000 (its file's name sorts after .300 only by number)
    # (noise 1e-11: round-off visible in the 12 printed digits, below SEAM_RTOL = 1e-9 of the column)
    _write_resumed(tmp_path, [("layers.dat", 0, 6, "600 3\n1 0.3"), ("layers.dat.300", 3, 11, ""),
                              ("layers.dat.1000", 10, 16, "")], steps, values, noise=1e-11)
    r = gio.read_ave_time_record(tmp_path / "layers.dat", truncated="keep")
    np.testing.assert_array_equal(r.timesteps, steps)
    # the first copy of each repeated sample is kept: equal to the full record as printed
    np.testing.assert_array_equal(r.data, values)
    assert [n.kind for n in r.notes] == ["cut", "seam", "seam"]
    assert [n.n_samples for n in r.notes] == [6, 3, 1]
    assert r.files == tuple(str(tmp_path / f) for f in ("layers.dat", "layers.dat.300", "layers.dat.1000"))


def test_appended_record_joins_after_the_cut_line(tmp_path):
    steps, values = _full(n_samples=10)
    # fix ave/time ... append: the resumed run's header follows the line the kill cut
    text = _record(steps[:7], values[:7]) + "700 3\n1 0.25 1" + _record(steps[4:], values[4:])
    p = tmp_path / "layers.dat"
    p.write_text(text)
    r = gio.read_ave_time_vector(p, truncated="keep")
    np.testing.assert_array_equal(r.timesteps, steps)
    np.testing.assert_array_equal(r.data, values)
    cut, seam = r.notes
    # the left-out sample starts at its block header; the file was cut where the new header begins
    assert cut.kind == "cut" and cut.n_samples == 7 and cut.byte == text.index("700 3\n1 0.25")
    assert f"cut at byte {text.index('# Time-averaged', 10)}" in cut.text
    assert seam.kind == "seam" and seam.n_samples == 3


@pytest.mark.parametrize("first, change, message", [
    (4, 1e-6, r"line 5: overlap: step 400 was recorded before with other values \(row 1, column c_l\[1\]"),  # 1e-6 > 1e-9 of the column
    (7, 0.0, r"line 4: gap: the record before it ends at step 500, this continues at step 700 "
             r"\(sample interval 100 steps\): steps 600..600 are missing"),
])
def test_overlap_that_differs_and_gap_are_errors_naming_the_step(tmp_path, first, change, message):
    steps, values = _full(n_samples=10)
    (tmp_path / "layers.dat").write_text(_record(steps[:6], values[:6]))
    v = values[first:].copy()
    v[0, 0, 0] += change * np.max(np.abs(values[:, :, 0]))
    cont = tmp_path / "layers.dat.1"
    cont.write_text(_record(steps[first:], v))
    with pytest.raises(ValueError, match=re.escape(str(cont)) + ", " + message):
        gio.read_ave_time_record(tmp_path / "layers.dat")


def test_overlap_off_the_sample_grid_is_an_error(tmp_path):
    steps, values = _full(n_samples=6)
    (tmp_path / "layers.dat").write_text(_record(steps, values))
    cont = tmp_path / "layers.dat.1"
    cont.write_text(_record(steps[3:] + 50, values[3:]))
    with pytest.raises(ValueError, match=re.escape(str(cont)) + r", line 4: overlap: step 350 is not a step"):
        gio.read_ave_time_record(tmp_path / "layers.dat")


def test_round_off_column_is_judged_on_its_unit_group(tmp_path):
    # column 2 is a shear stress of round-off size (1e-13 of column 1, the normal stress); after a restart
    # its round-off differs by its own size, which is round-off of the group's scale but not of its own
    steps, values = _full(n_samples=6)
    values[:, :, 0] = 1e3 + values[:, :, 0]
    values[:, :, 1] *= 1e-10
    (tmp_path / "layers.dat").write_text(_record(steps, values))
    v = values[4:].copy()
    v[:, :, 1] *= -1
    (tmp_path / "layers.dat.1").write_text(_record(steps[4:], v))
    with pytest.raises(ValueError, match="overlap: step 400"):
        gio.read_ave_time_record(tmp_path / "layers.dat")
    r = gio.read_ave_time_record(tmp_path / "layers.dat", seam_groups=[[0, 1]])
    np.testing.assert_array_equal(r.timesteps, steps)


def test_stress_component_of_direction_and_polarisation():
    assert [columns.stress_name(d, p) for d, p in [("z", "z"), ("x", "x"), ("z", "x"), ("x", "z"), ("x", "y")]] \
        == ["szz", "sxx", "sxz", "sxz", "sxy"]
    assert columns.LAYER_COLUMNS["sxx"] == 3 and columns.LAYER_COLUMNS["vz"] == 14  # compute stress/layer order
    with pytest.raises(ValueError, match="direction must be x, y or z, got 'w'"):
        columns.stress_name("w", "z")


A, KN = 1e-3, 1e5                      # paper particle (section 2.2)
M = 2000 * 4 / 3 * np.pi * A**3
W = np.sqrt(2 * KN / M)                # P-wave layer chain, K = 2 kn per particle
DT = 0.02 / W


@pytest.fixture(scope="module")
def chain_run(tmp_path_factory):
    r = chain.simulate_chain(80, 2 * KN, M, DT, int(80 / W / DT), sample_every=5, amplitude=2e-7)
    d = tmp_path_factory.mktemp("cut") / "whole"
    chain.write_run_dir(str(d), r, 2 * A / np.sqrt(2), KN, M, A, timestep=DT)
    return d


def test_report_speed_and_dispersion_on_a_killed_run(chain_run, tmp_path, capsys):
    d = tmp_path / "killed"
    shutil.copytree(chain_run, d)
    text = (chain_run / "layers.dat").read_text()
    whole = grun.load_run(str(chain_run))
    cut = text.index("\n", int(0.9 * len(text))) + 5  # a few bytes into a row, 90 % through the file
    (d / "layers.dat").write_text(text[:cut])
    n_complete = sum(e <= cut for e in _block_ends(text))
    out = tmp_path / "rep"
    assert cli.main(["--no-progress", "report", str(d), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"granwave report: warning: {d / 'layers.dat'}: cut at byte {cut}" in err
    assert f"{n_complete} complete samples read" in err
    data = json.loads((out / "report.json").read_text())
    assert data["run"]["n_samples"] == n_complete < whole.t.size
    (note,) = data["record_notes"]
    assert (note["kind"], note["n_samples"], note["file"]) == ("cut", n_complete, str(d / "layers.dat"))
    assert f"- {note['text']}" in (out / "report.md").read_text()
    for cmd in ("speed", "dispersion"):
        assert cli.main(["--no-progress", cmd, str(d)]) == 0
        assert f"granwave {cmd}: warning: {d / 'layers.dat'}: cut at byte {cut}" in capsys.readouterr().err
    # the samples read are the whole run's first ones, unchanged
    run = grun.load_run(str(d))
    np.testing.assert_array_equal(run.fields["szz"], whole.fields["szz"][:n_complete])


def test_speed_tracks_sigma_xx_of_a_p_wave_along_x(tmp_path, capsys):
    # a P wave along x carries sigma_xx; the chain writes it there and leaves sigma_xz at zero
    r = chain.simulate_chain(80, 2 * KN, M, DT, int(80 / W / DT), sample_every=5, amplitude=2e-7)
    d = tmp_path / "x"
    chain.write_run_dir(str(d), r, A, KN, M, A, timestep=DT, polarisation="x", direction="x")
    run = grun.load_run(str(d))
    assert np.ptp(run.fields["sxx"]) > 0 and np.ptp(run.fields["sxz"]) == 0
    assert cli.main(["--no-progress", "speed", str(d)]) == 0
    default = capsys.readouterr().out
    assert cli.main(["--no-progress", "speed", str(d), "--column", "sxx"]) == 0
    assert capsys.readouterr().out == default
    res = ana.analyse_run(run)
    assert res.track is not None
    v1 = float(re.search(r"V1 \(linear fit\)\s+(\S+) m/s", default).group(1))
    # speed and report track the same field and layers: V1 equal to its 8 printed digits
    assert v1 == pytest.approx(res.linear.velocity, rel=1e-7)
