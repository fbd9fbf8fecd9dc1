"""Drivers that evaluate batches of designs on the model a study hands them: pymoo's NSGA-II
(:mod:`.nsga2`, its state between generations in :mod:`.nsga2_state`), the full-factorial
sweep (:mod:`.sweep`), the batched-driver base both stand on (:mod:`.base`) and where each
variable sits in a design's vector (:mod:`.layout`), the spread of a population over MPI
ranks (:mod:`.mpi`), Pareto sets and hypervolumes (:mod:`.pareto`). Imports recorders and
physics constants, never components."""
