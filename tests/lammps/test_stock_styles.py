"""Cross-check against LAMMPS' own granular styles on a random packing.

Sample: tests/lammps/data/packing_287.data, 287 equal spheres (m = 8.3776e-6 kg,
so m_eff = m/2 for every contact), periodic, just above jamming.

Equivalent coefficients (ours: absolute dashpots in kg/s; mus = mud = mu):
- pair_style gran/hooke/history kn kt gamman' gammat' mu 1: its dashpots are per
  unit effective mass, gamman' = gamman/m_eff, gammat' = gammat/m_eff.
- pair_style granular, pair_coeff * * hooke kn gamman tangential linear_history
  kt x mu damping velocity: 'damping velocity' makes eta_n = gamman absolute, and
  the tangential dashpot is x eta_n, so x = gammat/gamman.

Known differences, each accounted for below:
1. At the setup of a run (run 0, history not updated) the stock styles use the
   stored spring without increment; a contact without spring whose dashpot
   alone exceeds mu |f_n| then gets f_t = 0 there (their `shrmag != 0` guard),
   ours gets mu |f_n| along the test force (eq. 8).
2. pair granular applies f_t at the lever arm a - delta/2 (centre of the
   overlap), ours and gran/hooke/history at a (eq. 4): its torques differ by
   (delta/2) n x f_t per contact.
3. gran/hooke/history increments the spring then projects it into the
   tangential plane without restoring its length: |xi| shrinks by cos(theta)
   when n turns by theta in a step (ours, eq. 2, and granular keep it).
4. Both stock styles tally no pair energy: forces, torques and stress only.
Otherwise the step is the same: spring rotated, incremented by this step's
v_t dt, eq. 5, Coulomb limit mu |f_n| with the dashpot in f_n, eq. 7 when
sliding.
"""
from pathlib import Path

import numpy as np

from lammps_run import KN, MASS, PLUGIN, RADIUS
from helpers import thermo

DATA = Path(__file__).parent / "data" / "packing_287.data"
MEFF = MASS / 2              # kg, equal spheres
KT = KN * 2 / 7              # N/m
GAMMAN, GAMMAT = 0.05, 0.025    # kg/s: eta0 = gamman/(2 m_eff) = 6e3 /s, r = 0.74
MU = 0.3


def styles(gammat):
    return {
        "ours": f"pair_style gran/hooke/stickslip\npair_coeff * * kn {KN} gamman {GAMMAN} "
                f"kt {KT!r} gammat {gammat} mus {MU} mud {MU}",
        "gran/hooke/history": f"pair_style gran/hooke/history {KN} {KT!r} {GAMMAN / MEFF!r} "
                              f"{gammat / MEFF!r} {MU} 1\npair_coeff * *",
        "granular": f"pair_style granular\npair_coeff * * hooke {KN} {GAMMAN} tangential "
                    f"linear_history {KT!r} {gammat / GAMMAN!r} {MU} damping velocity",
    }


def open_lammps(style, log, triclinic=False):
    import lammps

    lmp = lammps.lammps(cmdargs=["-screen", "none", "-log", str(log), "-nocite"])
    lmp.command(f"plugin load {PLUGIN}")
    data = DATA
    if triclinic:    # the same box as a (zero-tilt) triclinic one, for fix deform xy
        data = log.parent / "packing_tri.data"
        data.write_text(DATA.read_text().replace("zlo zhi\n", "zlo zhi\n0.0 0.0 0.0 xy xz yz\n"))
    lmp.commands_string(f"""
units si
atom_style sphere
atom_modify map array sort 0 0.0
boundary p p p
comm_modify vel yes
read_data {data}
{style}
neighbor 0.0002 bin
fix integrate all nve/sphere
timestep 2e-7
compute stress all pressure NULL virial
""")
    return lmp


def per_atom(lmp, name):
    count = lmp.extract_global("nlocal")
    ids = lmp.numpy.extract_atom("id")[:count]
    return lmp.numpy.extract_atom(name)[:count][np.argsort(ids)].copy()


def test_run0_forces_torques_stress(tmp_path):
    """Moving sample (shear profile and random spins), no spring yet: after
    run 0 the three styles give the same forces, torques and virial once
    differences 1 and 2 are applied contact by contact."""
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    length = 0.012351412017007828
    spins = np.random.default_rng(3).normal(size=(287, 3)) * 0.05 / RADIUS    # rad/s
    results = {}
    for name, style in styles(GAMMAT).items():
        lmp = open_lammps(style, tmp_path / f"log.{name.replace('/', '_')}")
        lmp.command(f"velocity all ramp vx -0.05 0.05 y 0 {length!r}")    # m/s
        w = lmp.numpy.extract_atom("omega")
        w[:287] = spins[lmp.numpy.extract_atom("id")[:287] - 1]    # by atom id
        if name == "ours":
            lmp.command("compute contact all pair/local p1 p2 p3 p4 p5 p6")
            lmp.command("compute ids all property/local patom1 patom2")
        lmp.command("run 0")
        results[name] = {"f": per_atom(lmp, "f"), "torque": per_atom(lmp, "torque"),
                         "stress": np.array(lmp.extract_compute("stress", 0, 1)[0:6]),
                         "x": per_atom(lmp, "x")}
        if name == "ours":
            results["contacts"] = lmp.numpy.extract_compute("contact", LMP_STYLE_LOCAL,
                                                            LMP_TYPE_ARRAY).copy()
            results["ids"] = lmp.numpy.extract_compute("ids", LMP_STYLE_LOCAL,
                                                       LMP_TYPE_ARRAY).astype(int) - 1
        lmp.close()

    ours = results["ours"]
    x, contacts, ids = ours["x"], results["contacts"], results["ids"]
    fn, overlap, ft, ftmag = contacts[:, 0], contacts[:, 1], contacts[:, 2:5], contacts[:, 5]
    r = x[ids[:, 0]] - x[ids[:, 1]]
    r -= length * np.round(r / length)
    n = r / np.linalg.norm(r, axis=1)[:, None]
    # difference 1: the dashpot alone exceeded mu |f_n| (no spring at the setup)
    capped = ftmag >= MU * np.abs(fn) * (1 - 1e-12)
    assert 10 < capped.sum() < len(fn) - 10    # both kinds are there to compare
    drop = np.zeros((287, 3))     # f_t that the stock styles do not apply
    tdrop = np.zeros((287, 3))    # its torques (lever arm a)
    lever = np.zeros((287, 3))    # difference 2 for granular: (delta/2) n x f_t
    for c in range(len(fn)):
        i, j = ids[c]
        torque = -RADIUS * np.cross(n[c], ft[c])        # on i and on j alike
        if capped[c]:
            drop[i] += ft[c]
            drop[j] -= ft[c]
            tdrop[i] += torque
            tdrop[j] += torque
        else:
            extra = 0.5 * overlap[c] * np.cross(n[c], ft[c])
            lever[i] += extra
            lever[j] += extra
    virial = np.einsum("ca,cb->ab", r[capped], ft[capped])
    vdrop = np.array([virial[0, 0], virial[1, 1], virial[2, 2], virial[0, 1], virial[0, 2],
                      virial[1, 2]]) / length**3

    # Round-off: the overlap radsum - r is known to ~2 ulps of r (the square root and
    # the coordinate differences), so each contact force to df = 2 eps kn 2a whatever
    # the order of evaluation (our loop may use FMA); a particle sums <= 12 contacts,
    # a torque carries at most mu of that on the lever arm a, the virial sums all
    # contacts with branch vectors <= 2a.
    fscale = np.abs(ours["f"]).max()
    df = 2 * np.finfo(float).eps * KN * 2 * RADIUS
    ncontact = len(fn)
    assert np.abs(drop).max() > 1e-6 * fscale    # difference 1 matters here
    for name in ("gran/hooke/history", "granular"):
        other = results[name]
        np.testing.assert_allclose(other["f"], ours["f"] - drop, rtol=0, atol=12 * df, err_msg=name)
        expected = ours["torque"] - tdrop + (lever if name == "granular" else 0.0)
        np.testing.assert_allclose(other["torque"], expected, rtol=0, atol=12 * MU * RADIUS * df,
                                   err_msg=name)
        np.testing.assert_allclose(other["stress"], ours["stress"] - vdrop, rtol=0,
                                   atol=ncontact * 2 * RADIUS * df / length**3, err_msg=name)
    # difference 2 is visible at this precision (delta/2a ~ 1e-3)
    assert np.abs(lever).max() > 1e3 * 12 * MU * RADIUS * df


def test_sheared_sample_stress_history(tmp_path):
    """Simple shear at 200 /s for 2000 steps (strain 0.08; fix deform xy with the
    affine velocity profile to start), from the packing at rest, gammat = 0 so
    that difference 1 does not arise (the test force of a new contact is then
    the spring's, zero).  The stress tensor is compared every 100 steps."""
    rate, steps, length = 200.0, 2000, 0.012351412017007828
    series = {}
    for name, style in styles(0.0).items():
        log = tmp_path / f"log.{name.replace('/', '_')}"
        lmp = open_lammps(style, log, triclinic=True)
        lmp.commands_string(f"""
velocity all ramp vx 0 {rate * length!r} y 0 {length!r}
fix shear all deform 1 xy erate {rate} remap v
thermo_style custom step c_stress[1] c_stress[2] c_stress[3] c_stress[4] c_stress[5] c_stress[6]
thermo_modify format float %.17g
thermo 100
""")
        if name == "ours":
            lmp.command("compute contact all pair/local p2 p3 p4 p5 p7")
            lmp.command("compute ids all property/local patom1 patom2")
        lmp.command(f"run {steps}")
        if name == "ours":
            from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

            local = lmp.numpy.extract_compute("contact", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY).copy()
            ids = lmp.numpy.extract_compute("ids", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY).astype(int)
            x = per_atom(lmp, "x")
            box = lmp.extract_box()
            overlaps, ft, slid = local[:, 0], local[:, 1:4], int(local[:, 4].sum())
        lmp.close()
        table = thermo(log.read_text())
        series[name] = np.stack([table[f"c_stress[{k}]"] for k in range(1, 7)], axis=1)
    ours = series["ours"]
    scale = np.abs(ours).max()
    # the shear loads the packing: pressure x4, shear stress -1.2e5 Pa, contacts sliding
    assert np.abs(ours[-1, 3]) > 0.3 * np.abs(ours[-1, :3]).mean()
    assert slid > 20

    # gran/hooke/history: only difference 3.  Relative velocities of touching surfaces
    # stay below v ~ 1 m/s (0.4 m/s affine across a contact plus fluctuations), so n
    # turns by at most theta = v dt/d = 1e-4 per step and a spring loses at most
    # theta^2/2 = 5e-9 of its length per step, 1e-5 over the run; f_t carries less than
    # a tenth of the stress: 1e-6 of |P| bounds the difference (measured 1e-8).
    np.testing.assert_allclose(series["gran/hooke/history"], ours, rtol=0, atol=1e-6 * scale)

    # granular: difference 2.  Each contact's torque is smaller by delta/2a of its
    # f_t term; the rotations, and through them the springs, respond in proportion,
    # so each f_t changes by ~ its delta/2a and the stress by at most
    # <delta/2a>_ft * sum_c |r_c| |f_t,c| / V (f_t-weighted mean of delta/2a, 7e-3
    # here; the bound is 3e-3 of |P|, the measured difference 8e-4).
    xy = box[2]
    r = x[ids[:, 0] - 1] - x[ids[:, 1] - 1]    # minimum image in the sheared box
    r[:, 0] -= xy * np.round(r[:, 1] / length)
    for k in range(3):
        r[:, k] -= length * np.round(r[:, k] / length)
    size = np.linalg.norm(ft, axis=1)
    assert np.linalg.norm(r, axis=1).max() < 2 * RADIUS    # real contact vectors
    lever = (size * overlaps).sum() / size.sum() / (2 * RADIUS)
    assert 1e-3 < lever < 2e-2
    bound = lever * (np.linalg.norm(r, axis=1) * size).sum() / length**3
    np.testing.assert_allclose(series["granular"], ours, rtol=0, atol=bound)
    # ... and the difference is really there, so this comparison has a meaning
    assert np.abs(series["granular"] - ours).max() > 1e-2 * bound
