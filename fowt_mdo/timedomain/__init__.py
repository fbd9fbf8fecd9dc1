"""Time-domain simulation of one design (issue 14, stage 1).

A layer above :mod:`fowt_mdo.physics` (it reuses its hydrodynamics, drag geometry, wave
spectra, rotor and mooring) and below :mod:`fowt_mdo.study`:

- :mod:`.retardation`: added mass at infinite frequency, the retardation kernel of the
  radiation damping and its state-space fit (Cummins 1962, Ogilvie 1964);
- :mod:`.excitation`: seeded irregular waves, the exciting force and the wave kinematics
  at the drag strips, from the spectrum and the design's excitation ``X(w)``;
- :mod:`.simulate`: the Cummins equation of surge, heave and pitch, integrated with RK4,
  with nonlinear Morison drag, the rotor's thrust and damping, and a linear mooring spring
  or MoorDyn;
- :mod:`.moordyn_lines`: the MoorDyn model of the quasi-static mooring (same line type,
  unstretched length, anchors and fairleads), its statics and its coupling at the fairleads.
"""
