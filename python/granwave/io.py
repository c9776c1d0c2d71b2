"""Readers for LAMMPS output used by the granwave analysis.

Three formats are supported:

* ``fix ave/time ... mode vector`` files (:func:`read_ave_time_vector`),
* LAMMPS log files, one thermo table per run (:func:`read_log`),
* ``dump local`` text files with a contact list (:func:`read_dump_local`),
  the input of the micro-macro stiffness tensor, eq. 10 of Mouraille &
  Luding (2006),
* ``dump custom`` text files of per-atom values, plain or gzipped
  (:func:`iter_dump_custom`), which :mod:`granwave.layers` averages over
  layers.

Every reader either returns the complete content or raises ``ValueError``
with the file name and the (1-based) line number of the first problem; a
truncated file never yields a silent partial result. The layer record of a
killed run is the exception: its complete samples are read, and the cut is
reported (file, samples, line and byte) in the result's ``notes``.
"""

from __future__ import annotations

import contextlib
import gzip
import os
import re
import time
import warnings
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = [
    "AveTimeVector",
    "RecordNote",
    "RecordCutWarning",
    "ContactList",
    "DumpSnapshot",
    "read_ave_time_vector",
    "read_ave_time_record",
    "describe_nonfinite",
    "continuation_files",
    "read_log",
    "read_dump_local",
    "iter_dump_custom",
]

PathLike = Union[str, "os.PathLike[str]"]


def _error(path: PathLike, lineno: Optional[int], message: str) -> ValueError:
    where = f"{os.fspath(path)}" if lineno is None else f"{os.fspath(path)}, line {lineno}"
    return ValueError(f"{where}: {message}")


def _floats(path: PathLike, lineno: int, fields: Sequence[str]) -> List[float]:
    try:
        return [float(f) for f in fields]
    except ValueError:
        raise _error(path, lineno, f"non-numeric value in {' '.join(fields)!r}") from None


# ---------------------------------------------------------------------------
# fix ave/time mode vector
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RecordNote:
    """What a reader left out of a record, and where.

    kind : "cut" (an incomplete sample where a file, or a section of it,
        ends: a killed run), "seam" (samples a resumed run wrote again) or
        "nonfinite" (NaN or inf values of one column, each named by layer
        and sample: :func:`describe_nonfinite`).
    path : the file; line, byte : 1-based line and byte offset where the
        left-out part starts (nonfinite: the line of the first such value,
        byte 0); n_samples : complete samples of the file before it (cut),
        samples dropped (seam) or the column's non-finite values
        (nonfinite); text : the message.
    """

    kind: str
    path: str
    line: int
    byte: int
    n_samples: int
    text: str


@dataclass(frozen=True)
class AveTimeVector:
    """Content of a ``fix ave/time ... mode vector`` file.

    Attributes
    ----------
    timesteps : ndarray, shape (n_times,), int
        Time step of each block.
    data : ndarray, shape (n_times, n_rows, n_cols)
        Values of each block; the leading ``Row`` column is checked and
        dropped.
    columns : tuple of str, length n_cols
        Column names from the ``# Row c_ID[1] ...`` header (``Row`` itself
        excluded); ``("c1", "c2", ...)`` if the header has no such line.
    notes : tuple of RecordNote
        Incomplete samples left out and seams joined (empty for a whole file).
    files : tuple of str
        The files read, in order.
    """

    timesteps: np.ndarray
    data: np.ndarray
    columns: Tuple[str, ...]
    notes: Tuple[RecordNote, ...] = ()
    files: Tuple[str, ...] = ()

    def column(self, name_or_index: Union[str, int]) -> np.ndarray:
        """Return one column as an array of shape (n_times, n_rows)."""
        if isinstance(name_or_index, str):
            if name_or_index not in self.columns:
                raise KeyError(f"no column {name_or_index!r}; have {self.columns}")
            name_or_index = self.columns.index(name_or_index)
        return self.data[:, :, name_or_index]


class RecordCutWarning(UserWarning):
    """A record ends in an incomplete sample (a killed run); the complete ones were read."""


@dataclass
class _Section:
    """One header and its blocks; a file appended to by a resumed run has several."""

    path: str
    line: int
    columns: Optional[List[str]] = None
    steps: List[int] = field(default_factory=list)
    lines: List[int] = field(default_factory=list)
    blocks: List[List[List[float]]] = field(default_factory=list)


_TRUNCATED_MODES = ("warn", "keep", "error")

#: Relative tolerance at a seam. 12 printed digits resolve 5e-13 of a value; a
#: restarted run sums its forces in another order, a round-off of ~1e-16 of the
#: largest value of a unit group per step, which the dynamics may amplify over
#: the repeated samples. A physical difference is of the order of the wave.
SEAM_RTOL = 1e-9


#: Version of the side-car cache layout (:func:`_read_sections`); a cache of another version is not read.
_CACHE_VERSION = 1
#: A record modified less than this long (s) before it is read is not cached: file times have the
#: resolution of the kernel's clock tick, so a rewrite of the same size within it could look unchanged.
_CACHE_MIN_AGE = 2.0


def cache_path(path: PathLike) -> str:
    """The side-car cache of a record file: ``.NAME.granwave.npz`` beside it."""
    folder, base = os.path.split(os.fspath(path))
    return os.path.join(folder, f".{base}.granwave.npz")


def _stat_key(path: PathLike) -> np.ndarray:
    st = os.stat(path)
    return np.array([_CACHE_VERSION, st.st_size, st.st_mtime_ns, st.st_ino], dtype=np.int64)


def _cached_section(path: PathLike) -> Optional[_Section]:
    """The section stored by :func:`_store_section`, if its file's size, time and inode are unchanged."""
    if os.environ.get("GRANWAVE_NO_CACHE"):
        return None
    try:
        with np.load(cache_path(path), allow_pickle=False) as z:
            if not np.array_equal(z["key"], _stat_key(path)):
                return None
            p = os.fspath(path)
            columns = [str(c) for c in z["columns"]] if bool(z["has_columns"]) else None
            return _Section(p, int(z["line"]), columns, z["steps"].tolist(), z["lines"].tolist(), z["data"])
    except (OSError, KeyError, ValueError):
        return None


def _store_section(path: PathLike, sec: _Section, key: np.ndarray) -> None:
    """Write the cache of a whole one-section file read when its stat was ``key`` (best effort:
    a read-only folder is no error). A file changed since, or too recently, is not cached."""
    if os.environ.get("GRANWAVE_NO_CACHE"):
        return
    target = cache_path(path)
    tmp = f"{target}.{os.getpid()}.tmp"
    try:
        if not np.array_equal(_stat_key(path), key) or time.time_ns() - int(key[2]) < _CACHE_MIN_AGE * 1e9:
            return
        with open(tmp, "wb") as fh:
            np.savez(fh, key=key, line=sec.line, has_columns=sec.columns is not None,
                     columns=np.array(sec.columns or [], dtype=str), steps=np.asarray(sec.steps, dtype=np.int64),
                     lines=np.asarray(sec.lines, dtype=np.int64), data=np.asarray(sec.blocks, dtype=float))
        os.replace(tmp, target)
    except OSError:
        with contextlib.suppress(OSError):
            os.remove(tmp)


def _parse(text: bytes, count: int) -> Optional[np.ndarray]:
    """The ``count`` numbers of text by numpy's C parser; None if it reads another count or stops early."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        try:
            values = np.fromstring(text, sep=" ")
        except (DeprecationWarning, ValueError):
            return None
    return values if values.size == count else None


#: Bytes of a record read and parsed at a time by :func:`_fast_section`: small enough that each
#: piece's text and temporaries reuse the memory of the piece before (the numbers go into one
#: array, which numpy backs with large pages). A buffer of a whole 54 MB record has each of its
#: 4 kB pages faulted in on first touch: its one read took 0.25 s here, in pieces 0.005 s.
_CHUNK_BYTES = 1 << 17


def _block_shape(text: bytes, columns: Optional[List[str]]) -> Optional[Tuple[int, int]]:
    """(rows, data columns) of a record's blocks from its first two data lines; None if they are not
    a block header ``step rows`` and a row."""
    end1 = text.find(b"\n")
    end2 = text.find(b"\n", end1 + 1)
    head, row = text[:end1].split(), text[end1 + 1:end2].split()
    if len(head) != 2 or len(row) < 2 or not all(w.isdigit() for w in head):
        return None
    n_rows, n_cols = int(head[1]), len(row) - 1
    if n_rows <= 0 or (columns is not None and len(columns) != n_cols):
        return None
    return n_rows, n_cols


def _fast_section(path: PathLike) -> Optional[_Section]:
    """The one section of a whole, well-formed file, parsed by a C parser; None for any other file.

    A file qualifies when it ends in a line end, its comment lines all come
    first, and every block has the first block's row count, row indices 1..n
    and lines of 2 and n_cols + 1 fields, each field followed by one space or
    the line end. Anything else (a cut, an appended run, a malformed line)
    returns None, and the line-by-line reader reads the file and names the
    problem. The numbers are parsed by src/record_reader.cpp where it is built
    (:func:`_native_parser`), else by numpy's parser; both read the data in
    pieces of whole lines (:data:`_CHUNK_BYTES`) and decline the same files.
    """
    p = os.fspath(path)
    lineno, columns, first_comment, pos = 0, None, None, 0
    with open(path, "rb") as fh:
        while True:
            line = fh.readline()
            if not line.startswith(b"#") or not line.endswith(b"\n"):
                break
            lineno += 1
            first_comment = first_comment or lineno
            words = line[1:].decode("utf-8", errors="replace").split()
            if words and words[0] == "Row":
                columns = words[1:]
            pos += len(line)
        fh.seek(pos)
        head = fh.read(_CHUNK_BYTES)
        while head.count(b"\n") < 2:   # the first block header and row give the blocks' shape
            more = fh.read(_CHUNK_BYTES)
            if not more:
                return None
            head += more
        shape = _block_shape(head, columns)
        if shape is None:
            return None
        native = _native_parser()
        if native is not None:
            parsed = native(p, pos, shape, os.fstat(fh.fileno()).st_size)
        else:
            fh.seek(pos)
            parsed = _numpy_fields(fh, shape)
    if parsed is None:
        return None
    frame, rows = parsed
    n_rows = shape[0]
    n_blocks = len(frame)
    steps = frame[:, 0]
    if (np.any(frame[:, 1] != n_rows) or np.any(frame[:, 2:] != np.arange(1, n_rows + 1))
            or np.any(steps != np.floor(steps)) or np.any(np.abs(steps) >= 2.0**53)):
        return None
    block_lines = lineno + 1 + (n_rows + 1) * np.arange(n_blocks)
    return _Section(p, first_comment or lineno + 1, columns, steps.astype(np.int64).tolist(), block_lines.tolist(),
                    rows)


def _numpy_fields(fh, shape: Tuple[int, int]) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """The blocks from fh's position to its end, by numpy's parser in pieces of whole lines, of
    ``shape`` (rows, data columns): (each block's step, row count and row indices, shape
    (n_blocks, 2 + rows); its values, (n_blocks, rows, data columns)); None where
    :func:`_fast_section` declines."""
    n_rows, n_cols = shape
    # which field ends its line: 2 fields in a block header, n_cols + 1 in each row
    period = 2 + n_rows * (n_cols + 1)
    line_end = np.zeros(period, dtype=bool)
    line_end[1::n_cols + 1] = True
    size = os.fstat(fh.fileno()).st_size
    values = np.empty(0)
    n_fields, carry = 0, b""
    while True:
        data = fh.read(_CHUNK_BYTES)
        if not data:
            if carry:   # the last line has no line end
                return None
            break
        text = carry + data
        cut = text.rfind(b"\n") + 1
        if cut == 0:
            carry = text    # no whole line yet
            continue
        text, carry = text[:cut], text[cut:]
        if b"#" in text:
            return None
        # bytes up to the space are spaces and line ends, each one after a field (a piece
        # starts after a line end); numpy must read one number from each field
        b = np.frombuffer(text, dtype=np.uint8)
        ends = np.flatnonzero(b <= 32)
        sep = b[ends]
        nl = sep == 10
        if (ends[0] == 0 or np.any(np.diff(ends) == 1) or not np.all(nl | (sep == 32))
                or not np.array_equal(nl, np.resize(np.roll(line_end, -(n_fields % period)), nl.size))):
            return None
        got = _parse(text, ends.size)
        if got is None:
            return None
        if n_fields + got.size > values.size:    # the fields of the rest of the file as dense as these
            more = np.empty(n_fields + got.size + int(got.size * 1.25 * (size - fh.tell()) / len(text)))
            more[:n_fields] = values[:n_fields]
            values = more
        values[n_fields:n_fields + got.size] = got
        n_fields += got.size
    if n_fields % period:
        return None
    blocks = values[:n_fields].reshape(n_fields // period, period)
    rows = blocks[:, 2:].reshape(len(blocks), n_rows, n_cols + 1)
    return np.concatenate([blocks[:, :2], rows[:, :, 0]], axis=1), np.ascontiguousarray(rows[:, :, 1:])


#: The C parser of src/record_reader.cpp once loaded (None: not built); see :func:`_native_parser`.
_NATIVE: object = "unloaded"
#: The library's file name, beside this package (tools/build.sh installs it there) unless
#: $GRANWAVE_RECORD_LIB names it.
NATIVE_LIBRARY = "libgranwave_record.so"


def _load_native():
    """granwave_read_record of the library, or None where it is not built; a library that
    $GRANWAVE_RECORD_LIB names and that cannot be loaded is an error."""
    import ctypes

    named = os.environ.get("GRANWAVE_RECORD_LIB")
    lib_path = named or os.path.join(os.path.dirname(os.path.abspath(__file__)), NATIVE_LIBRARY)
    try:
        fn = ctypes.CDLL(lib_path).granwave_read_record
    except (OSError, AttributeError) as exc:
        if named:
            raise RuntimeError(f"GRANWAVE_RECORD_LIB={named}: {exc}") from None
        return None
    ll = ctypes.c_longlong
    fn.restype = ll
    fn.argtypes = [ctypes.c_char_p, ll, ll, ll, ll, ctypes.c_void_p, ll, ctypes.c_void_p, ll]
    return fn


def _native_parser():
    """A function (path, start, (rows, data columns), file size) -> the blocks from byte ``start``
    to the end as :func:`_numpy_fields` gives them, or None where :func:`_fast_section` declines;
    None when the C parser is not built (then numpy's parser reads the record, slower, to the
    same numbers)."""
    global _NATIVE
    if _NATIVE == "unloaded":
        _NATIVE = _load_native()
    fn = _NATIVE
    if fn is None:
        return None

    def parse(path: str, start: int, shape: Tuple[int, int], size: int):
        n_rows, n_cols = shape
        # each number takes at least two bytes, itself and the space or line end after it
        most = (size - start) // (2 * (2 + n_rows * (n_cols + 1))) + 1
        data, frame = np.empty((most, n_rows, n_cols)), np.empty((most, 2 + n_rows))
        n = fn(os.fsencode(path), start, n_rows, n_cols, _CHUNK_BYTES, data.ctypes.data, data.size,
               frame.ctypes.data, frame.size)
        return (frame[:n], data[:n]) if n >= 0 else None

    return parse


def _read_sections(path: PathLike, progress: bool, truncated: str) -> Tuple[List[_Section], List[RecordNote]]:
    """Blocks of one file by section; an incomplete block where the file or a section ends is a note.

    A whole one-section file is read from its side-car cache (:func:`cache_path`)
    when its size, time and inode match, else by :func:`_fast_section` (and the
    cache is written); any other file line by line.
    """
    sec = _cached_section(path)
    if sec is None:
        key = _stat_key(path)
        sec = _fast_section(path)
        if sec is not None:
            _store_section(path, sec, key)
    if sec is not None:
        return [sec], []
    return _read_sections_by_line(path, progress, truncated)


class _LineReader:
    """The state of :func:`_read_sections_by_line` in one file: the sections and notes so far and
    the open block; :meth:`line` reads one line, :meth:`finish` closes the file."""

    def __init__(self, p: str, truncated: str):
        self.p, self.truncated = p, truncated
        self.sections: List[_Section] = []
        self.notes: List[RecordNote] = []
        self.sec: Optional[_Section] = None
        self.n_rows: Optional[int] = None
        self.n_cols: Optional[int] = None
        self.current: Optional[List[List[float]]] = None
        self.expected = 0
        self.block_line = self.block_byte = 0
        self.step = 0

    def cut(self, line: int, byte: int, why: str, line_start: int = 0) -> None:
        """Drop the open block (if any) or the partial line, and note where the file was cut."""
        start_line, start_byte = (self.block_line, self.block_byte) if self.expected else (line, line_start)
        if self.expected:
            self.sec.steps.pop()
            self.sec.lines.pop()
            self.sec.blocks.pop()
            what = (f"the incomplete sample at step {self.step} (line {self.block_line}, "
                    f"{self.n_rows - self.expected} of {self.n_rows} rows) is left out")
        else:
            what = f"the partial line {line} is left out"
        if self.truncated == "error":
            raise _error(self.p, line, f"truncated file: {why}; {what}")
        n = sum(len(sec.steps) for sec in self.sections)
        self.notes.append(RecordNote("cut", self.p, start_line, start_byte, n,
                                     f"{self.p}: cut at byte {byte} (line {line}), {why}: {n} complete "
                                     f"sample{'' if n == 1 else 's'} read, {what}"))
        self.current, self.expected = None, 0

    def line(self, lineno: int, raw: bytes, start: int, offset: int) -> bool:
        """Read line ``lineno`` (``raw``, bytes start..offset of the file); False at a last line
        without its end (written up to a kill), after which nothing is read."""
        line = raw.decode("utf-8", errors="replace").strip()
        if not raw.endswith(b"\n"):
            if line:
                self.cut(lineno, offset, "the last line has no line end", start)
            return False
        if "#" in line and not line.startswith("#"):
            # a line cut by a kill, then the header of a run appended to the file
            self.cut(lineno, start + raw.index(b"#"), "a line cut short runs into a new header", start)
            line = line[line.index("#"):]
        if not line:
            return True
        if line.startswith("#"):
            self._comment(lineno, line, start)
            return True
        if self.sec is None:
            self.sec = _Section(self.p, lineno)
            self.sections.append(self.sec)
        if self.expected == 0:
            self._block_header(lineno, line, start)
        else:
            self._row(lineno, line.split())
        return True

    def _comment(self, lineno: int, line: str, start: int) -> None:
        """A comment line: it closes an open block and starts a section; '# Row' names its columns."""
        if self.expected:
            self.cut(lineno, start, "a new header follows")
        if self.sec is None or self.sec.steps:
            self.sec = _Section(self.p, lineno)
            self.sections.append(self.sec)
        words = line[1:].split()
        if words and words[0] == "Row":
            self.sec.columns = words[1:]
            if self.n_cols is not None and len(self.sec.columns) != self.n_cols:
                raise _error(self.p, lineno, f"'# Row' header names {len(self.sec.columns)} columns, "
                                             f"the data before has {self.n_cols}")

    def _block_header(self, lineno: int, line: str, start: int) -> None:
        """A block's first line, "timestep nrows": opens the block."""
        fields = line.split()
        if len(fields) != 2:
            raise _error(self.p, lineno, f"expected 'timestep nrows', got {line!r}")
        try:
            step, rows = int(fields[0]), int(fields[1])
        except ValueError:
            raise _error(self.p, lineno, f"expected two integers, got {line!r}") from None
        self.step = step
        if rows <= 0:
            raise _error(self.p, lineno, f"block with {rows} rows")
        if self.n_rows is not None and rows != self.n_rows:
            raise _error(self.p, lineno, f"block has {rows} rows, first block had {self.n_rows}")
        self.n_rows = rows
        self.current = []
        self.sec.steps.append(step)
        self.sec.lines.append(lineno)
        self.sec.blocks.append(self.current)
        self.expected = rows
        self.block_line, self.block_byte = lineno, start

    def _row(self, lineno: int, fields: List[str]) -> None:
        """A row of the open block: its index and its data columns."""
        values = _floats(self.p, lineno, fields)
        if self.n_cols is None:
            self.n_cols = len(values) - 1
            if self.n_cols < 1:
                raise _error(self.p, lineno, "row line has no data column")
            if self.sec.columns is not None and len(self.sec.columns) != self.n_cols:
                raise _error(self.p, lineno, f"{self.n_cols} data columns but the '# Row' header names "
                                             f"{len(self.sec.columns)}")
        if len(values) != self.n_cols + 1:
            raise _error(self.p, lineno, f"expected {self.n_cols + 1} fields, got {len(values)}")
        assert self.current is not None and self.n_rows is not None
        row_index = len(self.current) + 1
        if values[0] != row_index:
            raise _error(self.p, lineno, f"row index {fields[0]} out of sequence (expected {row_index})")
        self.current.append(values[1:])
        self.expected -= 1

    def finish(self, lineno: int, offset: int) -> Tuple[List[_Section], List[RecordNote]]:
        """The sections with blocks and the notes, after the file's last line ``lineno`` (byte offset)."""
        if self.expected:
            self.cut(lineno + 1, offset, "the file ends inside a block")
        sections = [sec for sec in self.sections if sec.steps]
        if not sections:
            detail = f" ({self.notes[0].text})" if self.notes else ""
            raise _error(self.p, lineno if lineno else None, "no complete data blocks found" + detail)
        return sections, self.notes


def _read_sections_by_line(path: PathLike, progress: bool, truncated: str) -> Tuple[List[_Section], List[RecordNote]]:
    """:func:`_read_sections` line by line: any file, with the notes of a cut and the errors of a bad line."""
    p = os.fspath(path)
    reader = _LineReader(p, truncated)
    if progress:
        from tqdm import tqdm

        bar_ctx = tqdm(total=os.path.getsize(path), unit="B", unit_scale=True, desc=os.path.basename(p),
                       mininterval=0.5)
    else:
        bar_ctx = contextlib.nullcontext()
    lineno = offset = 0
    with open(path, "rb") as fh, bar_ctx as bar:
        for lineno, raw in enumerate(fh, start=1):
            start, offset = offset, offset + len(raw)
            if bar is not None:
                bar.update(len(raw))
            if not reader.line(lineno, raw, start, offset):
                break
    return reader.finish(lineno, offset)


def _join(sections: Sequence[_Section], rtol: float, groups):
    """(timesteps, data, columns, seam notes, (file, block line) of each sample) of sections
    in order, joined by time step.

    Steps of a later section up to the last step before it must be steps of
    the record and equal to it within rtol of the largest magnitude of their
    unit group (a column alone by default); they are dropped. The first new
    step must follow the last by the sample interval.
    """
    first = sections[0]
    data = np.asarray(first.blocks, dtype=float)
    n_cols = data.shape[2]
    names = tuple(first.columns) if first.columns is not None else tuple(f"c{i + 1}" for i in range(n_cols))
    steps = np.asarray(first.steps, dtype=np.int64)
    where = [(first.path, int(line)) for line in first.lines]    # file and block line of each sample
    if callable(groups):
        groups = groups(names)
    groups = [list(g) for g in groups if len(g)] if groups else []
    grouped = {i for g in groups for i in g}
    groups += [[i] for i in range(n_cols) if i not in grouped]
    interval = next((s.steps[1] - s.steps[0] for s in sections if len(s.steps) > 1), None)
    notes: List[RecordNote] = []
    for sec in sections[1:]:
        if sec.columns is not None and tuple(sec.columns) != names and first.columns is not None:
            raise _error(sec.path, sec.line, f"columns {tuple(sec.columns)} differ from {names} before")
        new = np.asarray(sec.blocks, dtype=float)
        new_steps = np.asarray(sec.steps, dtype=np.int64)
        last = int(steps[-1])
        n_old = int(np.count_nonzero(new_steps <= last))
        if np.any(new_steps[n_old:] <= last):
            j = n_old + int(np.argmax(new_steps[n_old:] <= last))
            raise _error(sec.path, sec.lines[j], f"step {new_steps[j]} is not after step {new_steps[j - 1]}")
        if n_old:
            idx = np.searchsorted(steps, new_steps[:n_old])
            for j, i in enumerate(idx):
                if i >= steps.size or steps[i] != new_steps[j]:
                    raise _error(sec.path, sec.lines[j], f"overlap: step {new_steps[j]} is not a step of the "
                                                         f"record before it (steps {steps[0]}..{last})")
            old = data[idx]
            scale = np.zeros(n_cols)
            for g in groups:
                both = np.concatenate([np.abs(data[:, :, g]).ravel(), np.abs(new[:n_old][:, :, g]).ravel()])
                both = both[np.isfinite(both)]
                scale[g] = both.max() if both.size else 0.0
            diff = np.abs(new[:n_old] - old)
            bad = ~(diff <= rtol * scale) & ~(np.isnan(new[:n_old]) & np.isnan(old))
            if np.any(bad):
                j, r, c = (int(v[0]) for v in np.nonzero(bad))
                raise _error(sec.path, sec.lines[j] + 1 + r,
                             f"overlap: step {new_steps[j]} was recorded before with other values (row {r + 1}, "
                             f"column {names[c]}: {new[j, r, c]!r} against {old[j, r, c]!r}, more than {rtol:g} "
                             f"of the largest magnitude {scale[c]:.6g})")
            notes.append(RecordNote("seam", sec.path, sec.lines[0], 0, n_old,
                                    f"{sec.path}, line {sec.lines[0]}: {n_old} samples (steps {new_steps[0]}.."
                                    f"{new_steps[n_old - 1]}) repeat the record before it to round-off "
                                    f"(rtol {rtol:g}); read once"))
        if n_old < new_steps.size:
            nxt = int(new_steps[n_old])
            if interval is not None and nxt != last + interval:
                what = "gap" if nxt > last + interval else "off the sample grid"
                raise _error(sec.path, sec.lines[n_old],
                             f"{what}: the record before it ends at step {last}, this continues at step {nxt} "
                             f"(sample interval {interval} steps)"
                             + (f": steps {last + interval}..{nxt - interval} are missing" if what == "gap" else ""))
            steps = np.concatenate([steps, new_steps[n_old:]])
            data = np.concatenate([data, new[n_old:]])
            where += [(sec.path, int(line)) for line in sec.lines[n_old:]]
    return steps, data, names, notes, where


#: At most this many non-finite values are named one by one in a message; the rest are counted.
NONFINITE_NAMED = 20


def _value_word(v: float) -> str:
    return "NaN" if np.isnan(v) else ("inf" if v > 0 else "-inf")


def describe_nonfinite(x: np.ndarray, name: str, n_valid: Optional[np.ndarray] = None,
                       steps: Optional[np.ndarray] = None) -> Optional[str]:
    """Where ``x[sample, layer]`` is NaN or inf, as text naming ``name``, the layer
    (column index) and the sample (row index, with its time step when ``steps``
    is given); only the first ``n_valid[layer]`` samples of each layer count.
    None when every value counted is finite.

    The first :data:`NONFINITE_NAMED` values are named (in sample order), the
    rest counted, with the last of them named.
    """
    a = np.asarray(x, dtype=float)
    bad = ~np.isfinite(a)
    if n_valid is not None:
        bad &= np.arange(a.shape[0])[:, None] < np.asarray(n_valid)[None, :]
    if not bad.any():
        return None
    i, j = np.nonzero(bad)

    def one(k: int) -> str:
        at = f"layer {j[k]}, sample {i[k]}" + (f" (step {int(steps[i[k]])})" if steps is not None else "")
        return f"{_value_word(a[i[k], j[k]])} at {at}"

    n = i.size
    if n == 1:
        return f"{name} is {one(0)}"
    named = "; ".join(one(k) for k in range(min(n, NONFINITE_NAMED)))
    rest = "" if n <= NONFINITE_NAMED else f"; and {n - NONFINITE_NAMED} more, the last {one(n - 1)}"
    return f"{name} is not finite at {n} values: {named}{rest}"


def _nonfinite_notes(data: np.ndarray, steps: np.ndarray, names: Sequence[str], where: Sequence[Tuple[str, int]],
                     labels) -> List[RecordNote]:
    """One note per column with a NaN or inf value, naming each (layer, sample); the columns
    that hold no finite value at all (not recorded, as the stress of ``stress no``) in one note."""
    finite = np.isfinite(data)
    if finite.all():
        return []
    labels = labels(names) if callable(labels) else (labels or {})
    label = lambda c: f"{labels[c]} ({names[c]})" if c in labels else names[c]
    notes: List[RecordNote] = []
    empty = [c for c in range(data.shape[2]) if not finite[:, :, c].any()]
    if empty:
        path, line = where[0]
        what = ", ".join(label(c) for c in empty)
        notes.append(RecordNote("nonfinite", path, line, 0, int(data.shape[0] * data.shape[1] * len(empty)),
                                f"{path}: {what} hold{'s' if len(empty) == 1 else ''} no finite value at any layer "
                                f"or sample (not recorded, as the stress of compute stress/layer ... stress no)"))
    for c in range(data.shape[2]):
        if c in empty or finite[:, :, c].all():
            continue
        bad_i, bad_j = np.nonzero(~finite[:, :, c])
        path, line = where[int(bad_i[0])]
        text = describe_nonfinite(data[:, :, c], label(c), steps=steps)
        notes.append(RecordNote("nonfinite", path, line + 1 + int(bad_j[0]), 0, int(bad_i.size), f"{path}: {text}"))
    return notes


def _check_mode(truncated: str) -> None:
    if truncated not in _TRUNCATED_MODES:
        raise ValueError(f"truncated must be one of {_TRUNCATED_MODES}, got {truncated!r}")


def _result(sections, notes, files, truncated, rtol, groups, labels) -> AveTimeVector:
    steps, data, names, seams, where = _join(sections, rtol, groups)
    if truncated == "warn":
        for n in notes:
            warnings.warn(n.text, RecordCutWarning, stacklevel=3)
    nonfinite = _nonfinite_notes(data, steps, names, where, labels)
    return AveTimeVector(timesteps=steps, data=data, columns=names,
                         notes=tuple(notes) + tuple(seams) + tuple(nonfinite), files=tuple(files))


def read_ave_time_vector(path: PathLike, progress: bool = False, truncated: str = "warn",
                         seam_rtol: float = SEAM_RTOL,
                         seam_groups=None, labels=None) -> AveTimeVector:
    """Read a LAMMPS ``fix ave/time ... mode vector`` output file.

    The format is: comment lines starting with ``#`` (the last of which is
    ``# Row c_ID[1] c_ID[2] ...``), then blocks, each a line
    ``timestep nrows`` followed by ``nrows`` lines ``row c1 c2 ...``.

    A killed run leaves an incomplete last block: a last line without its
    line end, or fewer rows than the blocks before. The complete blocks are
    kept; a :class:`RecordNote` in ``notes`` names the file, the number of
    complete samples and the line and byte of the cut. ``truncated`` is
    "warn" (also a :class:`RecordCutWarning`), "keep" (note only) or
    "error" (ValueError). A run resumed with ``fix ave/time ... append``
    writes a new header after the cut: each section is joined by time step
    as continuation files are (:func:`read_ave_time_record`).

    ``progress=True`` shows a tqdm bar over the bytes read (large files).

    Every NaN or inf value is named (column, layer, sample) in a note of kind
    "nonfinite"; ``labels`` ({column index: name}, or a function of the
    column names that returns it) names the columns in those notes.

    Raises
    ------
    ValueError
        If the file has no complete block, a block has a different number
        of rows or columns than the first one, a row index is out of
        sequence, or a line before the end is malformed; on a gap or a
        differing overlap between sections. The message names the file and
        the line number.
    """
    _check_mode(truncated)
    sections, notes = _read_sections(path, progress, truncated)
    return _result(sections, notes, [os.fspath(path)], truncated, seam_rtol, seam_groups, labels)


def continuation_files(path: PathLike) -> List[str]:
    """``path`` and its continuations ``path.N`` (N an integer, for instance
    the first step of the resumed run), ordered by N."""
    p = os.fspath(path)
    folder, base = os.path.split(p)
    pat = re.compile(re.escape(base) + r"\.(\d+)$")
    found = sorted((int(m.group(1)), name) for name in os.listdir(folder or ".")
                   for m in [pat.match(name)] if m)
    return [p] + [os.path.join(folder, name) for _, name in found]


def read_ave_time_record(path: PathLike, progress: bool = False, truncated: str = "warn",
                         seam_rtol: float = SEAM_RTOL,
                         seam_groups=None, labels=None) -> AveTimeVector:
    """A record written in several files by resumed runs, as one :class:`AveTimeVector`.

    ``path`` (e.g. ``layers.dat``) and its continuations ``path.N``
    (:func:`continuation_files`) are read as :func:`read_ave_time_vector`
    and joined by time step: a file may start before the previous one ends
    (a restart re-writes the samples from its checkpoint on, the first at
    its first step); those samples must equal the record to round-off
    (``seam_rtol`` times the largest magnitude of the column, or of its
    group in ``seam_groups``: lists of column indices sharing a unit, or a
    function of the column names that returns them) and
    are read once. The first new sample must follow the record's last by
    the sample interval. Every file may end in a cut (a kill), noted as in
    :func:`read_ave_time_vector`, as are its NaN and inf values (``labels``).

    Raises
    ------
    ValueError
        On a gap, on an overlap that differs or is off the record's steps
        (naming the file, the line and the step), or on a malformed file.
    """
    _check_mode(truncated)
    files = continuation_files(path)
    sections: List[_Section] = []
    notes: List[RecordNote] = []
    for f in files:
        s, n = _read_sections(f, progress, truncated)
        sections += s
        notes += n
    return _result(sections, notes, files, truncated, seam_rtol, seam_groups, labels)


# ---------------------------------------------------------------------------
# log files
# ---------------------------------------------------------------------------


def read_log(path: PathLike) -> List[Dict[str, np.ndarray]]:
    """The thermo tables of a LAMMPS log file, one dict (column -> float array) per run.

    :func:`granwave.logs.read_log` with ``strict=True``: ``WARNING:`` and
    ``Fix halt condition ... met`` lines inside a table are skipped, any other
    non-numeric line or a row with the wrong number of fields is a ValueError,
    as is a table not closed by ``Loop time`` or a file without a table.
    """
    from . import logs

    return [run.table for run in logs.read_log(path, strict=True).runs]


# ---------------------------------------------------------------------------
# dump local contact lists
# ---------------------------------------------------------------------------

ColumnRef = Union[str, int]

#: Default column mapping for :func:`read_dump_local`: names as written by
#: ``compute pair/local dx dy dz fx fy fz`` when the dump uses
#: ``dump_modify colname`` (or a custom mapping given by the user).
DEFAULT_CONTACT_COLUMNS: Mapping[str, Tuple[ColumnRef, ...]] = {
    "branch": ("dx", "dy", "dz"),
    "force": ("fx", "fy", "fz"),
}


@dataclass(frozen=True)
class ContactList:
    """One snapshot of a contact list.

    Attributes
    ----------
    timestep : int
    branch : ndarray, shape (n_contacts, 3)
        Branch vectors r_i - r_j (m).
    force : ndarray, shape (n_contacts, 3) or None
        Contact force on i (N), if mapped.
    box : ndarray, shape (3, 2)
        Box bounds (lo, hi) per direction (m); volume is their product.
    columns : tuple of str
        All column names of the ENTRIES header.
    """

    timestep: int
    branch: np.ndarray
    force: Optional[np.ndarray]
    box: np.ndarray
    columns: Tuple[str, ...]

    @property
    def volume(self) -> float:
        """Box volume (m^3); triclinic tilt factors do not change it."""
        return float(np.prod(self.box[:, 1] - self.box[:, 0]))


def _resolve(path: PathLike, lineno: int, columns: Sequence[str], ref: ColumnRef) -> int:
    if isinstance(ref, (int, np.integer)):
        if not 0 <= int(ref) < len(columns):
            raise _error(path, lineno, f"column index {ref} out of range (0..{len(columns) - 1})")
        return int(ref)
    if ref not in columns:
        raise _error(
            path,
            lineno,
            f"no column {ref!r} in ENTRIES header {' '.join(columns)!r}; pass a column mapping",
        )
    return list(columns).index(ref)


def read_dump_local(
    path: PathLike,
    columns: Optional[Mapping[str, Optional[Sequence[ColumnRef]]]] = None,
    snapshot: int = -1,
) -> ContactList:
    """Read one snapshot of a LAMMPS ``dump local`` text file as a contact list.

    Parameters
    ----------
    path : path of the dump file.
    columns : mapping, optional
        ``{"branch": (cx, cy, cz), "force": (fx, fy, fz) or None}`` where each
        entry is a column name from the ``ITEM: ENTRIES`` line or a 0-based
        column index. Defaults to :data:`DEFAULT_CONTACT_COLUMNS`; a missing
        ``"force"`` key or ``None`` means no force is read.
    snapshot : int
        Index of the snapshot (Python indexing, default the last one).

    Raises
    ------
    ValueError
        On a truncated or malformed file, naming file and line.
    """
    mapping = dict(DEFAULT_CONTACT_COLUMNS if columns is None else columns)
    with open(path, "r", encoding="utf-8") as fh:
        lines = fh.readlines()
    snaps: List[Tuple[int, np.ndarray, np.ndarray, Tuple[str, ...], int]] = []
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        snap, i = _local_snapshot(path, lines, i)
        snaps.append(snap)
    if not snaps:
        raise _error(path, None, "no snapshot found")
    try:
        step, box, table, names, header_line = snaps[snapshot]
    except IndexError:
        raise _error(path, None, f"snapshot {snapshot} requested, file has {len(snaps)}") from None
    branch = _local_columns(path, mapping, "branch", table, names, header_line)
    if branch is None:
        raise ValueError("column mapping must give 'branch'")
    force = _local_columns(path, mapping, "force", table, names, header_line)
    return ContactList(timestep=step, branch=branch, force=force, box=box, columns=names)


def _need(path: PathLike, lines: Sequence[str], idx: int, what: str) -> str:
    """Line idx (0-based) of a dump, stripped; a truncated file where it is missing."""
    if idx >= len(lines):
        raise _error(path, len(lines), f"truncated file: expected {what}")
    return lines[idx].strip()


def _local_header(path: PathLike, lines: Sequence[str], i: int) -> Tuple[int, int, np.ndarray, Tuple[str, ...]]:
    """(time step, number of entries, box bounds (3, 2), column names) of the dump local snapshot
    whose 'ITEM: TIMESTEP' is line i (0-based); its entries follow from line i + 9."""
    line = lines[i].strip()
    if line != "ITEM: TIMESTEP":
        raise _error(path, i + 1, f"expected 'ITEM: TIMESTEP', got {line!r}")
    step_line = _need(path, lines, i + 1, "time step value")
    try:
        step = int(step_line)
    except ValueError:
        raise _error(path, i + 2, f"bad time step {step_line!r}") from None
    if _need(path, lines, i + 2, "ITEM: NUMBER OF ENTRIES") != "ITEM: NUMBER OF ENTRIES":
        raise _error(path, i + 3, "expected 'ITEM: NUMBER OF ENTRIES'")
    count_line = _need(path, lines, i + 3, "number of entries")
    try:
        count = int(count_line)
    except ValueError:
        raise _error(path, i + 4, f"bad number of entries {count_line!r}") from None
    if count < 0:
        raise _error(path, i + 4, f"negative number of entries {count}")
    box_head = _need(path, lines, i + 4, "ITEM: BOX BOUNDS")
    if not box_head.startswith("ITEM: BOX BOUNDS"):
        raise _error(path, i + 5, f"expected 'ITEM: BOX BOUNDS', got {box_head!r}")
    box = np.empty((3, 2))
    for d in range(3):
        fields = _need(path, lines, i + 5 + d, "box bounds").split()
        vals = _floats(path, i + 6 + d, fields)
        if len(vals) not in (2, 3):
            raise _error(path, i + 6 + d, "box bounds need 2 or 3 numbers")
        box[d] = vals[:2]
    ent = _need(path, lines, i + 8, "ITEM: ENTRIES")
    if not ent.startswith("ITEM: ENTRIES"):
        raise _error(path, i + 9, f"expected 'ITEM: ENTRIES', got {ent!r}")
    names = tuple(ent.split()[2:])
    if not names:
        raise _error(path, i + 9, "ENTRIES header names no column")
    return step, count, box, names


def _local_snapshot(path: PathLike, lines: Sequence[str], i: int):
    """((time step, box, entries table, column names, line of the ENTRIES header), the line after
    it) of the dump local snapshot starting at line i (0-based)."""
    step, count, box, names = _local_header(path, lines, i)
    first = i + 9
    if first + count > len(lines):
        raise _error(
            path, len(lines), f"truncated file: snapshot at line {i + 1} announces {count} entries, "
            f"only {len(lines) - first} lines follow"
        )
    table = np.empty((count, len(names)))
    for r in range(count):
        fields = lines[first + r].split()
        if len(fields) != len(names):
            raise _error(path, first + r + 1, f"expected {len(names)} fields, got {len(fields)}")
        table[r] = _floats(path, first + r + 1, fields)
    return (step, box, table, names, i + 9), first + count


def _local_columns(path: PathLike, mapping: Mapping[str, Optional[Sequence[ColumnRef]]], key: str,
                   table: np.ndarray, names: Tuple[str, ...], header_line: int) -> Optional[np.ndarray]:
    """The three columns ``mapping[key]`` of a snapshot's table (n, 3), None when not mapped."""
    refs = mapping.get(key)
    if refs is None:
        return None
    if len(refs) != 3:
        raise ValueError(f"column mapping for {key!r} needs 3 entries, got {refs!r}")
    idx = [_resolve(path, header_line, names, ref) for ref in refs]
    return table[:, idx].copy()


# ---------------------------------------------------------------------------
# dump custom (per-atom) snapshots
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class DumpSnapshot:
    """One snapshot of a ``dump custom`` file, atoms sorted by id.

    Attributes
    ----------
    timestep : int
    box : ndarray, shape (3, 2)
        Box bounds (lo, hi) per direction (distance units of the run, m for units si).
    periodic : tuple of 3 bool
        Whether x, y, z are periodic (``pp`` in the BOX BOUNDS line).
    columns : tuple of str
        Names of the ``ITEM: ATOMS`` line (``id``, ``type``, ``x``, ...).
    ids : ndarray, shape (n_atoms,), int
        Atom ids, ascending.
    table : ndarray, shape (n_atoms, n_columns)
        Per-atom values, row i for atom ids[i].
    line : int
        1-based line number of the snapshot's ``ITEM: TIMESTEP``.
    """

    timestep: int
    box: np.ndarray
    periodic: Tuple[bool, bool, bool]
    columns: Tuple[str, ...]
    ids: np.ndarray
    table: np.ndarray
    line: int

    def column(self, name: str) -> np.ndarray:
        """Values of one column, shape (n_atoms,), in the order of ``ids``."""
        if name not in self.columns:
            raise KeyError(f"no column {name!r} in ATOMS header {' '.join(self.columns)!r}")
        return self.table[:, self.columns.index(name)]


def _open_text(path: PathLike):
    """A text handle; a file whose name ends in .gz is read through gzip."""
    if os.fspath(path).endswith(".gz"):
        return gzip.open(path, "rt", encoding="utf-8")
    return open(path, "r", encoding="utf-8")


def iter_dump_custom(path: PathLike) -> Iterator[DumpSnapshot]:
    """Snapshots of a LAMMPS ``dump custom`` (or ``dump atom``) text file, one at a time.

    Each snapshot is ``ITEM: TIMESTEP``, the step, ``ITEM: NUMBER OF ATOMS``,
    the count, ``ITEM: BOX BOUNDS ...`` with three lines ``lo hi``, and
    ``ITEM: ATOMS name ...`` followed by one line per atom in any order; the
    ``ITEM: UNITS`` and ``ITEM: TIME`` blocks of ``dump_modify units/time
    yes`` are skipped. The atoms are returned sorted by the ``id`` column,
    which must be present and unique. A ``.gz`` file is decompressed.

    Raises ValueError naming the file and line on a truncated or malformed
    snapshot, a triclinic box (not supported, as by compute stress/layer), a
    missing ``id`` column or a repeated id.
    """
    with _open_text(path) as fh:
        lineno = 0

        def need(what: str) -> str:
            nonlocal lineno
            raw = fh.readline()
            if not raw:
                raise _error(path, lineno, f"truncated file: expected {what}")
            lineno += 1
            return raw.strip()

        while True:
            raw = fh.readline()
            if not raw:
                return
            lineno += 1
            line = raw.strip()
            if not line:
                continue
            if line in ("ITEM: UNITS", "ITEM: TIME"):
                need(line[6:].lower())
                continue
            if line != "ITEM: TIMESTEP":
                raise _error(path, lineno, f"expected 'ITEM: TIMESTEP', got {line!r}")
            start = lineno
            text = need("time step value")
            try:
                step = int(text)
            except ValueError:
                raise _error(path, lineno, f"bad time step {text!r}") from None
            if need("ITEM: NUMBER OF ATOMS") != "ITEM: NUMBER OF ATOMS":
                raise _error(path, lineno, "expected 'ITEM: NUMBER OF ATOMS'")
            text = need("number of atoms")
            try:
                count = int(text)
            except ValueError:
                raise _error(path, lineno, f"bad number of atoms {text!r}") from None
            if count <= 0:
                raise _error(path, lineno, f"snapshot with {count} atoms")
            head = need("ITEM: BOX BOUNDS")
            if not head.startswith("ITEM: BOX BOUNDS"):
                raise _error(path, lineno, f"expected 'ITEM: BOX BOUNDS', got {head!r}")
            flags = head.split()[3:]
            if flags[:3] == ["xy", "xz", "yz"]:
                raise _error(path, lineno, "triclinic box: not supported (layers need an orthogonal box)")
            periodic = tuple(f == "pp" for f in (flags + ["", "", ""])[:3])
            box = np.empty((3, 2))
            for d in range(3):
                vals = _floats(path, lineno + 1, need("box bounds").split())
                if len(vals) != 2:
                    raise _error(path, lineno, f"box bounds need 2 numbers, got {len(vals)}")
                box[d] = vals
            head = need("ITEM: ATOMS")
            if not head.startswith("ITEM: ATOMS"):
                raise _error(path, lineno, f"expected 'ITEM: ATOMS', got {head!r}")
            names = tuple(head.split()[2:])
            if "id" not in names:
                raise _error(path, lineno, f"no 'id' column in ATOMS header {' '.join(names)!r} "
                                           "(dump custom ... id ...)")
            first = lineno + 1
            rows = [fh.readline() for _ in range(count)]
            got = next((i for i, r in enumerate(rows) if not r), count)
            lineno += got
            if got < count:
                raise _error(path, lineno, f"truncated file: snapshot at line {start} announces {count} atoms, "
                                           f"only {got} lines follow")
            try:
                table = np.array(" ".join(rows).split(), dtype=float)
            except ValueError:
                table = None
            if table is None or table.size != count * len(names):
                for i, r in enumerate(rows):  # name the first bad line
                    fields = r.split()
                    if len(fields) != len(names):
                        raise _error(path, first + i, f"expected {len(names)} fields, got {len(fields)}")
                    _floats(path, first + i, fields)
            table = table.reshape(count, len(names))
            ids = table[:, names.index("id")].astype(np.int64)
            order = np.argsort(ids, kind="stable")
            ids, table = ids[order], table[order]
            dup = np.nonzero(np.diff(ids) == 0)[0]
            if dup.size:
                raise _error(path, start, f"atom id {ids[dup[0]]} appears twice in the snapshot of step {step}")
            yield DumpSnapshot(timestep=step, box=box, periodic=periodic, columns=names, ids=ids, table=table,
                               line=start)
