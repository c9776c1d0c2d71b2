"""Numbers printed in Mouraille & Luding, J. Stat. Mech. (2006) P07023, defined once.

Each constant is a number as the paper prints it, with the section, figure
or equation it comes from; SI units, or the ratio the name and comment give
(``_OVER_``, ``_L0`` = in units of the layer spacing l0, z/l0 positions).
The one derived value (PARTICLE_MASS) is marked so. Measured values and the
package's theory never come from here: the report prints these beside them.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping, Tuple

import numpy as np

# --- section 2.2, model system ------------------------------------------------
RADIUS = 1e-3                  # m, a = d/2 = 0.001 m
MATERIAL_DENSITY = 2e3         # kg/m^3, rho0 = 2 x 10^3
NORMAL_STIFFNESS = 1e5         # N/m, k = 10^5
#: kg, m = rho0 (4/3) pi a^3 (the formula is printed, the value 8.3776e-6 is derived)
PARTICLE_MASS = MATERIAL_DENSITY * 4.0 / 3.0 * np.pi * RADIUS**3
N_PARTICLES = 3200             # N = 3200 (4 x 4 particles per layer)
N_LAYERS = 200                 # lz = 200 l0
COORDINATION_FCC = 12          # C = 12, the ordered packing
OVERLAP_OVER_DIAMETER = 1e-3   # delta/d ~ 10^-3 (section 3.6 writes delta/a = 10^-3)
MAX_EKIN_OVER_EPOT = 1e-7      # static (relaxed) when E_kin/E_pot < 10^-7 (criterion (A))
CONTACT_DURATION = 2.033e-5    # s, two-particle tc without damping (formulas of section 2.1)
MAX_TIMESTEP_OVER_TC = 1.0 / 50.0  # dt_MD < tc/50 (~ 4e-7 s)

# --- section 3.1, excitation ----------------------------------------------------
SOURCE_SHIFT_OVER_DIAMETER = 1e-4  # Delta z/d = 10^-4
FIG2_POSITIONS: Tuple[float, ...] = (10, 80, 150)  # z/l0 of the signals of figures 2 and 8

# --- section 3.2 and figure 3, damping ------------------------------------------
DAMPING_GAMMA0 = 0.1           # kg/s, gamma0 of figure 3 (left)
DAMPING_RESTITUTION = 0.78     # r at gamma0 = 0.1 kg/s (figure 3 caption)
DAMPING_CONTACT_DURATION = 2.039e-5  # s, tc at gamma0 = 0.1 kg/s (figure 3 caption)
DAMPING_TIMESCALE = 4.19e-5    # s, t_gamma = m_ij/gamma0 at gamma0 = 0.1 kg/s (figure 3 caption)
STRONGEST_DECAY_TGAMMA_OVER_TC = 2.0  # strongest decay at t_gamma ~ 2 tc (section 3.2)
FIG3_RIGHT_POSITIONS: Tuple[float, ...] = (10, 45, 80, 115, 150)  # z/l0, figure 3 (right)

# --- section 3.3, wave speeds (frictionless) ------------------------------------
VP1 = 216.0                    # m/s, Vp1 ~ 216, linear fit of the peak's z(t)
VS1 = 153.0                    # m/s, Vs1 ~ 153
VPZ = 218.5                    # m/s, Vpz from eq. 10 (218.50 in section 3.4)
VSZ = 154.5                    # m/s, Vsz from eq. 10 (154.50 in section 3.4)
CXXXX_OVER_CZZZZ = 1.25        # anisotropy of eq. 10 (end of section 3.3)
CZXZX_OVER_CYXYX = 2.0
CZZZZ_OVER_CZXZX = 2.0         # = (Vpz/Vsz)^2, also confirmed in [17]

# --- section 3.4, dispersion relation -------------------------------------------
OMEGA0_PZ = 309132.0           # 1/s, sine fit omega0 of the P wave along z
OMEGA0_SZ = 218437.0           # 1/s, of the S wave
V_OMEGA_PZ = 218.59            # m/s, omega0 l0/2 of the P fit
V_OMEGA_SZ = 154.45            # m/s, of the S fit
V_OMEGA_PZ_AT_20 = 208.0       # m/s, local P speed at z/l0 ~ 20 (figure 4), input of k(V)
WAVELENGTH_POSITIONS: Tuple[float, ...] = (10, 15, 20, 80, 150)  # z/l0
WAVELENGTH_VT_L0: Tuple[float, ...] = (8, 9, 10, 16, 19)  # lambda = V T / l0 at those z/l0
WAVELENGTH_VT_MARGIN_L0 = 1.0  # "with error-margin +-1"
WAVELENGTH_K_L0: Tuple[float, ...] = (8.3, 9.2, 10.1, 13.9, 17.0)  # 2 pi/(k l0), k(V) = (2/l0) arccos(V/V(k=0))
DISPERSION_SAMPLE_INTERVAL = 1e-6  # s, Delta t of the (t, z) data
DISPERSION_SAMPLES = 1200      # t_max = 1199 Delta t

# --- section 3.5, friction -------------------------------------------------------
FRICTION_KT_OVER_K: Tuple[float, ...] = (0.0, 0.2, 0.5, 1.0, 1.5, 2.0)  # parameter study (figure 6)
FRICTION_MU = 0.5              # mu_d = mu_s = mu
FRICTION_MU_SLIDING = 0.001    # "artificially low" mu at which contacts slide
FIG7_KT_OVER_K = 2.0           # the S wave of figure 7

# --- section 3.6, polydispersity -------------------------------------------------
POLYDISPERSITY_DA_OVER_DELTA: Tuple[float, ...] = (0.5, 1.0, 2.0)  # Delta a = delta/2, delta, 2 delta
POLYDISPERSITY_SIZE_VARIATION = 0.002  # 0.2 % of the radius at Delta a = 2 delta
COORDINATION_2DELTA = 9.975    # relaxed packing at Delta a = 2 delta (the relation sign is lost in the text)
CONTACT_LOSS_2DELTA = 0.17     # "a loss of 17 % of the contacts" vs C = 12
MAX_COORDINATION_OSCILLATION = 1e-4  # relative, "by less than 0.01 %" during the wave
MAX_SPEED_DISCREPANCY_2DELTA = 0.09  # linear theory vs simulation, "up to 9 %"

#: The run.json values of the paper's frictionless runs (section 2.2; kt = 0 in 3.3, 3.4).
RUN_PARAMETERS: Mapping[str, float] = MappingProxyType(
    {"a": RADIUS, "k": NORMAL_STIFFNESS, "m": PARTICLE_MASS, "kt": 0.0})

#: The report's paper column by mode, waves along z (sections 3.3, 3.4).
BY_MODE: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "P": MappingProxyType({"V_theory": VPZ, "V_1": VP1, "omega0": OMEGA0_PZ, "V_omega": V_OMEGA_PZ}),
    "S": MappingProxyType({"V_theory": VSZ, "V_1": VS1, "omega0": OMEGA0_SZ, "V_omega": V_OMEGA_SZ}),
})
