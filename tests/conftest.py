"""Shared fixtures: real URDFs from the example-robot-data package and Pinocchio as the oracle."""

import os
import sys

import numpy as np
import pytest


def _robots_dir():
    for entry in sys.path:
        candidate = os.path.join(entry, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(candidate):
            return candidate
    return None


ROBOTS_DIR = _robots_dir()

# name -> path inside example-robot-data: a serial arm, arms with prismatic fingers, trees
URDFS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "solo12": "solo_description/robots/solo12.urdf",
    "allegro": "allegro_hand_description/urdf/allegro_right_hand.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
    "talos_arm": "talos_data/robots/talos_left_arm.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
}


# The generated-kernel tests (tests/unrolled/test_generated.py, tests/unrolled/test_c.py) compile each robot's own
# kernels, seconds to half a minute per robot.  By default they take the three URDFs that differ in kind -- a
# serial arm, an arm whose fixed joints and fingers are merged and mimicked, a tree of legs -- beside random
# chains, trees and DH arms; NEDYN_ALL_ROBOTS=1 takes every URDF above (the full run, before a release).
GENERATED_URDFS = sorted(URDFS) if os.environ.get("NEDYN_ALL_ROBOTS") == "1" else ["panda", "solo12", "ur5"]


def urdf_path(name):
    if ROBOTS_DIR is None:
        pytest.skip("example-robot-data is not installed (pip install -e '.[test]')")
    return os.path.join(ROBOTS_DIR, URDFS[name])


@pytest.fixture(params=sorted(URDFS))
def urdf_name(request):
    return request.param


def pin_config(pin_model, q):
    """Pinocchio configuration for joint angles q (continuous joints are stored as cos, sin)."""
    out = []
    for joint, value in zip(list(pin_model.joints)[1:], q, strict=True):
        if joint.nq == 2:
            out += [np.cos(value), np.sin(value)]
        else:
            out.append(value)
    return np.array(out)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session", autouse=True)
def generated_kernels_cache(tmp_path_factory):
    """Kernels generated for specialised robots (nedyn.specialize) go to this session's tmp folder,
    not the user's cache: every run generates and compiles them afresh, as on a clean machine."""
    folder = str(tmp_path_factory.mktemp("nedyn-generated"))
    old = os.environ.get("NEDYN_CACHE_DIR")
    os.environ["NEDYN_CACHE_DIR"] = folder
    yield folder
    if old is None:
        os.environ.pop("NEDYN_CACHE_DIR", None)
    else:
        os.environ["NEDYN_CACHE_DIR"] = old


# --- the `slow` marker ---------------------------------------------------------------------------
# `pytest -m "not slow"` is the quick local run (README); plain `pytest` runs everything.  The tests
# that took 2 s of CPU or more (each test timed in a full run and in the quick run that followed, on
# the 2-core machine; marking one moves the first compile of a kernel onto another) are named here,
# by file name (wherever the file sits under tests/) and test function name, or EVERY for all tests
# of a file, so a file can move between folders without losing its marks; tests/test_slow_marks.py
# fails on a name here that no longer names a test.
EVERY = "every test of the file"
SLOW: dict[str, str | tuple[str, ...]] = {
    # the envelope's sweeps and Dask
    "test_envelope.py": ("test_on_a_six_joint_arm_two_seeds_agree_and_more_samples_never_lower_a_worst_value",),
    "test_envelope_dask.py": EVERY,
    "test_examples_design.py": EVERY,
    "test_cli_design.py": ("test_size_writes_parsable_outputs_and_exits_by_the_ratings",),
    # compiling: specialised kernels, the exported C, numba's cache in fresh processes, many signatures
    "test_generated.py": ("test_every_quantity_equals_the_generic_kernels",
                          "test_friction_armature_payload_and_external_wrenches_are_kept",
                          "test_random_robots_equal_the_generic_kernels",
                          "test_the_envelope_and_identification_run_the_specialised_kernels",
                          "test_two_processes_generating_at_once_and_a_third_loading"),
    "test_c.py": EVERY,
    "test_cache.py": EVERY,
    "test_derivatives_api.py": ("test_shapes_broadcast_and_views",),
    "test_inputs.py": ("test_more_dimensions_than_numpy_broadcasts_are_named",),
    "test_no_code_from_input.py": ("test_names_from_files_do_not_run_in_generated_python",),
    # the command line end to end, in fresh processes (signals, GIFs, calibrations from logs and bags)
    "test_cli.py": ("test_lecture_csv_agrees_with_the_library", "test_lecture_writes_files_and_refuses_to_overwrite"),
    "test_cli_arm.py": ("test_lecture_for_the_students_arm_and_payload",),
    "test_cli_processes.py": ("test_a_signal_during_the_gif_leaves_nothing_and_the_rerun_needs_no_force",
                              "test_sigkill_leaves_only_a_hidden_folder_that_the_rerun_ignores_and_removes"),
    "test_cli_simulate.py": ("test_control_prints_peak_error_and_payload_makes_it_worse", "test_control_writes_a_gif"),
    "test_tracking_animation.py": ("test_planar_gif",),
    "test_cli_calibrate.py": ("test_simulated_experiment", "test_log_with_rates"),
    "test_cli_calibrate_align.py": EVERY,
    "test_cli_calibrate_logs.py": ("test_a_log_in_degrees_exits_2_naming_the_joint",
                                   "test_unmodelled_friction_exits_3_and_friction_clears_it"),
    "test_cli_load_text.py": ("test_model_payload_from_any_vendors_file",),
    "test_cli_locked_bag.py": ("test_the_arm_only_bag_calibrates_with_the_fingers_locked",),
    # payload identification over long logs and Monte Carlo
    "test_payload.py": ("test_clean_case", "test_motion_that_does_not_excite_names_the_joints",
                        "test_positions_only_matches_given_rates", "test_realistic_case", "test_validation_and_report"),
    "test_payload_logs.py": ("test_ros2_bag_with_shuffled_joints_equals_the_csv",),
    "test_torque_sources.py": ("test_the_default_recording_is_refused_for_its_model_torque",
                               "test_the_sign_off_report", "test_motor_currents_with_torque_constants",
                               "test_the_model_torque_knowingly_is_flagged"),
    "test_ft.py": ("test_a_bag_with_a_wrench_topic_and_an_rtde_file_with_actual_tcp_force", "test_ur5_wrist_sensor",
                   "test_orientation_and_position_instead_of_the_robot",
                   "test_panda_wrist_sensor_with_the_fingers_locked"),
    "test_guards.py": ("test_unmodelled_friction_is_flagged_and_its_std_covers_the_error",
                       "test_friction_identified_jointly_clears_the_flag"),
    "test_load_std.py": EVERY,
    # the lecture's control section end to end
    "test_control_section.py": ("test_lecture_section",),
    # symbolic derivations and their LaTeX
    "test_christoffel.py": ("test_numeric_c_is_the_symbolic_christoffel_matrix", "test_the_torque_split_is_read_off_c"),
    "test_codegen.py": ("test_puma_function_and_python_source",),
    "test_parse.py": ("test_cli_check_with_hostile_text_exits_2_and_runs_nothing",),
    "test_printing.py": ("test_every_latex_line_typesets",),
    "test_robots.py": ("test_both_agree_with_inverse_dynamics", "test_numeric_urdf_arm_matches_inverse_dynamics"),
    # the README's blocks, the notebook, mypy on a user's file
    "test_readme.py": ("test_every_python_block_runs",),
    "test_notebook.py": ("test_runs_top_to_bottom",),
    "test_stub.py": ("test_mypy_reads_the_lazy_names_with_their_home_types",),
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        names = SLOW.get(item.path.name)
        if names == EVERY or (names is not None and getattr(item, "originalname", item.name) in names):
            item.add_marker(pytest.mark.slow)
