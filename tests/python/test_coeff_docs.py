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
TOOLS = os.path.join(fx.SOURCE_DIR, "reports", "tools")
# (marker in the page, example file): format 1 and format 2
EXAMPLES = (("dump", "example_coefficients.json"), ("dump-v2", "example_coefficients_v2.json"))


def documented_dump(marker):
    with open(DOC) as f:
        text = f.read()
    m = re.search(r"<!-- " + marker + r":begin -->\n```text\n(.*?)```\n<!-- " + marker + ":end -->", text, re.S)
    return m.group(1) if m else None


class CoeffDocsTest(unittest.TestCase):
    def test_worked_example_dumps_in_the_docs_are_what_the_tool_prints(self):
        for marker, example in EXAMPLES:
            with self.subTest(example=example), tempfile.TemporaryDirectory() as tmp:
                blob = os.path.join(tmp, "example.bin")
                r = fx.run([fx.BLOB_TOOL, "blob", "--json", os.path.join(TOOLS, example), "--out", blob])
                self.assertEqual(r.returncode, 0, r.stderr)
                r = fx.run([fx.BLOB_TOOL, "dump", "--blob", blob])
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(blob, "rb") as f:
                    data = f.read()
                doc = documented_dump(marker)
                self.assertIsNotNone(doc, f"docs/coefficients.md lacks the {marker}:begin/end block")
                self.assertEqual(doc, r.stdout, f"regenerate: ats_blob_tool dump --blob <blob of {example}>")
                # The dump annotates every byte exactly once: its hex bytes are the blob.
                dumped = bytes.fromhex("".join(line[8:58] for line in doc.splitlines()[1:]))
                self.assertEqual(dumped, data)


if __name__ == "__main__":
    unittest.main()
