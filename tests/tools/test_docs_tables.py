#!/usr/bin/env python3
"""tools/docs_tables.py on a copy of docs/: the tables pass as they are, a number typed over one is
found (exit 1), and rendering puts the data's number back."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "tools", "docs_tables.py")


def run(root, *args):
    return subprocess.run([sys.executable, SCRIPT, "--root", root, *args],
                          capture_output=True, text=True).returncode


class DocsTables(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp()
        shutil.copytree(os.path.join(ROOT, "docs"), os.path.join(self.tmp, "docs"))
        self.page = os.path.join(self.tmp, "docs", "performance.md")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def test_a_number_typed_over_a_table_is_found_and_rendering_restores_it(self):
        self.assertEqual(run(self.tmp, "--check"), 0)
        text = open(self.page, encoding="utf-8").read()
        start = text.index("<!-- table paper-solve: begin -->")
        row = text.index("| default:", start)
        cell = text.index("|", row + 2) + 2  # the p50 cell of the default solver
        typed = text[:cell] + "1" + text[cell:]
        open(self.page, "w", encoding="utf-8").write(typed)
        self.assertEqual(run(self.tmp, "--check"), 1)
        self.assertEqual(run(self.tmp), 0)
        self.assertEqual(open(self.page, encoding="utf-8").read(), text)

    def test_a_page_without_its_markers_is_refused(self):
        text = open(self.page, encoding="utf-8").read()
        open(self.page, "w", encoding="utf-8").write(text.replace("<!-- table e2e: begin -->", ""))
        self.assertNotEqual(run(self.tmp, "--check"), 0)


if __name__ == "__main__":
    unittest.main()
