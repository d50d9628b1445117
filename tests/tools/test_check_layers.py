#!/usr/bin/env python3
"""tools/check_layers.py can fail: on a tiny tree of its own (a git repository, since the checker
reads `git ls-files`) with one breach of each rule, it exits 1 and names each breach, and it lets
the same rules pass on their limits (a 60-line function, a 400-line file, an include down)."""
import os
import subprocess
import sys
import tempfile
import unittest

CHECKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools",
                       "check_layers.py")


def function(name, lines):
    """C++ text of a function `lines` lines long, from its signature to its closing brace."""
    body = [f"  x += {i};" for i in range(lines - 3)]
    return "\n".join([f"int {name}(int x) {{", *body, "  return x;", "}"]) + "\n"


class CheckerFindsBreaches(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, path, text):
        full = os.path.join(self.root, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w", encoding="utf-8") as f:
            f.write(text)

    def check(self, *rules):
        subprocess.run(["git", "init", "-q", self.root], check=True)
        subprocess.run(["git", "add", "-A"], cwd=self.root, check=True)
        return subprocess.run([sys.executable, CHECKER, "--root", self.root, *rules],
                              capture_output=True, text=True)

    def test_each_rule_names_its_breach(self):
        self.write("common/scenario/src/long.cpp", function("tooLong", 61) + function("fits", 60))
        self.write("common/eval/src/big.cpp", "// a line\n" * 401)
        self.write("common/eval/src/full.cpp", "// a line\n" * 400)
        # model is below scenario: it may not include it; scenario may include model's headers.
        self.write("common/model/src/up.cpp", '#include "skein/scenario/scenario.hpp"\n')
        self.write("common/scenario/src/down.cpp", '#include "skein/model/types.hpp"\n')
        result = self.check()
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        out = result.stdout
        self.assertIn("common/scenario/src/long.cpp:1: tooLong is 61 lines", out)
        self.assertNotIn("fits", out)
        self.assertIn("common/eval/src/big.cpp: 401 lines", out)
        self.assertNotIn("full.cpp", out)
        self.assertIn("common/model/src/up.cpp: includes skein/scenario/scenario.hpp: "
                      "model may not use scenario", out)
        self.assertNotIn("down.cpp", out)
        self.assertIn("check_layers: 3 breach(es) of layers, sizes, functions", out)

    def test_include_cycle_within_a_component(self):
        self.write("tools/a/a.cpp", '#include "b.hpp"\n')
        self.write("tools/a/b.hpp", '#include "a.hpp"\n')
        self.write("tools/a/a.hpp", "#pragma once\n")
        result = self.check("layers")
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        self.assertIn("tools: include cycle a -> b -> a", result.stdout)

    def test_a_tree_that_keeps_the_rules_passes(self):
        self.write("common/scenario/src/fits.cpp", function("fits", 60))
        result = self.check()
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)


if __name__ == "__main__":
    unittest.main()
