"""The wave experiment (paper sections 2.2, 3.1, 3.3): the FCC packing of
examples/common/fcc_packing.lmp, fix wave/source and compute stress/layer."""
import math
import re

import numpy as np
import pytest

from lammps_run import DENSITY, KN, MASS, RADIUS, REPO, run_lammps, lammps_error
from granwave.chain import simulate_chain
from helpers import chain_at_samples
from granwave.io import read_ave_time_vector
from granwave.speed import front_speed

PACKING = REPO / "examples" / "common" / "fcc_packing.lmp"
OVERLAP = 1e-3                       # delta/d of every contact (section 2.2)
D = 2 * RADIUS
DC = D * (1 - OVERLAP)               # contact distance
L0 = DC / math.sqrt(2)               # layer distance along z
F_CONTACT = KN * OVERLAP * D         # k delta = 0.2 N
# Static stress: sigma_ab = (1/V_p) (1/2) sum_c F d_c n_a n_b, fabric sum_c n n = 4 I
# for FCC (out-of-plane neighbours at (+-d/2, +-d/2, +-l0)), V_p = d_c^2 l0 = d_c^3/sqrt(2):
# sigma0 = 2 sqrt(2) F / d_c^2 = 141.70 kPa, ISOTROPIC (the paper's sigma0_xx != sigma0_zz
# cannot hold for equal overlaps in this packing).
SIGMA0 = 2 * math.sqrt(2) * F_CONTACT / DC**2
# Eq. 10 / section 3.3: Vpz = sqrt(Czzzz/rho) = 218.51 m/s, Vsz = 154.51 m/s,
# Cxxxx/Czzzz = 1.25 so Vpx = sqrt(1.25) Vpz.
VPZ = 218.51
VSZ = 154.51
VPX = math.sqrt(1.25) * VPZ


def packing(**variables):
    """Input lines defining the packing variables, then the shared include."""
    lines = [f"variable {k} index {v}" for k, v in variables.items()]
    return "\n".join(lines) + f"\ninclude {PACKING}\n"


def record(columns="c_layers[*]", every=None):
    every = every or "${steps_per_sample}"
    return (f"fix record all ave/time {every} 1 {every} {columns} mode vector "
            f"file layers.dat format ' %.17g'\n")


def layers(path):
    ave = read_ave_time_vector(path)
    names = list(ave.columns)
    return ave, (lambda k: ave.data[:, :, names.index(f"c_layers[{k}]")])


def test_packing_is_static_with_analytic_stress(lmp, tmp_path):
    lmp.commands_string(packing(nlayers=20, outdir=tmp_path))
    lmp.command("run 0")
    n = lmp.extract_global("nlocal")
    f = lmp.numpy.extract_atom("f")[:n]
    mobile = lmp.numpy.extract_atom("mask")[:n] & (1 << _group_bit(lmp, "mobile"))
    # Interior particles: 12 contact forces of 0.2 N cancel by symmetry; the
    # residual is the round-off of the overlaps, eps*|x| per coordinate, times k,
    # for 12 contacts: 12 k eps max|x| (= 8e-12 N here, 4e-11 of one contact force).
    zmax = np.abs(lmp.numpy.extract_atom("x")[:n]).max()
    assert np.abs(f[mobile != 0]).max() < 12 * KN * np.finfo(float).eps * zmax
    sigma = lmp.numpy.extract_compute("layers", 0, 2)  # global array
    interior = sigma[2:-2]
    # the compute reproduces sigma0 to round-off in the interior layers
    np.testing.assert_allclose(interior[:, 3:6], SIGMA0, rtol=1e-10)
    np.testing.assert_allclose(interior[:, 6:9], 0.0, atol=1e-9 * SIGMA0)
    # end layers miss the 4 contacts on one side: sigma_zz = sigma0/2, sigma_xx = 3/4 sigma0
    np.testing.assert_allclose(sigma[0, 5], SIGMA0 / 2, rtol=1e-10)
    np.testing.assert_allclose(sigma[0, 3], 0.75 * SIGMA0, rtol=1e-10)
    assert (sigma[:, 2] == 16).all()  # 4x4 particles per layer


def _group_bit(lmp, name):
    # groups are numbered in order of definition: all, source, receiver, ends, mobile
    return ["all", "source", "receiver", "ends", "mobile"].index(name)


@pytest.mark.parametrize("waveform,param", [("ramp", 2e-5), ("halfsine", 3e-5), ("ricker", 5e4)])
def test_source_follows_prescribed_waveform(lmp, tmp_path, waveform, param):
    amplitude = 1e-4  # Delta/d
    lmp.commands_string(packing(nlayers=10, waveform=waveform, wave_param=param, outdir=tmp_path))
    lmp.command("run 0")
    n = lmp.extract_global("nlocal")
    mask = lmp.numpy.extract_atom("mask")[:n]
    src = (mask & (1 << _group_bit(lmp, "source"))) != 0
    z_ref = lmp.numpy.extract_atom("x")[:n][src, 2].copy()
    x_ref = lmp.numpy.extract_atom("x")[:n][src, :2].copy()
    dt = lmp.extract_global("dt")
    for step in range(1, 301):
        lmp.command("run 1 pre no post no")
        t = step * dt
        tau = t
        a = amplitude * D
        if waveform == "ramp":
            u = a * min(tau / param, 1.0)
        elif waveform == "halfsine":
            u = a * math.sin(math.pi * tau / param) if tau < param else 0.0
        else:
            s = math.pi * param * (tau - 1.5 / param)
            u = a * (1 - 2 * s * s) * math.exp(-s * s) if tau <= 3 / param else 0.0
        x = lmp.numpy.extract_atom("x")[:n][src]  # no atom migrates: 300 steps, skin 0.1 a
        # exact: x = x_ref + u pol, computed in double precision from the same formula
        np.testing.assert_allclose(x[:, 2] - z_ref, u, atol=1e-18)
        np.testing.assert_allclose(x[:, :2], x_ref, atol=0)
        assert lmp.extract_fix("source", 0, 1, 0) == pytest.approx(u, abs=1e-18)


@pytest.mark.parametrize("waveform,amplitude", [("step", 1e-4), ("velocity", 1e-3)])
def test_energy_balance_with_source_work(tmp_path, waveform, amplitude):
    """Total energy change equals the work of the source (fix scalar)."""
    script = packing(nlayers=60, waveform=waveform, amplitude=amplitude, outdir=tmp_path) + """
compute rot all erotate/sphere
variable etot equal ke+c_rot+pe
thermo_style custom step v_etot f_source ke pe
thermo_modify format float %.17g
thermo 100
run 1500
"""
    out = run_lammps(script, tmp_path)
    from helpers import thermo
    table = thermo(out)
    e, w, ke = table["v_etot"], table["f_source"], table["KinEng"]
    wave_energy = w[-1]
    assert wave_energy > 0
    # Velocity Verlet conserves a shadow energy; the energy of a harmonic mode
    # fluctuates by ~(omega dt)^2/4 relative, omega <= omega_max = sqrt(8k/m)
    # (exact FCC, section 'critical time step'): (3.09e5 * 3.33e-7)^2/4 = 2.7e-3.
    dt = 1e-6 / 3
    bound = (math.sqrt(8 * KN / MASS) * dt) ** 2 / 4 * wave_energy
    drift = (e - e[0]) - (w - w[0] if waveform == "velocity" else w)
    if waveform == "velocity":
        drift = (e - e[0]) - (w - w[0])  # the kick is given in setup, before e[0]
    assert np.abs(drift).max() < bound, (np.abs(drift).max(), bound)
    if waveform == "step":
        # the step's work is the spring energy of a shift Delta of 16 source particles
        # against their 4 neighbours each: W = 16 * 4 * (1/2 k (n_z Delta)^2 + f0 n_z Delta)
        # where n_z = 1/sqrt(2) and f0 = k delta pushes back: the linear term
        # -f0 n_z Delta per contact, quadratic k (n_z Delta)^2 / 2 (plus O(Delta^2 delta/d)
        # geometric terms, 1e-3 relative).
        delta_shift = amplitude * D
        nz = 1 / math.sqrt(2)
        linear = 16 * 4 * F_CONTACT * nz * delta_shift
        quad = 16 * 4 * 0.5 * KN * (nz * delta_shift) ** 2
        assert w[-1] == pytest.approx(linear + quad, rel=2e-3)


def layer_chain_springs(direction, pol):
    """(K1, K2) (N/m per particle): the springs to the next and next-nearest plane of
    the pre-loaded packing for a plane wave (doc/theory.md, "Lattice dynamics").  A
    contact of normal n couples the displacement along pol by kn (n.e)^2 - (f0/d_c)
    (1 - (n.e)^2), its normal spring and the transverse stiffness of the static
    force f0 = k delta (the "Overlap" paragraph there)."""
    soft = F_CONTACT / DC
    return {("z", "z"): (4 * (KN / 2 - soft / 2), 0.0),       # 4 contacts, (n.e)^2 = 1/2
            ("z", "x"): (4 * (KN / 4 - 3 * soft / 4), 0.0),   # 4 contacts, (n.e)^2 = 1/4
            ("x", "x"): (4 * (KN / 4 - 3 * soft / 4), KN)}[(direction, pol)]    # and 1 at +-d, n = e


@pytest.mark.parametrize("direction,pol,expected,nlayers,fit_layers", [
    ("z", "z", VPZ, 100, (10, 70)),    # P along z (section 3.3)
    ("z", "x", VSZ, 100, (10, 50)),    # S along z polarised x (section 3.3)
    ("x", "x", VPX, 160, (10, 110)),   # P along x: Cxxxx/Czzzz = 1.25 (section 3.3)
])
def test_front_speed_matches_micro_macro_theory(tmp_path, direction, pol, expected, nlayers, fit_layers):
    nsamples, steps_per_sample, dt = 500, 3, 1e-6 / 3
    script = packing(nlayers=nlayers, direction=direction, pol=pol, nsamples=nsamples,
                     outdir=tmp_path) + record() + "run $(v_nsamples*v_steps_per_sample)\n"
    run_lammps(script, tmp_path)
    ave, col = layers(tmp_path / "layers.dat")
    axis = "xyz".index(pol)
    u = col(10 + axis)                     # mean displacement along pol
    z = col(2)[0]
    lo, hi = fit_layers
    # first arrival at 5% of the source shift, Airy-head fit (granwave.speed.front_speed)
    speed = front_speed(z[lo:hi], u[:, lo:hi], 1e-6, 1e-4 * D).velocity
    # Against eq. 10 within 1 %: the paper's own agreement (section 3.3: its fits give
    # Vp1 = 216 and Vs1 = 153 against eq. 10's 218.5 and 154.5 m/s, -1.1 % and -1.0 %).
    # The lattice lies below eq. 10 by the contact distance d_c = d (1 - delta/d) and
    # the pre-load (-0.15 % P, -0.25 % S along z, doc/theory.md).
    assert speed == pytest.approx(expected, rel=0.01)
    # At the fit's own resolution: the same fit of the layer chain of this packing
    # (granwave.chain, springs above, the same Verlet steps) gives the same speed,
    # whatever the fit's bias.  fix wave/source shifts the source at the first
    # position update, the chain before the first forces: the packing lags by dt/2
    # (its first neighbour's half-step kick comes a half step later), so the chain is
    # read at t - dt/2 (linear interpolation between its steps: error (dt/2)^2 |u''|/8,
    # second order in dt).  What remains is the contacts' geometric nonlinearity, of
    # relative size (relative layer displacement)/d_c <= Delta/d_c = 1e-4 in the
    # springs, 0.5e-4 in the speed (V ~ sqrt(K)): 1e-4 is twice that.  (Read at t
    # instead, the chain is up to 1.1e-4 faster; without the pre-load, 3e-4 to 1.5e-3.)
    ends = 1 if direction == "z" else 2    # planes held at each end (examples/common/fcc_packing.lmp)
    k1, k2 = layer_chain_springs(direction, pol)
    steps = nsamples * steps_per_sample
    run = simulate_chain(nlayers - 2 * ends, k1, MASS, dt, steps, amplitude=1e-4 * D, K2=k2)
    chain = np.zeros((steps + 1, nlayers))
    chain[:, :ends] = 1e-4 * D
    chain[:, ends:nlayers - ends] = run.displacement
    lagged = chain_at_samples(chain, steps_per_sample, nsamples + 1)
    chain_speed = front_speed(z[lo:hi], lagged[:, lo:hi], 1e-6, 1e-4 * D).velocity
    assert speed == pytest.approx(chain_speed, rel=1e-4)


def test_layer_sums_equal_global_pressure(lmp, tmp_path):
    lmp.commands_string(packing(nlayers=40, outdir=tmp_path))
    lmp.commands_string("""
compute press all pressure thermo_temp
thermo_style custom step c_press[*] c_layers[1][1]
run 200
""")
    sigma = lmp.numpy.extract_compute("layers", 0, 2)
    press = lmp.numpy.extract_compute("press", 0, 1)
    boxlo, boxhi = lmp.extract_box()[:2]
    volume = np.prod(np.array(boxhi) - np.array(boxlo))
    layer_volume = volume / 40
    # compute pressure orders xx yy zz xy xz yz like the layer columns 4-9; the
    # box (f boundary in z) is exactly the 40 layers of thickness l0.
    total = sigma[:, 3:9].sum(axis=0) * layer_volume
    np.testing.assert_allclose(total, np.asarray(press) * volume, rtol=1e-12, atol=1e-12 * SIGMA0 * volume)


def test_inline_per_atom_virial_equals_generic_tally(lmp, tmp_path):
    """On steps where only the per-atom virial is asked for (compute stress/layer
    alone), the force loop tallies it inline; where the global pressure is asked for
    too (always at a run's setup), through Pair::ev_tally_xyz.  Both must give the
    same layer stresses."""
    # an S wave (source along x): the shear stress sigma_xz is carried by f_t
    lmp.commands_string(packing(nlayers=40, kt=2e4, mus=0.5, pol="x", outdir=tmp_path))
    lmp.commands_string("""
thermo_style custom step c_layers[1][1]
thermo 50
run 200
""")
    inline = np.array(lmp.numpy.extract_compute("layers", 0, 2))
    # run 0 recomputes the forces of the same state with the global virial; its spring
    # increment is zero, so the tangential forces change only by the round-off of
    # re-rotating an already tangential spring (1e-16 relative)
    lmp.commands_string("""
compute press all pressure thermo_temp
thermo_style custom step c_press[1] c_layers[1][1]
run 0
""")
    generic = np.array(lmp.numpy.extract_compute("layers", 0, 2))
    stress = generic[:, 3:9]
    assert np.abs(stress[:, 4]).max() > 1e-3 * SIGMA0    # sigma_xz of the S wave (1.7 %)
    # sums of 12 contacts per particle in another rounding order: 1e-13 of sigma0
    np.testing.assert_allclose(inline[:, 3:9], stress, rtol=0, atol=1e-13 * SIGMA0)


def test_stress_no_records_the_same_motion_without_the_virial(tmp_path):
    """stress no: no per-atom virial is asked for, the stress columns are NaN, and the
    displacements and velocities are those of the full compute."""
    tables = {}
    for flag in ("yes", "no"):
        d = tmp_path / flag
        out = run_lammps(packing(nlayers=40, kt=2e4, mus=0.5, outdir=d) + f"""
compute motion all stress/layer dim z spacing ${{layer_spacing}} origin 0 nlayers 40 stress {flag}
""" + record("c_motion[*]") + ("""variable u equal c_motion[5][12]
fix peek all print 7 "U ${u}"
""" if flag == "no" else "") + "run 300\n", d)
        tables[flag] = read_ave_time_vector(d / "layers.dat").data
    full, motion = tables["yes"], tables["no"]
    # without the virial it may be invoked on any step (here every 7th, off the samples)
    assert len(re.findall(r"^U \S+", out, re.M)) == 300 // 7 + 1    # steps 0, 7, ..., 294
    assert np.all(np.isnan(motion[:, :, 3:9]))
    assert np.all(np.isfinite(full[:, :, 3:9]))
    # index, layer centre and count do not depend on the trajectory: exact
    np.testing.assert_array_equal(motion[:, :, :3], full[:, :, :3])
    # The two routes compute the same forces, but the virial tally changes how the
    # compiler orders the force sums, so a position may differ by an ulp (LAMMPS
    # 4 Jul 2026: 8 of 12,120 layer means, by 4.3e-19 m).  Round-off scale of the
    # quantities: a coordinate carries eps |z| <= eps z_max, a layer mean of u as
    # much; allow 16 such steps accumulated over the run.  An ulp of position
    # gives forces differing by kn ulp, velocities by omega_max ulp, with
    # omega_max^2 <= (8 kn + 16 kt)/m (the setup estimate, doc of the pair style).
    zmax = 40 * L0
    du = 16 * np.finfo(float).eps * zmax
    omega_max = math.sqrt((8 * KN + 16 * 2e4) / MASS)
    for cols, tol in ((slice(9, 12), du), (slice(12, 15), omega_max * du)):
        scale = np.abs(full[:, :, cols]).max()
        assert scale > 1e6 * tol    # the wave is far above round-off
        np.testing.assert_allclose(motion[:, :, cols], full[:, :, cols], rtol=0, atol=tol)


def test_two_ranks_and_restart_give_the_same_signals(tmp_path):
    base = packing(nlayers=40, outdir=".")
    one = run_lammps(base + record() + "run 600\n", tmp_path / "np1")
    two = run_lammps(base + record() + "run 600\n", tmp_path / "np2", nprocs=2)
    first = run_lammps(base + record() + "run 300\nwrite_restart state.restart\n", tmp_path / "restart")
    again = (f"variable plugin_loaded index 1\nread_restart state.restart\n"
             f"comm_modify vel yes\nneighbor {0.1 * RADIUS} bin\nneigh_modify delay 0 every 1 check yes\n"
             "pair_coeff * * 1e5 0 0 0 0 0\n"
             "fix integrate mobile nve\n"
             "fix source source wave/source step $(1e-4*2e-3) polarisation 0 0 1\n"
             "fix receiver receiver setforce 0 0 0\n"
             f"compute layers all stress/layer dim z spacing {L0!r} origin 0 nlayers 40\n"
             "fix record all ave/time 3 1 3 c_layers[*] mode vector file layers2.dat format ' %.17g'\n"
             "run 300\n")
    run_lammps(again, tmp_path / "restart")
    _, c1 = layers(tmp_path / "np1" / "layers.dat")
    _, c2 = layers(tmp_path / "np2" / "layers.dat")
    # 1 vs 2 ranks: the same arithmetic but sums in another order: round-off,
    # 1e-9 of sigma0 in the stress, 1e-9 of the amplitude in displacements.
    np.testing.assert_allclose(c2(6), c1(6), rtol=0, atol=1e-9 * SIGMA0)
    np.testing.assert_allclose(c2(12), c1(12), rtol=0, atol=1e-9 * 1e-4 * D)
    _, r1 = layers(tmp_path / "restart" / "layers.dat")
    _, r2 = layers(tmp_path / "restart" / "layers2.dat")
    # the restarted run continues the same signals (its first sample repeats step 300)
    np.testing.assert_allclose(r2(6)[1:], c1(6)[101:], rtol=0, atol=1e-9 * SIGMA0)
    np.testing.assert_allclose(r2(12)[1:], c1(12)[101:], rtol=0, atol=1e-9 * 1e-4 * D)
    np.testing.assert_allclose(r1(6), c1(6)[:101], rtol=0, atol=1e-9 * SIGMA0)


FIX_ERRORS = [
    ("fix s source wave/source", "expected a waveform"),
    ("fix s source wave/source wiggle 1e-7", "unknown waveform 'wiggle'"),
    ("fix s source wave/source ramp 1e-7 -1", "a duration T must be > 0"),
    ("fix s source wave/source ricker 1e-7 0", "a peak frequency f0 must be > 0"),
    ("fix s source wave/source step 1e-7 polarisation 0 0 0", "polarisation vector must not be zero"),
    ("fix s source wave/source step 1e-7 polarisation 1e200 1e200 0", "polarisation vector too long"),
    ("fix s source wave/source step 1e-7 colour red", "unknown keyword 'colour'"),
    ("group empty empty\nfix s empty wave/source step 1e-7\nrun 0", "group empty is empty"),
    ("fix s mobile wave/source step 1e-7\nrun 0", "also integrated by fix integrate"),
    ("fix s source wave/source ricker 5e4 2e-7\nrun 0", "amplitude 50000 is not smaller than the smallest radius"),
    ("fix s source wave/source step 1e-3\nrun 0", "amplitude 0.001 is not smaller than the smallest radius 0.001"),
    ("fix s source wave/source ricker 2e-7 2e6\nrun 0", "gives 1.5 steps per period"),
    ("fix s source wave/source step 1e-7 guard", "keyword guard needs 'no' or N"),
    ("fix s source wave/source step 1e-7 guard 0", "guard interval must be a number of steps > 0"),
    ("fix s source wave/source step 1e-7 guard 100 -2", "guard tolerance must be finite and > 0, got '-2'"),
]


COMPUTE_ERRORS = [
    ("compute c all stress/layer spacing 1e-3", "keyword dim is required"),
    ("compute c all stress/layer dim w spacing 1e-3", "dim must be x, y or z, got 'w'"),
    ("compute c all stress/layer dim z", "keyword spacing is required"),
    ("compute c all stress/layer dim z spacing -1", "spacing must be > 0, got '-1'"),
    ("compute c all stress/layer dim z spacing 1e-3 nlayers 0", "nlayers must be >= 1 and <= 10000000, got '0'"),
    ("compute c all stress/layer dim z spacing 1e-3 nlayers 2000000000",
     "nlayers must be >= 1 and <= 10000000, got '2000000000'"),
    ("compute c all stress/layer dim z spacing 1e-300", "spacing 1e-300 gives"),
    ("compute c all stress/layer dim z spacing 1e-3 depth 2", "unknown keyword 'depth'"),
    ("compute c all stress/layer dim z spacing 1e-3 stress maybe", "stress must be yes or no, got 'maybe'"),
]


@pytest.mark.parametrize("command,message", [("unfix source\n" + c, m) for c, m in FIX_ERRORS]
                         + COMPUTE_ERRORS)
def test_fix_and_compute_errors(tmp_path, command, message):
    line = lammps_error(packing(nlayers=6, outdir=".") + command + "\n", tmp_path)
    assert message in line


def test_step_source_stretches_tangential_springs(lmp, tmp_path):
    """A step shift Delta along x of the source layer shears its 64 contacts with
    layer 1 (n = (+-1/2, +-1/2, -1/sqrt 2) from layer 1): each pushes back along x by
    kn n_x^2 Delta + kt (1 - n_x^2) Delta (normal spring + tangential spring on the
    tangential part), so after the step the packing's force on the source is
    F_x = -64 (kn/4 + 3 kt/4) Delta.  The tangential part needs the source's half-step
    velocity Delta/dt (velocity Verlet), not its full-step velocity 0."""
    kt = 0.2 * KN
    delta = 1e-4 * D
    lmp.commands_string(packing(nlayers=12, pol="x", kt=kt, mus=0.5, outdir=tmp_path))
    lmp.command("run 1")
    force_x = lmp.extract_fix("source", 0, 1, 2)    # f_source[3]
    expected = -64 * (KN / 4 + 3 * kt / 4) * delta
    # neglected: the rotation of the 0.2 N static forces by Delta/d = 1e-4 (~0.5 % of
    # the result) and layer 1's motion within one step (a dt^2/2 ~ 1e-10 m = 5e-4 Delta)
    assert force_x == pytest.approx(expected, rel=1e-2)
