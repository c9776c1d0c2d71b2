"""Section 3.1: the velocity source beside the displacement (step) source.

The sweep study "velocity" runs the P wave of figure 2 driven by an initial
velocity v0 of the layer next to the held end (which then moves freely); the
"cross_section" study's 4 x 4 run is the default step P wave (the source layer
shifted by Delta at t = 0 and held) of the same packing and length. Measured:

* the signals at z/l0 = 10, 80, 150 of both (figure 2 with both sources);
* the first lobe against the coda (:func:`granwave.studies.damping.pulse_and_coda`)
  at every layer of both: the paper's "weaker primary pulse relative to the coda";
* the speeds of both: the first lobe's V1 and front (:func:`first_lobe_speeds`);
* why: the kicked lattice's response is the time derivative of the stepped one
  (:func:`derivative_relation`, :func:`kick_over_step_scale`), and the layer next
  to the source rings at the zone-edge frequency (:func:`ringing_frequency`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from .. import paper, speed
from .. import run as grun, theory as gth, windows
from . import _common
from .damping import FIRST_LOBE_REL_HEIGHT, PULSE_END_LEVEL, pulse_and_coda

STUDIES = ("velocity", "cross_section")

#: The step run of the "cross_section" study used beside the velocity run: the
#: default 4 x 4 cross-section (section 2.2), the same packing as the velocity run.
STEP_NCELL = "4"

#: Arrival level of the first-lobe front: fraction of each layer's first-lobe peak
#: (the report's front speed of a step uses 5 % of the source shift).
FRONT_FRACTION = 0.05

#: The coda of a layer is compared only when the record after its first lobe lasts at
#: least this many periods 2 pi/omega0 of the zone-edge frequency (the coda's
#: slowest part): near the far end the reflection cuts the coda short.
CODA_MIN_PERIODS = 5

#: The ringing of the layer next to the source is read after this many periods 2 pi/omega0
#: (its first swing, with the first lobe, lasts about one).
RINGING_START_PERIODS = 5

#: Layers skipped at each end of the column (the source and held layers and their
#: neighbours), as the report's peak tracking.
SKIP_LAYERS = 2

# --- thresholds of the verdicts in doc/reproduction.md ---------------------------------------

#: "Same properties" of the two sources' speeds, judged at the precision of the paper's own
#: speed of this wave, Vp1 ~ 216 m/s (section 3.3): half a unit of its last digit, percent.
SAME_SPEED_PERCENT = 100.0 * _common.half_unit("216") / paper.VP1
#: The ringing is "the zone-edge frequency omega0" when within the pre-load's shift of omega0,
#: 1 - sqrt(1 - delta/d_c) (the P plane spring 2 kn (1 - delta/d_c) at the contact distance
#: d_c = 2a - delta, delta = 1e-3 x 2a; studies.waves.plane_springs): the difference between
#: the unloaded lattice and the pre-loaded packing the run integrates.
RINGING_PERCENT = 100.0 * (1.0 - np.sqrt(1.0 - paper.OVERLAP_OVER_DIAMETER / (1.0 - paper.OVERLAP_OVER_DIAMETER)))


# --- numerics on arrays -----------------------------------------------------------------------

@dataclass(frozen=True)
class FirstLobeSpeeds:
    """Speeds of a pulse's first lobe along consecutive layers.

    layers : column indices tracked; peak_time (s) : their first-lobe peaks;
    v1 (m/s) : linear fit of z(peak_time) (section 3.3's Vp1); front (m/s) : the
    fit z = z0 + V t + b t^(1/3) of the arrivals at FRONT_FRACTION of each
    layer's first-lobe peak (:func:`granwave.speed.front_speed`), None with
    ``front_reason`` when the arrivals do not follow it.
    """

    layers: np.ndarray
    peak_time: np.ndarray
    v1: float
    front: Optional[float]
    front_reason: Optional[str]


def first_lobe_speeds(z: np.ndarray, s: np.ndarray, dt: float, t_end: np.ndarray,
                      rel_height: float = FIRST_LOBE_REL_HEIGHT, fraction: float = FRONT_FRACTION) -> FirstLobeSpeeds:
    """V1 and front speed of the first (positive) lobe of s[t, layer] at positions z (m).

    Each layer is read up to its t_end (s); the first lobe is the first maximum
    above ``rel_height`` of the layer's largest value, so that a coda that has
    outgrown the first lobe (the velocity source) is not tracked instead of it.
    """
    tr = speed.track_pulse(s, dt, t_end=t_end, sign=1.0, rel_height=rel_height)
    zz = np.asarray(z, dtype=float)[tr.layers]
    v1 = speed.linear_speed(zz, tr.peaks.time).velocity
    n = int(np.floor(float(np.min(np.asarray(t_end)[tr.layers])) / dt * (1 + 1e-12))) + 1
    cols = s[:n, tr.layers] / tr.peaks.amplitude
    try:
        front, why = speed.front_speed(zz, cols, dt, 1.0, fraction=fraction).velocity, None
    except ValueError as exc:
        front, why = None, str(exc)
    return FirstLobeSpeeds(layers=tr.layers, peak_time=tr.peaks.time, v1=float(v1), front=front, front_reason=why)


def kick_over_step_scale(v0: float, amplitude: float, omega0: float) -> float:
    """C (s) in s_kick(t) = C d s_step/dt for a layer chain with omega(k) = omega0 sin(k l0/2).

    Both sources drive the same chain (m u_n'' = K (u_{n+1} - 2 u_n + u_{n-1}),
    K/m = omega0^2/4, layer 0 held at rest for t > 0). After the step the
    velocities u'_n of the stepped chain start from 0 with the accelerations
    (K/m) Delta on layer 1 only and then obey the same chain equations: they are
    the displacements of a chain whose layer 1 was kicked with (K/m) Delta.
    So u_kick = v0/((K/m) Delta) u'_step, and every signal linear in u follows:
    C = 4 v0/(omega0^2 Delta). v0 (m/s), amplitude Delta (m), omega0 (1/s).
    """
    return float(4.0 * v0 / (omega0 ** 2 * amplitude))


@dataclass(frozen=True)
class DerivativeFit:
    """Least-squares fit s_kick(t) = C (s_step'(t) + shift s_step''(t)), i.e.
    s_kick(t) = C s_step'(t + shift) to first order in the shift.

    scale : C (s); shift (s) : time by which the kicked signal leads the
    stepped one; rms_residual : rms of the residual over the rms of s_kick;
    rms_residual_no_shift : the same for the fit of C alone.
    """

    scale: float
    shift: float
    rms_residual: float
    rms_residual_no_shift: float


def derivative_relation(s_kick: np.ndarray, s_step: np.ndarray, dt: float) -> DerivativeFit:
    """Fit the kicked signals s_kick[t, layer] by the time derivative of the stepped
    ones s_step[t, layer] (same shape, sampled at dt s).

    The derivatives are five-point central differences (truncation error
    (omega dt)^4/30 of the first derivative: 3e-4 at the chain's top
    frequency 3.1e5 1/s for dt = 1e-6 s); the first and last two samples are
    left out.
    """
    a = np.asarray(s_kick, dtype=float)
    b = np.asarray(s_step, dtype=float)
    if a.shape != b.shape or a.ndim != 2 or a.shape[0] < 5:
        raise ValueError(f"need two arrays [t >= 5, layer] of one shape, got {a.shape} and {b.shape}")
    d1 = (-b[4:] + 8 * b[3:-1] - 8 * b[1:-3] + b[:-4]) / (12 * dt)
    d2 = (-b[4:] + 16 * b[3:-1] - 30 * b[2:-2] + 16 * b[1:-3] - b[:-4]) / (12 * dt * dt)
    y = a[2:-2].ravel()
    X = np.vstack([d1.ravel(), d2.ravel()]).T
    (c1, c2), *_ = np.linalg.lstsq(X, y, rcond=None)
    norm = float(np.sqrt(np.mean(y * y)))
    c0 = float(X[:, 0] @ y / (X[:, 0] @ X[:, 0]))
    return DerivativeFit(scale=float(c1), shift=float(c2 / c1),
                         rms_residual=float(np.sqrt(np.mean((y - X @ np.array([c1, c2])) ** 2))) / norm,
                         rms_residual_no_shift=float(np.sqrt(np.mean((y - c0 * X[:, 0]) ** 2))) / norm)


def net_impulse_ratio(s: np.ndarray) -> float:
    """sum(s)/sum(|s|) of a signal relative to t = 0: 1 for a pulse of one sign,
    0 for one whose compression and tension cancel (no net momentum carried)."""
    x = np.asarray(s, dtype=float)
    return float(np.sum(x) / np.sum(np.abs(x)))


def ringing_frequency(v: np.ndarray, dt: float, t_start: float = 0.0) -> float:
    """Angular frequency (1/s) of an oscillation v[t] from its zero crossings after t_start (s):
    pi over the mean interval between consecutive crossings (linear interpolation)."""
    x = np.asarray(v, dtype=float)
    i0 = int(np.ceil(t_start / dt))
    y = x[i0:]
    idx = np.nonzero(np.signbit(y[:-1]) != np.signbit(y[1:]))[0]
    if idx.size < 3:
        raise ValueError(f"{idx.size} zero crossings after t = {t_start:.4g} s (3 needed)")
    t = (i0 + idx + y[idx] / (y[idx] - y[idx + 1])) * dt
    return float(np.pi / np.mean(np.diff(t)))


# --- analysis of the runs ------------------------------------------------------------------

def _signal(run: grun.RunData) -> np.ndarray:
    """(sigma_zz - sigma0_zz)/sigma0_zz of every layer (the source layer's own sigma0 too)."""
    s = run.fields["szz"]
    return (s - s[0]) / s[0]



def _step_run(runs: Sequence[dict]) -> Optional[dict]:
    return next((r for r in runs if str(_common.recorded(r, "ncell", 4)) == STEP_NCELL), None)


def _source_numbers(run: grun.RunData, t_end: np.ndarray, omega0: float) -> Dict[str, object]:
    """Signals, first lobe and coda, speeds, net impulse and ringing of one source's run."""
    dt = run.params.dt
    x = _signal(run)
    out: Dict[str, object] = {"signals": [], "reasons": []}
    for zl in paper.FIG2_POSITIONS:
        j = grun.layer_at(run, zl)
        try:
            pc = pulse_and_coda(x[:, j], dt, t_end=float(t_end[j]))
        except ValueError as exc:
            out["signals"].append({"z_over_l0": zl, "reason": str(exc)})
            continue
        out["signals"].append({"z_over_l0": zl, "first_peak": pc.peak, "peak_time": pc.peak_time,
                               "end_time": pc.end_time, "coda": pc.coda, "coda_ratio": pc.coda_ratio,
                               "lobe_energy_fraction": pc.lobe_energy_fraction,
                               "net_impulse_ratio": net_impulse_ratio(x[: int(t_end[j] / dt) + 1, j]),
                               "reason": None})
    ratios = []
    min_window = CODA_MIN_PERIODS * 2 * np.pi / omega0
    for j in range(SKIP_LAYERS, run.z.size - SKIP_LAYERS):
        try:
            pc = pulse_and_coda(x[:, j], dt, t_end=float(t_end[j]))
        except ValueError:
            continue
        if pc.coda_window >= min_window:
            ratios.append([float((run.z[j] - run.z[0]) / run.params.l0), pc.coda_ratio])
    out["coda_ratio_by_layer"] = ratios
    out["coda_min_window"] = min_window
    lo, hi = SKIP_LAYERS, run.z.size - SKIP_LAYERS
    try:
        sp = first_lobe_speeds(run.z[lo:hi], x[:, lo:hi], dt, t_end[lo:hi])
        out.update({"V1": sp.v1, "front": sp.front, "tracked": [int(sp.layers[0]) + lo, int(sp.layers[-1]) + lo]})
        if sp.front is None:
            out["reasons"].append(f"front speed: {sp.front_reason}")
    except ValueError as exc:
        out.update({"V1": None, "front": None, "tracked": None})
        out["reasons"].append(f"first-lobe tracking: {exc}")
    # the layer next to the source (index 1): after its first swing it rings
    v1 = run.fields["vz"][:, 1]
    try:
        out["ringing_omega"] = ringing_frequency(v1, dt, t_start=RINGING_START_PERIODS * 2 * np.pi / omega0)
    except ValueError as exc:
        out["ringing_omega"] = None
        out["reasons"].append(f"ringing of layer 1: {exc}")
    return out


def analyse(runs: Mapping[str, List[dict]]) -> Dict[str, object]:
    """The numbers of section 3.1's two sources (see the module docstring)."""
    kick_row = runs["velocity"][0]
    kick = grun.load_run(kick_row["dir"])
    step_row = _step_run(runs.get("cross_section", []))
    th = gth.theory(kick.meta)
    out: Dict[str, object] = {"omega0": th.omega0, "v_long": th.v_long, "v0": kick.params.amplitude,
                              "step": None, "derivative": None, "not_measured": []}
    te_kick = windows.usable_record(kick, th)
    out["velocity"] = _source_numbers(kick, te_kick, th.omega0)
    out["not_measured"] += [f"velocity: {why}" for why in out["velocity"].pop("reasons")]
    if step_row is None:
        out["not_measured"].append(f"the step source: no cross_section run with ncell = {STEP_NCELL} in the tree")
        return out
    step = grun.load_run(step_row["dir"])
    if step.z.size != kick.z.size or step.t.size != kick.t.size or step.params.dt != kick.params.dt:
        out["not_measured"].append(f"the step run has {step.z.size} layers x {step.t.size} samples, the velocity run "
                                   f"{kick.z.size} x {kick.t.size}: not the same scene")
        return out
    te_step = windows.usable_record(step, th)
    out["step"] = _source_numbers(step, te_step, th.omega0)
    out["step"]["amplitude"] = step.params.amplitude
    out["not_measured"] += [f"step: {why}" for why in out["step"].pop("reasons")]
    # the kicked signals against the derivative of the stepped ones, all mobile layers, up to the reflection
    n = int(np.floor(min(te_kick.min(), te_step.min()) / kick.params.dt)) + 1
    lo, hi = SKIP_LAYERS, kick.z.size - SKIP_LAYERS
    sk = kick.fields["szz"][:n, lo:hi] - kick.fields["szz"][0, lo:hi]
    ss = step.fields["szz"][:n, lo:hi] - step.fields["szz"][0, lo:hi]
    fit = derivative_relation(sk, ss, kick.params.dt)
    dt_md = kick.params.dt / (kick.params.steps_per_sample or 1)
    out["derivative"] = {"scale": fit.scale, "scale_theory": kick_over_step_scale(out["v0"], out["step"]["amplitude"],
                                                                                th.omega0),
                         "shift": fit.shift, "dt_md": dt_md, "rms_residual": fit.rms_residual,
                         "rms_residual_no_shift": fit.rms_residual_no_shift,
                         "t_window": (n - 1) * kick.params.dt,
                         "layers": [lo, hi - 1]}
    return out


# --- figures -------------------------------------------------------------------------------

def plot_signals(kick: grun.RunData, step: Optional[grun.RunData], scale: Optional[float] = None,
                 shift: float = 0.0, axes=None):
    """Figure 2 with both sources: (sigma_zz - sigma0)/sigma0 against t (ms) at
    z/l0 = 10, 80, 150, one panel each; with ``scale`` also C d s_step/dt (t + shift)
    over the velocity signal. Returns the Axes."""
    if axes is None:
        import matplotlib.pyplot as plt

        axes = plt.subplots(3, 1, figsize=(7.5, 8), sharex=True)[1]
    for ax, zl in zip(axes, paper.FIG2_POSITIONS):
        j = grun.layer_at(kick, zl)
        if step is not None:
            ax.plot(step.t * 1e3, _signal(step)[:, j], color="tab:blue", lw=1.2,
                    label="step source (shift Delta, held)")
        ax.plot(kick.t * 1e3, _signal(kick)[:, j], color="tab:red", lw=1.2,
                label="velocity source (v0 on layer 1)")
        if step is not None and scale is not None:
            x = _signal(step)[:, j]
            d = np.gradient(x, step.params.dt)
            ax.plot((step.t - shift) * 1e3, scale * d, "k:", lw=1.0,
                    label="C d/dt of the step signal, C = 4 v0/(omega0^2 Delta)")
        ax.set_ylabel(f"(sigma_zz - sigma0)/sigma0\nz = {zl:g} l0")
        ax.grid(alpha=0.3)
    axes[0].set_title("Figure 2 with both sources of section 3.1")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (ms)")
    return axes[0]


def plot_coda_ratio(result: Mapping[str, object], ax=None):
    """Largest |coda| over the first-lobe peak against z/l0 for both sources, at the layers
    whose record after the first lobe lasts CODA_MIN_PERIODS zone-edge periods."""
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.subplots(figsize=(6.4, 4.2))[1]
    for src, c, lab in (("step", "tab:blue", "step source"), ("velocity", "tab:red", "velocity source")):
        if result.get(src) and result[src]["coda_ratio_by_layer"]:
            a = np.array(result[src]["coda_ratio_by_layer"])
            ax.plot(a[:, 0], a[:, 1], color=c, label=lab)
    ax.axhline(1.0, color="0.5", lw=0.8, ls="--", label="coda as high as the first lobe")
    ax.set_ylim(0, None)
    ax.set_xlabel("z / l0")
    ax.set_ylabel("largest |coda| / first-lobe peak")
    ax.set_title("Section 3.1: primary pulse against the coda, both sources")
    ax.legend(fontsize=8)
    return ax


def plot(result: Mapping[str, object], runs: Mapping[str, List[dict]], out_dir: str) -> List[str]:
    import matplotlib

    matplotlib.use("Agg")
    from .. import figures

    kick = grun.load_run(runs["velocity"][0]["dir"])
    row = _step_run(runs.get("cross_section", []))
    step = grun.load_run(row["dir"]) if row is not None and result.get("step") else None
    der = result.get("derivative")
    ax = plot_signals(kick, step, scale=der["scale_theory"] if der else None, shift=der["shift"] if der else 0.0)
    figures.save(ax, os.path.join(out_dir, "velocity_signals.png"))
    figures.save(plot_coda_ratio(result), os.path.join(out_dir, "velocity_coda.png"))
    return ["velocity_signals.png", "velocity_coda.png"]


# --- doc/reproduction.md ------------------------------------------------------------------

def _pct(x: Optional[float], ref: Optional[float]) -> str:
    return "n/a" if x is None or ref is None else f"{100 * (x / ref - 1):+.2f} %"


def _span(values: Sequence[float], fmt: str) -> str:
    return "n/a" if not values else f"{min(values):{fmt}} .. {max(values):{fmt}}"


Verdict = _common.Verdict


def verdict_same_speed(v_kick: float, v_step: float, threshold_percent: float = SAME_SPEED_PERCENT) -> Verdict:
    """The paper's "a wave of the same nature and with the same properties" for one speed."""
    return _common.agreement(100 * (v_kick / v_step - 1), threshold_percent,
                             basis="the paper's Vp1 ~ 216 m/s to half a unit")


def verdict_weaker_primary(kick_ratios: Sequence[float], step_ratios: Sequence[float],
                           floor: float = PULSE_END_LEVEL) -> Verdict:
    """The paper's "a weaker primary pulse relative to the coda" for the velocity source:
    its coda/first-lobe ratio above the step's at every position, by more than the measure's
    floor (the level where the first lobe ends, below which a coda is not told from none)."""
    ok = [k > s + floor for k, s in zip(kick_ratios, step_ratios)]
    basis = f"threshold: above the step's by more than the measure's floor, {floor:g} of the first lobe"
    if ok and all(ok):
        return Verdict(True, f"weaker relative to the coda at every position ({basis})")
    return Verdict(False, f"not weaker relative to the coda at {len(ok) - sum(ok)} of {len(ok)} positions ({basis})")


def verdict_ringing(omega: float, omega0: float, threshold_percent: float = RINGING_PERCENT) -> Verdict:
    """Is the ringing of the layer next to the source the zone-edge frequency omega0?"""
    v = _common.agreement(100 * (omega / omega0 - 1), threshold_percent,
                          basis="the pre-load's shift of omega0, 1 - sqrt(1 - delta/d_c)")
    return Verdict(v.holds, v.text)


def markdown(result: Mapping[str, object], figures: Sequence[str]) -> str:
    kick, step = result["velocity"], result.get("step")
    lines = ["## The velocity source (section 3.1)", "",
             f"The P wave of figure 2 driven by an initial velocity v0 = {result['v0']:g} m/s of the layer next to "
             "the held end (sweep study `velocity`), beside the step source (the source layer shifted by "
             + (f"Delta = {step['amplitude']:.3g} m" if step else "Delta") + " and held; the 4 x 4 run of "
             "`cross_section`). Signals relative to sigma0_zz of their layer; the first lobe is the first maximum "
             f"above {FIRST_LOBE_REL_HEIGHT:g} of the layer's largest value, the coda everything after it has fallen "
             f"to {100 * PULSE_END_LEVEL:g} % of its peak, up to the far-end reflection.", ""]
    lines += ["| z/l0 | first lobe, step (sigma0) | first lobe, velocity (sigma0) | coda/first lobe, step | "
              "coda/first lobe, velocity | net impulse ratio, step | velocity |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    by = {s["z_over_l0"]: s for s in (step["signals"] if step else [])}
    for s in kick["signals"]:
        t = by.get(s["z_over_l0"])
        if s.get("reason") or (t is not None and t.get("reason")):
            lines.append(f"| {s['z_over_l0']:g} | not measured: {s.get('reason') or t.get('reason')} | | | | | |")
            continue
        lines.append(f"| {s['z_over_l0']:g} | {t['first_peak']:.4g} | {s['first_peak']:.4g} | {t['coda_ratio']:.3f} | "
                     f"{s['coda_ratio']:.3f} | {t['net_impulse_ratio']:+.3f} | {s['net_impulse_ratio']:+.2e} |")
    lines += ["", "| quantity | paper | ours | difference | why |", "| --- | --- | --- | --- | --- |"]
    if step and step["V1"] is not None:
        lines.append(f"| Vp1, step source (first-peak tracking) | {paper.VP1:g} m/s | {step['V1']:.5g} m/s | "
                     f"{_pct(step['V1'], paper.VP1)} | |")
    same = []
    if step and step["V1"] is not None and kick["V1"] is not None:
        v = verdict_same_speed(kick["V1"], step["V1"])
        same.append(v)
        lines.append(f"| V1 velocity source vs step source | \"same properties\" | {kick['V1']:.5g} vs "
                     f"{step['V1']:.5g} m/s | {v} | "
                     + ("not explained: the kicked signal is the step's derivative (below), so its first lobe is "
                        "where the step's signal rises fastest, whose speed is not measured |" if not v.holds else "|"))
    if step and step["front"] is not None and kick["front"] is not None:
        v = verdict_same_speed(kick["front"], step["front"])
        same.append(v)
        lines.append(f"| front speed ({100 * FRONT_FRACTION:g} % of the first-lobe peak, Airy-head fit), "
                     "velocity vs step | "
                     f"\"same properties\" | {kick['front']:.5g} vs {step['front']:.5g} m/s | {v} | |")
    weaker = None
    if step:
        by_step = {t["z_over_l0"]: t for t in step["signals"] if not t.get("reason")}
        both = [(s["coda_ratio"], by_step[s["z_over_l0"]]["coda_ratio"]) for s in kick["signals"]
                if not s.get("reason") and s["z_over_l0"] in by_step]
        if both:
            rk, rs = [a for a, _ in both], [b for _, b in both]
            weaker = verdict_weaker_primary(rk, rs)
            lines.append(f"| primary pulse relative to the coda | weaker for the velocity source | coda/first lobe "
                         f"{min(rk):.2f} .. {max(rk):.2f} (velocity) vs {min(rs):.2f} .. {max(rs):.2f} (step) at "
                         f"z/l0 = {', '.join(f'{p:g}' for p in paper.FIG2_POSITIONS)} | {weaker} | |")
    lines.append("")
    der = result.get("derivative")
    if der:
        lines.append(
            f"Why (measured): in a layer chain the kicked response is the time derivative of the stepped one, "
            f"s_velocity(t) = C d s_step/dt with C = 4 v0/(omega0^2 Delta) = {der['scale_theory']:.5g} s "
            f"(`kick_over_step_scale`, omega0 = {result['omega0']:.6g} 1/s). Fitted over all layers "
            f"{der['layers'][0]}..{der['layers'][1]} and t <= {1e3 * der['t_window']:.3g} ms: "
            f"C = {der['scale']:.5g} s ({_pct(der['scale'], der['scale_theory'])}), rms residual "
            f"{100 * der['rms_residual']:.3f} % of the signal with a lag of {der['shift']:.4g} s = "
            f"{der['shift'] / der['dt_md']:.3f} dt_MD (the step jumps on the first time step, the kick is given "
            "at setup; "
            f"{100 * der['rms_residual_no_shift']:.2f} % without the lag). A derivative has no net area: "
            "the velocity source's stress carries compression and tension in equal parts (net impulse ratio "
            + _span([x["net_impulse_ratio"] for x in kick["signals"] if not x.get("reason")], "+.1e")
            + " in the table, against " + _span([x["net_impulse_ratio"] for x in step["signals"]
                                                if not x.get("reason")], "+.3f")
            + " for the step), and it weighs each frequency by omega, so the "
            "long waves that make the compact, fast first peak are suppressed relative to the short, slow waves near "
            "omega0 that make the coda: measured, the primary pulse is "
            + ("weaker relative to the coda" if weaker is not None and weaker.holds else
               "not weaker relative to the coda at every position" if weaker is not None else "(not compared)")
            + (", at the same speeds" if same and all(v.holds for v in same) else
               ", and the speeds differ beyond the threshold (table)" if same else "") + ".")
    rings = [(src, result[src]["ringing_omega"]) for src in ("step", "velocity")
             if result.get(src) and result[src].get("ringing_omega")]
    if rings:
        lines.append(
            "The layer next to the source rings (section 3.2: the coda \"created by the oscillation of the layer "
            "closest to the shifted layer\") at " + ", ".join(
                f"{w:.6g} 1/s for the {src} source, against omega0: {verdict_ringing(w, result['omega0'])}"
                for src, w in rings)
            + f" (zero crossings of its velocity after {RINGING_START_PERIODS * 2e6 * np.pi / result['omega0']:.0f} "
            "us). "
            + ("That is the zone-edge frequency omega0 of the lattice branch, whose group velocity is zero; the "
               "components near it travel slowest and arrive after the first lobe, as the coda."
               if all(verdict_ringing(w, result["omega0"]).holds for _, w in rings) else
               "That is not the zone-edge frequency omega0 within the threshold."))
    if result["not_measured"]:
        lines += ["", "Not measured:", ""] + [f"- {n}" for n in result["not_measured"]]
    lines += [""] + [f"![{os.path.basename(f)}]({f})" for f in figures]
    return "\n".join(lines) + "\n"
