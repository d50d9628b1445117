#!/usr/bin/env python3
"""The house rules of the tree, checked in CI (ctest HouseRules.*).

  layers     an include of a skein header goes only to a component this one may use
             (the DAG below), and no two modules of one component include each other
             (a module: x.hpp with its x.cpp)
  sizes      no source file over MAX_FILE_LINES lines
  functions  no function over MAX_FUNCTION_LINES lines (universal-ctags finds them), but for
             the few in LONG_FUNCTIONS

Usage: tools/check_layers.py [--root DIR] [layers|sizes|functions ...]
Exit codes: 0 all hold, 1 a rule is broken (each breach printed), 2 bad usage or no ctags.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60

# Component of a path (first matching prefix) and the components it may include.
COMPONENTS = [
    ("common/model/", "model"), ("common/controller/", "controller"),
    ("common/safety/", "safety"), ("common/uav/", "uav"), ("common/scenario/", "scenario"),
    ("common/eval/", "eval"), ("common/protocol/", "protocol"), ("common/dds/", "dds"),
    ("agent/", "agent"), ("groundstation/process/", "process"),
    ("groundstation/monitor/", "monitor"), ("groundstation/results/", "results"),
    ("groundstation/src/", "ground"), ("tools/", "tools"), ("tests/", "tests"),
]
USES = {
    "model": [], "protocol": [], "controller": ["model"], "safety": ["controller"],
    "uav": ["controller", "safety"], "scenario": ["safety"], "eval": ["scenario", "uav"],
    "dds": ["eval", "protocol"], "process": ["protocol"], "agent": ["dds", "process"],
    "monitor": ["eval", "protocol"], "results": ["eval", "process"],
    "ground": ["monitor", "results", "dds"], "tools": ["ground", "agent"],
    "tests": ["tools"],
}
# Where each component's headers live: skein/<dir>/ -> component.
HEADER_DIRS = {
    "model": "model", "controller": "controller", "safety": "safety", "uav": "uav",
    "scenario": "scenario", "eval": "eval", "protocol": "protocol", "dds": "dds",
    "agent": "agent", "process": "process", "monitor": "monitor", "results": "results",
    "fleet": "tools",
}
SOURCE_EXT = (".cpp", ".hpp", ".h", ".c", ".py", ".sh", ".idl")
EXCLUDED = ("common/third_party/", "tests/fuzz/corpus/", "tests/data/")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
# Functions allowed over MAX_FUNCTION_LINES, (path, name) -> why: the ports of the vendored SLSQP
# (common/third_party/) keep the shape of the C they port, to be read against it line by line.
LONG_FUNCTIONS = {
    ("common/controller/src/slsqp.cpp", "minimize"): "port of NLopt's nlopt_slsqp() loop",
    ("common/controller/src/slsqp_lsq.cpp", "nnls"): "port of slsqp.c's nnls_ (Lawson & Hanson)",
    ("common/controller/src/slsqp_lsq.cpp", "skein_lsq"): "port of slsqp.c's LSQ -> LDP chain",
}


def closure():
    allowed = {}
    def visit(c):
        if c not in allowed:
            allowed[c] = {c}
            for d in USES[c]:
                allowed[c] |= visit(d)
        return allowed[c]
    for c in USES:
        visit(c)
    return allowed


def component(path):
    for prefix, name in COMPONENTS:
        if path.startswith(prefix):
            return name
    return None


def tracked(root):
    out = subprocess.check_output(["git", "ls-files"], cwd=root, text=True)
    return [f for f in out.split() if f.endswith(SOURCE_EXT) and not f.startswith(EXCLUDED)]


def check_layers(root, files):
    allowed, breaches = closure(), []
    modules = {}  # (component, module) -> modules it includes within the component
    for f in files:
        comp = component(f)
        if comp is None or not f.endswith((".cpp", ".hpp", ".h")):
            continue
        text = open(os.path.join(root, f), encoding="utf-8").read()
        mod = (comp, os.path.splitext(os.path.basename(f))[0])
        modules.setdefault(mod, set())
        for inc in INCLUDE.findall(text):
            parts = inc.split("/")
            if parts[0] == "skein" and len(parts) == 3 and parts[1] in HEADER_DIRS:
                target = HEADER_DIRS[parts[1]]
                if target not in allowed[comp]:
                    breaches.append(f"{f}: includes {inc}: {comp} may not use {target}")
                elif target == comp:
                    modules[mod].add((comp, os.path.splitext(parts[2])[0]))
            elif len(parts) == 1:  # a private header of the same folder
                modules[mod].add((comp, os.path.splitext(inc)[0]))
    breaches += module_cycles(modules)
    return breaches


def module_cycles(graph):
    breaches, state = [], {}
    def dfs(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt == node or nxt not in graph:
                continue
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt):] + [nxt]
                breaches.append(f"{node[0]}: include cycle " + " -> ".join(m for _, m in cycle))
            elif nxt not in state:
                dfs(nxt, stack)
        stack.pop()
        state[node] = 2
    for node in sorted(graph):
        if node not in state:
            dfs(node, [])
    return breaches


def check_sizes(root, files):
    breaches = []
    for f in files:
        with open(os.path.join(root, f), encoding="utf-8", errors="replace") as fh:
            n = sum(1 for _ in fh)
        if n > MAX_FILE_LINES:
            breaches.append(f"{f}: {n} lines (at most {MAX_FILE_LINES})")
    return breaches


def check_functions(root, files):
    if shutil.which("ctags") is None:
        print("check_layers: universal-ctags is needed (apt-get install universal-ctags)",
              file=sys.stderr)
        sys.exit(2)
    code = [f for f in files if f.endswith((".cpp", ".hpp", ".h", ".c"))]
    out = subprocess.check_output(
        ["ctags", "--output-format=json", "--fields=+ne", "--kinds-c++=f", "--kinds-c=f",
         "-o", "-"] + code, cwd=root, text=True)
    breaches = []
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") != "tag" or "end" not in tag:
            continue
        n = tag["end"] - tag["line"] + 1
        if n > MAX_FUNCTION_LINES and (tag["path"], tag["name"]) not in LONG_FUNCTIONS:
            breaches.append(f"{tag['path']}:{tag['line']}: {tag['name']} is {n} lines "
                            f"(at most {MAX_FUNCTION_LINES})")
    return breaches


RULES = ("layers", "sizes", "functions")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), ".."))
    # Checked here, not by choices=: argparse tests an empty or default list against them as
    # one value.
    parser.add_argument("rules", nargs="*", metavar="{layers,sizes,functions}")
    args = parser.parse_args()
    args.rules = args.rules or list(RULES)
    for rule in args.rules:
        if rule not in RULES:
            parser.error(f"no rule {rule!r} (choose from {', '.join(RULES)})")
    root = os.path.abspath(args.root)
    files = tracked(root)
    checks = {"layers": check_layers, "sizes": check_sizes, "functions": check_functions}
    breaches = []
    for rule in args.rules:
        breaches += checks[rule](root, files)
    for b in breaches:
        print(b)
    print(f"check_layers: {len(breaches)} breach(es) of {', '.join(args.rules)}")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
