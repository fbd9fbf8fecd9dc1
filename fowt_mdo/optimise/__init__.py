"""Drivers that evaluate batches of designs on the model a study hands them: pymoo's NSGA-II
(:mod:`.nsga2`), the full-factorial sweep (:mod:`.sweep`), their shared machinery
(:mod:`.base`), the spread of a population over MPI ranks (:mod:`.mpi`), Pareto sets and
hypervolumes (:mod:`.pareto`). Imports recorders and physics constants, never components."""
