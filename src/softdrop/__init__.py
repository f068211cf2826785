"""softdrop: stationary liquid droplets on soft elastic substrates.

Axisymmetric sharp-interface model (neo-Hookean substrate, nearly incompressible
liquid, constant surface tensions, pinned contact line) relaxed by a
Kelvin–Voigt gradient flow with P2 finite elements (DOLFINx).

Units used throughout: lengths in µm, moduli in kPa, surface tensions in mN/m,
energies in fJ (1e-15 J).  Any other consistent unit system works as well.
"""

__version__ = "0.1.0"
