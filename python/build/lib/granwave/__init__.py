"""granwave: analysis of sound propagation in granular packings.

Implements the analysis of O. Mouraille and S. Luding, "Wave acceleration
and dispersion in simulations of sound propagation in granular materials",
J. Stat. Mech. (2006) P07023: readers for LAMMPS output (:mod:`granwave.io`),
dispersion relations (:mod:`granwave.dispersion`, section 3.4), wave-speed
tracking (:mod:`granwave.speed`, section 3.3), the micro-macro stiffness
tensor (:mod:`granwave.stiffness`, eq. 10), the exact FCC lattice dynamics
with rotations (:mod:`granwave.lattice`), a 1D chain integrator
(:mod:`granwave.chain`) and the run report (:mod:`granwave.report`).
Modules are imported on use; matplotlib is needed only for plotting.
"""

__version__ = "0.1.0"
