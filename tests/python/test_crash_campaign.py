"""The short version of scripts/crash-campaign in the suite: 3 SIGKILLs of `ats run` at
random moments on a rig at x120 (about 5 s of wall time: the kills need real
processes and time passing), each followed by `ats run --resume` without --chamber.
The script checks the store after every kill (integrity, duplicates, rewritten
rows, loss against the rig's own clock read over pymodbus, resume continuity) and
prints its figures; this test runs it and reads them back."""
import os
import re
import subprocess
import unittest

SRC = os.environ.get("ATS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(SRC, "scripts", "crash-campaign")
KILLS = 3


class CrashCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.ran = subprocess.run(["/usr/bin/python3", SCRIPT, str(KILLS), "--seed", "14"],
                                 capture_output=True, text=True, timeout=280)
        cls.out = cls.ran.stdout + cls.ran.stderr

    def figure(self, name):
        m = re.search(r"^\s+%s\s+(\S+)" % re.escape(name), self.out, re.M)
        self.assertIsNotNone(m, "no '%s' figure in:\n%s" % (name, self.out))
        return m.group(1)

    def test_every_target_is_met_and_the_script_says_so(self):
        self.assertEqual(self.ran.returncode, 0, self.out)
        self.assertIn("result: ok", self.out)

    def test_the_kills_happened_and_the_store_survived_them(self):
        self.assertIn("%d kills of ats run" % KILLS, self.out)
        self.assertEqual(self.figure("corrupt databases"), "0")
        self.assertEqual(self.figure("duplicate readings"), "0")
        self.assertEqual(self.figure("rewritten rows"), "0")
        self.assertEqual(self.figure("final status"), "completed")

    def test_at_most_the_last_second_is_lost_and_every_resume_continued(self):
        loss = float(self.figure("loss, max"))
        limit = float(re.search(r"target <= ([0-9.]+) s", self.out).group(1))
        self.assertLessEqual(loss, limit, self.out)
        done, started = self.figure("resumes continued").split("/")
        self.assertEqual(done, started, self.out)
        self.assertGreater(int(started), 0, "at least one resume got as far as its session")


if __name__ == "__main__":
    unittest.main()
