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
truncated file never yields a silent partial result.
"""

from __future__ import annotations

import contextlib
import gzip
import os
from dataclasses import dataclass
from typing import Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = [
    "AveTimeVector",
    "ContactList",
    "DumpSnapshot",
    "read_ave_time_vector",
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
    """

    timesteps: np.ndarray
    data: np.ndarray
    columns: Tuple[str, ...]

    def column(self, name_or_index: Union[str, int]) -> np.ndarray:
        """Return one column as an array of shape (n_times, n_rows)."""
        if isinstance(name_or_index, str):
            if name_or_index not in self.columns:
                raise KeyError(f"no column {name_or_index!r}; have {self.columns}")
            name_or_index = self.columns.index(name_or_index)
        return self.data[:, :, name_or_index]


def read_ave_time_vector(path: PathLike, progress: bool = False) -> AveTimeVector:
    """Read a LAMMPS ``fix ave/time ... mode vector`` output file.

    The format is: comment lines starting with ``#`` (the last of which is
    ``# Row c_ID[1] c_ID[2] ...``), then blocks, each a line
    ``timestep nrows`` followed by ``nrows`` lines ``row c1 c2 ...``.

    ``progress=True`` shows a tqdm bar over the bytes read (large files).

    Raises
    ------
    ValueError
        If the file is empty, truncated (last block incomplete), a block has
        a different number of rows or columns than the first one, a row
        index is out of sequence, or a value is not numeric. The message
        names the file and the line number.
    """
    columns: Optional[List[str]] = None
    timesteps: List[int] = []
    blocks: List[List[List[float]]] = []
    n_rows: Optional[int] = None
    n_cols: Optional[int] = None
    current: Optional[List[List[float]]] = None
    expected = 0
    block_line = 0
    lineno = 0
    if progress:
        from tqdm import tqdm

        bar_ctx = tqdm(total=os.path.getsize(path), unit="B", unit_scale=True, desc=os.path.basename(path),
                       mininterval=0.5)
    else:
        bar_ctx = contextlib.nullcontext()
    with open(path, "r", encoding="utf-8") as fh, bar_ctx as bar:
        for lineno, raw in enumerate(fh, start=1):
            if bar is not None:
                bar.update(len(raw))
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                if timesteps:
                    raise _error(path, lineno, "comment line inside the data blocks")
                words = line[1:].split()
                if words and words[0] == "Row":
                    columns = words[1:]
                continue
            fields = line.split()
            if expected == 0:
                # block header: "timestep nrows"
                if len(fields) != 2:
                    raise _error(path, lineno, f"expected 'timestep nrows', got {line!r}")
                try:
                    step, rows = int(fields[0]), int(fields[1])
                except ValueError:
                    raise _error(path, lineno, f"expected two integers, got {line!r}") from None
                if rows <= 0:
                    raise _error(path, lineno, f"block with {rows} rows")
                if n_rows is not None and rows != n_rows:
                    raise _error(path, lineno, f"block has {rows} rows, first block had {n_rows}")
                n_rows = rows
                timesteps.append(step)
                current = []
                blocks.append(current)
                expected = rows
                block_line = lineno
                continue
            values = _floats(path, lineno, fields)
            if n_cols is None:
                n_cols = len(values) - 1
                if n_cols < 1:
                    raise _error(path, lineno, "row line has no data column")
                if columns is not None and len(columns) != n_cols:
                    raise _error(
                        path,
                        lineno,
                        f"{n_cols} data columns but the '# Row' header names {len(columns)}",
                    )
            if len(values) != n_cols + 1:
                raise _error(path, lineno, f"expected {n_cols + 1} fields, got {len(values)}")
            assert current is not None and n_rows is not None
            row_index = len(current) + 1
            if values[0] != row_index:
                raise _error(path, lineno, f"row index {fields[0]} out of sequence (expected {row_index})")
            current.append(values[1:])
            expected -= 1
    if not timesteps:
        raise _error(path, lineno if lineno else None, "no data blocks found")
    if expected != 0:
        raise _error(
            path,
            lineno,
            f"truncated file: block starting at line {block_line} has "
            f"{n_rows - expected} of {n_rows} rows",
        )
    assert n_cols is not None
    names = tuple(columns) if columns is not None else tuple(f"c{i + 1}" for i in range(n_cols))
    return AveTimeVector(
        timesteps=np.asarray(timesteps, dtype=np.int64),
        data=np.asarray(blocks, dtype=float),
        columns=names,
    )


# ---------------------------------------------------------------------------
# log files
# ---------------------------------------------------------------------------


def read_log(path: PathLike) -> List[Dict[str, np.ndarray]]:
    """Read the thermo tables of a LAMMPS log file.

    A table starts at a header line whose first word is ``Step`` and ends at
    the line starting with ``Loop time``. Lines starting with ``WARNING:``
    inside a table are skipped (LAMMPS interleaves them with thermo output);
    any other non-numeric line, or a row with the wrong number of fields, is
    an error.

    Returns
    -------
    list of dict
        One dict per run, mapping column name to a float array of shape
        (n_rows,). ``Step`` is returned as float like the other columns.

    Raises
    ------
    ValueError
        If a table is not closed by ``Loop time`` (truncated log), a row is
        malformed, or the file has no thermo table.
    """
    runs: List[Dict[str, np.ndarray]] = []
    header: Optional[List[str]] = None
    rows: List[List[float]] = []
    start = 0
    lineno = 0
    with open(path, "r", encoding="utf-8", errors="replace") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.strip()
            words = line.split()
            if header is None:
                if words and words[0] == "Step":
                    header = words
                    rows = []
                    start = lineno
                continue
            if line.startswith("Loop time"):
                arr = np.asarray(rows, dtype=float).reshape(len(rows), len(header))
                runs.append({name: arr[:, i].copy() for i, name in enumerate(header)})
                header = None
                continue
            if not words or line.startswith("WARNING:"):
                continue
            if len(words) != len(header):
                raise _error(
                    path, lineno, f"thermo row has {len(words)} fields, header at line {start} has {len(header)}"
                )
            rows.append(_floats(path, lineno, words))
    if header is not None:
        raise _error(path, lineno, f"truncated log: thermo table started at line {start} has no 'Loop time' line")
    if not runs:
        raise _error(path, None, "no thermo table (line starting with 'Step') found")
    return runs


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
    snaps: List[Tuple[int, np.ndarray, np.ndarray, Tuple[str, ...], int]] = []
    with open(path, "r", encoding="utf-8") as fh:
        lines = fh.readlines()
    i = 0
    n = len(lines)

    def need(idx: int, what: str) -> str:
        if idx >= n:
            raise _error(path, n, f"truncated file: expected {what}")
        return lines[idx].strip()

    while i < n:
        line = lines[i].strip()
        if not line:
            i += 1
            continue
        if line != "ITEM: TIMESTEP":
            raise _error(path, i + 1, f"expected 'ITEM: TIMESTEP', got {line!r}")
        step_line = need(i + 1, "time step value")
        try:
            step = int(step_line)
        except ValueError:
            raise _error(path, i + 2, f"bad time step {step_line!r}") from None
        if need(i + 2, "ITEM: NUMBER OF ENTRIES") != "ITEM: NUMBER OF ENTRIES":
            raise _error(path, i + 3, "expected 'ITEM: NUMBER OF ENTRIES'")
        count_line = need(i + 3, "number of entries")
        try:
            count = int(count_line)
        except ValueError:
            raise _error(path, i + 4, f"bad number of entries {count_line!r}") from None
        if count < 0:
            raise _error(path, i + 4, f"negative number of entries {count}")
        box_head = need(i + 4, "ITEM: BOX BOUNDS")
        if not box_head.startswith("ITEM: BOX BOUNDS"):
            raise _error(path, i + 5, f"expected 'ITEM: BOX BOUNDS', got {box_head!r}")
        box = np.empty((3, 2))
        for d in range(3):
            fields = need(i + 5 + d, "box bounds").split()
            vals = _floats(path, i + 6 + d, fields)
            if len(vals) not in (2, 3):
                raise _error(path, i + 6 + d, "box bounds need 2 or 3 numbers")
            box[d] = vals[:2]
        ent = need(i + 8, "ITEM: ENTRIES")
        if not ent.startswith("ITEM: ENTRIES"):
            raise _error(path, i + 9, f"expected 'ITEM: ENTRIES', got {ent!r}")
        names = tuple(ent.split()[2:])
        if not names:
            raise _error(path, i + 9, "ENTRIES header names no column")
        first = i + 9
        if first + count > n:
            raise _error(
                path, n, f"truncated file: snapshot at line {i + 1} announces {count} entries, "
                f"only {n - first} lines follow"
            )
        table = np.empty((count, len(names)))
        for r in range(count):
            fields = lines[first + r].split()
            if len(fields) != len(names):
                raise _error(path, first + r + 1, f"expected {len(names)} fields, got {len(fields)}")
            table[r] = _floats(path, first + r + 1, fields)
        snaps.append((step, box, table, names, i + 9))
        i = first + count
    if not snaps:
        raise _error(path, None, "no snapshot found")
    try:
        step, box, table, names, header_line = snaps[snapshot]
    except IndexError:
        raise _error(path, None, f"snapshot {snapshot} requested, file has {len(snaps)}") from None

    def pick(key: str) -> Optional[np.ndarray]:
        refs = mapping.get(key)
        if refs is None:
            return None
        if len(refs) != 3:
            raise ValueError(f"column mapping for {key!r} needs 3 entries, got {refs!r}")
        idx = [_resolve(path, header_line, names, ref) for ref in refs]
        return table[:, idx].copy()

    branch = pick("branch")
    if branch is None:
        raise ValueError("column mapping must give 'branch'")
    force = pick("force")
    return ContactList(timestep=step, branch=branch, force=force, box=box, columns=names)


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
