"""Every library source has a test named after its unit: for <lib>/src/<name>.cpp a
tests/**/<name>_test.cpp (GoogleTest) or tests/**/test_<name>.py (pytest or a script). The
sources that are really covered under other names are listed in ALLOWED below, each with where
and why; a new source without such a test fails this check, and so does an entry of ALLOWED
that has its own test by now or whose source is gone (remove the entry), so the list can only
shrink on purpose.

  python3 test_names.py [CHECKOUT]    (default: this test's checkout)
"""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(HERE, "..", "..")

# Source (path in the checkout) -> where its behaviour is tested instead, and why it has no test
# of its own name.
ALLOWED = {
    # Issue 26's pieces, each tested through the test of the whole it belongs to.
    "core/src/mimo_axis_controller.cpp":
        "tests/unit/mimo_pieces_test.cpp (the axis controllers and the plant == MimoLoop)",
    "core/src/delta_feedforward.cpp":
        "tests/unit/rational_exactness_test.cpp (the one-axis controller's delta-operator Cff "
        "against a quad loop) and mimo_rational_test.cpp (a multi-axis axis's rational entry)",
    "core/src/mimo_exact_stage.cpp":
        "tests/unit/mimo_rational_test.cpp (noise-free recovery of theta0 on the exact stage) and "
        "mimo_loop_test.cpp (perfect feedforward at theta0)",
    "core/src/mimo_rational_columns.cpp":
        "tests/unit/mimo_rational_test.cpp and mimo_rational_coverage_test.cpp (the estimator "
        "with rational entries)",
    "core/src/mimo_plant.cpp":
        "tests/unit/mimo_pieces_test.cpp (the axis controllers and the plant == MimoLoop)",
    "core/src/second_task_noise.cpp":
        "tests/unit/theory_test.cpp and rational_covariance_test.cpp (m2's Table I, both bases)",
    "core/src/extended_delta.cpp":
        "tests/unit/rational_exactness_test.cpp (the regressor's columns, and the rig loop's "
        "delta-operator plant and Cff, against a quad loop)",
    "rig/src/mimo_rig.cpp":
        "tests/integration/test_mimo_lockstep.py and test_mimo_demo_hosts.py (the rig's bits)",
    "study/src/mimo_figures.cpp": "tests/study/mimo_study_test.cpp (the figures name every entry)",
    "study/src/mimo_outputs.cpp": "tests/study/mimo_study_test.cpp (the files name every entry)",
    "study/src/mimo_study_config.cpp":
        "tests/study/mimo_study_test.cpp (a mismatched setup refused)",
    # Issue 25's core: tested through the rational estimator and the session.
    "core/src/iv_steps.cpp":
        "the update header, bootstrap and IV gain both estimators share: tests/unit/"
        "estimator_test.cpp and tests/unit/rational_estimator_test.cpp",
    "core/src/rational_theory.cpp":
        "Table I of a rational basis: the Monte Carlo coverage tests of ffrig_rational_mc_tests "
        "(tests/unit/rational_covariance_test.cpp)",
    # Issue 27: the MCAP export, read back by an independent reader.
    "import/src/session_mcap.cpp":
        "tests/integration/test_export_mcap.py (@mcap/core reads every topic back) and "
        "tests/import/mcap_writer_test.cpp",
    # The pieces bus.hpp was split into: tested where the processes use them.
    "rig/src/bus_url.cpp": "tests/unit/errors_test.cpp (a bad URL) and every integration test",
    "rig/src/clocks.cpp": "the controller's clock: tests/unit/task_loop_test.cpp, test_realtime.py",
    "rig/src/fnv1a.cpp":
        "tests/rig_unit/task_file_reader_test.cpp and tests/lab_unit/index_test.cpp (checksums "
        "against tests/integration/rig.py's own FNV-1a)",
    "rig/src/guarded_main.cpp":
        "tests/unit/errors_test.cpp, tests/integration/test_startup_errors.py",
    "rig/src/priority.cpp": "tests/integration/test_realtime.py (the realtime clock's priorities)",
    "rig/src/theta_text.cpp":
        "the console's theta format: tests/node_unit/view_model_test.cpp and "
        "tests/lab_unit/status_listener tests (ffrig-status)",
    # config: the loader's layers, tested through the loader that uses them.
    "config/src/config_location.cpp":
        "where_in_config, the file:line of a refused key: the loader's refusals in "
        "tests/unit/config_file_test.cpp and tests/integration/test_rig_config_errors.py",
    "config/src/csv.cpp":
        "write_reference_csv: tests/unit/config_file_test.cpp (written, read back, an "
        "unwritable path)",
    "config/src/install_layout.cpp":
        "where an installed program finds share/ffrig: only observable in an installed tree "
        "(tests/install/test_installed_tree.py, tests/python/test_installed_module.py)",
    "config/src/toml_origins.cpp":
        "toml_origins: tests/unit/config_file_test.cpp (each key's file and line)",
    "config/src/mimo_config_file.cpp":
        "the reader of [[axes]], [[feedforward]] and [[plant.entries]]: tests/unit/"
        "mimo_config_test.cpp (the example files, every refusal at its line)",
    "config/src/toml_section.cpp":
        "the TOML reading and key checks: tests/unit/config_file_test.cpp, "
        "toml_depth_test.cpp, tests/rig_unit/key_lookup_test.cpp",
    # core
    "core/src/instrument_table.cpp":
        "every instrument's z and theory: tests/unit/estimator_test.cpp, fastpath_test.cpp, "
        "covariance_test.cpp (issue 30 item 4 changes the table on another branch)",
    "core/src/model_set_analysis.cpp":
        "analyse_model_set: tests/unit/residual_whitening_test.cpp, model_set_test.cpp",
    # fastpath
    "fastpath/src/batched_estimator.cpp":
        "held to core's estimate_update bit for bit: tests/unit/fastpath_test.cpp",
    # import
    "import/src/export.cpp": "tests/import/task_file_test.cpp (export of a task file)",
    "import/src/recording.cpp":
        "Recording::where, the place a refusal names: tests/import/csv_recording_test.cpp, "
        "mat_recording_test.cpp, test_import_refusals.py",
    "import/src/task_file_writer.cpp":
        "tests/import/task_file_test.cpp (written and read back), "
        "tests/node_unit/task_log_auth_test.cpp",
    # lab
    "lab/src/session_log.cpp": "tests/lab_unit/session_report_test.cpp (real log files)",
    # python: the module's bindings, tested from Python (pytest, tests/python/).
    "python/src/arrays.cpp": "tests/python/test_bindings.py",
    "python/src/config.cpp": "tests/python/test_bindings.py",
    "python/src/data_dir.cpp": "tests/python/test_installed_module.py",
    "python/src/errors.cpp": "tests/python/test_bindings.py (the exceptions Python sees)",
    "python/src/estimator.cpp": "tests/python/test_bindings.py, test_against_programs.py",
    "python/src/session.cpp": "tests/python/test_bindings.py, test_example.py",
    "python/src/study.cpp": "tests/python/test_bindings.py",
    "python/src/task_log.cpp": "tests/python/test_against_programs.py (the programs' task files)",
    "python/src/models.cpp": "tests/python/test_bindings.py, test_against_programs.py",
    "python/src/module.cpp": "tests/python/test_bindings.py (the module itself)",
    # rig: the adapters, tested on memq:// in tests/node_unit and on a real bus.
    "rig/src/bus.cpp":
        "split by concern on branch ctrl (issue 30 item 3); every tests/node_unit test "
        "runs on it (memq://)",
    "rig/src/channels.cpp": "tests/node_unit/channel_table_test.cpp (the channel table)",
    "rig/src/fnv1a_thread.cpp":
        "the task files' checksum thread: tests/node_unit/logger_node_test.cpp and "
        "tuner_node_test.cpp against tests/node_unit/fnv1a_oracle.hpp",
    "rig/src/heartbeat.cpp":
        "tests/unit/auth_test.cpp (signed heartbeats), tests/node_unit (memq_bus.hpp), "
        "tests/integration/test_startup_errors.py (no heartbeat)",
    "rig/src/messages.cpp":
        "tests/rig_unit/message_bounds_test.cpp, tests/node_unit/message_init_test.cpp",
    "rig/src/ready_file.cpp":
        "announce_ready: the ready files every integration test waits for "
        "(tests/integration/rig.py)",
    # study: the Monte Carlo study and its outputs, run reduced in tests/study/study_test.cpp.
    "study/src/flexibility_outputs.cpp": "tests/study/flexibility_test.cpp",
    "study/src/monte_carlo.cpp":
        "tests/study/study_test.cpp (slice, merge and thread determinism, the paper's claims)",
    "study/src/outputs.cpp":
        "tests/study/study_test.cpp, update_warnings_test.cpp, tests/figures/",
    "study/src/png_file.cpp": "tests/figures/figures_test.cpp (the PNG files written)",
}


def tracked(top):
    out = subprocess.run(["git", "-C", top, "ls-files", "-z"], capture_output=True, text=True,
                         check=True).stdout
    return [p for p in out.split("\0") if p]


def library_sources(files):
    """<lib>/src/*.cpp at the top of the checkout: the libraries' units."""
    return sorted(p for p in files
                  if p.count("/") == 2 and p.split("/")[1] == "src" and p.endswith(".cpp"))


# Libraries whose tests live in one folder of their own: only a test there counts (python/src's
# errors.cpp is not core's, whose test is tests/unit/errors_test.cpp).
TEST_FOLDER = {"python": "tests/python/"}


def test_names(files, folder="tests/"):
    """The unit names the tests carry: <name>_test.cpp and test_<name>.py under `folder`."""
    names = set()
    for p in files:
        if not p.startswith(folder):
            continue
        base = os.path.basename(p)
        if base.endswith("_test.cpp"):
            names.add(base[:-len("_test.cpp")])
        elif base.startswith("test_") and base.endswith(".py"):
            names.add(base[len("test_"):-len(".py")])
    return names


def main():
    files = tracked(TOP)
    sources = library_sources(files)
    named = {folder: test_names(files, folder)
             for folder in set(TEST_FOLDER.values()) | {"tests/"}}

    def has_test(source):
        folder = TEST_FOLDER.get(source.split("/")[0], "tests/")
        return os.path.basename(source)[:-len(".cpp")] in named[folder]

    untested = [s for s in sources if not has_test(s)]
    new = [s for s in untested if s not in ALLOWED]
    stale_tested = [s for s in ALLOWED if s in sources and s not in untested]
    stale_gone = [s for s in ALLOWED if s not in sources]
    for s in new:
        unit = os.path.basename(s)[:-len(".cpp")]
        where = TEST_FOLDER.get(s.split("/")[0], "tests/<folder>/")
        print(f"test_names: {s}: no test named after it ({where}{unit}_test.cpp or "
              f"test_{unit}.py); "
              f"write one, or add it to ALLOWED in {os.path.relpath(__file__, TOP)} with where "
              f"it is tested")
    for s in stale_tested:
        print(f"test_names: {s} has a test named after it now: remove it from ALLOWED")
    for s in stale_gone:
        print(f"test_names: {s} is in ALLOWED but no longer a library source: remove it")
    print(f"test_names: {len(sources)} library sources, {len(sources) - len(untested)} with a "
          f"test named after them, {len(untested) - len(new)} allowed without "
          f"(ALLOWED: {len(ALLOWED)}), {len(new)} new without one")
    return 1 if new or stale_tested or stale_gone else 0


if __name__ == "__main__":
    sys.exit(main())
