"""Shared fixtures (the thesis reference data) and the kind of every test (markers).

The thesis data are the copies shipped in ``fowt_mdo/data`` (see its README.md), read
through the loaders of :mod:`fowt_mdo.study.thesis_comparison`, the one place that reads them.

Markers, registered in pyproject.toml: ``unit`` (physics and numerical kernels, no
OpenMDAO problem), ``integration`` (the OpenMDAO model, recorder, driver, evaluate and
sweep pieces, in this process), ``end_to_end`` (console scripts, notebooks, MPI, crash
safety and real runs, mostly in subprocesses). ``pytest -m unit`` runs one kind.
"""

import os
import tempfile

import pandas as pd
import pytest

# With mpi4py installed (it is in the test extra) OpenMDAO initialises MPI in every
# om.Problem() built without a communicator, and fails ("cannot load MPI library") where no
# MPI library is installed. Outside mpirun the tests want neither; tests/test_mpi.py starts
# its own mpirun without this setting.
if not any(key in os.environ for key in ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE")):
    os.environ.setdefault("OPENMDAO_USE_MPI", "0")

# The key that seals NSGA-II checkpoints (fowt_mdo.optimise.checkpoint_seal): one for the
# whole session, outside the user's home, inherited by the runs the tests start.
os.environ.setdefault("FOWT_MDO_KEY", os.path.join(tempfile.mkdtemp(prefix="fowt_mdo_key_"),
                                                   "checkpoint.key"))

KINDS = ("unit", "integration", "end_to_end")
#: the kind of the tests of each module
MODULE_KIND = {
    "test_catenary": "unit", "test_layers": "unit", "test_dynamics": "unit", "test_hydro_analytic": "unit",
    "test_hydro_bem": "unit", "test_mooring": "unit", "test_platform": "unit",
    "test_waves_turbine": "unit", "test_rotor": "unit", "test_wall_elevation": "unit",
    "test_spectral_grid": "unit", "test_drag": "unit", "test_coupled_modes": "unit",
    "test_timedomain": "integration",
    "test_explorer_profile": "unit", "test_explorer_data": "integration",
    "test_explorer_browser": "end_to_end",
    "test_physics_switch": "integration", "test_partials": "integration",
    "test_totals": "integration", "test_slsqp": "integration", "test_polish": "end_to_end",
    "test_model": "integration", "test_evaluate_workers": "integration",
    "test_properties": "integration", "test_recorder": "integration",
    "test_resume": "integration", "test_sweep": "integration",
    "test_cli": "end_to_end", "test_checkpoint_seal": "end_to_end",
    "test_crash_safety": "end_to_end", "test_mpi": "end_to_end",
    "test_newcomer": "end_to_end", "test_notebooks": "end_to_end",
    "test_physical_guards": "end_to_end", "test_study_checks": "end_to_end",
}
#: tests whose kind differs from their module's: (module, test function) -> kind
TEST_KIND = {
    **{("test_sweep", name): "unit" for name in (
        "test_non_dominated_matches_brute_force", "test_non_dominated_ignores_non_finite_and_empty",
        "test_pareto_archive_of_a_stream_is_the_front_of_the_whole",
        "test_hypervolume_of_a_box_and_of_a_dominated_point", "test_restricted_grid")},
    ("test_sweep", "test_cli_sweep_end_to_end"): "end_to_end",
    ("test_sweep", "test_thesis_study_tiny"): "end_to_end",
    ("test_sweep", "test_thesis_study_on_two_workers_gives_the_same_results"): "end_to_end",
    ("test_evaluate_workers", "test_repeated_rows_reconstructs_every_row"): "unit",
    ("test_evaluate_workers", "test_cli_workers"): "end_to_end",
    ("test_model", "test_cli_reports_bad_rows_and_still_writes_the_good"): "end_to_end",
    ("test_model", "test_cli_missing_file_is_one_line"): "end_to_end",
    ("test_resume", "test_toy_sigkill_in_the_middle_of_a_write"): "end_to_end",
    ("test_resume", "test_real_run_killed_after_generation_1_resumes_to_the_same_pareto_set"):
        "end_to_end",
    ("test_resume", "test_record_written_before_the_physics_switch_resumes_as_the_thesis_physics"):
        "end_to_end",
    **{("test_study_checks", name): "integration" for name in (
        "test_every_field_of_a_study_has_a_bad_case", "test_each_bad_field_is_one_line_naming_it",
        "test_a_study_round_trips_through_its_specification",
        "test_an_unknown_field_in_a_stored_specification_is_named")},
}


def pytest_collection_modifyitems(config, items):
    """Give every test exactly one kind: its own marker, else TEST_KIND, else MODULE_KIND."""
    unknown = set()
    for item in items:
        if any(item.get_closest_marker(kind) for kind in KINDS):
            continue
        module = item.path.stem
        name = getattr(item, "originalname", item.name)
        kind = TEST_KIND.get((module, name), MODULE_KIND.get(module))
        if kind is None:
            unknown.add(module)
        else:
            item.add_marker(kind)
    if unknown:
        raise pytest.UsageError(f"tests of unknown kind in {', '.join(sorted(unknown))}: add "
                                "each module to MODULE_KIND in tests/conftest.py")


@pytest.fixture(scope="session")
def thesis_designs() -> pd.DataFrame:
    """The thesis's named designs (``fowt_mdo/data/thesis_designs.csv``)."""
    from fowt_mdo.study.thesis_comparison import reference_designs

    return reference_designs()


@pytest.fixture(scope="session")
def thesis_example() -> dict:
    """The thesis's worked example (``fowt_mdo/data/thesis_example.yaml``)."""
    from fowt_mdo.study.thesis_comparison import reference_example

    return reference_example()
