"""Print the numbers of a ``problems/*_slsqp.py`` script from an NSGA-II record.

::

    run_problem problems/tlp_10m.py --run-dir /tmp/tlp_10m      # NSGA-II, seed 1, 100 x 60
    python benchmarks/make_slsqp_bounds.py /tmp/tlp_10m/record.h5

prints the bounds (the medians of the record's Pareto set: displacement and largest static
+ 3 sigma tension), five starts from that set and the recorded NSGA-II design of least
acceleration within the bounds (:func:`fowt_mdo.study.gradient.bounds_from_record` says
how each is chosen), as the lines to paste into the script. NSGA-II is seeded, so the same
study and code give the same record and the same numbers.
"""

import argparse
import logging

from fowt_mdo.study.gradient import bounds_from_record

logger = logging.getLogger("make_slsqp_bounds")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("record", help="record.h5 of an NSGA-II run")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    b = bounds_from_record(args.record)
    logger.info("# from %s: %d evaluations (generation %d), %d on the Pareto set",
                args.record, b["cases"], b["last_generation"], b["front_size"])
    logger.info("DISPLACEMENT_T = %r  # median of the Pareto set's displacement [t]",
                b["displacement_t"])
    logger.info("TENSION_T = %r  # median of its largest static + 3 sigma tension [t]",
                b["tension_t"])
    logger.info("STARTS = (  # (radius m, draft m, pretension t), nearest the bounds first")
    for start in b["starts"]:
        logger.info("    %r,", start)
    logger.info(")")
    logger.info("BEST_NSGA2 = %r  # least acceleration within the bounds (None: no design)",
                b["best_nsga2"])


if __name__ == "__main__":
    main()
