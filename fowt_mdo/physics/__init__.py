"""The physics of one design, as pure numpy functions with a leading design axis.

No OpenMDAO and no run files here: waves and spectra, rigid bodies, the NREL 5 MW turbine,
the platform's masses, hydrostatics, the steady offset, the frequency-domain dynamics, the
constraints and figures of merit; :mod:`.mooring` (line types, the catenary, the system at
an offset) and :mod:`.hydrodynamics` (the cylinder solver and the BEM backend). Imports
only :mod:`fowt_mdo.constants` and :mod:`fowt_mdo.data` from the package.
"""
