"""Independent formulations kept only to test the product's code against (never imported
by the product): the numpy catenary that the compiled per-line kernel repeats."""
