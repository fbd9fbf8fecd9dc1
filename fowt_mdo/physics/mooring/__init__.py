"""Mooring: line types from MoorPy's property scaling (:mod:`.lines`), the elastic catenary
with seabed contact (:mod:`.catenary`, compiled per line in :mod:`.catenary_kernel`), and
the eight-line system at zero offset and at an offset (:mod:`.system`, :mod:`.batch`)."""
