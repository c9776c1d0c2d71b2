"""Dispersion relation from a space-time field, section 3.4 of Mouraille & Luding (2006).

A field u[t, z] (one sample per layer and output step) is Fourier
transformed in time and space. Sign convention: F(omega, k) =
sum_t sum_z u exp(-i (k z - omega t)), so a wave travelling towards +z,
cos(k0 z - omega0 t), appears at (k0, omega0) and (-k0, -omega0). (MATLAB's
fft2, used by the paper, has exp(-i (k z + omega t)) and shows the forward
wave at (-k0, omega0) for omega > 0; |F| is the same up to k -> -k.)

Frequency spacing: the paper multiplies the frequency index by
d_omega = 2 pi / t_max with t_max = (N_t - 1) dt, while the exact spacing of
the discrete Fourier transform is 2 pi / (N_t dt). ``spacing="paper"``
reproduces the paper, ``spacing="fft"`` (default) is exact; the paper's
choice scales all frequencies by N_t/(N_t - 1) (+0.083 % for N_t = 1200).
The wavenumber spacing is d_k = 2 pi / l_z with l_z = N_z dz in both.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

__all__ = [
    "Spectrum",
    "SineFit",
    "fft_backend",
    "spectrum",
    "ridge",
    "ridge_k",
    "fit_sine",
    "fit_sine_both_ridges",
    "ExcitedBand",
    "measure_dispersion",
    "excited_band",
    "RIDGE_TONE_BIAS_MAX_BINS",
    "RIDGE_TONE_BIAS_RMS_BINS",
    "LONG_WAVE_DISPERSION",
    "RidgeComparison",
    "compare_ridge",
    "dispersion_pipeline",
    "map_levels",
    "plot_map",
]


def _load_fft():
    # pyfftw.interfaces imports scipy.fftpack for its scipy interfaces, which are not used here
    # (0.1 s of an analysis' start): hidden from that import only
    import sys

    hide = "scipy.fftpack" not in sys.modules
    if hide:
        sys.modules["scipy.fftpack"] = None  # type: ignore[assignment]
    try:
        from pyfftw.interfaces import numpy_fft as fft  # type: ignore

        return fft, "pyfftw"
    except ImportError as exc:  # pragma: no cover - depends on the machine
        warnings.warn(f"pyfftw not available ({exc}); using numpy.fft", RuntimeWarning, stacklevel=2)
        return np.fft, "numpy"
    finally:
        if hide and sys.modules.get("scipy.fftpack", False) is None:
            del sys.modules["scipy.fftpack"]


_FFT, _FFT_NAME = _load_fft()


def fft_backend() -> str:
    """Name of the FFT implementation in use: "pyfftw" or "numpy"."""
    return _FFT_NAME


@dataclass(frozen=True)
class Spectrum:
    """2D spectrum of a field u[t, z].

    Attributes
    ----------
    omega : ndarray (n_t,), angular frequency (1/s), ascending, omega = 0 at
        index n_t // 2 (fftshift order).
    k : ndarray (n_z,), wavenumber (1/m), ascending, k = 0 at n_z // 2.
    amplitude : ndarray (n_t, n_z), |F(omega, k)| (units of u).
    spacing : "fft" or "paper", how d_omega was chosen.
    field : ndarray (n_t, n_z) or None, the transformed (detrended) field,
        kept for the map's tapered transform (:func:`map_levels`).
    """

    omega: np.ndarray
    k: np.ndarray
    amplitude: np.ndarray
    spacing: str
    field: Optional[np.ndarray] = field(default=None, repr=False, compare=False)

    @property
    def d_omega(self) -> float:
        return float(self.omega[1] - self.omega[0])

    @property
    def d_k(self) -> float:
        return float(self.k[1] - self.k[0])

    def plot(self, ax=None, **kwargs):
        """Grey-scale map of |F|; see :func:`plot_map`. Returns the Axes."""
        return plot_map(self, ax=ax, **kwargs)


def spectrum(u: np.ndarray, dt: float, dz: float, spacing: str = "fft", detrend: bool = True) -> Spectrum:
    """2D Fourier amplitude of u[t, z].

    Parameters
    ----------
    u : ndarray, shape (n_t, n_z); samples at t = i dt, z = j dz. Not modified.
    dt : sample interval (s); dz : layer spacing (m).
    spacing : "fft" (d_omega = 2 pi/(n_t dt)) or "paper"
        (d_omega = 2 pi/((n_t - 1) dt), section 3.4). d_k = 2 pi/(n_z dz).
    detrend : subtract the mean of u (removes the omega = k = 0 peak only).
    """
    a = np.asarray(u, dtype=float)
    if a.ndim != 2 or min(a.shape) < 2:
        raise ValueError(f"u must be a 2D array (n_t, n_z) with n_t, n_z >= 2, got shape {a.shape}")
    if dt <= 0 or dz <= 0:
        raise ValueError(f"dt and dz must be positive, got dt={dt}, dz={dz}")
    nt, nz = a.shape
    if detrend:
        a = a - a.mean()
    F = _transform(a)
    if spacing == "fft":
        d_omega = 2.0 * np.pi / (nt * dt)
    elif spacing == "paper":
        d_omega = 2.0 * np.pi / ((nt - 1) * dt)
    else:
        raise ValueError(f"spacing must be 'fft' or 'paper', got {spacing!r}")
    d_k = 2.0 * np.pi / (nz * dz)
    omega = (np.arange(nt) - nt // 2) * d_omega
    k = (np.arange(nz) - nz // 2) * d_k
    return Spectrum(omega=omega, k=k, amplitude=np.abs(F), spacing=spacing, field=a)


def _transform(a: np.ndarray) -> np.ndarray:
    """F(omega, k) in fftshift order: exp(-i k z) along z (forward FFT), exp(+i omega t) along t
    (n_t times the inverse FFT)."""
    F = _FFT.fft(a, axis=1)
    F = _FFT.ifft(F, axis=0) * a.shape[0]
    return np.fft.fftshift(F)


def ridge(spec: Spectrum, phi: float = 4.0) -> np.ndarray:
    """omega_max(k) = sum F^phi omega / sum F^phi over omega > 0 (section 3.4).

    Returns ndarray (n_k,) (1/s); NaN for a k column with no amplitude at
    omega > 0.
    """
    pos = spec.omega > 0
    w = spec.amplitude[pos, :] ** phi
    num = np.sum(w * spec.omega[pos, None], axis=0)
    den = np.sum(w, axis=0)
    out = np.full(spec.k.shape, np.nan)
    ok = den > 0
    out[ok] = num[ok] / den[ok]
    return out


def ridge_k(spec: Spectrum, phi: float = 4.0) -> np.ndarray:
    """k_max(omega) = sum F^phi k / sum F^phi over k > 0, the ridge read along each frequency row.

    Returns ndarray (n_omega,) (1/m); NaN for a row with no amplitude at k > 0.
    """
    fwd = spec.k > 0
    w = spec.amplitude[:, fwd] ** phi
    num = w @ spec.k[fwd]
    den = np.sum(w, axis=1)
    out = np.full(spec.omega.shape, np.nan)
    ok = den > 0
    out[ok] = num[ok] / den[ok]
    return out


@dataclass(frozen=True)
class SineFit:
    """Fit omega(k) = omega0 sin(k l0/2).

    Attributes
    ----------
    omega0 : float (1/s).
    l0 : float, layer spacing (m).
    velocity : float, V(k -> 0) = omega0 l0/2 (m/s).
    k : ndarray, wavenumbers used (1/m); omega : ridge values used (1/s).
    rms : float, rms residual of the fit (1/s).
    omega0_columns, omega0_rows : float (1/s), for :func:`fit_sine_both_ridges`
        the fits of the column ridge omega_max(k) and of the row ridge
        k_max(omega); row_weight : their weight c^2 in omega0 (NaN otherwise).
    """

    omega0: float
    l0: float
    velocity: float
    k: np.ndarray
    omega: np.ndarray
    rms: float
    omega0_columns: float = float("nan")
    omega0_rows: float = float("nan")
    row_weight: float = float("nan")

    def curve(self, k: np.ndarray) -> np.ndarray:
        return self.omega0 * np.sin(np.asarray(k) * self.l0 / 2.0)


def fit_sine(k: np.ndarray, omega: np.ndarray, l0: float,
             k_range: Optional[Tuple[float, float]] = None) -> SineFit:
    """Least-squares omega0 of omega = omega0 sin(k l0/2) (linear in omega0).

    Parameters
    ----------
    k, omega : ridge points (1/m, 1/s), same shape; NaNs are dropped.
    l0 : layer spacing (m).
    k_range : (k_lo, k_hi), default (0, pi/l0]: only k > 0 is used, the
        half-plane where a wave travelling towards +z has its energy.
    """
    k = np.asarray(k, dtype=float)
    omega = np.asarray(omega, dtype=float)
    lo, hi = (0.0, np.pi / l0) if k_range is None else k_range
    sel = (k > lo) & (k <= hi * (1 + 1e-12)) & np.isfinite(omega)
    if np.count_nonzero(sel) < 1:
        raise ValueError(f"no ridge point with {lo} < k <= {hi}")
    s = np.sin(k[sel] * l0 / 2.0)
    w0 = float(np.sum(s * omega[sel]) / np.sum(s * s))
    rms = float(np.sqrt(np.mean((omega[sel] - w0 * s) ** 2)))
    return SineFit(omega0=w0, l0=l0, velocity=w0 * l0 / 2.0, k=k[sel], omega=omega[sel], rms=rms)


def fit_sine_both_ridges(spec: Spectrum, ridge_omega: np.ndarray, l0: float, k_range: Tuple[float, float],
                         phi: float = 4.0) -> SineFit:
    """Sine fit free of the tilt of the source spectrum, from the column and the row ridge.

    Near the branch F(omega, k) ~ S(omega) K(omega - omega', k - k(omega')):
    the source spectrum S times the window kernel K, of widths d_omega in
    omega and d_k in k (both windows are rectangular). Where ln S has a
    slope beta the column centroid omega_max(k) moves by
    +beta c^2 sigma^2 d_k^2 and the row centroid k_max(omega) moves the
    branch by -beta sigma^2 d_omega^2 (Gaussian kernel of width sigma in
    grid units, c = d omega/dk of the branch): opposite signs, so
    omega0 = (omega0_columns + c^2 omega0_rows)/(1 + c^2) with
    c = (d omega/dk) d_k/d_omega, the branch slope in grid units, is free
    of beta to first order. omega0_columns is :func:`fit_sine` of
    ridge_omega over k_range; omega0_rows fits omega = omega0 sin(k_max l0/2)
    over the rows between the column fit's omega at the two ends of
    k_range; c^2 is averaged over the fitted k with the weight sin^2(k l0/2)
    of the least squares. The returned k, omega and rms are the column
    fit's. Raises ValueError when no column or no row is in range.
    """
    col = fit_sine(spec.k, ridge_omega, l0, k_range=k_range)
    k_row = ridge_k(spec, phi=phi)
    w_lo, w_hi = col.curve(np.array([col.k.min(), col.k.max()]))
    sel = (spec.omega >= w_lo) & (spec.omega <= w_hi) & np.isfinite(k_row)
    if not np.any(sel):
        raise ValueError(f"no frequency row between {w_lo:.6g} and {w_hi:.6g} 1/s for the row ridge")
    s_row = np.sin(k_row[sel] * l0 / 2.0)
    w0_row = float(np.sum(s_row * spec.omega[sel]) / np.sum(s_row * s_row))
    s = np.sin(col.k * l0 / 2.0)
    c = col.omega0 * l0 / 2.0 * np.cos(col.k * l0 / 2.0) * spec.d_k / spec.d_omega
    c2 = float(np.sum(s * s * c * c) / np.sum(s * s))
    w0 = (col.omega0 + c2 * w0_row) / (1.0 + c2)
    return SineFit(omega0=w0, l0=l0, velocity=w0 * l0 / 2.0, k=col.k, omega=col.omega, rms=col.rms,
                   omega0_columns=col.omega0, omega0_rows=w0_row, row_weight=c2)


@dataclass(frozen=True)
class ExcitedBand:
    """Forward wavenumbers whose ridge is a wave of its own (not leakage).

    Attributes
    ----------
    k_lo, k_hi : float, first and last wavenumber of the band (1/m), k > 0.
    dominance : ndarray (n_k,), for each k of the spectrum |F(omega_r, k)|
        over the largest |F(omega_r, k')| at the same frequency, k' > 0,
        where omega_r is the ridge at k (NaN for k <= 0 or no ridge).
    threshold : float, the dominance a wavenumber needs to be in the band.
    """

    k_lo: float
    k_hi: float
    dominance: np.ndarray
    threshold: float

    @property
    def k_range(self) -> Tuple[float, float]:
        """The band as ``k_range`` of :func:`fit_sine` (which excludes its lower end)."""
        return (self.k_lo * (1 - 1e-9), self.k_hi)


def excited_band(spec: Spectrum, ridge_omega: np.ndarray, threshold: float = 0.4) -> ExcitedBand:
    """Band of wavenumbers actually excited, for a fit of the ridge restricted to it.

    A source that excites a band of frequencies leaves the other k columns
    with spatial leakage of the band (a finite row of layers is a
    rectangular window): the ridge there sits at the band's frequencies,
    far below the branch. Leakage at frequency omega is weaker than the
    wave at omega itself by at least the first sidelobe of the window,
    0.217; a wave between two k bins keeps sinc(1/2) = 0.64 in each. A
    column belongs to the band when its amplitude at its ridge frequency is
    at least ``threshold`` (default 0.4, between the two) of the largest
    amplitude at that frequency over k > 0. The band is the run of such
    columns around the strongest column.
    """
    om = np.asarray(ridge_omega, dtype=float)
    if om.shape != spec.k.shape:
        raise ValueError(f"ridge_omega must have shape {spec.k.shape}, got {om.shape}")
    pos_w = spec.omega > 0
    w = spec.omega[pos_w]
    F = spec.amplitude[pos_w]
    fwd = np.nonzero(spec.k > 0)[0]
    dom = np.full(spec.k.shape, np.nan)
    for j in fwd:
        if not np.isfinite(om[j]):
            continue
        i = int(np.clip(np.rint((om[j] - w[0]) / spec.d_omega), 0, w.size - 1))
        top = float(np.max(F[i, fwd]))
        dom[j] = F[i, j] / top if top > 0 else np.nan
    ok = dom >= threshold
    if not np.any(ok[fwd]):
        raise ValueError(f"no wavenumber k > 0 whose ridge dominates its frequency (threshold {threshold})")
    energy = np.where(ok, np.sum(F**2, axis=0), -np.inf)
    j0 = int(np.argmax(energy))
    lo = hi = j0
    while lo - 1 >= 0 and ok[lo - 1]:
        lo -= 1
    while hi + 1 < spec.k.size and ok[hi + 1]:
        hi += 1
    return ExcitedBand(k_lo=float(spec.k[lo]), k_hi=float(spec.k[hi]), dominance=dom, threshold=threshold)


#: Largest error of the column ridge (phi = 4) of one wave, in frequency bins d_omega:
#: the centroid of sinc^4(i - delta) over the bins i is pulled towards the nearest bin,
#: by at most 0.2757 (offset delta = 0.33 of a bin; rectangular time window).
RIDGE_TONE_BIAS_MAX_BINS = 0.276

#: The same error's rms over offsets delta spread uniformly in a bin (0.1878).
RIDGE_TONE_BIAS_RMS_BINS = 0.188

#: The long-wave part of a branch: the wavenumbers where omega(k) is within this
#: fraction of v_long k.
LONG_WAVE_DISPERSION = 0.05


@dataclass(frozen=True)
class RidgeComparison:
    """The column ridge omega_max(k) against a theory branch at the same wavenumbers.

    No fit: the ridge is compared point by point. The ridge of one wave
    resolves its frequency to a fraction of a bin d_omega = 2 pi/t_max
    (:data:`RIDGE_TONE_BIAS_MAX_BINS`, rms :data:`RIDGE_TONE_BIAS_RMS_BINS`);
    columns at the band's edges, where the source spectrum falls steeply,
    also collect the neighbouring wavenumbers' waves through the spatial
    window and may be off by up to about a bin.

    Attributes
    ----------
    k : ndarray (n,), wavenumbers compared (1/m); ridge, branch : ndarray
        (n,), measured and theory frequency there (1/s); d_omega : frequency
        bin (1/s).
    rms_percent, max_percent : rms and largest |ridge/branch - 1| (%).
    rms_bins, max_bins : rms and largest |ridge - branch| / d_omega.
    expected_rms_percent, expected_max_percent : the single-wave resolution
        in %, 100 RIDGE_TONE_BIAS_RMS_BINS d_omega sqrt(mean(1/branch^2)) and
        100 RIDGE_TONE_BIAS_MAX_BINS d_omega / min(branch).
    v_long : long-wave speed of the theory branch (m/s).
    v_long_ridge : v_long sum(k ridge)/sum(k branch) over the long-wave
        part (m/s): the ridge's slope through the origin over the slope of
        the branch with the same least squares, so the branch's own
        dispersion there cancels; NaN with fewer than 3 points.
    v_long_percent : 100 (v_long_ridge/v_long - 1).
    v_long_expected_percent : its resolution, independent per-point errors
        of rms RIDGE_TONE_BIAS_RMS_BINS d_omega:
        100 RIDGE_TONE_BIAS_RMS_BINS d_omega sqrt(sum k^2)/sum(k branch).
    k_long : largest k of the long-wave part (1/m); n_long : its points.
    """

    k: np.ndarray
    ridge: np.ndarray
    branch: np.ndarray
    d_omega: float
    rms_percent: float
    max_percent: float
    rms_bins: float
    max_bins: float
    expected_rms_percent: float
    expected_max_percent: float
    v_long: float
    v_long_ridge: float
    v_long_percent: float
    v_long_expected_percent: float
    k_long: float
    n_long: int


def compare_ridge(k: np.ndarray, ridge_omega: np.ndarray, branch_omega: np.ndarray, d_omega: float,
                  v_long: float, long_wave: float = LONG_WAVE_DISPERSION) -> RidgeComparison:
    """Compare ridge points with a theory branch, fit-free, in any direction.

    Parameters
    ----------
    k : ndarray (n,), wavenumbers (1/m), k > 0, ascending (e.g. ``SineFit.k``:
        the excited band the sine fit uses); ridge_omega : ndarray (n,), the
        column ridge there (1/s), e.g. ``SineFit.omega``; branch_omega :
        ndarray (n,), the theory branch at k (1/s), positive.
    d_omega : frequency bin of the spectrum (1/s).
    v_long : long-wave speed of the theory branch (m/s).
    long_wave : the long-wave part is the run of points from the lowest k
        with |branch/(v_long k) - 1| <= long_wave.

    Raises ValueError for mismatched shapes, no point, or a branch <= 0.
    """
    k = np.asarray(k, dtype=float)
    w = np.asarray(ridge_omega, dtype=float)
    b = np.asarray(branch_omega, dtype=float)
    if not (k.shape == w.shape == b.shape) or k.ndim != 1:
        raise ValueError(f"k, ridge_omega and branch_omega must be 1D of one shape, got {k.shape}, {w.shape}, {b.shape}")
    ok = np.isfinite(w) & np.isfinite(b)
    k, w, b = k[ok], w[ok], b[ok]
    if k.size == 0:
        raise ValueError("no ridge point to compare")
    if np.any(b <= 0) or np.any(k <= 0):
        raise ValueError("the branch and k must be positive at every compared point")
    rel = w / b - 1.0
    dev = (w - b) / d_omega
    lin = np.abs(b / (v_long * k) - 1.0) <= long_wave
    n_long = int(np.argmin(lin)) if not np.all(lin) else int(k.size)
    kl, wl, bl = k[:n_long], w[:n_long], b[:n_long]
    if n_long >= 3:
        v_r = v_long * float(np.sum(kl * wl) / np.sum(kl * bl))
        v_res = 100.0 * RIDGE_TONE_BIAS_RMS_BINS * d_omega * float(np.sqrt(np.sum(kl * kl)) / np.sum(kl * bl))
    else:
        v_r = v_res = float("nan")
    return RidgeComparison(
        k=k, ridge=w, branch=b, d_omega=float(d_omega),
        rms_percent=100.0 * float(np.sqrt(np.mean(rel * rel))), max_percent=100.0 * float(np.max(np.abs(rel))),
        rms_bins=float(np.sqrt(np.mean(dev * dev))), max_bins=float(np.max(np.abs(dev))),
        expected_rms_percent=100.0 * RIDGE_TONE_BIAS_RMS_BINS * d_omega * float(np.sqrt(np.mean(1.0 / b**2))),
        expected_max_percent=100.0 * RIDGE_TONE_BIAS_MAX_BINS * d_omega / float(np.min(b)),
        v_long=float(v_long), v_long_ridge=v_r, v_long_percent=100.0 * (v_r / v_long - 1.0),
        v_long_expected_percent=v_res, k_long=float(kl[-1]) if n_long else float("nan"), n_long=n_long)


def measure_dispersion(motion: np.ndarray, dt: float, l0: float, t_window: float, nt: int, bad_window: Optional[str],
            k_range: Optional[Tuple[float, float]], missing: List[Tuple[str, str]]):
    """(spectrum, ridge, excited band, sine fit, its fit with the paper's spacing, k_range) of the
    layers' ``motion`` (shape (n_t, n_layers), spacing l0 m, time step dt s) in its FFT window of
    t_window s (nt samples), the stage of :func:`granwave.analysis.analyse_run`; ``bad_window``
    names the non-finite values there. None for what is not measured, its reason appended to
    ``missing``."""
    spec = om = band = fit = fit_p = None
    if bad_window:
        missing.append(("dispersion relation", f"{bad_window} inside the FFT window (choose --field)"))
    elif nt < 4:
        missing.append(("dispersion relation", f"the FFT window of {t_window:.3g} s holds {nt} samples"))
    else:
        u = motion[:nt]
        spec = spectrum(u, dt, l0, spacing="fft")
        om = ridge(spec)
        spec_p = spectrum(u, dt, l0, spacing="paper")
        try:
            if k_range is None:
                band = excited_band(spec, om)
                k_range = band.k_range
            fit = fit_sine_both_ridges(spec, om, l0, k_range)
            fit_p = fit_sine_both_ridges(spec_p, ridge(spec_p), l0, k_range)
        except ValueError as exc:
            missing.append(("sine fit of the dispersion relation", str(exc)))
    return spec, om, band, fit, fit_p, k_range


def dispersion_pipeline(u: np.ndarray, dt: float, dz: float, l0: Optional[float] = None,
                        spacing: str = "fft", phi: float = 4.0,
                        k_range: Optional[Tuple[float, float]] = None) -> Tuple[Spectrum, np.ndarray, SineFit]:
    """Spectrum, ridge and sine fit in one call (l0 defaults to dz)."""
    spec = spectrum(u, dt, dz, spacing=spacing)
    om = ridge(spec, phi=phi)
    fit = fit_sine(spec.k, om, dz if l0 is None else l0, k_range=k_range)
    return spec, om, fit


#: The map's taper along z: a wave train that ends inside the chain (the front at
#: t_window) is a rectangular window of its own length, whose leakage has zeros
#: every 2 pi / (its length) in k; on the bins 2 pi / (n_z dz) those zeros beat
#: into empty (white) columns every few bins. The Hann window's leakage has no
#: such zeros beyond its main lobe and falls off smoothly (doc/python.md,
#: "Dispersion maps").
MAP_TAPER = "hann along z"


def map_levels(spec: Spectrum, decades: float = 3.0) -> np.ndarray:
    """The grey levels of :func:`plot_map`: log10(|F_w| / max) clipped to [-decades, 0], shape (n_t, n_z).

    F_w is the transform of the field times a Hann window along z
    (:data:`MAP_TAPER`; |F| itself for a Spectrum without its field), the
    maximum is taken over omega > 0 excluding k = 0 and omega = 0 (the static
    offset would otherwise dominate). The ridge and every fit use the
    untapered |F|.
    """
    if spec.field is not None:
        amp = np.abs(_transform(spec.field * np.hanning(spec.field.shape[1])[None, :]))
    else:
        amp = spec.amplitude
    inner = amp[(spec.omega > 0)][:, spec.k != 0]
    top = float(inner.max()) if inner.size else float(amp.max())
    with np.errstate(divide="ignore"):
        level = np.log10(amp / max(top, np.finfo(float).tiny))
    return np.clip(level, -decades, 0.0)


def plot_map(spec: Spectrum, ax=None, theory: Sequence[Tuple[np.ndarray, np.ndarray, str]] = (),
             ridge_omega: Optional[np.ndarray] = None, fit: Optional[SineFit] = None,
             omega_range: Optional[Tuple[float, float]] = None, decades: float = 3.0):
    """Grey-scale map of |F(omega, k)| like the paper's figures 5, 7 and 9.

    Parameters
    ----------
    ax : matplotlib Axes, created if None. Returned.
    theory : sequence of (k, omega, label) curves to overlay (solid lines).
    ridge_omega : ridge omega_max(k) on spec.k to overlay as points (NaN hides a point).
    fit : SineFit to overlay (dashed).
    omega_range : y limits (1/s); default (0, max omega).
    decades : grey scale over this many decades (:func:`map_levels`: the
        field tapered along z; the ridge points and the fit are those of the
        untapered spectrum).
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    img = map_levels(spec, decades)
    ext = (spec.k[0] - spec.d_k / 2, spec.k[-1] + spec.d_k / 2,
           spec.omega[0] - spec.d_omega / 2, spec.omega[-1] + spec.d_omega / 2)
    ax.imshow(img, origin="lower", aspect="auto", extent=ext, cmap="gray_r", interpolation="nearest")
    for kk, ww, label in theory:
        ax.plot(kk, ww, "-", lw=1.2, label=label)
    if ridge_omega is not None:
        ax.plot(spec.k, ridge_omega, ".", ms=2, color="tab:red", label="ridge (phi=4)")
    if fit is not None:
        kk = np.linspace(0, np.pi / fit.l0, 200)
        ax.plot(kk, fit.curve(kk), "--", lw=0.8, color="tab:orange", label=f"fit omega0={fit.omega0:.6g} 1/s")
    lo, hi = (0.0, float(spec.omega[-1])) if omega_range is None else omega_range
    ax.set_ylim(lo, hi)
    ax.set_xlabel("k (1/m)")
    ax.set_ylabel("omega (1/s)")
    if theory or ridge_omega is not None or fit is not None:
        ax.legend(loc="upper left", fontsize=7)
    return ax
