"""The wave experiment with Hertz contacts (doc/hertz.md): the FCC packing of
examples/common/fcc_packing.lmp with -var law hertz, run by
examples/hertz_pressure/in.hertz_pressure (source shift 1e-4 delta0, sample
interval scaled by (1e-3/delta0)^(1/4)).

The reference is written here from the physics: a Hertz contact F = kn sqrt(R delta)
delta, R = a/2, has the tangent stiffness dF/d delta = (3/2) kn sqrt(R delta0) at the
static overlap delta0; a wave of amplitude Delta << delta0 sees the linear lattice
with that stiffness, and the plane chain of tests/lammps/test_wave_experiment.py
(springs with the static force's transverse softening f0/d_c) with it."""
import math

import numpy as np
import pytest

from helpers import chain_at_samples
from lammps_run import MASS, PLUGIN, RADIUS, REPO, run_lammps
from granwave import law
from granwave.chain import simulate_chain
from granwave.run import load_run, read_run_metadata
from granwave.speed import front_speed
from granwave.theory import theory

DECK = REPO / "examples" / "hertz_pressure" / "in.hertz_pressure"
D = 2 * RADIUS
KN_HERTZ = 2e9                        # N/m^2, the packing's default for law hertz


def crystal(overlap):
    """(tangent stiffness (N/m), static force (N), contact distance (m)) at delta0/d = overlap."""
    delta0 = overlap * D
    a0 = math.sqrt(RADIUS / 2 * delta0)
    return 1.5 * KN_HERTZ * a0, KN_HERTZ * a0 * delta0, D - delta0


def plane_chain_springs(direction, pol, k, f0, dc):
    """(K1, K2) (N/m per particle) to the next and next-nearest plane: a contact of
    normal n couples the displacement along pol by k (n.e)^2 - (f0/d_c) (1 - (n.e)^2)."""
    soft = f0 / dc
    return {("z", "z"): (4 * (k / 2 - soft / 2), 0.0),        # 4 contacts, (n.e)^2 = 1/2
            ("z", "x"): (4 * (k / 4 - 3 * soft / 4), 0.0),    # 4 contacts, (n.e)^2 = 1/4
            ("x", "x"): (4 * (k / 4 - 3 * soft / 4), k)}[(direction, pol)]   # and 1 at +-d, n = e


def run_scene(tmp_path, overlap=1e-3, direction="z", pol="z", nlayers=100, nsamples=500, fit=(10, 70)):
    """Run the deck; return (front speed of the run, the same fit of its plane chain, run, log)."""
    out = run_lammps(f"include {DECK}\n", tmp_path, plugin=False,
                     variables=dict(plugin=PLUGIN, examples=REPO / "examples", overlap=overlap, direction=direction,
                                    pol=pol, nlayers=nlayers, nsamples=nsamples, outdir="."))
    run = load_run(str(tmp_path))
    sample, amplitude = float(run.meta["dt"]), float(run.meta["amplitude"])
    assert amplitude == pytest.approx(1e-4 * overlap * D, rel=1e-12)
    lo, hi = fit
    u = run.fields["u" + pol]
    speed = front_speed(run.z[lo:hi], u[:, lo:hi], sample, amplitude).velocity
    # the plane chain, read half a step later (test_wave_experiment.py: the packing lags by dt/2)
    k, f0, dc = crystal(overlap)
    k1, k2 = plane_chain_springs(direction, pol, k, f0, dc)
    ends = 1 if direction == "z" else 2
    steps_per_sample = int(run.meta["steps_per_sample"])
    steps = nsamples * steps_per_sample
    chain_run = simulate_chain(nlayers - 2 * ends, k1, MASS, sample / steps_per_sample, steps,
                               amplitude=amplitude, K2=k2)
    chain = np.zeros((steps + 1, nlayers))
    chain[:, :ends] = amplitude
    chain[:, ends:nlayers - ends] = chain_run.displacement
    lagged = chain_at_samples(chain, steps_per_sample, nsamples + 1)
    chain_speed = front_speed(run.z[lo:hi], lagged[:, lo:hi], sample, amplitude).velocity
    return speed, chain_speed, run, out


def test_record_static_pressure_and_theory_column(tmp_path):
    """run.txt of a Hertz run gives the tangent stiffness to the analysis, the layers
    record the crystal's pressure, the setup report's dt_crit is the exact FCC one."""
    overlap = 1e-3
    k, f0, dc = crystal(overlap)
    l0 = dc / math.sqrt(2)
    out = run_lammps(
        f"include {DECK}\n", tmp_path, plugin=False,
        variables=dict(plugin=PLUGIN, examples=REPO / "examples", nlayers=20, nsamples=2, outdir="."))
    meta, _ = read_run_metadata(str(tmp_path))
    assert meta["law"] == "hertz" and meta["e"] == 1
    assert meta["k"] == pytest.approx(k, rel=1e-12)          # same formula, other rounding order
    # static stress: sigma = (1/V_p) sum_c (1/2) f0 d_c n n, sum_c n n = 4 I, V_p = d_c^3/sqrt(2)
    sigma0 = 2 * math.sqrt(2) * f0 / dc**2
    assert law.static_pressure(meta) == pytest.approx(sigma0, rel=1e-12)
    run = load_run(str(tmp_path))
    for s in ("sxx", "syy", "szz"):     # interior layers reproduce sigma0 to round-off (as the linear law)
        np.testing.assert_allclose(run.fields[s][0, 2:-2], sigma0, rtol=1e-10)
    # the theory column: along z without friction the lattice branch is the chain sine with
    # K1 = 2 k, long-wave speed l0 sqrt(2 k/m); theory.py's slope at k = 1e-4 pi/l0 is low
    # by (k l0/2)^2/6 = 4e-9
    assert theory(meta).v_long == pytest.approx(l0 * math.sqrt(2 * k / MASS), rel=1e-8)
    # exact FCC: omega_max^2 = 8 k/m without tangential springs (doc/theory.md, critical time
    # step); the report prints 6 digits
    line = next(x for x in out.splitlines() if "critical time step estimate" in x)
    dt_crit = float(line.split("2/omega_max = ")[1].split()[0])
    assert dt_crit == pytest.approx(2 / math.sqrt(8 * k / MASS), rel=1e-5)
    assert "Hertz: tangent stiffnesses" in line


# Eq. 10 speeds of the linear law at k = 1e5 N/m (test_wave_experiment.py); C is linear in k.
EQ10_AT_1E5 = {("z", "z"): 218.51, ("z", "x"): 154.51, ("x", "x"): math.sqrt(1.25) * 218.51}


@pytest.mark.parametrize("direction,pol,nlayers,fit_layers", [
    ("z", "z", 100, (10, 70)),    # P along z
    ("z", "x", 100, (10, 50)),    # S along z polarised x
    ("x", "x", 160, (10, 110)),   # P along x
])
def test_front_speed_matches_tangent_lattice(tmp_path, direction, pol, nlayers, fit_layers):
    k, _, _ = crystal(1e-3)
    speed, chain_speed, _, _ = run_scene(tmp_path, direction=direction, pol=pol, nlayers=nlayers, fit=fit_layers)
    expected = EQ10_AT_1E5[(direction, pol)] * math.sqrt(k / 1e5)
    print(f"{direction}{pol}: front {speed:.6g} m/s, eq. 10 {expected:.6g}, chain {chain_speed:.6g} "
          f"({speed / chain_speed - 1:+.2e})")
    # the linear law's bounds (test_wave_experiment.py): eq. 10 within 1 %, and the same fit of
    # the plane chain within 1e-4.  Beyond the linear law's geometric term (Delta/d_c, 5e-8 at
    # this shift), the Hertz stiffness varies with the overlap, dK/K = (1/2) d delta/delta0 with
    # |d delta| <= Delta/sqrt(2): 1e-4/(2 sqrt 2) = 3.5e-5 in K, 1.8e-5 in the speed.
    assert speed == pytest.approx(expected, rel=0.01)
    assert speed == pytest.approx(chain_speed, rel=1e-4)


def slope_bound(x, eps):
    """Largest change of the least-squares slope of ln V against ln x when each ln V moves by <= eps."""
    X = np.log(x)
    dev = X - X.mean()
    return eps * np.abs(dev).sum() / (dev**2).sum()


def exponents(tmp_path, overlaps, pol, fit):
    rows = []
    for i, overlap in enumerate(overlaps):
        speed, chain_speed, run, out = run_scene(tmp_path / f"{pol}{i}", overlap=overlap, pol=pol, fit=fit)
        assert "dt_crit" in out
        rows.append((overlap, law.static_pressure(run.meta), speed, chain_speed))
    overlap, p, v, vc = (np.array(c) for c in zip(*rows))
    for name, x, ideal in (("p", p, 1 / 6), ("delta0", overlap, 1 / 4)):
        n = np.polyfit(np.log(x), np.log(v), 1)[0]
        nc = np.polyfit(np.log(x), np.log(vc), 1)[0]
        # resolution: each front speed is within 1e-4 of its chain's (the bound above), so the
        # slope is within slope_bound(x, 1e-4) of the chain's (4e-5 to 8e-5 here, <= 0.03 %)
        res = slope_bound(x, 1e-4)
        print(f"pol {pol}: V ~ {name}^{n:.6f} (chain {nc:.6f}, ideal {ideal:.6f}, "
              f"{100 * (n / ideal - 1):+.3f} %; resolution {res:.2g})")
        # the bound: within 1 % of delta0^(1/4), p^(1/6); the crystal's geometry (d_c,
        # l0 and the transverse softening shrink with delta0) moves the exact exponent by
        # -0.15 to -0.27 % over these pressures (doc/hertz.md)
        assert abs(n / ideal - 1) < 0.01
        assert abs(n - nc) <= res
    assert p.max() / p.min() >= 99.0     # two decades (p ~ delta0^(3/2) d_c^-2)


#: delta0/d from 1e-3 down by 10^(4/3): p by a factor 100 (examples/hertz_pressure/hertz_pressure.toml)
OVERLAPS = 1e-3 * 10 ** (-(4 / 3) * np.arange(6, -1, -1) / 6)


def test_speed_exponent_over_two_decades_of_pressure(tmp_path):
    """P waves at three pressures spanning two decades (the fast version)."""
    exponents(tmp_path, OVERLAPS[::3], "z", (10, 70))


@pytest.mark.slow
@pytest.mark.parametrize("pol,fit", [("z", (10, 70)), ("x", (10, 50))])
def test_speed_exponent_seven_pressures(tmp_path, pol, fit):
    """P and S waves at the seven pressures of the example sweep (doc/hertz.md)."""
    exponents(tmp_path, OVERLAPS, pol, fit)


@pytest.mark.parametrize("variables,message", [
    ({"law": "hooke"}, "law must be linear or hertz, got hooke"),
    ({"law": "hertz", "gamman": 0.1}, "law hertz takes e and xgammat, not gamman or gammat"),
    ({"law": "linear", "e": 0.9}, "law linear takes gamman and gammat, not e or xgammat"),
])
def test_packing_law_errors(tmp_path, variables, message):
    """fcc_packing.lmp names a wrong law, or the other law's damping coefficients."""
    out = run_lammps(f"include {DECK}\n", tmp_path, plugin=False, check=False,
                     variables=dict(plugin=PLUGIN, examples=REPO / "examples", nlayers=6, nsamples=1,
                                    outdir=".", **variables))
    assert f"granwave fcc_packing: {message}" in out
