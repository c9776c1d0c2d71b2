"""The layer record's fast reader and its side-car cache give what the line-by-line reader gives."""

import os
import time

import numpy as np
import pytest

from granwave import io as gio

#: every test runs with both number parsers of the fast reader (conftest.record_parser)
pytestmark = pytest.mark.usefixtures("record_parser")


def _record(n_blocks=7, n_rows=5, n_cols=4, seed=3):
    """A fix ave/time mode vector text as LAMMPS writes it (%.12g values, signs, exponents, nan, inf)
    and the values it holds."""
    rng = np.random.default_rng(seed)
    vals = rng.normal(size=(n_blocks, n_rows, n_cols)) * 10.0 ** rng.integers(-12, 8, size=(n_blocks, n_rows, n_cols))
    vals[2, 1, 3] = np.nan
    vals[3, 4, 2] = -np.inf
    vals[4, 0, 0] = 0.0
    lines = ["# Time-averaged data for fix record", "# TimeStep Number-of-rows",
             "# Row " + " ".join(f"c_layers[{i + 1}]" for i in range(n_cols))]
    for b in range(n_blocks):
        lines.append(f"{300 * b} {n_rows}")
        lines += [f"{r + 1} " + " ".join(f"{v:.12g}" for v in vals[b, r]) for r in range(n_rows)]
    return "\n".join(lines) + "\n", vals


def _by_line(path):
    secs, notes = gio._read_sections_by_line(path, False, "error")
    assert len(secs) == 1 and not notes
    return secs[0]


def _old(path):
    """Date the file 10 s back, so that the cache may be written (the reader skips a file changed
    within its clock-tick margin, granwave.io._CACHE_MIN_AGE)."""
    t = time.time_ns() - 10**10
    os.utime(path, ns=(t, t))


def test_fast_reader_equals_line_reader(tmp_path):
    text, vals = _record()
    p = tmp_path / "layers.dat"
    p.write_text(text)
    fast, slow = gio._fast_section(p), _by_line(p)
    assert fast is not None
    # both parse each printed decimal to the nearest double: bit for bit equal, NaN where NaN
    np.testing.assert_array_equal(np.asarray(fast.blocks), np.asarray(slow.blocks, dtype=float))
    assert fast.steps == slow.steps and fast.lines == slow.lines
    assert fast.columns == slow.columns and fast.line == slow.line
    # %.12g keeps 12 significant digits: 5e-12 of each value (the rounding of the print)
    np.testing.assert_allclose(np.asarray(fast.blocks), vals, rtol=5e-12, equal_nan=True)


#: Piece sizes of the fast reader (bytes) against a record of ~2.5 kB: a piece shorter than a line, one
#: cutting lines and blocks at every phase (prime), one near a block, and the whole file in one piece.
PIECES = [1, 37, 211, 1 << 17]


@pytest.mark.parametrize("piece", PIECES)
def test_fast_reader_in_pieces_equals_line_reader(tmp_path, monkeypatch, piece):
    # the file is read in pieces of whole lines: any cut of a line or a block by a piece gives the same
    # section, bit for bit, as the line reader
    monkeypatch.setattr(gio, "_CHUNK_BYTES", piece)
    text, _ = _record(n_blocks=9, n_rows=6, n_cols=5, seed=11)
    p = tmp_path / "layers.dat"
    p.write_text(text)
    fast, slow = gio._fast_section(p), _by_line(p)
    assert fast is not None
    np.testing.assert_array_equal(np.asarray(fast.blocks), np.asarray(slow.blocks, dtype=float))
    assert fast.steps == slow.steps and fast.lines == slow.lines and fast.columns == slow.columns


def _move_line_end(text):
    """The first row's last number moved to the start of the next line: same numbers, same lines."""
    lines = text.split("\n")
    i = next(j for j, ln in enumerate(lines) if ln.startswith("1 "))
    head, last = lines[i].rsplit(" ", 1)
    lines[i], lines[i + 1] = head, f"{last} {lines[i + 1]}"
    return "\n".join(lines)


@pytest.mark.parametrize("edit", [
    _move_line_end,
    lambda t: t.replace("\n2 ", "\n2\n", 1),                                # a row split over two lines
    lambda t: t[:-1],                                                       # no line end: a kill
    lambda t: t + "# Row c_layers[1] c_layers[2] c_layers[3] c_layers[4]\n",  # a header after the data
    lambda t: t.replace("\n3 ", "\n3 x", 1),                                # a bad number
    lambda t: t.replace("\n600 5\n", "\n600 5\n\n", 1),                     # a blank line
    lambda t: t[:t.rindex("\n", 0, -1) + 1],                                # a whole line short: a kill
], ids=["moved-line-end", "split-row", "cut", "late-header", "non-numeric", "blank-line", "cut-at-line-end"])
@pytest.mark.parametrize("piece", PIECES)
def test_fast_reader_declines_what_it_cannot_check(tmp_path, monkeypatch, edit, piece):
    # the line-by-line reader reads (or names the fault of) every such file; the fast one must not guess,
    # whichever piece of the file holds the fault
    monkeypatch.setattr(gio, "_CHUNK_BYTES", piece)
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(edit(text))
    assert gio._fast_section(p) is None


def test_moved_line_end_is_still_an_error(tmp_path):
    # the same numbers in the same order, one line end moved: the reader names the line as before
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(_move_line_end(text))
    with pytest.raises(ValueError, match=r"line 5: 3 data columns but the .# Row. header names 4"):
        gio.read_ave_time_vector(p)


def test_cache_is_written_read_and_refused_when_stale(tmp_path, monkeypatch):
    monkeypatch.delenv("GRANWAVE_NO_CACHE", raising=False)
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(text)
    first = gio.read_ave_time_vector(p)
    assert not os.path.exists(gio.cache_path(p))  # just written: not cached
    _old(p)
    gio.read_ave_time_vector(p)
    assert os.path.exists(gio.cache_path(p))
    cached = gio.read_ave_time_vector(p)
    np.testing.assert_array_equal(cached.data, first.data)
    np.testing.assert_array_equal(cached.timesteps, first.timesteps)
    assert cached.columns == first.columns
    # the file appended to (a resumed run): the cache no longer matches its size, the new block is read
    with open(p, "a") as fh:
        fh.write("2100 5\n" + "".join(f"{r + 1} 1 2 3 4\n" for r in range(5)))
    grown = gio.read_ave_time_vector(p)
    assert grown.data.shape[0] == first.data.shape[0] + 1
    np.testing.assert_array_equal(grown.data[-1], np.tile([1.0, 2, 3, 4], (5, 1)))


def test_cache_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("GRANWAVE_NO_CACHE", "1")
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(text)
    _old(p)
    gio.read_ave_time_vector(p)
    assert not os.path.exists(gio.cache_path(p))


def test_cache_that_cannot_be_written_is_no_error(tmp_path, monkeypatch):
    # a folder in the cache's place: the write fails (as in a read-only run directory), the read does not
    monkeypatch.delenv("GRANWAVE_NO_CACHE", raising=False)
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(text)
    _old(p)
    os.mkdir(gio.cache_path(p))
    r = gio.read_ave_time_vector(p)
    assert r.data.shape == (7, 5, 4) and os.path.isdir(gio.cache_path(p))


def test_a_field_one_parser_declines_is_read_alike(tmp_path, record_parser):
    # "+1.5" is a number to numpy's parser and Python's float(), not to std::from_chars: the C parser
    # declines the file and the line reader reads it, to the numbers numpy's parser reads
    text, _ = _record()
    i = text.index("\n1 ") + 3
    plus = text[:i] + "+" + text[i:].lstrip("-")
    p, q = tmp_path / "plus.dat", tmp_path / "plain.dat"
    p.write_text(plus)
    q.write_text(text[:i] + text[i:].lstrip("-"))
    assert (gio._fast_section(p) is None) == (record_parser == "native")
    np.testing.assert_array_equal(gio.read_ave_time_vector(p).data, gio.read_ave_time_vector(q).data)
