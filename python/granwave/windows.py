"""What of a run's record each measurement reads: the windows of one run's analysis.

Each layer is read up to its :func:`usable_record` end, before the wave
reflected at the far end arrives; the 2D FFT reads the window a fraction of
the fastest signal's crossing time; the peak tracking reads its candidate
layers. :func:`reads` takes them all at once, with the NaN and inf values
inside each (:func:`granwave.io.describe_nonfinite`), for
:func:`granwave.analysis.analyse_run`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .io import describe_nonfinite
from .run import RunData, WaveSignals
from .theory import Theory, theory_of

__all__ = ["REFLECTION_MARGIN_WIDTHS", "Reads", "usable_record", "record_end", "samples_until", "read_only",
           "check_field", "candidate_range", "reads"]


def samples_until(run: RunData, t_end: np.ndarray) -> np.ndarray:
    """Samples of each layer up to its t_end (s), shape (n_layers,)."""
    n = np.floor(np.asarray(t_end, dtype=float) / run.params.dt * (1 + 1e-12)).astype(np.int64) + 1
    return np.clip(n, 0, run.t.size)


def read_only(n: np.ndarray, layers) -> np.ndarray:
    """n for the given layers, 0 for the others (what a measurement reads of each layer)."""
    out = np.zeros_like(n)
    out[layers] = n[layers]
    return out


#: The reflected front's Airy head is cut where Ai has fallen to 1e-3 of its
#: peak (Ai(4) = 9.5e-4, peak 0.536 at -1.02): this many head widths.
REFLECTION_MARGIN_WIDTHS = 4.0


def usable_record(run: RunData, th: Optional[Theory] = None, t_max: Optional[float] = None) -> np.ndarray:
    """End of each layer's usable record (s), shape (n_layers,).

    The part before the wave reflected at the far end arrives, and at most
    ``t_max`` (s) and the record's end. The far end is taken at the last
    layer (the held layers lie beyond it, so this is early by their
    thickness); the fastest signal travels at the largest lattice group
    velocity v. The reflected front reaches layer j at
    t_r = (2 L - z_j)/v (z_j, L: distances of layer j and of the far end
    from the source), led by its Airy head of width
    X = (v l0^2 t_r / 8)^(1/3) (the k^3 term of omega = omega0 sin(k l0/2));
    the record ends REFLECTION_MARGIN_WIDTHS X / v before t_r.
    """
    return record_end(run, theory_of(run.params) if th is None else th, t_max)


def record_end(run: RunData, th: Theory, t_max: Optional[float]) -> np.ndarray:
    """:func:`usable_record` with the run's theory given."""
    l0 = run.params.l0
    v = th.v_group_max
    z_src = run.params.z_source if run.params.z_source is not None else float(run.z[0])
    dist = np.abs(run.z - z_src)
    t_r = (2.0 * dist.max() - dist) / v
    width = np.cbrt(v * l0 * l0 * t_r / 8.0)
    end = t_r - REFLECTION_MARGIN_WIDTHS * width / v
    cap = float(run.t[-1]) if t_max is None else min(float(run.t[-1]), float(t_max))
    if t_max is not None and not t_max > 0:
        raise ValueError(f"t_max must be positive, got {t_max!r}")
    return np.minimum(end, cap)


def check_field(run: RunData, name: str, is_wave_stress: bool) -> None:
    """A ValueError when field ``name`` cannot be tracked: absent, or NaN everywhere."""
    if name not in run.fields:
        raise ValueError(f"no field {name!r}; fields: {sorted(run.fields)}")
    if np.all(np.isnan(run.fields[name])):
        raise ValueError(f"the layer {'stress' if is_wave_stress else name} is NaN everywhere "
                         "(recorded with compute stress/layer ... stress no?): the peak tracking needs it; "
                         "'granwave dispersion' and 'granwave speed --column uz' need only the motion")


def candidate_range(run: RunData, layers: Optional[Tuple[int, int]], skip: int) -> Tuple[int, int]:
    """(first, stop) candidate layers of the peak tracking: ``layers`` or skip .. n_layers - skip."""
    lo, hi = layers if layers is not None else (skip, run.z.size - skip)
    if not 0 <= lo < hi <= run.z.size:
        raise ValueError(f"layers {lo}:{hi} outside 0:{run.z.size}")
    return lo, hi


@dataclass(frozen=True)
class Reads:
    """What the measurements of :func:`granwave.analysis.analyse_run` read of the record, with the
    NaN and inf values there: each layer's usable record (t_end s, :func:`usable_record`; n_until
    samples); the peak tracking's candidate layers (lo, hi), or why it cannot run; the FFT window
    (t_window s, nt samples); a text naming the non-finite values read by each (None: all finite)."""

    t_end: np.ndarray
    n_until: np.ndarray
    candidates: Optional[Tuple[int, int]]
    refused: Optional[str]
    bad_track: Optional[str]
    t_window: float
    nt: int
    bad_window: Optional[str]
    bad_fig2: Optional[str]


def reads(run: RunData, sig: WaveSignals, th: Theory, layers, skip: int, field_kind: str,
          window_fraction: float, t_max) -> Reads:
    """The :class:`Reads` of a run: each layer is read up to :func:`usable_record` (before the
    far-end reflection and ``t_max``); the FFT window is ``window_fraction`` of the fastest signal's
    crossing time, capped by the record and ``t_max``; the figure-2 layers are read to their t_end."""
    t_end = record_end(run, th, t_max)
    l0, dt = run.params.l0, run.params.dt
    cand = refused = None
    try:
        check_field(run, sig.stress_name, True)
        cand = candidate_range(run, layers, skip)
    except ValueError as exc:
        refused = str(exc)
    crossing = (np.ptp(run.z) + l0) / th.v_group_max
    t_cap = float(run.t[-1]) if t_max is None else min(float(run.t[-1]), float(t_max))
    t_window = min(t_cap, window_fraction * crossing)
    nt = int(np.floor(t_window / dt * (1 + 1e-12))) + 1
    n_until = samples_until(run, t_end)
    n_track = None if cand is None else read_only(n_until, slice(*cand))
    n_fig2 = read_only(n_until, list(sig.fig2))
    fig2 = not np.all(np.isnan(sig.stress))
    bad_track = None if cand is None else describe_nonfinite(sig.stress, sig.stress_name, n_track)
    bad_window = describe_nonfinite(sig.motion[:nt], f"the {field_kind} field")
    bad_fig2 = describe_nonfinite(sig.stress, sig.stress_name, n_fig2) if fig2 else None
    return Reads(t_end, n_until, cand, refused, bad_track, float(t_window), nt, bad_window, bad_fig2)
