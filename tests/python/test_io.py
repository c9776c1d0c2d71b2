"""Readers: content, and ValueError naming file and line on bad input."""

import re

import numpy as np
import pytest

from granwave import io as gio

AVE = """# Time-averaged data for fix layers
# TimeStep Number-of-rows
# Row c_z c_s[3]
0 3
1 0.5 10.0
2 1.5 20.0
3 2.5 30.0
100 3
1 0.5 11.0
2 1.5 21.0
3 2.5 31.0
"""


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_ave_time_vector_content(tmp_path):
    p = write(tmp_path, "layers.dat", AVE)
    r = gio.read_ave_time_vector(p)
    assert r.columns == ("c_z", "c_s[3]")
    np.testing.assert_array_equal(r.timesteps, [0, 100])
    assert r.data.shape == (2, 3, 2)
    np.testing.assert_array_equal(r.column("c_s[3]")[1], [11.0, 21.0, 31.0])
    np.testing.assert_array_equal(r.column(0)[0], [0.5, 1.5, 2.5])


@pytest.mark.parametrize(
    "text, line",
    [
        (AVE.replace("2 1.5 21.0", "2 1.5 abc"), 10),     # non-numeric value
        (AVE.replace("2 1.5 21.0", "2 1.5"), 10),         # missing field
        (AVE.replace("3 2.5 30.0", "4 2.5 30.0"), 7),     # row index out of sequence
        (AVE.replace("100 3", "100 2"), 8),               # block with a different row count
        (AVE.replace("# Row c_z c_s[3]", "# Row c_z"), 5),  # header names 1 column, data has 2
    ],
    ids=["non-numeric", "short-row", "row-sequence", "row-count", "header-columns"],
)
def test_ave_time_vector_errors(tmp_path, text, line):
    p = write(tmp_path, "bad.dat", text)
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line {line}\b"):
        gio.read_ave_time_vector(p)


def test_ave_time_vector_truncated_is_an_error_when_asked(tmp_path):
    # last block 2 of 3 rows, the file ends after line 10 (tests/python/test_record_cut.py: the default keeps it)
    p = write(tmp_path, "cut.dat", AVE[: AVE.rindex("3 2.5 31.0")])
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line 11: truncated file"):
        gio.read_ave_time_vector(p, truncated="error")


def test_ave_time_vector_empty(tmp_path):
    p = write(tmp_path, "empty.dat", "# only a header\n")
    with pytest.raises(ValueError, match=re.escape(str(p))):
        gio.read_ave_time_vector(p)


LOG = """LAMMPS (2 Aug 2023)
units si
Step Temp PotEng
       0   0   1.5
      10   0.1 1.4
WARNING: something harmless (src/foo.cpp:1)
      20   0.2 1.3
Loop time of 0.1 on 1 procs for 20 steps with 10 atoms

run 10
  Step Temp PotEng
      20   0.2 1.3
      30   0.3 1.2
Loop time of 0.05 on 1 procs for 10 steps with 10 atoms
Total wall time: 0:00:00
"""


def test_log_runs(tmp_path):
    p = write(tmp_path, "log.lammps", LOG)
    runs = gio.read_log(p)
    assert len(runs) == 2
    assert list(runs[0]) == ["Step", "Temp", "PotEng"]
    np.testing.assert_array_equal(runs[0]["Step"], [0, 10, 20])   # WARNING line skipped
    np.testing.assert_array_equal(runs[1]["PotEng"], [1.3, 1.2])


@pytest.mark.parametrize(
    "text, line",
    [
        (LOG[: LOG.index("Loop time of 0.05")], 13),   # truncated: second table not closed, file ends at line 13
        (LOG.replace("      10   0.1 1.4", "      10   0.1"), 5),
        (LOG.replace("      30   0.3 1.2", "      30   0.3 x"), 13),
    ],
    ids=["truncated", "short-row", "non-numeric"],
)
def test_log_errors(tmp_path, text, line):
    p = write(tmp_path, "log.bad", text)
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line {line}\b"):
        gio.read_log(p)


DUMP = """ITEM: TIMESTEP
1000
ITEM: NUMBER OF ENTRIES
2
ITEM: BOX BOUNDS pp pp pp
0 0.004
0 0.004
0 0.01
ITEM: ENTRIES c_p[1] c_p[2] c_p[3] fx fy fz dx dy dz
1 2 0.002 0.1 0 0 0.002 0 0
1 3 0.002 0 0.1 0 0 0.002 0
"""


def test_dump_local_by_name_and_index(tmp_path):
    p = write(tmp_path, "contacts.local", DUMP)
    c = gio.read_dump_local(p)  # default mapping dx dy dz / fx fy fz
    np.testing.assert_array_equal(c.branch, [[0.002, 0, 0], [0, 0.002, 0]])
    np.testing.assert_array_equal(c.force, [[0.1, 0, 0], [0, 0.1, 0]])
    assert c.timestep == 1000
    assert c.volume == pytest.approx(0.004 * 0.004 * 0.01, rel=1e-12)
    c2 = gio.read_dump_local(p, columns={"branch": (6, 7, 8), "force": None})
    np.testing.assert_array_equal(c2.branch, c.branch)
    assert c2.force is None


@pytest.mark.parametrize(
    "text, line",
    [
        (DUMP[: DUMP.rindex("1 3")], 10),                     # 1 of 2 entries: file ends at line 10
        (DUMP.replace("0 0.002 0\n", "0 0.002\n"), 11),       # short row
        (DUMP.replace("ITEM: NUMBER OF ENTRIES", "ITEM: NUMBER"), 3),
    ],
    ids=["truncated", "short-row", "bad-item"],
)
def test_dump_local_errors(tmp_path, text, line):
    p = write(tmp_path, "bad.local", text)
    with pytest.raises(ValueError, match=rf"{re.escape(str(p))}, line {line}\b"):
        gio.read_dump_local(p)


def test_dump_local_unknown_column(tmp_path):
    p = write(tmp_path, "c.local", DUMP)
    # the ENTRIES header is line 9; the message names the missing column
    with pytest.raises(ValueError, match=r"line 9\b.*'bx'"):
        gio.read_dump_local(p, columns={"branch": ("bx", "by", "bz")})
