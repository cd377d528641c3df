"""Shared fixtures and the two test tiers. The persistent compilation cache is on for the test suite
(see mjxgait.cache).

``make test`` is the fast tier (``-m "not slow"``: every module's semantics at tiny budgets, a few
minutes on 2 cores from a cold cache); ``make test-all`` runs everything (notebooks, MJX on the CPU,
subprocesses, the wheel, Ray). A test is slow when it is marked ``@pytest.mark.slow`` or listed
here: :data:`SLOW_FILES` whole, :data:`SLOW_TESTS` by name (each took more than a few seconds on
2 cores, mostly compiling a physics rollout of its own).
"""

import os

import pytest

os.environ.setdefault("XLA_FLAGS", "--xla_force_host_platform_device_count=1")

from mjxgait import cache  # noqa: E402

cache.enable()

#: whole files that belong to ``make test-all`` only
SLOW_FILES = {
    "test_notebooks.py",  # Jupyter kernels
    "test_packaging.py",  # builds and installs the wheel
    "test_cluster.py",  # Ray and jax.distributed processes
    "test_devices.py",  # a 2-device subprocess
    "test_bench.py",  # benchmark rows
    "test_sim.py",  # MJX and native rollouts of every robot
    "test_golden.py",  # seed-0 runs on both backends
    "test_servo.py",  # servo step responses on every robot
}

#: single tests that compile a physics rollout of their own (file::name)
SLOW_TESTS: set[str] = {
    "tests/test_checkpoint.py::test_chunked_runs_equal_one_compiled_call",
    "tests/test_checkpoint.py::test_sigkill_then_resume_gives_the_uninterrupted_result",
    "tests/test_cli.py::test_compare_writes_the_table_and_the_plot",
    "tests/test_cli.py::test_sweep_runs_each_cell_once_and_tabulates",
    "tests/test_cli.py::test_run_writes_a_complete_folder",
    "tests/test_cli.py::test_resume_finishes_an_interrupted_run",
    "tests/test_cli.py::test_rerun_from_config_toml_gives_the_same_numbers",
    "tests/test_cli.py::test_report_redraws_from_the_folder",
    "tests/test_comparison.py::test_compare_at_equal_budgets",
    "tests/test_experiments.py::test_rong2009_optimises_beats_random_search_and_its_best_is_reproducible",
    "tests/test_experiments.py::test_results_folder",
    "tests/test_hornby2005.py::test_a_tiny_ers110_evolution_runs",
    "tests/test_hornby2005.py::test_paper_best_ers110_gait_walks_at_the_papers_speed",
    "tests/test_lima.py::test_x0_walks_forward_like_the_paper",
    "tests/test_ssea.py::test_batch_one_and_batch_ten_reach_the_same_quality_per_evaluation",
    "tests/test_loop.py::test_small_spso2006_parity_on_rastrigin",
    "tests/test_loop.py::test_sweep_over_inertia_is_one_compiled_call_and_matches_separate_runs",
    "tests/test_hornby2005.py::test_openr_controller_commands_eq1_gains",
    "tests/test_hornby2005.py::test_assess_straightness_of_the_papers_ers110_gait",
    "tests/test_hornby2005.py::test_trial_noise_is_unbiased_with_the_stated_spread",
    "tests/test_lima.py::test_ssa_improves_on_x0_in_one_compiled_run",
    "tests/test_hillclimb.py::test_freeze_and_release_counts_each_distinct_point_once",
    "tests/test_niehaus2007.py::test_no_foot_jumps_in_the_acceleration_walk",
    "tests/test_niehaus2007.py::test_feet_measure_is_the_sole_midpoint",
    "tests/test_niehaus2007.py::test_table2_forward_walks_over_a_metre_in_the_acceleration_walk",
    "tests/test_lima.py::test_x0_walks_without_falling_on_the_mipsd_model",
    "tests/test_lima.py::test_the_rigid_model_is_a_labelled_control_not_the_default",
    "tests/test_cli.py::test_sweep_fuses_cells_that_differ_only_in_optimizer_params",
    "tests/test_comparison.py::test_compare_fuses_one_family_scores_at_the_exact_budget_and_reports_seeds",
    "tests/test_hornby2005.py::test_two_trials_of_one_gait_walk_differently",
    "tests/test_hornby2005.py::test_openr_without_the_gain_dip_runs_on_the_native_backend",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        name = item.nodeid.split("[")[0]
        if item.path.name in SLOW_FILES or name in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
