"""gran/hertz/stickslip's Tsuji damping gives the restitution e it is set for,
at every impact speed (doc/pair_gran_hertz_stickslip.rst, "Normal force").

A head-on collision with eta = alpha sqrt(m_ij kn a) is, in x = delta/delta_0,
delta_0 = (m_ij v^2/(kn sqrt(R_ij)))^(2/5) and time in delta_0/v,
x'' = -x^(3/2) - alpha x^(1/4) x' with x(0) = 0, x'(0) = 1, for every v; e is
-x' when x returns to 0.  The reference alpha(e) here is that equation solved
by scipy's Dormand-Prince integrator (not our C++ integrator), and the
restitution is measured on LAMMPS' velocity Verlet.
"""
import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from helpers import lammps_tsuji_alpha, reported_tsuji_alpha
from lammps_run import MASS, RADIUS, run_lammps, two_sphere_script

KN = 2e8            # N/m^2
REFF = RADIUS / 2   # R_ij of equal spheres
MIJ = MASS / 2      # m_ij


def reference_restitution(alpha):
    """e(alpha) of x'' = -x^(3/2) - alpha x^(1/4) x' (DOP853, rtol 1e-12)."""
    def rhs(_, y):
        x = max(y[0], 0.0)
        return [y[1], -x**1.5 - alpha * x**0.25 * y[1]]

    def back(_, y):
        return y[0]
    back.terminal, back.direction = True, -1
    sol = solve_ivp(rhs, [0, 100], [0.0, 1.0], events=back, method="DOP853", rtol=1e-12, atol=1e-14)
    return -sol.y_events[0][0][1] if len(sol.y_events[0]) else 0.0


def reference_alpha(e):
    return brentq(lambda a: reference_restitution(a) - e, 0.0, 2.0, xtol=1e-14)


def collide(tmp_path, e, v, steps_per_t0):
    """Relative exit speed / approach speed of a head-on collision at speed v,
    dt = t0/steps_per_t0 with t0 = delta_0/v, entering at a gap of 0.37 v dt."""
    t0 = (MIJ * v * v / (KN * math.sqrt(REFF)))**0.4 / v
    dt = t0 / steps_per_t0
    gap = 0.37 * v * dt
    script = two_sphere_script(2 * RADIUS + gap, coeffs=f"kn {KN!r} e {e!r}", v1=(v / 2, 0, 0),
                               v2=(-v / 2, 0, 0), dt=dt)
    script = script.replace("pair_style gran/hooke/stickslip", "pair_style gran/hertz/stickslip")
    # the undamped contact lasts 2.94 t0 (delta_max = 1.09 delta_0), damped ones less
    script += f"run {int(6 * steps_per_t0)}\nprint \"exit $(vx[2]:%.17g) $(vx[1]:%.17g)\"\n"
    log = run_lammps(script, tmp_path)
    v2, v1 = map(float, re.findall(r"^exit (\S+) (\S+)", log, re.M)[-1])
    return (v2 - v1) / v, log


@pytest.mark.parametrize("e", [0.3, 0.8, 0.95])
def test_restitution_is_the_set_value_at_speeds_a_decade_apart(tmp_path, e):
    fast, _ = collide(tmp_path / "fast", e, 0.5, 300)
    measured = {}
    for n in (300, 600, 1200, 2400):
        measured[n], log = collide(tmp_path / f"n{n}", e, 0.05, n)
    # the same discrete map in the scaled variables: equal to round-off (1,800
    # steps of a few operations, 16 eps each is generous)
    assert measured[300] == pytest.approx(fast, abs=1800 * 16 * np.finfo(float).eps)
    # Verlet's error here: a first-order term (it halves with dt: 1.9-2.0 at
    # e = 0.3) plus a part of either sign from where in a step the contact
    # begins and ends.  For a first-order term |e(h) - e| = |e(h) - e(2h)|; twice
    # the larger of the last two halvings' changes covers the phase part too,
    # plus the 1e-11 of the style's alpha(e).
    bound = 2 * max(abs(measured[2400] - measured[1200]), abs(measured[1200] - measured[600])) + 1e-10
    assert abs(measured[2400] - e) <= bound, (measured, bound)
    # alpha is that of the equation above, solved by another integrator: both
    # solve e(alpha) to 1e-10 or better, and |de/dalpha| >= 1 for e >= 0.3
    assert reported_tsuji_alpha(log) == pytest.approx(reference_alpha(e), abs=2e-10)
    print(f"e = {e}: restitution {[f'{measured[n]:.9f}' for n in measured]} (v = 0.05, dt = t0/300..2400), "
          f"{fast:.9f} (v = 0.5), bound {bound:.2g}, alpha {reported_tsuji_alpha(log):.12f}")


def test_lammps_polynomial_gives_other_restitutions():
    """The documented difference from pair_style granular's tsuji: its
    polynomial alpha(e) gives a restitution of 0.853 for e = 0.8 (in
    m_ij delta'' = ... with eta = alpha sqrt(m_ij kn a), as both styles write it)."""
    e = 0.8
    poly = lammps_tsuji_alpha(e)
    assert reference_restitution(poly) == pytest.approx(0.853, abs=5e-4)
    # about sqrt(2) too little damping: the polynomial fits a mass twice m_ij
    assert reference_alpha(e) / poly == pytest.approx(math.sqrt(2), rel=0.01)
