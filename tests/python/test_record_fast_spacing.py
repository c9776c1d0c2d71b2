"""The fast record reader counts fields per line by the spaces in it: files whose
spacing that count cannot vouch for go to the line-by-line reader, which reads
them (or names their fault) as before."""

import numpy as np
import pytest

from granwave import io as gio

#: every test runs with both number parsers of the fast reader (conftest.record_parser)
pytestmark = pytest.mark.usefixtures("record_parser")
from test_record_fast import PIECES, _by_line, _record


def _glue_and_drop(text):
    """Two faults that keep the count of numbers: row 1's last two numbers glued
    into one field ("a-b", which the fast reader must not take for a and -b) and row 2's last field gone."""
    lines = text.split("\n")
    i = next(j for j, ln in enumerate(lines) if ln.startswith("1 "))
    head, a, b = lines[i].rsplit(" ", 2)
    lines[i] = f"{head} {a}{b if b.startswith('-') else '-' + b}"
    lines[i + 1] = lines[i + 1].rsplit(" ", 1)[0]
    return "\n".join(lines)


def _glue(text, extra_space):
    """Row 2 of the block of step 900: its last two numbers glued into one field ("a-b") and, on the
    same line, a space more, which keeps the line's count of spaces (the line reader names the field)."""
    lines = text.split("\n")
    i = lines.index("900 5") + 2
    head, a, b = lines[i].rsplit(" ", 2)
    lines[i] = extra_space(f"{head} {a}{b if b.startswith('-') else '-' + b}")
    return "\n".join(lines)


@pytest.mark.parametrize("edit", [
    lambda t: _glue(t, lambda ln: ln.replace(" ", "  ", 1)),   # glued, and two spaces between fields
    lambda t: _glue(t, lambda ln: " " + ln),                     # glued, and a leading space
    lambda t: t.replace("\n3 ", "\n3  ", 1),        # two spaces between fields
    lambda t: t.replace("\n3 ", "\n 3 ", 1),        # a leading space
    lambda t: t.replace("\n4 ", "\n4\t", 1),        # a tab
    lambda t: t.replace("\n", "\r\n"),              # Windows line ends
    _glue_and_drop,
    lambda t: t.replace("\n2 ", " \n2 ", 1),       # a space before a line end
], ids=["glued-double-space", "glued-leading-space", "double-space", "leading-space", "tab", "crlf",
        "glued-and-dropped", "trailing-space"])
@pytest.mark.parametrize("piece", PIECES)
def test_spacing_the_count_cannot_vouch_for_is_declined(tmp_path, monkeypatch, edit, piece):
    monkeypatch.setattr(gio, "_CHUNK_BYTES", piece)
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(edit(text))
    assert gio._fast_section(p) is None


@pytest.mark.parametrize("edit", [lambda t: t.replace("\n3 ", "\n3  ", 1), lambda t: t.replace("\n4 ", "\n4\t", 1)],
                         ids=["double-space", "tab"])
def test_declined_spacing_is_still_read(tmp_path, edit):
    # the line reader splits on any whitespace: the same numbers as the file without the edit
    text, _ = _record()
    p, q = tmp_path / "edited.dat", tmp_path / "plain.dat"
    p.write_text(edit(text))
    q.write_text(text)
    np.testing.assert_array_equal(gio.read_ave_time_vector(p).data, np.asarray(_by_line(q).blocks, dtype=float))


def test_glued_numbers_are_an_error(tmp_path):
    text, _ = _record()
    p = tmp_path / "layers.dat"
    p.write_text(_glue_and_drop(text))
    with pytest.raises(ValueError, match="line 5"):
        gio.read_ave_time_vector(p)
