"""`granwave report` on wave runs of packings that are not the paper's.

Scenes drawn with a fixed seed: radius, density, kn, friction (kt/k, mu),
cross-section, source waveform, P or S, along z or x; each run long enough
(1.6 crossing times) for the pulse to reflect at the held far end.  The
report must exit 0; in every direction the measured dispersion ridge must
follow the exact lattice branch within its frequency resolution and give
the long-wave speed within 3 of its resolution (report.json
ridge_vs_lattice); along z, where the branch is a sine, omega0 of the sine
fit must be the pre-loaded lattice's zone-edge frequency within 3 standard
errors of the fit (from the fitted band and the ridge's 0.188-bin rms
resolution, at most the 0.5 % this test first asserted; check()).  Along x
the layers couple to next-nearest layers and the branch is no sine
(doc/theory.md).  S waves are drawn frictionless: with tangential springs the S
branch is not a sine (section 3.5), so a sine fit has no lattice value.

Two scenes run by default; `-m slow` runs twelve more (all four waveforms,
P and S, along z and x, kt/k = 0, 0.2, 0.5).
"""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from lammps_run import REPO, run_lammps

WAVEFORMS = ["step", "ricker", "halfsine", "ramp"]


def draw(seed):
    rng = np.random.default_rng(seed)
    radius = float(rng.uniform(0.5e-3, 2e-3))
    density = float(rng.uniform(1000.0, 4000.0))
    kn = float(np.exp(rng.uniform(np.log(3e4), np.log(3e5))))
    wave = "S" if rng.random() < 0.4 else "P"
    direction = str(rng.choice(["z", "x"]))
    ktk = 0.0 if wave == "S" else float(rng.choice([0.0, 0.2, 0.5]))
    pol = direction if wave == "P" else ("x" if direction == "z" else "z")
    return dict(radius=radius, density=density, kn=kn, kt=ktk * kn, mus=0.5 if ktk else 0.0,
                ncell=int(rng.choice([4, 6])), waveform=WAVEFORMS[seed % 4], direction=direction,
                pol=pol)


def scene_variables(p, nlayers=200):
    mass = p["density"] * 4.0 / 3.0 * math.pi * p["radius"] ** 3
    # dt = 0.05 of the frictionless critical step 2/sqrt(8 kn/m) (friction here
    # keeps kt <= k/2: its limit max(8(k + kt), 40 kt)/m stays within 1.6x)
    dt = 0.05 * 2.0 / math.sqrt(8 * p["kn"] / mass)
    omega_p = 2.0 * math.sqrt(2.0 * p["kn"] / mass)     # P zone edge along z
    f0 = 0.3 * omega_p / (2 * math.pi)                   # inside every band
    wave_param = {"step": "", "ricker": f0, "halfsine": 1 / f0, "ramp": 1 / f0}[p["waveform"]]
    # slowest long-wave speed of these scenes: S along z, sqrt(k/m) l0z
    l0z = 2 * p["radius"] / math.sqrt(2)
    layer = l0z if p["direction"] == "z" else p["radius"]
    v_slow = math.sqrt(p["kn"] / mass) * l0z * (1.0 if p["pol"] != p["direction"] else math.sqrt(2.0))
    nsamples = int(math.ceil(1.6 * nlayers * layer / v_slow / (3 * dt)))
    scene = dict(p, nlayers=nlayers, sample=3 * dt, steps_per_sample=3, nsamples=nsamples)
    if wave_param != "":
        scene["wave_param"] = wave_param
    return scene


def run_and_report(tmp_path, seed):
    variables = scene_variables(draw(seed))
    run_lammps(f"include {REPO}/examples/common/fcc_packing.lmp\n"
               f"include {REPO}/examples/common/record.lmp\n", tmp_path,
               variables=dict(variables, outdir=tmp_path))
    proc = subprocess.run([sys.executable, "-m", "granwave", "report", str(tmp_path),
                           "--out", str(tmp_path / "report")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, f"report failed for {variables}:\n{proc.stderr[-2000:]}"
    data = json.loads((tmp_path / "report" / "report.json").read_text())
    return variables, data


def check(variables, data):
    # fit-free, any direction: the measured ridge against the exact lattice branch
    # at the same k.  A ridge is pulled towards the nearest frequency bin d_omega by
    # 0.188 bins rms (0.276 at most); band-edge columns, where the source spectrum
    # falls off, stay within one bin: rms <= sqrt(0.188^2 + 2/20) = 0.36 -> 0.4, max 1.
    # The long-wave speed from the low-k ridge within 3 of its resolution
    # (0.188 d_omega over the fitted k omega sums, report.json v_long_expected).
    ridge = data["ridge_vs_lattice"]
    assert ridge["reason"] is None, f"{ridge['reason']} ({variables})"
    assert ridge["rms_bins"]["value"] <= 0.4, f"ridge {ridge['rms_bins']} rms ({variables})"
    assert ridge["max_bins"]["value"] <= 1.0, f"ridge {ridge['max_bins']} max ({variables})"
    assert abs(ridge["v_long_error"]["value"]) <= 3 * ridge["v_long_expected"]["value"], variables
    if variables["direction"] == "x":
        return    # along x the branch is not a sine: no sine-fit omega0 to compare
    rows = {q["name"]: q for q in data["quantities"]}
    fit = rows["omega0_fft"]
    assert fit["measured"] is not None, f"no sine fit: {fit.get('reason')} ({variables})"
    err = fit["measured"] / fit["theory"] - 1
    # The report's lattice leaves out the static pre-load, which lowers omega0 by
    # delta/(2 d_c) k/(k + kt) for P and 3 delta/(2 d_c) for S (delta/d_c = 1e-3:
    # -0.05 %/(1 + kt/k) and -0.15 %; doc/theory.md, "Overlap").
    p_wave = variables["pol"] == variables["direction"]
    preload = -0.5e-3 / (1 + variables["kt"] / variables["kn"]) if p_wave else -1.5e-3
    # The fit's resolution: each ridge point is off the branch by 0.188 bins rms
    # (report.json ridge_vs_lattice.expected_rms_bins), independently from column to
    # column, so omega0 = sum(s omega)/sum(s^2), s = sin(k l0/2) over the fitted
    # columns, is off by sigma = 0.188 d_omega/sqrt(sum s^2).  The bin: d_omega/omega0 = 2 pi/340 =
    # 1.85 % (window 0.85 x 200 l0 at the long-wave speed omega0 l0/2).  This is the
    # column fit's sigma; the row fit that fit_sine_both_ridges averages in is taken to
    # be no worse.  3 sigma is 0.15 % on the widest band (99 columns) and 1.5 % on the
    # narrowest (18 columns, k < 0.18 pi/l0, where s is small); where it is above the
    # 0.5 % this test always asserted, 0.5 % is kept (not widened).
    band = data["spectrum"]["fit_band"]
    s = np.sin(0.5 * np.pi * np.linspace(band["k_lo_over_zone"], band["k_hi_over_zone"], band["n_k"]))
    per_point = ridge["expected_rms_bins"]["value"] * ridge["d_omega"]["value"] / fit["theory"]
    sigma = per_point / np.sqrt(np.sum(s * s))
    tolerance = min(3 * sigma, 5e-3)
    assert abs(err - preload) < tolerance, (f"omega0 {100 * err:+.3f} % of the lattice, "
                                            f"{100 * (err - preload):+.3f} % of the pre-loaded one "
                                            f"(tolerance {100 * tolerance:.3f} %) for {variables}")


@pytest.mark.parametrize("seed", [13, 14])    # S along z (Ricker); P with kt = 0.2 k, mu = 0.5
def test_report_on_drawn_scenes(tmp_path, seed):
    check(*run_and_report(tmp_path, seed))


@pytest.mark.slow
@pytest.mark.parametrize("seed", [s for s in range(1, 15) if s not in (13, 14)])
def test_report_on_more_drawn_scenes(tmp_path, seed):
    check(*run_and_report(tmp_path, seed))
