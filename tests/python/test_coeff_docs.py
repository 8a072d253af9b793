"""docs/coefficients.md's worked example is the real output of the code: regenerating the
annotated dump of reports/tools/example_coefficients.json must give the page's text exactly."""
import os
import re
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.environ.get("ATS_SOURCE_DIR", os.path.join(
    os.path.dirname(__file__), "..", "..")), "reports", "tests"))
import coeff_fixtures as fx  # noqa: E402

DOC = os.path.join(fx.SOURCE_DIR, "docs", "coefficients.md")
EXAMPLE = os.path.join(fx.SOURCE_DIR, "reports", "tools", "example_coefficients.json")


def documented_dump():
    with open(DOC) as f:
        text = f.read()
    m = re.search(r"<!-- dump:begin -->\n```text\n(.*?)```\n<!-- dump:end -->", text, re.S)
    return m.group(1) if m else None


class CoeffDocsTest(unittest.TestCase):
    def test_worked_example_dump_in_the_docs_is_what_the_tool_prints(self):
        with tempfile.TemporaryDirectory() as tmp:
            blob = os.path.join(tmp, "example.bin")
            r = fx.run([fx.BLOB_TOOL, "blob", "--json", EXAMPLE, "--out", blob])
            self.assertEqual(r.returncode, 0, r.stderr)
            r = fx.run([fx.BLOB_TOOL, "dump", "--blob", blob])
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(blob, "rb") as f:
                data = f.read()
        doc = documented_dump()
        self.assertIsNotNone(doc, "docs/coefficients.md lacks the dump:begin/end block")
        self.assertEqual(doc, r.stdout,
                         "regenerate: ats_blob_tool dump --blob <blob of example_coefficients.json>")
        # The dump annotates every byte exactly once: its hex bytes are the blob.
        dumped = bytes.fromhex("".join(line[8:58] for line in doc.splitlines()[1:]))
        self.assertEqual(dumped, data)


if __name__ == "__main__":
    unittest.main()
