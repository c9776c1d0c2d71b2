"""Invalid input to pair_style gran/hooke/stickslip fails with an error that names the problem.

Each case runs the lmp executable on a two-sphere script (lammps_run.two_sphere_script)
and checks LAMMPS' ERROR line: it must come from our style (its prefix) and name
the offending argument and value, so that a user can fix the input from the
message alone.
"""
import math

import pytest

from lammps_run import DENSITY, RADIUS, lammps_error, two_sphere_script

COEFF = "pair_coeff gran/hooke/stickslip:"
GOOD = "kn 1e5 gamman 0.1 kt 2e4 gammat 0.05 mus 0.5 mud 0.3"
X2 = 1.9 * RADIUS    # the spheres overlap, so a run has a contact to evaluate


def error_of(tmp_path, coeffs=GOOD, style="pair_style gran/hooke/stickslip", body=None):
    script = body if body is not None else two_sphere_script(X2, coeffs=coeffs)
    script = script.replace("pair_style gran/hooke/stickslip", style) + "\nrun 0\n"
    return lammps_error(script, tmp_path)


@pytest.mark.parametrize("name", ["kn", "gamman", "kt", "gammat", "mus", "mud"])
def test_negative_keyword_value(tmp_path, name):
    coeffs = GOOD.replace(f"{name} ", f"{name} -")    # each name occurs once in GOOD
    line = error_of(tmp_path, coeffs)
    assert COEFF in line
    assert f"{name} must be finite and >= 0" in line and "got '-" in line


@pytest.mark.parametrize("position,name", [(0, "kn"), (1, "gamman"), (2, "kt"), (3, "gammat"),
                                           (4, "mus"), (5, "mud")])
def test_negative_positional_value(tmp_path, position, name):
    values = ["1e5", "0.1", "2e4", "0.05", "0.5", "0.3"]
    values[position] = "-" + values[position]
    line = error_of(tmp_path, " ".join(values))
    assert COEFF in line and f"{name} must be finite and >= 0, got '{values[position]}'" in line


def test_dynamic_friction_above_static(tmp_path):
    line = error_of(tmp_path, "kn 1e5 kt 2e4 mus 0.3 mud 0.5")
    assert COEFF in line and "mud = 0.5 must not exceed mus = 0.3" in line


@pytest.mark.parametrize("coeffs,name,value", [("kn 1e5 kt stiff mu 0.5", "kt", "stiff"),
                                               ("1e5 0.1 2e4 0.05 half 0.3", "mus", "half")])
def test_non_numeric_value(tmp_path, coeffs, name, value):
    line = error_of(tmp_path, coeffs)
    assert COEFF in line and f"{name} must be a number, got '{value}'" in line


def test_unknown_keyword(tmp_path):
    line = error_of(tmp_path, "kn 1e5 kt 2e4 friction 0.5")
    assert COEFF in line and "unknown keyword 'friction'" in line


def test_keyword_without_value(tmp_path):
    line = error_of(tmp_path, "kn 1e5 kt")
    assert COEFF in line and "keyword 'kt' needs a value" in line


def test_missing_kn(tmp_path):
    line = error_of(tmp_path, "kt 2e4 mu 0.5")
    assert COEFF in line and "kn is required" in line


@pytest.mark.parametrize("values", ["1e5 0.1 2e4 0.05 0.5", "1e5 0.1 2e4 0.05 0.5 0.3 0.1"])
def test_wrong_number_of_positional_values(tmp_path, values):
    line = error_of(tmp_path, values)
    assert COEFF in line and "expected 6 values" in line
    assert f"got {len(values.split())} values" in line


def test_pair_style_takes_at_most_a_cutoff(tmp_path):
    line = error_of(tmp_path / "two", style="pair_style gran/hooke/stickslip 0.003 5")
    assert "pair_style gran/hooke/stickslip: unexpected argument '5'" in line
    for value in ("big", "1e400", "0", "-1e-3"):
        line = error_of(tmp_path / value, style=f"pair_style gran/hooke/stickslip {value}")
        assert f"global cutoff must be finite and > 0, got '{value}'" in line


def test_a_cutoff_below_the_radii_stops_at_setup(tmp_path):
    # a global cutoff of 1 mm cannot hold two 1 mm spheres (sum 2 mm)
    line = error_of(tmp_path, style="pair_style gran/hooke/stickslip 0.001")
    assert "at step 0 particle 1 of type 1 has radius 0.001" in line
    assert "exceeds the cutoff 0.001 of types 1 1" in line


def test_atom_style_without_radius(tmp_path):
    body = f"""
units si
atom_style atomic
boundary f f f
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {X2} 0 0
mass 1 {DENSITY * 4 / 3 * math.pi * RADIUS**3}
comm_modify vel yes
pair_style gran/hooke/stickslip
pair_coeff * * {GOOD}
"""
    line = error_of(tmp_path, body=body)
    assert "pair_style gran/hooke/stickslip requires per-atom radius and mass" in line
    assert "atom_style sphere" in line


def test_missing_comm_modify_vel(tmp_path):
    body = two_sphere_script(X2, coeffs=GOOD).replace("comm_modify vel yes", "")
    line = error_of(tmp_path, body=body)
    assert "gran/hooke/stickslip" in line and "comm_modify vel yes" in line


def test_unset_type_pair_that_cannot_be_mixed(tmp_path):
    # Types 1 and 2 exist; only 1 1 is set, so 1 2 cannot be mixed (2 2 is missing).
    # LAMMPS' Pair::init() (not virtual, both versions) stops at the unset I,I before
    # any style code runs, with its own message that names no type pair; the style's
    # own "pair_coeff for types I J is not set and cannot be mixed" in init_one() is
    # therefore unreachable.  We check that the run is refused with LAMMPS' message.
    body = two_sphere_script(X2, coeffs=GOOD).replace("pair_coeff * *", "pair_coeff 1 1")
    line = error_of(tmp_path, body=body)
    assert "All pair coeffs are not set" in line


def test_valid_input_runs(tmp_path):
    # the control case: the same script with good coefficients raises no error,
    # so every failure above is caused by its one changed argument
    from lammps_run import run_lammps

    out = run_lammps(two_sphere_script(X2, coeffs=GOOD) + "\nrun 10\n", tmp_path)
    assert "gran/hooke/stickslip: model friction with tangential spring" in out


def test_coincident_particles_stop_with_a_clear_error(tmp_path):
    """Two particles at the same position have no contact normal (eq. 1 divides by
    |r_i - r_j|): the run stops naming both atoms instead of producing NaN."""
    from lammps_run import lammps_error, two_sphere_script
    line = lammps_error(two_sphere_script(0.0) + "run 1\n", tmp_path)
    assert "particles 1 and 2 are at the same position" in line


@pytest.mark.parametrize("coeffs,name,value", [
    ("1e5 0.1 2e4 0.01 1e400 0.3", "mus", "1e400"),    # overflows a double
    ("kn 1e400 kt 1e5 mu 0.5", "kn", "1e400"),
    ("kn 1e-310 mu 0.5 kt 1e4", "kn", "1e-310"),        # a denormal
    ("kn 1e5 cutoff 1e999", "cutoff", "1e999")])
def test_numbers_outside_the_range_of_a_double(tmp_path, coeffs, name, value):
    # strtod() reports these with ERANGE; std::stod threw an uncaught exception
    line = error_of(tmp_path, coeffs)
    assert COEFF in line and f"{name} must be a finite number within the normal range" in line
    assert f"got '{value}'" in line


@pytest.mark.parametrize("coeffs,message", [
    ("kn 1e5 cutoff 0", "cutoff must be > 0, got '0'"),
    ("kn 1e5 cutoff -2e-3", "cutoff must be finite and >= 0, got '-2e-3'"),
    ("1e5 0 0 0 0 0 cut 3e-3", "expected 6 values"),
    ("kn 1e5 cutoff", "keyword 'cutoff' needs a value")])
def test_bad_pair_cutoff(tmp_path, coeffs, message):
    line = error_of(tmp_path, coeffs)
    assert COEFF in line and message in line


def test_a_cutoff_larger_than_the_box(tmp_path):
    # the two-sphere box is 40 mm wide
    line = error_of(tmp_path, "kn 1e5 cutoff 2e4")
    assert "cutoff 20000 of types 1 1 exceeds the largest box length 0.04" in line
