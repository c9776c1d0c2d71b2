"""Analysis of one wave-propagation run and its markdown report.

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
  (m, position of the source layer, default the first layer's z) and
  ``columns``.

The measured speeds and dispersion are set against the theory of this
package (eq. 10 continuum speeds, exact lattice branches) and against the
numbers printed in the paper (sections 3.3 and 3.4).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import dispersion as disp
from . import io as gio
from . import lattice, speed, stiffness

__all__ = [
    "DEFAULT_LAYER_COLUMNS",
    "PAPER",
    "RunData",
    "RunAnalysis",
    "load_run",
    "read_run_metadata",
    "default_layers",
    "theory",
    "analyse_run",
    "write_report",
]

#: Field -> 0-based data column of layers.dat (the ``Row`` column excluded).
DEFAULT_LAYER_COLUMNS: Mapping[str, int] = {
    "layer": 0, "z": 1, "count": 2,
    "sxx": 3, "syy": 4, "szz": 5, "sxy": 6, "sxz": 7, "syz": 8,
    "ux": 9, "uy": 10, "uz": 11,
    "vx": 12, "vy": 13, "vz": 14,
}

#: Numbers printed in Mouraille & Luding (2006) for a = 1 mm, rho0 = 2000 kg/m^3,
#: k = 1e5 N/m, kt = 0 (sections 3.3, 3.4).
PAPER: Mapping[str, Mapping[str, float]] = {
    "P": {"V_theory": 218.5, "V_1": 216.0, "omega0": 309132.0, "V_omega": 218.59},
    "S": {"V_theory": 154.5, "V_1": 153.0, "omega0": 218437.0, "V_omega": 154.45},
}
_PAPER_PARAMS = {"a": 1e-3, "k": 1e5, "m": 8.3776e-6, "kt": 0.0}

_REQUIRED = ("dt", "l0", "direction", "polarisation", "k", "m", "a", "n_layers")


@dataclass(frozen=True)
class RunData:
    """Signals of one run.

    t : ndarray (n_t,), time since the first output (s).
    z : ndarray (n_layers,), layer centres (m) from the first block.
    fields : dict field -> ndarray (n_t, n_layers).
    meta : dict, content of run.json.
    """

    t: np.ndarray
    z: np.ndarray
    fields: Dict[str, np.ndarray]
    meta: Dict[str, object]

    @property
    def mode(self) -> str:
        """"P" if polarisation equals direction, else "S"."""
        return "P" if self.meta["polarisation"] == self.meta["direction"] else "S"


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
    values are read as int, float or string. Returns (metadata, path).
    Raises ValueError on a malformed run.txt line, OSError if neither file exists.
    """
    js = os.path.join(run_dir, "run.json")
    txt = os.path.join(run_dir, "run.txt")
    if os.path.exists(js) or not os.path.exists(txt):
        with open(js, "r", encoding="utf-8") as fh:
            return json.load(fh), js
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
    return meta, txt


def load_run(run_dir: str, columns: Optional[Mapping[str, Union[int, str]]] = None,
             progress: bool = False) -> RunData:
    """Read the metadata (``run.json`` or ``run.txt``) and ``layers.dat`` of a run directory.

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
    mapping = dict(DEFAULT_LAYER_COLUMNS)
    mapping.update(meta.get("columns", {}))
    if columns is not None:
        mapping.update(columns)
    data_path = os.path.join(run_dir, "layers.dat")
    ave = gio.read_ave_time_vector(data_path, progress=progress)
    if ave.data.shape[1] != int(meta["n_layers"]):
        raise ValueError(f"{data_path}: {ave.data.shape[1]} rows per block, run.json says n_layers={meta['n_layers']}")
    steps = np.diff(ave.timesteps)
    if steps.size and np.any(steps != steps[0]):
        raise ValueError(f"{data_path}: output time steps are not equally spaced")
    fields = {name: ave.data[:, :, _column_index(ave.columns, ref, name)] for name, ref in mapping.items()}
    t = np.arange(ave.data.shape[0]) * float(meta["dt"])
    return RunData(t=t, z=fields["z"][0].copy(), fields=fields, meta=meta)


@dataclass(frozen=True)
class Theory:
    """Predictions for the run's parameters (all SI)."""

    mode: str
    rho: float
    v_continuum: float          # eq. 10 (literal, kt term with t t -> 1 - n n)
    v_continuum_sym: float      # minor-symmetrised C (= lattice limit with rotations)
    omega0: float               # zone-boundary frequency of the acoustic branch along z
    v_omega: float              # omega0 l0 / 2
    v_long: float               # long-wavelength slope of the lattice branch (m/s)
    k_axis: np.ndarray
    lattice_branches: np.ndarray   # (n_k, n_branch) branches for the map
    branch_labels: Tuple[str, ...]


def _pick_branch(direction: np.ndarray, k_axis: np.ndarray, kn: float, kt: float, m: float, a: float,
                 pol: int, d: float) -> np.ndarray:
    """Branch whose eigenvector has the largest u_pol component, per k, shape (n_k,)."""
    br = lattice.branches_along(direction, k_axis, kn, kt, m, a, d=d)
    pick = np.argmax(np.abs(br.modes[:, pol, :]), axis=1)
    return br.omega[np.arange(k_axis.size), pick]


def theory(meta: Mapping[str, object], n_k: int = 121) -> Theory:
    """Continuum (eq. 10) and lattice predictions for the run's parameters.

    The lattice branches are computed along the run's direction for
    0 <= k <= pi/l0 (l0: the layer spacing of the run). Along z the layers
    form a nearest-neighbour chain and omega(k) = omega0 sin(k l0/2) exactly
    for kt = 0; along x or y (layers d/2 apart, also coupled to the
    next-nearest layer) the sine form is only approximate. The contact
    distance d is taken from l0 (d = sqrt(2) l0 along z, 2 l0 along x, y),
    so a pre-compressed packing (overlap delta) gets its own geometry.
    """
    a = float(meta["a"]); kn = float(meta["k"]); m = float(meta["m"])
    kt = float(meta.get("kt", 0.0)); l0 = float(meta["l0"])
    mode = "P" if meta["polarisation"] == meta["direction"] else "S"
    # contact distance of the (pre-compressed) packing from the layer spacing:
    # l0 = d/sqrt(2) along z, d/2 along x and y; a stays the lever arm of eq. 4
    d = l0 * np.sqrt(2.0) if meta["direction"] == "z" else 2.0 * l0
    axes = {"x": 0, "y": 1, "z": 2}
    e = np.zeros(3)
    e[axes[str(meta["direction"])]] = 1.0
    pol = axes[str(meta["polarisation"])]
    fab = stiffness.fcc_fabric(d)
    rho = m / fab.volume
    C = stiffness.stiffness_tensor(fab.normals, fab.lengths, kn, fab.volume, kt=kt)
    G = stiffness.christoffel(C, rho, e)
    Gs = stiffness.christoffel(stiffness.symmetrize_minor(C), rho, e)
    k_axis = np.linspace(0, np.pi / l0, n_k)
    if mode == "S" and e[2] == 1.0:
        br = lattice.frictional_s_branches(k_axis, kn, kt, m, a, d=d)  # same for pol x and y
        labels = ("lattice S", "lattice rotational") if kt > 0 else ("lattice S",)
        if kt == 0:
            br = br[:, :1]
    else:
        br = _pick_branch(e, k_axis, kn, kt, m, a, pol, d)[:, None]
        labels = (f"lattice {mode}",)
    omega0 = float(br[-1, 0])
    k_small = 1e-4 * np.pi / l0
    v_long = float(_pick_branch(e, np.array([k_small]), kn, kt, m, a, pol, d)[0] / k_small)
    return Theory(mode=mode, rho=rho, v_continuum=float(np.sqrt(G[pol, pol])),
                  v_continuum_sym=float(np.sqrt(Gs[pol, pol])), omega0=omega0,
                  v_omega=omega0 * l0 / 2, v_long=v_long, k_axis=k_axis, lattice_branches=br,
                  branch_labels=labels)


@dataclass(frozen=True)
class RunAnalysis:
    """Everything measured from one run."""

    theory: Theory
    layers: np.ndarray            # indices of the analysed layers
    peaks: speed.PeakTimes
    profile: speed.SpeedProfile
    linear: speed.LinearFit
    spectrum: disp.Spectrum
    ridge: np.ndarray
    fit: disp.SineFit
    fit_paper: disp.SineFit
    t_window: float
    signal_sign: float
    wavelengths: List[Tuple[float, float, float, float]] = field(default_factory=list)
    note: str = ""
    field_kind: str = "displacement"


def _stress_name(run: RunData) -> str:
    return "s" + "".join(sorted(str(run.meta["polarisation"]) + str(run.meta["direction"])))


def _raw_stress(run: RunData) -> np.ndarray:
    return run.fields[_stress_name(run)]


def _has_static_stress(run: RunData, j: int) -> bool:
    """True when the stress of the polarisation has a static value at layer j
    (normal stress of a P wave), not just round-off (shear stress of an S wave)."""
    scale = max(abs(float(run.fields[c][0, j])) for c in ("sxx", "syy", "szz") if c in run.fields)
    return abs(float(_raw_stress(run)[0, j])) > 1e-8 * scale


def signal_layers(run: RunData, positions=(10, 80, 150)) -> List[int]:
    """Layers at z/l0 = 10, 80, 150 from the source (figure 2), those present."""
    l0 = float(run.meta["l0"])
    out = []
    for zl in positions:
        j = int(np.argmin(np.abs(run.z - run.z[0] - zl * l0)))
        if abs(run.z[j] - run.z[0] - zl * l0) <= 0.5 * l0:
            out.append(j)
    return out


@dataclass(frozen=True)
class SignalSummary:
    """First arrival (1 % of the first peak), first-peak time and height of the
    stress signal at one layer (figure 2); height relative to sigma0 when that
    is non-zero, else in Pa."""

    z_over_l0: float
    arrival: float
    peak_time: float
    peak_height: float
    relative: bool


def summarise_signals(run: RunData) -> List[SignalSummary]:
    raw = _raw_stress(run)
    dt = float(run.meta["dt"])
    l0 = float(run.meta["l0"])
    layers = signal_layers(run)
    if not layers:
        return []
    s = raw[:, layers] - raw[0, layers]
    sign = 1.0 if np.max(s) >= -np.min(s) else -1.0
    out = []
    for n, j in enumerate(layers):
        column = sign * s[:, n:n + 1]
        try:
            dur = speed.pulse_duration(column, dt, level=0.01)
            peaks = speed.first_peaks(column, dt)
        except ValueError:
            continue  # the pulse has not arrived (or not passed) within the record
        relative = _has_static_stress(run, j)
        height = sign * peaks.amplitude[0] / (raw[0, j] if relative else 1.0)
        out.append(SignalSummary((run.z[j] - run.z[0]) / l0, float(dur.arrival[0]), float(peaks.time[0]),
                                 float(height), relative))
    return out


def _signal(run: RunData, kind: str) -> np.ndarray:
    pol = str(run.meta["polarisation"])
    if kind == "stress":
        name = "s" + "".join(sorted(pol + str(run.meta["direction"])))
    elif kind == "displacement":
        name = "u" + pol
    elif kind == "velocity":
        name = "v" + pol
    else:
        raise ValueError(f"unknown signal kind {kind!r}")
    x = run.fields[name]
    return x - x[0]


def default_layers(run: RunData, skip: int = 2, v_front: Optional[float] = None) -> Tuple[int, int]:
    """(first, stop) layers whose first peak is inside the record.

    From ``skip`` up to the last layer that a front at ``v_front`` (m/s,
    default the lattice long-wavelength speed) reaches within 80 % of the
    record, and at most n_layers - skip.
    """
    v = theory(run.meta, n_k=2).v_long if v_front is None else v_front
    reach = (run.z - run.z[0]) / v < 0.8 * run.t[-1]
    last = int(np.nonzero(reach)[0][-1]) + 1 if np.any(reach) else 0
    return skip, min(last, run.z.size - skip)


def analyse_run(run: RunData, layers: Optional[Tuple[int, int]] = None, field_kind: str = "displacement",
                window_fraction: float = 0.85, skip: int = 2) -> RunAnalysis:
    """Measure speeds and dispersion of a run.

    Parameters
    ----------
    layers : (first, stop) layer indices (0-based, stop exclusive) for the
        peak tracking. Default: from ``skip`` up to the last layer that the
        pulse reaches (at the lattice long-wavelength speed) within 80 % of
        the record, and at most n_layers - skip.
    field_kind : signal for the 2D FFT: "displacement" (default),
        "velocity" or "stress". Layer stress averages the two neighbouring
        contact planes, which multiplies the spectrum by |sin(k l0)| and
        erases the zone boundary, so it is a poor choice for the fit.
    window_fraction : the FFT window is this fraction of the time the
        long-wavelength front needs to cross all layers (section 3.4: no
        reflections in the window), capped by the record length.
    skip : layers skipped at each end (source and fixed layers).

    The peak tracking uses the stress component of the polarisation
    relative to t = 0, sign-flipped if its largest excursion is negative
    (an S pulse can be either sign).
    """
    th = theory(run.meta)
    l0 = float(run.meta["l0"])
    dt = float(run.meta["dt"])
    s = _signal(run, "stress")
    if np.all(np.isnan(s)):
        raise ValueError("the layer stress is NaN everywhere (recorded with compute stress/layer ... "
                         "stress no?): the report tracks the stress pulse; 'granwave dispersion' and "
                         "'granwave speed --column uz' need only the motion")
    v_front = th.v_long
    if layers is None:
        layers = default_layers(run, skip=skip, v_front=v_front)
    lo, hi = layers
    if hi - lo < 7:
        raise ValueError(f"need at least 7 layers for the speed profile, got layers {lo}:{hi}")
    sel = np.arange(lo, hi)
    sub = s[:, sel]
    sign = 1.0 if np.max(sub) >= -np.min(sub) else -1.0
    peaks = speed.first_peaks(sign * sub, dt)
    prof = speed.speed_profile(run.z[sel], peaks.time)
    lin = speed.linear_speed(run.z[sel], peaks.time)

    length = run.z[-1] - run.z[0] + l0
    t_window = min(run.t[-1], window_fraction * length / v_front)
    nt = int(np.floor(t_window / dt)) + 1
    u = _signal(run, field_kind)[:nt]
    spec = disp.spectrum(u, dt, l0, spacing="fft")
    om = disp.ridge(spec)
    fit = disp.fit_sine(spec.k, om, l0)
    spec_p = disp.spectrum(u, dt, l0, spacing="paper")
    fit_p = disp.fit_sine(spec_p.k, disp.ridge(spec_p), l0)

    wl = []
    note = ""
    z_source = float(run.meta.get("z_source", run.z[0]))
    try:
        dur = speed.pulse_duration(sign * sub, dt)
    except ValueError as exc:
        dur = None
        note = f"wavelength estimates skipped: {exc}"
    if dur is not None:
        for zl in (10, 15, 20, 80, 150):
            zpos = z_source + zl * l0
            j = int(np.argmin(np.abs(prof.z - zpos)))
            if abs(prof.z[j] - zpos) > l0:
                continue
            jl = int(np.argmin(np.abs(run.z[sel] - prof.z[j])))
            v = float(prof.speed[j])
            lam_T = v * float(dur.duration[jl])
            lam_k = float(speed.wavelength_from_speed(np.array([v]), fit.velocity, l0)[0])
            wl.append((zl, v, lam_T / l0, lam_k / l0))
    return RunAnalysis(theory=th, layers=sel, peaks=peaks, profile=prof, linear=lin, spectrum=spec,
                       ridge=om, fit=fit, fit_paper=fit_p, t_window=float(t_window), signal_sign=sign,
                       wavelengths=wl, note=note, field_kind=field_kind)


def _same_as_paper(meta: Mapping[str, object]) -> bool:
    return all(abs(float(meta.get(key, 0.0)) - val) <= 1e-4 * max(abs(val), 1e-30) for key, val in _PAPER_PARAMS.items())


def _fmt(x: Optional[float], digits: int = 6) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _rel(x: float, ref: Optional[float]) -> str:
    if ref is None or not np.isfinite(ref) or ref == 0:
        return "n/a"
    return f"{100 * (x / ref - 1):+.3f} %"


def report_rows(run: RunData, res: RunAnalysis) -> List[Tuple[str, float, Optional[float], Optional[float]]]:
    """Rows (quantity, measured, theory, paper) of the report table."""
    th = res.theory
    paper = PAPER[th.mode] if _same_as_paper(run.meta) else None
    mode = th.mode
    pick = (lambda key: paper[key]) if paper else (lambda key: None)
    if run.meta["direction"] != "z":
        pick = lambda key: None  # noqa: E731 - the paper's numbers are for z
    return [
        (f"V{mode.lower()}1 linear fit of peak z(t) (m/s)", res.linear.velocity, th.v_long, pick("V_1")),
        (f"omega0 {mode} sine fit, spacing fft (1/s)", res.fit.omega0, th.omega0, pick("omega0")),
        (f"omega0 {mode} sine fit, spacing paper (1/s)", res.fit_paper.omega0, th.omega0, pick("omega0")),
        (f"V_omega {mode} = omega0 l0/2, spacing fft (m/s)", res.fit.velocity, th.v_omega, pick("V_omega")),
        (f"V_omega {mode} = omega0 l0/2, spacing paper (m/s)", res.fit_paper.velocity, th.v_omega, pick("V_omega")),
    ]


def write_report(run: RunData, res: RunAnalysis, out_dir: str) -> List[str]:
    """Write ``report.md`` and PNG figures into out_dir; returns the file paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    th = res.theory
    l0 = float(run.meta["l0"])
    paper = PAPER[th.mode] if _same_as_paper(run.meta) and run.meta["direction"] == "z" else None
    files = []

    # figure 2 analogue: stress signals at three positions, scaled by the static
    # stress where it is non-zero (sigma_zz/sigma0_zz for a P wave)
    fig, ax = plt.subplots(figsize=(6, 4))
    raw = _raw_stress(run)
    sigma0 = raw[0]
    scaled = all(_has_static_stress(run, j) for j in signal_layers(run))
    for j in signal_layers(run):
        y = raw[:, j] / sigma0[j] if scaled else raw[:, j] - sigma0[j]
        ax.plot(run.t * 1e3, y, label=f"z = {(run.z[j] - run.z[0]) / l0:.0f} l0")
    ax.set_xlabel("t (ms)")
    comp = _stress_name(run)[1:]
    ax.set_ylabel(f"sigma_{comp} / sigma0_{comp}" if scaled else f"sigma_{comp} - sigma_{comp}(t=0) (Pa)")
    ax.legend()
    files.append(os.path.join(out_dir, "signals.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # figure 4 analogue
    fig, ax = plt.subplots(figsize=(6, 4))
    res.profile.plot(ax=ax, l0=l0)
    ax.axhline(res.linear.velocity, ls="--", color="k", label=f"linear fit {res.linear.velocity:.4g} m/s")
    ax.axhline(th.v_long, ls="-", color="tab:green", label=f"theory {th.v_long:.4g} m/s")
    ax.legend()
    files.append(os.path.join(out_dir, "speed.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    # figures 5/7 analogue
    fig, ax = plt.subplots(figsize=(6, 4.5))
    # theory branches drawn at +-k: a branch with d omega/dk < 0 (the rotational one) carries
    # energy towards +z at k < 0 (section 3.5, figure 7)
    kk = np.concatenate([-th.k_axis[::-1], th.k_axis])
    curves = [(kk, np.concatenate([th.lattice_branches[::-1, i], th.lattice_branches[:, i]]), lab)
              for i, lab in enumerate(th.branch_labels)]
    top = 1.3 * float(np.max(th.lattice_branches))
    res.spectrum.plot(ax=ax, theory=curves, ridge_omega=np.where(res.spectrum.k > 0, res.ridge, np.nan), fit=res.fit,
                      omega_range=(0, min(top, float(res.spectrum.omega[-1]))))
    ax.set_xlim(-np.pi / l0, np.pi / l0)
    files.append(os.path.join(out_dir, "dispersion.png"))
    fig.savefig(files[-1], dpi=120, bbox_inches="tight")
    plt.close(fig)

    lines = [
        f"# granwave report: {th.mode} wave along {run.meta['direction']}, polarisation {run.meta['polarisation']}",
        "",
        f"Parameters: a = {run.meta['a']} m, k = {run.meta['k']} N/m, kt = {run.meta.get('kt', 0.0)} N/m, "
        f"m = {run.meta['m']} kg, l0 = {l0} m, {run.z.size} layers, sample interval {run.meta['dt']} s, "
        f"{run.t.size} samples.",
        f"Peak tracking on layers {res.layers[0]}..{res.layers[-1]} (stress signal, sign {res.signal_sign:+.0f}); "
        f"FFT of the {res.field_kind} field over {res.t_window:.6g} s ({res.spectrum.omega.size} samples).",
        "",
        "| quantity | measured | theory | measured vs theory | paper | measured vs paper |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, meas, thv, pap in report_rows(run, res):
        lines.append(f"| {name} | {_fmt(meas)} | {_fmt(thv)} | {_rel(meas, thv)} | {_fmt(pap)} | {_rel(meas, pap)} |")
    lines += [
        "",
        "Theory: V1 is compared with the long-wavelength speed of the exact lattice branch "
        f"({th.v_long:.6g} m/s); eq. 10 with the ideal FCC fabric gives {th.v_continuum:.6g} m/s as written and "
        f"{th.v_continuum_sym:.6g} m/s with the minor-symmetrised tensor (equal for kt = 0; with kt > 0 the "
        "S wave needs the rotations, section 3.5); omega0 = frequency of the lattice branch at k = pi/l0; "
        f"bulk density {th.rho:.6g} kg/m^3.",
    ]
    if paper is not None:
        lines.append(f"Paper (sections 3.3, 3.4): V{th.mode.lower()}z = {paper['V_theory']} m/s from eq. 10.")
    else:
        lines.append("Paper column: n/a, the run's parameters or direction differ from the paper's (a, k, m, kt, z).")
    if run.meta["direction"] != "z":
        lines.append("Along x or y the layer chain has next-nearest-layer coupling: the sine fit is an "
                     "approximation there; compare omega0 with the lattice branch.")
    summary = summarise_signals(run)
    if summary:
        lines += ["", "Signals of figure 2 (stress of the polarisation; arrival at 1 % of the first peak):", "",
                  "| z/l0 | first arrival (ms) | first peak (ms) | first-peak height |", "| --- | --- | --- | --- |"]
        for row in summary:
            height = f"{row.peak_height:+.4g} sigma0" if row.relative else f"{row.peak_height:.4g} Pa"
            lines.append(f"| {row.z_over_l0:.0f} | {row.arrival * 1e3:.4f} | {row.peak_time * 1e3:.4f} | {height} |")
        for a, b in zip(summary[:-1], summary[1:]):
            dz = (b.z_over_l0 - a.z_over_l0) * l0
            lines.append(f"Between z/l0 = {a.z_over_l0:.0f} and {b.z_over_l0:.0f}: peak speed "
                         f"{dz / (b.peak_time - a.peak_time):.5g} m/s, arrival speed "
                         f"{dz / (b.arrival - a.arrival):.5g} m/s.")
    amplitude = float(run.meta.get("amplitude", 0.0))
    if amplitude > 0 and str(run.meta.get("waveform", "step")) == "step":
        u = _signal(run, "displacement")[:, res.layers[0]:res.layers[-1] + 1]
        try:
            front = speed.front_speed(run.z[res.layers[0]:res.layers[-1] + 1], u, float(run.meta["dt"]), amplitude)
            lines.append(f"Front speed (arrivals at 5 % of the source shift, fit z = z0 + V t + b t^(1/3), "
                         f"the Airy head of a dispersive front): {front.velocity:.5g} m/s "
                         f"({_rel(front.velocity, th.v_long)} vs the lattice long-wave speed).")
        except ValueError as exc:
            lines.append(f"Front speed: not measured ({exc}).")
    if res.wavelengths:
        lines += ["", "Wavelengths (section 3.4):", "",
                  "| z/l0 | V(z) (m/s) | lambda = V T (l0) | lambda from k(V) (l0) |", "| --- | --- | --- | --- |"]
        for zl, v, lt, lk in res.wavelengths:
            lines.append(f"| {zl} | {v:.5g} | {lt:.3g} | {_fmt(lk, 3)} |")
    if res.note:
        lines += ["", res.note]
    lines += ["", "Figures: signals.png (fig. 2), speed.png (fig. 4), dispersion.png (figs. 5, 7).", ""]
    files.append(os.path.join(out_dir, "report.md"))
    with open(files[-1], "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))
    return files
