"""1D mass-spring chain integrated with velocity Verlet.

The layer chain of section 3.4 (each layer of the FCC packing coupled to the
next by an effective spring) reduced to a test signal generator: n masses m
(kg) joined by springs K (N/m), both ends fixed to walls at index -1 and n;
the left wall is displaced by a step of ``amplitude`` (m) at t = 0, as the
source layer shift of section 3.1, or follows one of the other waveforms of
``fix wave/source`` (:func:`source_displacement`). Exact dispersion
omega = 2 sqrt(K/m) |sin(k l/2)| for spacing l. A spring K2 to the
next-nearest mass gives the planes of the FCC packing along x (d/2 apart,
doc/theory.md), omega^2 = (4/m) (K sin^2(k l/2) + K2 sin^2(k l))
(:func:`chain_omega`). Used by the tests and by ``granwave synth``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from . import columns as gcol

__all__ = ["ChainRun", "WAVEFORMS", "source_displacement", "chain_omega", "chain_omega_max", "simulate_chain",
           "write_run_dir"]


@dataclass(frozen=True)
class ChainRun:
    """Sampled chain motion.

    Attributes
    ----------
    t : ndarray (n_samples,), sample times (s), t[0] = 0.
    displacement, velocity : ndarray (n_samples, n), per mass (m, m/s).
    force : ndarray (n_samples, n), mean compressive force of the two planes
        around each mass, K (u_{i-1} - u_{i+1}) / 2 (N) without K2, positive in
        compression.
    source : ndarray (n_samples,), displacement of the driven left wall (m).
    """

    t: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    source: np.ndarray


#: Displacement waveforms of ``fix wave/source`` that the chain's wall can follow.
WAVEFORMS = ("step", "ramp", "halfsine", "ricker")


def source_displacement(t: np.ndarray, waveform: str, amplitude: float, param: float = 0.0) -> np.ndarray:
    """Source displacement u(t) (m) of doc/fix_wave_source.rst at times t (s).

    step: A for t > 0; ramp: A t/T up to T (param = T, s); halfsine:
    A sin(pi t/T) for t < T; ricker: A (1 - 2 s^2) exp(-s^2),
    s = pi f0 (t - 1.5/f0), for t <= 3/f0 (param = f0, 1/s).
    """
    t = np.asarray(t, dtype=float)
    if waveform == "step":
        return np.where(t > 0, amplitude, 0.0)
    if not param > 0:
        raise ValueError(f"waveform {waveform!r} needs param > 0 (T in s or f0 in 1/s), got {param!r}")
    if waveform == "ramp":
        return amplitude * np.clip(t / param, 0.0, 1.0)
    if waveform == "halfsine":
        return np.where((t > 0) & (t < param), amplitude * np.sin(np.pi * t / param), 0.0)
    if waveform == "ricker":
        s = np.pi * param * (t - 1.5 / param)
        return np.where((t > 0) & (t <= 3.0 / param), amplitude * (1 - 2 * s * s) * np.exp(-s * s), 0.0)
    raise ValueError(f"waveform must be one of {WAVEFORMS}, got {waveform!r}")


def chain_omega(k: np.ndarray, K: float, m: float, l: float, K2: float = 0.0) -> np.ndarray:
    """Exact branch omega(k) (1/s) of the chain: omega^2 = (4/m) (K sin^2(k l/2) + K2 sin^2(k l)).

    k : wavenumbers (1/m); K, K2 : nearest and next-nearest springs (N/m);
    m : mass (kg); l : spacing (m).
    """
    x = np.asarray(k, dtype=float) * l
    return np.sqrt(4.0 / m * (K * np.sin(x / 2) ** 2 + K2 * np.sin(x) ** 2))


def chain_omega_max(K: float, m: float, K2: float = 0.0) -> float:
    """Largest frequency (1/s) of :func:`chain_omega`: at k l = pi for K2 <= K/4, else at
    cos(k l) = -K/(4 K2), where omega^2 = (4/m) (K/2 + K2 + K^2/(16 K2))."""
    if K2 <= K / 4:
        return float(2.0 * np.sqrt(K / m))
    return float(2.0 * np.sqrt((K / 2 + K2 + K * K / (16 * K2)) / m))


def simulate_chain(n: int, K: float, m: float, dt: float, n_steps: int, sample_every: int = 1,
                   amplitude: float = 1e-7, progress: bool = False, waveform: str = "step",
                   param: float = 0.0, K2: float = 0.0) -> ChainRun:
    """Integrate the chain with velocity Verlet for n_steps steps of dt (s).

    The left wall follows :func:`source_displacement` (waveform, amplitude
    in m, param), the right wall is held at 0. With a next-nearest spring
    K2 > 0 (N/m) each wall is two masses thick, both left ones following
    the source.
    """
    w_max = chain_omega_max(K, m, K2)
    if dt * w_max >= 2:
        raise ValueError(f"dt={dt} s is above the Verlet limit 2/omega_max = {2 / w_max} s")
    p = 2 if K2 > 0 else 1  # wall masses at each end
    u = np.zeros(n + 2 * p)  # walls at 0..p-1 and n+p..n+2p-1
    v = np.zeros(n + 2 * p)
    inner = slice(p, n + p)

    def wall(step: int) -> float:
        return float(source_displacement(np.array([step * dt]), waveform, amplitude, param)[0])

    # the step is at full height from t = 0 on (the paper's shift before the first step)
    u[:p] = amplitude if waveform == "step" else wall(0)
    w2, w2b = K / m, K2 / m

    def acc(x):
        a = np.zeros_like(x)
        a[inner] = w2 * (x[p - 1:n + p - 1] - 2 * x[inner] + x[p + 1:n + p + 1])
        if p == 2:
            a[inner] += w2b * (x[:n] - 2 * x[inner] + x[4:])
        return a

    a = acc(u)
    n_samples = n_steps // sample_every + 1
    U = np.empty((n_samples, n))
    V = np.empty((n_samples, n))
    W = np.empty(n_samples)
    U[0], V[0], W[0] = u[inner], v[inner], u[0]
    steps = range(1, n_steps + 1)
    if progress:
        from tqdm import tqdm

        steps = tqdm(steps, desc="chain", unit="step", mininterval=0.5)
    j = 1
    for s in steps:
        v[inner] += 0.5 * dt * a[inner]
        u[inner] += dt * v[inner]
        if waveform != "step":
            u[:p] = wall(s)
        a = acc(u)
        v[inner] += 0.5 * dt * a[inner]
        if s % sample_every == 0:
            U[j], V[j], W[j] = u[inner], v[inner], u[0]
            j += 1
    U, V, W = U[:j], V[:j], W[:j]
    full = np.hstack([np.repeat(W[:, None], p, axis=1), U, np.zeros((j, p))])
    if p == 1:
        force = 0.5 * K * (full[:, :-2] - full[:, 2:])
    else:
        # force across the plane between masses i and i+1: its K spring and the two K2 springs over it
        plane = K * (full[:, 1:-2] - full[:, 2:-1]) + K2 * (full[:, :-3] - full[:, 2:-1]) \
            + K2 * (full[:, 1:-2] - full[:, 3:])
        force = 0.5 * (plane[:, :-1] + plane[:, 1:])
    t = np.arange(j) * dt * sample_every
    return ChainRun(t=t, displacement=U, velocity=V, force=force, source=W)


def write_run_dir(path: str, run: ChainRun, l0: float, k: float, m: float, a: float,
                  area: Optional[float] = None, polarisation: str = "z", timestep: float = 1.0,
                  extra: Optional[Mapping[str, object]] = None, direction: str = "z") -> None:
    """Write ``layers.dat`` (fix ave/time mode vector layout) and ``run.json``.

    The chain's masses stand for layers with one particle each; the stress
    of a layer is the spring force divided by ``area`` (m^2, default d^2,
    the cross-section per particle of a square layer), placed in the
    component sigma_{direction, polarisation} (zz for a z-polarised chain along z,
    xz for "x", yz for "y"); ``direction`` labels the chain's axis.
    ``timestep`` is the MD step (s) used for the ``timestep`` column;
    ``extra`` adds metadata keys (e.g. ``waveform``, ``amplitude``).
    """
    os.makedirs(path, exist_ok=True)
    nt, n = run.displacement.shape
    area = (2 * a) ** 2 if area is None else area
    cols_of = gcol.LAYER_COLUMNS
    stress_col = cols_of[gcol.stress_name(direction, polarisation)]
    disp_col, vel_col = cols_of[gcol.displacement_name(polarisation)], cols_of[gcol.velocity_name(polarisation)]
    sigma0 = 1.0e3  # Pa, static pre-stress offset (the signal is read relative to t = 0)
    steps = np.rint(run.t / timestep).astype(np.int64)
    cols = ["c_layer", "c_z", "c_count"] + [f"c_s[{i}]" for i in range(1, 7)] + \
           [f"c_u[{i}]" for i in range(1, 4)] + [f"c_v[{i}]" for i in range(1, 4)]
    with open(os.path.join(path, "layers.dat"), "w", encoding="utf-8") as fh:
        fh.write("# Time-averaged data for fix layers (synthetic chain, granwave.chain)\n")
        fh.write("# TimeStep Number-of-rows\n")
        fh.write("# Row " + " ".join(cols) + "\n")
        for it in range(nt):
            fh.write(f"{steps[it]} {n}\n")
            for j in range(n):
                row = np.zeros(15)
                row[cols_of["layer"]] = j + 1
                row[cols_of["z"]] = (j + 1) * l0
                row[cols_of["count"]] = 1
                row[stress_col] = sigma0 + run.force[it, j] / area
                row[disp_col] = run.displacement[it, j]
                row[vel_col] = run.velocity[it, j]
                fh.write(f"{j + 1} " + " ".join(f"{x:.12g}" for x in row) + "\n")
    meta = {
        "dt": float(run.t[1] - run.t[0]),
        "timestep": timestep,
        "l0": l0,
        "direction": direction,
        "polarisation": polarisation,
        "k": k,
        "m": m,
        "a": a,
        "n_layers": n,
        "z_source": 0.0,
        "source": "granwave.chain synthetic layer chain",
    }
    meta.update(extra or {})
    with open(os.path.join(path, "run.json"), "w", encoding="utf-8") as fh:
        json.dump(meta, fh, indent=2)
