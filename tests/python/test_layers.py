"""The include and link arrows of the tree agree with docs/architecture.md
(scripts/check-layers), and the check does catch a forbidden include, a forbidden
link and a library the table does not name."""
import os
import shutil
import subprocess
import tempfile
import unittest

SOURCE_DIR = os.environ.get("ATS_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CHECK = os.path.join(SOURCE_DIR, "scripts", "check-layers")


def run_check(root):
    return subprocess.run([CHECK, "--root", root], capture_output=True, text=True, timeout=120)


def copy_tree(dst):
    """The folders the check reads, without build outputs or npm packages."""
    ignore = shutil.ignore_patterns("build*", "node_modules", ".git", "out")
    for name in ("docs", "input", "db", "thermal", "fit", "reports", "station", "tests", "CMakeLists.txt"):
        src = os.path.join(SOURCE_DIR, name)
        if os.path.isdir(src):
            shutil.copytree(src, os.path.join(dst, name), ignore=ignore)
        else:
            shutil.copy(src, dst)


def prepend(path, line):
    with open(path) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(line + "\n" + text)


class LayersTest(unittest.TestCase):
    def test_the_tree_agrees_with_the_architecture_table(self):
        r = run_check(SOURCE_DIR)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("agree with docs/architecture.md", r.stdout)

    def test_a_forbidden_include_link_or_unlisted_library_is_named_with_its_file_and_line(self):
        with tempfile.TemporaryDirectory() as tmp:
            copy_tree(tmp)
            # db may use nothing: an include of the engine is forbidden.
            prepend(os.path.join(tmp, "db", "src", "runs.cpp"), '#include "ats/station/run/engine.hpp"')
            # The engine must not know the virtual rig (its tests may).
            prepend(os.path.join(tmp, "station", "run", "src", "engine.cpp"), '#include "ats/station/rig/rig.hpp"')
            prepend(os.path.join(tmp, "station", "run", "tests", "engine_run_test.cpp"),
                    '#include "ats/station/rig/rig.hpp"')
            cm = os.path.join(tmp, "station", "plan", "CMakeLists.txt")
            with open(cm) as f:
                text = f.read()
            with open(cm, "w") as f:
                f.write(text.replace("DEPS ats_thermal", "DEPS ats_thermal ats_db", 1))
            os.makedirs(os.path.join(tmp, "station", "extra"))
            with open(os.path.join(tmp, "station", "extra", "CMakeLists.txt"), "w") as f:
                f.write("ats_library(station_extra DEPS ats_thermal)\n")
            r = run_check(tmp)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        out = r.stdout
        self.assertIn("db/src/runs.cpp:1: ats_db includes ats/station/run/engine.hpp", out)
        self.assertIn("station/run/src/engine.cpp:1: ats_station_run includes ats/station/rig/rig.hpp", out)
        self.assertNotIn("engine_run_test.cpp", out, "run's tests may use the rig (TEST_DEPS)")
        self.assertIn("station/plan/CMakeLists.txt", out)
        self.assertIn("ats_station_plan links ats_db", out)
        self.assertIn("library ats_station_extra (station/extra) is not in the table", out)
        self.assertIn("4 finding(s)", out)


if __name__ == "__main__":
    unittest.main()
