"""granwave modulus (examples/packing/in.modulus) and granwave.network on LAMMPS packings.

FCC through the same pipeline: a periodic FCC crystal written by LAMMPS (contact dump,
atoms dump, restart) gives eq. 10 from its contacts and the relaxed moduli of the strain
test. References from the geometry (z along a cube axis, contact distance d_c, each
particle an inversion centre, so that a homogeneous strain moves every particle affinely
and the relaxed moduli equal the affine ones): M_zz = sqrt(2) kn/d_c, G_xz = kn/(sqrt(2) d_c).
Eq. 10 leaves out the pre-stress: the contact force f on a turning and stretching branch
adds terms of relative size p/M (p/G for the shear), so those are the tolerances.
"""
import math
import os
import subprocess
import sys

import pytest

from helpers import fcc_block_script
from lammps_run import PLUGIN, REPO, run_lammps

from granwave import network
from granwave.pack import read_metadata

RADIUS, DENSITY, KN = 1e-3, 2000.0, 1e5
MODULUS_DECK = REPO / "examples" / "packing" / "in.modulus"


def _modulus(directory, *args):
    cmd = [sys.executable, "-m", "granwave", "modulus", str(directory), "--deck", str(MODULUS_DECK),
           "--plugin", PLUGIN, *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))


@pytest.fixture(scope="module")
def fcc(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fcc_modulus")
    overlap = 1e-3
    dc = 2 * RADIUS * (1 - overlap)
    script = fcc_block_script(f"{KN} 0 0 0 0 0", eps=overlap, radius=RADIUS, density=DENSITY) + f"""
compute pl all pair/local force p2 cutoff radius
compute pairs all property/local patom1 patom2 cutoff radius
compute pvir all pressure NULL virial
fix integrate all nve/sphere
timestep 1e-7
dump contacts all local 1 contacts.dump c_pairs[1] c_pairs[2] c_pl[1] c_pl[2]
dump_modify contacts format float %.17g
thermo_style custom step c_pvir
run 0 post no
undump contacts
# the pressure stored now: a compute in a variable after write_restart's init is not current (29 Sep 2021)
variable p0 equal $(c_pvir:%.10g)
write_dump all custom atoms.dump id type radius mass x y z modify format float %.17g
write_restart periodic.restart
print \"\"\"law linear
pair_style gran/hooke/stickslip
n $(atoms)
diameter {2 * RADIUS}
d_max {2 * RADIUS}
density {DENSITY}
kn {KN}
kt 0
mus 0
dt 1e-7
pressure ${{p0}}
rho_bulk $(mass(all)/vol:%.17g)
lx $(lx:%.17g)
ly $(ly:%.17g)
lz $(lz:%.17g)\"\"\" file packing.txt screen no
"""
    run_lammps(script, tmp)
    return tmp, dc


def test_fcc_affine_from_its_contact_dump(fcc):
    tmp, dc = fcc
    aff = network.affine_of_packing(tmp)
    assert aff.contacts == 6 * 32  # 12 contacts per particle, each pair once
    # closed forms of the module docstring; the contact dump's 17 digits and a sum of 192 terms
    assert aff.M_zz == pytest.approx(math.sqrt(2) * KN / dc, rel=1e-12)
    assert aff.G_xz == pytest.approx(KN / (math.sqrt(2) * dc), rel=1e-12)
    m = DENSITY * 4 / 3 * math.pi * RADIUS**3
    assert aff.v_p == pytest.approx(dc * math.sqrt(KN / m), rel=1e-12)


def test_fcc_relaxed_equals_affine(fcc):
    tmp, dc = fcc
    proc = _modulus(tmp)
    assert proc.returncode == 0, proc.stderr
    res = read_metadata(tmp / "modulus.txt")
    p = float(read_metadata(tmp / "packing.txt")["pressure"])
    M, G = math.sqrt(2) * KN / dc, KN / (math.sqrt(2) * dc)
    assert float(res["M_zz"]) == pytest.approx(M, rel=p / M)
    assert float(res["G_xz"]) == pytest.approx(G, rel=p / G)


@pytest.fixture(scope="module", params=["linear", "hertz"])
def disordered(request, tmp_path_factory):
    law = request.param
    tmp = tmp_path_factory.mktemp(f"modulus_{law}")
    coeffs = ["--kn", "1e5", "--kt", "2e4"] if law == "linear" else ["--kn", "2e8", "--kt", "1e8"]
    cmd = [sys.executable, "-m", "granwave", "pack", "--out", str(tmp), "--deck",
           str(REPO / "examples" / "packing" / "in.pack"), "--plugin", PLUGIN, "--law", law, "--n", "300",
           "--aspect", "3", "--mus", "0.4", "--mud", "0.3", "--mu-prep", "0", "--dist", "uniform",
           "--spread", "0.1", *coeffs]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert proc.returncode == 0, proc.stderr
    return tmp


def test_disordered_relaxed_below_affine(disordered):
    # the affine field is one trial displacement of the relaxation: the relaxed modulus is at most
    # the affine one, up to the pre-stress that eq. 10 leaves out (relative size p/M)
    proc = _modulus(disordered)
    assert proc.returncode == 0, proc.stderr
    res = read_metadata(disordered / "modulus.txt")
    p = float(read_metadata(disordered / "packing.txt")["pressure"])
    for key in ("M_zz", "G_xz"):
        relaxed, aff = float(res[key]), float(res["affine_" + key])
        assert 0 < relaxed <= aff * (1 + p / relaxed), key


def test_nonlinear_strain_refused(disordered):
    # a strain step of 3 % opens contacts whose overlap is ~0.2 % of d: M at eps and 2 eps part
    proc = _modulus(disordered, "--eps", "3e-2", "--mode", "zz")
    assert proc.returncode == 1
    assert "not the linear response, lower --eps" in proc.stderr
