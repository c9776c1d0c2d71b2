"""Two-sphere normal collision: contact duration and restitution (paper section 2.1).

tc = pi/omega, omega = sqrt(k/m_ij - eta0^2), eta0 = gamma0/(2 m_ij), r = exp(-eta0 tc).
With k = 1e5 N/m, a = 1 mm, rho = 2000 kg/m^3, gamma0 = 0.1 kg/s: tc = 2.039e-5 s, r = 0.784.
"""
import math

import numpy as np
import pytest

from lammps_run import DENSITY, KN, RADIUS, two_sphere_script


def sphere_mass(radius):
    return DENSITY * 4.0 / 3.0 * math.pi * radius**3


def collide(lmp, radius2, gamma0, dt, v0=0.01):
    """Head-on collision; returns (contact duration, restitution) measured from
    the first and last step with overlap, interpolated linearly in time."""
    gap = 1e-7  # start just apart
    x2 = RADIUS + radius2 + gap
    script = two_sphere_script(x2, radius2=radius2, coeffs=f"kn {KN} gamman {gamma0}",
                               v1=(v0 / 2, 0, 0), v2=(-v0 / 2, 0, 0), dt=dt)
    lmp.commands_string(script)
    lmp.command("run 0")
    steps = int(4e-5 / dt)
    t, overlap, vrel = [], [], []
    for n in range(steps):
        lmp.command("run 1 pre no post no")
        x = lmp.numpy.extract_atom("x")
        v = lmp.numpy.extract_atom("v")
        t.append((n + 1) * dt)
        overlap.append(RADIUS + radius2 - (x[1, 0] - x[0, 0]))
        vrel.append(v[1, 0] - v[0, 0])
    t, overlap, vrel = map(np.asarray, (t, overlap, vrel))
    inside = np.nonzero(overlap > 0)[0]
    first, last = inside[0], inside[-1]
    # linear interpolation of the zero crossings of the overlap
    t_in = t[first - 1] + dt * (-overlap[first - 1]) / (overlap[first] - overlap[first - 1])
    t_out = t[last] + dt * overlap[last] / (overlap[last] - overlap[last + 1])
    restitution = vrel[last + 2] / vrel[0] * -1.0
    return t_out - t_in, restitution


@pytest.mark.parametrize("radius2", [RADIUS, 0.6 * RADIUS])
@pytest.mark.parametrize("gamma0", [0.0, 0.1])
def test_contact_duration_and_restitution(lmp, radius2, gamma0):
    m1, m2 = sphere_mass(RADIUS), sphere_mass(radius2)
    mij = m1 * m2 / (m1 + m2)
    eta0 = gamma0 / (2 * mij)
    omega = math.sqrt(KN / mij - eta0**2)
    tc = math.pi / omega
    r = math.exp(-eta0 * tc)
    if radius2 == RADIUS:
        # the paper's numbers (sections 2.1 and 3.2, 4 significant digits)
        assert tc == pytest.approx(2.039e-5 if gamma0 else 2.0333e-5, rel=3e-4)
        if gamma0:
            assert r == pytest.approx(0.784, abs=5e-4)
    dt = tc / 200
    duration, restitution = collide(lmp, radius2, gamma0, dt)
    # Elastic: velocity Verlet is second order; after linear interpolation of
    # the overlap zero crossings the edge error is far below 2% of dt, and the
    # rebound speed is exact to O((omega dt)^2) = 2.5e-4, of which we allow 1%.
    # Damped, two first-order terms, derived:
    # - LAMMPS feeds the dashpot the half-step velocity v(t - dt/2) ~ v - a dt/2,
    #   so m x'' (1 - eta0 dt) = -k x - gamma0 x': omega0^2 and eta0 both grow
    #   by (1 + eta0 dt), hence dtc/tc = -(omega0/omega)^2 eta0 dt/2 and
    #   d ln r = ln r eta0 dt/2;
    # - the dashpot force jumps to gamma0 v at the contact's edges, and the step
    #   that straddles an edge applies it for the whole step instead of the part
    #   in contact: an impulse error <= gamma0 v dt, i.e. 2 eta0 dt of m_ij v at
    #   the entry (v0) and at the exit (r v0).  The crossing times come from the
    #   free flight before the entry and one curved step at the exit: O(dt^2).
    # The duration gets twice its lag term; the restitution both terms, at their bounds.
    wdt = omega * dt
    lag = (KN / mij) / omega**2 * eta0 * dt / 2
    assert duration == pytest.approx(tc * (1 - lag), abs=0.02 * dt + lag * tc)
    edges = 2 * eta0 * dt * (1 + r)
    assert restitution == pytest.approx(r, abs=edges + r * abs(math.log(r)) * eta0 * dt / 2
                                        + 0.01 * wdt**2)
