"""granwave.law: a run's contact law and the linear stiffnesses its lattice theory takes."""
import math

import numpy as np
import pytest

from granwave import law
from granwave.run import read_run_metadata
from granwave.theory import theory

A = 1e-3
D = 2 * A
MASS = 2000 * 4 / 3 * math.pi * A**3
HERTZ = {"dt": 1e-6, "l0": D * (1 - 1e-3) / math.sqrt(2), "direction": "z", "polarisation": "z", "m": MASS,
         "a": A, "n_layers": 100, "mus": 0.5, "law": "hertz", "overlap": 1e-3, "hertz_kn": 2e9,
         "hertz_kt": 1e9, "e": 1, "xgammat": 0}


def hertz_force(kn, delta):
    """F = kn sqrt(R delta) delta, R = a/2 (doc/pair_gran_hertz_stickslip.rst)."""
    return kn * math.sqrt(A / 2 * delta) * delta


def test_tangent_stiffness_is_the_derivative_of_the_force():
    delta0 = 1e-3 * D
    kn, kt = law.hertz_tangent_stiffnesses(2e9, 1e9, A, delta0)
    # central difference: truncation F''' h^2/6 relative ~ (h/delta0)^2/16 = 6e-10 for h = 1e-4 delta0,
    # round-off eps F/h ~ 2e-12 relative
    h = 1e-4 * delta0
    numeric = (hertz_force(2e9, delta0 + h) - hertz_force(2e9, delta0 - h)) / (2 * h)
    assert kn == pytest.approx(numeric, rel=1e-8)
    # Mindlin: kt a0, a0 = sqrt(R delta0) = 3.1623e-5 m
    assert kt == pytest.approx(1e9 * math.sqrt(A / 2 * delta0), rel=1e-15)


def test_linearised_sets_the_tangent_stiffnesses_and_keeps_linear_runs():
    out = law.linearised(HERTZ)
    kn, kt = law.hertz_tangent_stiffnesses(2e9, 1e9, A, 1e-3 * D)
    assert (out["k"], out["kt"]) == (kn, kt)
    assert "k" not in HERTZ                      # the input is not modified
    assert law.linearised(out) == out            # applied twice: the same
    linear = {"k": 1e5, "kt": 0.0, "a": A}
    assert law.linearised(linear) == linear and law.law_of(linear) == "linear"


@pytest.mark.parametrize("change,message", [
    ({"law": "hooke"}, "law must be one of"),
    ({"overlap": None}, "no static overlap"),
    ({"k": 1e5}, "differs from the tangent stiffness"),
])
def test_linearised_errors(change, message):
    meta = {**HERTZ, **change}
    meta = {k: v for k, v in meta.items() if v is not None}
    with pytest.raises(ValueError, match=message):
        law.linearised(meta)


def test_theory_of_a_hertz_run_is_the_linear_lattice_at_the_tangent_stiffnesses():
    lin = {k: v for k, v in HERTZ.items() if k not in ("law", "hertz_kn", "hertz_kt", "e", "xgammat")}
    lin["k"], lin["kt"] = law.hertz_tangent_stiffnesses(2e9, 1e9, A, 1e-3 * D)
    for pol in ("z", "x"):
        h, l = theory({**HERTZ, "polarisation": pol}), theory({**lin, "polarisation": pol})
        assert h.v_long == l.v_long and h.omega0 == l.omega0
        np.testing.assert_array_equal(h.lattice_branches, l.lattice_branches)


def test_run_txt_of_a_hertz_run_gives_k(tmp_path):
    (tmp_path / "run.txt").write_text("".join(f"{k} {v}\n" for k, v in HERTZ.items()))
    meta, _ = read_run_metadata(str(tmp_path))
    assert meta["k"] == law.linearised(HERTZ)["k"] and meta["hertz_kn"] == 2e9


def test_static_pressure_of_the_paper_packing():
    # linear law, k = 1e5 N/m, delta/d = 1e-3: sigma0 = 2 sqrt(2) k delta/d_c^2 = 141.70 kPa
    # (tests/lammps/test_wave_experiment.py, SIGMA0)
    meta = {"law": "linear", "k": 1e5, "a": A, "overlap": 1e-3}
    assert law.static_pressure(meta) == pytest.approx(141.70e3, rel=1e-4)
    # Hertz: f0 = kn sqrt(R delta0) delta0 = 2e9 x 3.1623e-5 x 2e-6 = 0.12649 N
    assert law.static_contact_force(HERTZ) == pytest.approx(hertz_force(2e9, 1e-3 * D), rel=1e-15)
    assert law.static_pressure(HERTZ) == pytest.approx(2 * math.sqrt(2) * 0.126491 / (D * 0.999) ** 2, rel=1e-5)
