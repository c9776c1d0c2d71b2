"""Reading a run directory: metadata and per-layer signals.

A run directory holds

* ``layers.dat``: per-layer time series from ``fix ave/time ... mode vector``;
  default columns (after ``Row``, 0-based): layer index, layer centre z (m),
  particle count, stress xx yy zz xy xz yz (Pa, positive in compression like
  LAMMPS pressure), mean displacement x y z (m), mean velocity x y z (m/s).
  Another layout is described by a ``columns`` mapping (field -> index or
  column name), given as an argument or as ``"columns"`` in run.json.
* ``run.json``: ``dt`` (sample interval, s), ``l0`` (m), ``direction``
  ("z"), ``polarisation`` ("z" = P, "x"/"y" = S), ``k`` (N/m), ``m`` (kg),
  ``a`` (m), ``n_layers``; optional ``kt`` (N/m, default 0), ``z_source``
  (m, position of the source layer, default the first layer's z),
  ``waveform`` and ``amplitude`` (m) of the source, and ``columns``
  (doc/python.md, "Metadata keys", lists every key). ``run.txt`` with
  ``key value`` lines is read when run.json is absent.

A per-atom ``dump custom`` record can stand in for layers.dat
(:func:`load_dump_run`).
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass
from functools import cached_property
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import columns as gcol
from . import io as gio
from . import law as glaw
from . import paper
from .params import RunParams

__all__ = [
    "layer_at",
    "RunData",
    "read_run_metadata",
    "load_run",
    "load_dump_run",
    "wave_stress_name",
    "wave_stress",
    "has_static_stress",
    "wave_signal",
    "signal_layers",
    "WaveSignals",
    "wave_signals",
]

_REQUIRED = ("dt", "l0", "direction", "polarisation", "k", "m", "a", "n_layers")


@dataclass(frozen=True)
class RunData:
    """Signals of one run.

    t : ndarray (n_t,), time since the first output (s).
    z : ndarray (n_layers,), layer centres (m) from the first block.
    fields : dict field -> ndarray (n_t, n_layers).
    meta : dict, content of run.json.
    notes : what the reader left out or joined (a record cut by a kill,
        samples repeated by a resumed run) and every NaN or inf value by
        field, layer and sample, :class:`granwave.io.RecordNote`.
    """

    t: np.ndarray
    z: np.ndarray
    fields: Dict[str, np.ndarray]
    meta: Dict[str, object]
    notes: Tuple[gio.RecordNote, ...] = ()

    @cached_property
    def params(self) -> RunParams:
        """The run's typed record, built once from ``meta``."""
        return RunParams.from_meta(self.meta)

    @property
    def mode(self) -> str:
        """"P" if polarisation equals direction, else "S"."""
        return self.params.mode


def _column_index(columns: Sequence[str], ref: Union[int, str], name: str) -> int:
    if isinstance(ref, int):
        if not 0 <= ref < len(columns):
            raise ValueError(f"column {name!r} -> index {ref} outside the {len(columns)} data columns")
        return ref
    if ref not in columns:
        raise ValueError(f"column {name!r} -> {ref!r} not in header {columns}")
    return list(columns).index(ref)


def _scalar(text: str) -> object:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def read_run_metadata(run_dir: str) -> Tuple[Dict[str, object], str]:
    """Metadata of a run: ``run.json``, or else ``run.txt`` with one ``key value`` per line.

    ``run.txt`` is what a LAMMPS input can write with ``print ... file``;
    values are read as int, float or string. A Hertz run's ``k`` and ``kt``
    are its tangent stiffnesses (:func:`granwave.law.linearised`).
    Returns (metadata, path).
    Raises ValueError on a malformed run.txt line, FileNotFoundError (naming
    both files) if neither exists.
    """
    js = os.path.join(run_dir, "run.json")
    txt = os.path.join(run_dir, "run.txt")
    if not os.path.exists(js) and not os.path.exists(txt):
        raise FileNotFoundError(f"no run metadata: neither {js} nor {txt} exists")
    if os.path.exists(js):
        with open(js, "r", encoding="utf-8") as fh:
            return glaw.linearised(json.load(fh)), js
    meta: Dict[str, object] = {}
    with open(txt, "r", encoding="utf-8") as fh:
        for lineno, raw in enumerate(fh, start=1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            words = line.split(None, 1)
            if len(words) != 2:
                raise ValueError(f"{txt}, line {lineno}: expected 'key value', got {line!r}")
            meta[words[0]] = _scalar(words[1].strip())
    return glaw.linearised(meta), txt


def load_run(run_dir: str, columns: Optional[Mapping[str, Union[int, str]]] = None,
             progress: bool = False) -> RunData:
    """Read the metadata (``run.json`` or ``run.txt``) and ``layers.dat`` of a run directory.

    ``layers.dat`` and its continuations ``layers.dat.N`` of resumed runs
    are joined by time step, and an incomplete last sample is left out
    (:func:`granwave.io.read_ave_time_record`); ``notes`` of the result say
    what was left out or joined.

    Raises ValueError when metadata keys are missing, the number of rows
    differs from ``n_layers``, the output time steps are not equally
    spaced, or a mapped column does not exist.
    """
    meta, meta_path = read_run_metadata(run_dir)
    missing = [key for key in _REQUIRED if key not in meta]
    if missing:
        raise ValueError(f"{meta_path}: missing key(s) {missing}")
    if meta["direction"] not in ("x", "y", "z"):
        raise ValueError(f"{meta_path}: direction must be x, y or z, got {meta['direction']!r}")
    if meta["polarisation"] not in ("x", "y", "z"):
        raise ValueError(f"{meta_path}: polarisation must be x, y or z, got {meta['polarisation']!r}")
    mapping = dict(gcol.LAYER_COLUMNS)
    mapping.update(meta.get("columns", {}))
    if columns is not None:
        mapping.update(columns)
    data_path = os.path.join(run_dir, "layers.dat")
    def unit_groups(names):
        # at a seam a column of round-off noise is judged on the scale of its unit group
        idx = {n: _column_index(names, ref, n) for n, ref in mapping.items() if any(n in g for g in gcol.UNIT_GROUPS)}
        return [[idx[n] for n in g if n in idx] for g in gcol.UNIT_GROUPS]

    def labels(names):
        # the notes name a NaN or inf value by its field (szz, vz, ...)
        out = {}
        for n, ref in mapping.items():
            with contextlib.suppress(ValueError):
                out[_column_index(names, ref, n)] = n
        return out

    ave = gio.read_ave_time_record(data_path, progress=progress, truncated="keep", seam_groups=unit_groups,
                                   labels=labels)
    if ave.data.shape[1] != int(meta["n_layers"]):
        raise ValueError(f"{data_path}: {ave.data.shape[1]} rows per block, run.json says n_layers={meta['n_layers']}")
    steps = np.diff(ave.timesteps)
    if steps.size and np.any(steps != steps[0]):
        j = int(np.argmax(steps != steps[0]))
        raise ValueError(f"{data_path}: output time steps are not equally spaced: step {ave.timesteps[j + 1]} "
                         f"follows {ave.timesteps[j]}, the first interval is {steps[0]}")
    index = {name: _column_index(ave.columns, ref, name) for name, ref in mapping.items()}
    fields = {name: ave.data[:, :, i] for name, i in index.items()}
    t = np.arange(ave.data.shape[0]) * float(meta["dt"])
    return RunData(t=t, z=fields["z"][0].copy(), fields=fields, meta=meta, notes=ave.notes)


def load_dump_run(run_dir: str, dump_path: str, spacing: Optional[float] = None, origin: Optional[float] = None,
                  stress_columns: Optional[Sequence[str]] = None) -> RunData:
    """A run recorded as per-atom ``dump custom`` snapshots instead of layers.dat.

    The metadata come from run_dir (``run.json`` or ``run.txt``, as
    :func:`load_run`); the atoms of ``dump_path`` are averaged over layers
    normal to ``direction`` (:func:`granwave.layers.read_dump_layers`):
    ``spacing`` (m) defaults to ``l0`` (one of the two is needed; given
    both must agree), ``n_layers`` is taken from the metadata when present,
    ``origin`` (m) defaults to the smallest reference coordinate.
    ``stress_columns`` names the six ``compute stress/atom`` columns; without
    them the stress is NaN (as ``compute stress/layer ... stress no``) and
    only the motion can be analysed. The snapshots' steps must be equally
    spaced; ``dt`` of the metadata is their interval in s.
    """
    from . import layers as glayers

    meta, meta_path = read_run_metadata(run_dir)
    if spacing is not None:
        if "l0" in meta and abs(float(meta["l0"]) - spacing) > 1e-9 * spacing:
            raise ValueError(f"layer spacing {spacing!r} m differs from l0 = {meta['l0']!r} m in {meta_path}")
        meta = dict(meta, l0=float(spacing))
    missing = [key for key in _REQUIRED if key not in meta and key != "n_layers"]
    if missing:
        raise ValueError(f"{meta_path}: missing key(s) {missing}" + (" (or give the layer spacing)"
                                                                      if missing == ["l0"] else ""))
    for key in ("direction", "polarisation"):
        if meta[key] not in ("x", "y", "z"):
            raise ValueError(f"{meta_path}: {key} must be x, y or z, got {meta[key]!r}")
    rec = glayers.read_dump_layers(dump_path, str(meta["direction"]), float(meta["l0"]), origin=origin,
                                   n_layers=int(meta["n_layers"]) if "n_layers" in meta else None,
                                   stress_columns=stress_columns)
    steps = np.diff(rec.timesteps)
    if steps.size and np.any(steps != steps[0]):
        raise ValueError(f"{dump_path}: snapshot time steps are not equally spaced")
    meta = dict(meta, n_layers=int(rec.z.size), layer_origin=rec.origin, dump=os.fspath(dump_path))
    t = np.arange(rec.timesteps.size) * float(meta["dt"])
    return RunData(t=t, z=rec.z.copy(), fields=rec.fields(), meta=meta)


def wave_stress_name(run: RunData) -> str:
    """The stress field the wave carries: ``szz`` for P along z, ``sxz`` for S along z polarised x."""
    return gcol.stress_name(run.params.direction, run.params.polarisation)


def wave_stress(run: RunData) -> np.ndarray:
    """That stress (Pa, positive in compression), shape (n_t, n_layers), not relative to t = 0."""
    return run.fields[wave_stress_name(run)]


def has_static_stress(run: RunData, j: int) -> bool:
    """True when the stress of the polarisation has a static value at layer j
    (normal stress of a P wave), not just round-off (shear stress of an S wave)."""
    return _is_static(run, wave_stress(run), j)


def _is_static(run: RunData, stress: np.ndarray, j: int) -> bool:
    """:func:`has_static_stress` of the wave's ``stress`` field."""
    scale = max(abs(float(run.fields[c][0, j])) for c in ("sxx", "syy", "szz") if c in run.fields)
    return abs(float(stress[0, j])) > 1e-8 * scale


def layer_at(run: RunData, z_over_l0: float) -> int:
    """The layer nearest z/l0 = ``z_over_l0`` from the first layer (l0 of :attr:`RunData.params`)."""
    return int(np.argmin(np.abs(run.z - run.z[0] - z_over_l0 * run.params.l0)))


def signal_layers(run: RunData, positions: Sequence[float] = paper.FIG2_POSITIONS) -> List[int]:
    """Layers at z/l0 = ``positions`` from the first layer (default 10, 80, 150 of figure 2), those present."""
    l0 = run.params.l0
    out = []
    for zl in positions:
        j = layer_at(run, zl)
        if abs(run.z[j] - run.z[0] - zl * l0) <= 0.5 * l0:
            out.append(j)
    return out


def wave_signal(run: RunData, kind: str) -> np.ndarray:
    """The "stress", "displacement" or "velocity" along the polarisation minus its
    value at t = 0, shape (n_t, n_layers)."""
    names = _signal_names(run)
    if kind not in names:
        raise ValueError(f"unknown signal kind {kind!r}")
    x = run.fields[names[kind]]
    return x - x[0]


def _signal_names(run: RunData) -> Dict[str, str]:
    """The fields of the "stress", "displacement" and "velocity" along the polarisation."""
    pol = run.params.polarisation
    return {"stress": gcol.stress_name(run.params.direction, pol), "displacement": gcol.displacement_name(pol),
            "velocity": gcol.velocity_name(pol)}


@dataclass(frozen=True)
class WaveSignals:
    """What an analysis of one run reads of its record, taken at once by :func:`wave_signals`.

    stress_name, stress : :func:`wave_stress_name`, :func:`wave_stress` (not relative to t = 0);
    motion : :func:`wave_signal` of the kind asked for (None if none was);
    displacement_name, displacement : the displacement along the polarisation and, for a step
        source whose record has it, its :func:`wave_signal` (else None);
    fig2 : :func:`signal_layers`; static : :func:`has_static_stress` at each of them.
    """

    stress_name: str
    stress: np.ndarray
    motion: Optional[np.ndarray]
    displacement_name: str
    displacement: Optional[np.ndarray]
    fig2: Tuple[int, ...]
    static: Tuple[bool, ...]


def wave_signals(run: RunData, kind: Optional[str] = None) -> WaveSignals:
    """The run's :class:`WaveSignals`, the motion being the ``kind`` of :func:`wave_signal`."""
    fig2 = tuple(signal_layers(run))
    names = _signal_names(run)
    if kind is not None and kind not in names:
        raise ValueError(f"unknown signal kind {kind!r}")
    relative = {}  # the signals of wave_signal: each minus its value at t = 0
    if run.params.waveform == "step" and names["displacement"] in run.fields:
        relative["displacement"] = run.fields[names["displacement"]] - run.fields[names["displacement"]][0]
    if kind is not None and kind not in relative:
        relative[kind] = run.fields[names[kind]] - run.fields[names[kind]][0]
    stress = run.fields[names["stress"]]
    normal = any(c in run.fields for c in ("sxx", "syy", "szz"))  # without any: no static stress recorded
    return WaveSignals(stress_name=names["stress"], stress=stress, motion=relative.get(kind),
                       displacement_name=names["displacement"], displacement=relative.get("displacement"),
                       fig2=fig2, static=tuple(normal and _is_static(run, stress, j) for j in fig2))
