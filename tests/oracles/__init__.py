"""Independent formulations kept only to test the product's code against (never imported
by the product): the numpy catenary that the compiled per-line kernel repeats
(``catenary_numpy``), the numpy formulations of the cylinder solver's compiled kernels
(``hydro_numpy``), the single-hull formulation of the cylinder solver
(``cylinder_single_hull``) and its mode functions from scipy (``modes_scipy``)."""
