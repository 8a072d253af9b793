"""What `ats` says when a person gets something wrong, and the exit code it gives (docs/cli.md):
a mistyped subcommand or option gets "did you mean" and exit 2; a run id that is not a number
gets one short line; a store that exists but cannot be read exits 3 from every command that
reads it (report, trend, db info, fit, export); a database file that does not exist exits 1;
`-o` into a folder that does not exist is refused (exit 1) and creates nothing; `trend-gen
--runs 10` works on its own defaults. Each case checks exit code, the one line on stderr and
that nothing was written."""
import os
import shutil
import subprocess
import tempfile
import unittest

BIN = os.environ.get("ATS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "build", "bin"))
ATS = os.path.join(BIN, "ats")
EXIT_BAD_INPUT, EXIT_USAGE, EXIT_STORE = 1, 2, 3


def run_ats(args, cwd=None):
    env = dict(os.environ)
    env.pop("ATS_DB", None)
    return subprocess.run([ATS] + args, capture_output=True, text=True, timeout=120, cwd=cwd, env=env)


class CliMessagesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ats-cli-")
        cls.db = os.path.join(cls.tmp, "trend.db")
        gen = run_ats(["trend-gen", "--db", cls.db, "--devices", "4", "--runs", "10", "--lots", "1", "--stations", "2"])
        if gen.returncode != 0:
            raise RuntimeError("trend-gen --runs 10 failed: " + gen.stderr)
        cls.gen_out = gen.stdout
        cls.corrupt = os.path.join(cls.tmp, "corrupt.db")
        with open(cls.corrupt, "wb") as f:
            f.write(b"this is not an SQLite database, just text " * 100)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def one_line(self, r):
        lines = r.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        return lines[0]

    def test_trend_gen_runs_on_its_own_defaults_for_ten_runs(self):
        # steps default to runs 5..8 of 10 (half and four fifths of the runs)
        self.assertIn("40 runs", self.gen_out)
        self.assertIn("injected bias steps (0):", self.gen_out)  # 4 devices: the 10th would get one

    def test_a_mistyped_subcommand_gets_a_suggestion(self):
        r = run_ats(["reprot", "--run", "1"])
        self.assertEqual(r.returncode, EXIT_USAGE)
        self.assertEqual(self.one_line(r), "ats: unknown command 'reprot'; did you mean 'report'? (ats --help lists them)")
        r = run_ats(["db", "inof"])
        self.assertEqual(r.returncode, EXIT_USAGE)
        self.assertIn("ats db: unknown command 'inof'; did you mean 'info'?", self.one_line(r))

    def test_a_mistyped_option_gets_a_suggestion(self):
        r = run_ats(["report", "--devcie", "TG-0001", "--db", self.db])
        self.assertEqual(r.returncode, EXIT_USAGE)
        self.assertIn("ats report: unknown option '--devcie'; did you mean '--device'?", self.one_line(r))
        r = run_ats(["trend", "--device", "TG-0001", "--parm", "bias_tref_g", "--db", self.db])
        self.assertEqual(r.returncode, EXIT_USAGE)
        self.assertIn("did you mean '--param'?", r.stderr)

    def test_a_run_id_that_is_not_a_number_gets_one_short_line(self):
        for cmd in (["fit", "--run", "abc"], ["report", "--run", "abc"]):
            with self.subTest(cmd=cmd):
                r = run_ats(cmd + ["--db", self.db])
                self.assertEqual(r.returncode, EXIT_USAGE)
                line = self.one_line(r)
                self.assertIn("expected a run id, a positive integer such as 12, got 'abc'", line)
                self.assertLess(len(line), 160, line)  # no 300-digit range

    def test_a_store_that_cannot_be_read_exits_3_everywhere(self):
        for cmd in (["report", "--run", "1"], ["trend", "--device", "X", "--param", "bias_tref_g"], ["db", "info"],
                    ["fit", "--run", "1"], ["export", "--device", "X", "--format", "bin", "-o", "-"]):
            with self.subTest(cmd=cmd[0]):
                r = run_ats(cmd + ["--db", self.corrupt])
                self.assertEqual(r.returncode, EXIT_STORE, r.stderr)
                self.assertIn(self.corrupt, self.one_line(r))

    def test_a_database_file_that_does_not_exist_exits_1_with_the_same_words(self):
        missing = os.path.join(self.tmp, "missing.db")
        for cmd in (["report", "--run", "1"], ["trend", "--device", "X", "--param", "bias_tref_g"], ["db", "info"],
                    ["fit", "--run", "1"]):
            with self.subTest(cmd=cmd[0]):
                r = run_ats(cmd + ["--db", missing])
                self.assertEqual(r.returncode, EXIT_BAD_INPUT, r.stderr)
                self.assertIn(missing + ": no such database file", self.one_line(r))
                self.assertFalse(os.path.exists(missing))

    def test_output_into_a_missing_folder_is_refused_and_nothing_is_created(self):
        folder = os.path.join(self.tmp, "no", "such")
        r = run_ats(["report", "--device", "TG-0001", "--db", self.db, "-o", os.path.join(folder, "r.html")])
        self.assertEqual(r.returncode, EXIT_BAD_INPUT, r.stderr)
        self.assertIn("no such folder", self.one_line(r))
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "no")))

    def test_an_unknown_serial_reads_the_same_in_every_command(self):
        for cmd in (["report", "--device", "TG-001"], ["trend", "--device", "TG-001", "--param", "bias_tref_g"],
                    ["fit", "--device", "TG-001"], ["export", "--device", "TG-001", "--format", "bin", "-o", "-"]):
            with self.subTest(cmd=cmd[0]):
                r = run_ats(cmd + ["--db", self.db])
                self.assertEqual(r.returncode, EXIT_BAD_INPUT, r.stderr)
                line = self.one_line(r)
                self.assertIn("device 'TG-001' not found in " + self.db + "; did you mean 'TG-0001'?", line)


if __name__ == "__main__":
    unittest.main()
