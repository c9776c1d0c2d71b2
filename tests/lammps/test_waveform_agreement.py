"""fix wave/source moves its layer by the same waveform as the Python
package's chain (granwave.chain.source_displacement, written from
doc/fix_wave_source.rst): one source sphere under each displacement waveform,
its position dumped at every step, compared sample by sample with the Python
waveform at t = n dt (minus the start time t0).

Where the two can differ (the tolerance):
- the fix's clock adds dt once per step, so after n steps its tau carries up
  to n rounding errors of at most eps/2 |tau| each: |tau - n dt| <=
  eps n max|tau|, and u moves by at most max|du/dt| times that;
- u pol and its normalisation, and the waveform's own sin/exp, are a few
  roundings of the amplitude: 8 eps A (the sphere starts at the origin, so
  its position is u pol with no larger reference added).
The breakpoints (T of ramp and halfsine, 3/f0 of ricker, t0) sit half a step
between samples, so no sample falls where a rounding of tau could flip a
branch.
"""
import math

import numpy as np
import pytest

from granwave.chain import source_displacement
from helpers import read_dump
from lammps_run import run_lammps, two_sphere_script

EPS = np.finfo(float).eps
DT = 1e-7           # s
STEPS = 500
A = 2e-5            # m: 0.02 radius, a small perturbation
POL = (1.0, 2.0, 2.0)    # normalised by the fix to (1, 2, 2)/3

# waveform, its parameter, the start time t0 (0: no keyword), max |du/dt| / A
CASES = {
    "step": ("step", 0.0, 0.0, 0.0),
    "ramp": ("ramp", 200.5 * DT, 0.0, 1.0 / (200.5 * DT)),
    "halfsine": ("halfsine", 300.5 * DT, 0.0, math.pi / (300.5 * DT)),
    # d/ds of (1 - 2 s^2) exp(-s^2) is (4 s^3 - 6 s) exp(-s^2), at most 2.5 in size
    "ricker": ("ricker", 3.0 / (400.5 * DT), 0.0, 2.5 * math.pi * 3.0 / (400.5 * DT)),
    "ricker_started": ("ricker", 3.0 / (200.5 * DT), 50.5 * DT, 2.5 * math.pi * 3.0 / (200.5 * DT)),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_source_follows_the_python_waveform(tmp_path, name):
    waveform, param, t0, rate = CASES[name]
    args = f"{waveform} {A!r}" + (f" {param!r}" if param else "")
    start = f" start {t0!r}" if t0 else ""
    script = two_sphere_script(0.01, dt=DT).replace("fix integrate all nve/sphere", "")
    script += f"""
group source id 1
group rest id 2
fix integrate rest nve/sphere
fix src source wave/source {args} polarisation {POL[0]} {POL[1]} {POL[2]}{start} guard no
dump d source custom 1 source.dump id x y z
dump_modify d format float %.17g
run {STEPS}
"""
    run_lammps(script, tmp_path)
    snaps = read_dump(tmp_path / "source.dump")
    steps = np.array([s for s, _ in snaps])
    assert list(steps) == list(range(STEPS + 1))
    position = np.array([[c["x"][0], c["y"][0], c["z"][0]] for _, c in snaps])
    pol = np.array(POL) / math.sqrt(sum(p * p for p in POL))
    u = source_displacement(steps * DT - t0, waveform, A, param)
    expected = u[:, None] * pol[None, :]
    tau_max = STEPS * DT + t0
    tol = 8 * EPS * A + rate * A * EPS * STEPS * tau_max
    err = np.abs(position - expected).max()
    print(f"{name}: largest difference {err:.3g} m, bound {tol:.3g} m, |u| up to {np.abs(u).max():.3g} m")
    assert err <= tol
    # the comparison is not empty: the source moved by a good part of A
    assert np.abs(u).max() > 0.5 * A
