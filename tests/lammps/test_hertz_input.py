"""pair_style gran/hertz/stickslip: bad coefficients stop with an error that
names the argument (as gran/hooke/stickslip's, test_input_errors.py), and
write_data writes the coefficients in the positional order of pair_coeff
(doc/pair_gran_hertz_stickslip.rst, "Restart, data files"), read back as
they were written."""
import pytest

from lammps_run import lammps_error, run_lammps, two_sphere_script

STYLE = "pair_style gran/hertz/stickslip"
PREFIX = "pair_coeff gran/hertz/stickslip:"


def script(coeffs):
    return two_sphere_script(1.9e-3, coeffs=coeffs).replace("pair_style gran/hooke/stickslip", STYLE)


@pytest.mark.parametrize("coeffs,message", [
    ("kn 2e8 kt 1e8 mu 0.3", "keyword e is required"),
    ("kn 2e8 e 1.5", "e = 1.5 must be in [0.01, 1]"),
    # below e = 0.01 Tsuji's alpha(e) is within 1 % of the limit where spheres never separate
    ("kn 2e8 e 0.005", "e = 0.005 must be in [0.01, 1]"),
    ("kn -2e8 e 0.9", "kn must be finite and >= 0, got '-2e8'"),
    ("kn 2e8 e 0.9 gamman 0.1", "unknown keyword 'gamman' (expected kn, e, kt, xgammat, mus, mud, mu, cutoff)"),
    ("kn 2e8 e 0.9 mus 0.2 mud 0.3", "mud = 0.3 must not exceed mus = 0.2"),
    ("2e8 0.9 1e8 0.05 0.3", "expected 6 values (kn e kt xgammat mus mud)"),
    ("kn 2e8 e nine", "e must be a number, got 'nine'")])
def test_bad_coefficients_are_named(tmp_path, coeffs, message):
    line = lammps_error(script(coeffs) + "run 0\n", tmp_path)
    assert PREFIX in line and message in line


def test_write_data_writes_the_positional_order(tmp_path):
    given = ["2e8", "0.9", "1e8", "0.05", "0.3", "0.2"]
    run_lammps(script(" ".join(given)) + "run 0\nwrite_data out.data pair ij\n", tmp_path)
    rows = (tmp_path / "out.data").read_text().split("PairIJ Coeffs")[1].strip().splitlines()[2:5]
    # two types: pairs 1 1, 1 2, 2 2, each "I J kn e kt xgammat mus mud" at full precision
    for row in rows:
        values = row.split("#")[0].split()[2:]
        assert [float(v) for v in values] == [float(v) for v in given], row
