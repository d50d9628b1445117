#!/usr/bin/env python3
"""The measurement tables of docs/, rendered from the data files in docs/figures/.

Each table sits between `<!-- table NAME: begin -->` and `<!-- table NAME: end -->` in a docs page
and is rendered from the JSON (or campaign.md) a benchmark or campaign script wrote, so that no
number in a table is typed by hand:

  paper-solve, safe-solve, e2e, scale, fleet   docs/performance.md, from skein-bench's JSON
  security                                     docs/security.md, from skein-bench's JSON
  campaign                                     docs/campaigns.md, from safety_campaign.sh's table
  families                                     docs/campaigns.md, from family_campaign.sh's JSON

Usage:
  tools/docs_tables.py [--root DIR] [--check]     render every table (--check: change nothing,
                                                  exit 1 if a page differs from its data)
  tools/docs_tables.py [--root DIR] --import KIND FILE
                                                  copy a new result into docs/figures/ first
                                                  (KIND: bench, fleet, campaign, families)
Exit codes: 0 done (or up to date), 1 a page differs (--check), 2 bad usage or data missing.
"""
import argparse
import json
import os
import re
import shutil
import sys

FIGURES = "docs/figures"
DATA = {  # KIND -> the file in docs/figures/ that holds the latest result
    "bench": "bench.json", "fleet": "bench_fleet.json",
    "campaign": "safety_campaign.md", "families": "families.json",
    "bench_families": "bench_families.json",
    "fleets_n30": "fleet_campaign_n30.md", "fleets_large": "fleet_campaign_large.md",
    "wind": "wind.json", "links": "links.json",
}


def row(cells):
    return "| " + " | ".join(str(c) for c in cells) + " |"


def table(header, rows):
    lines = [row(header), "|" + "---|" * len(header)]
    return "\n".join(lines + [row(r) for r in rows])


def fmt(v, digits=1):
    return f"{v:.{digits}f}"


def paper_solve(bench):
    names = [("default", "default: SLSQP, analytic gradient (adjoint), warm start", "default"),
             ("finite_difference", "SLSQP, central finite differences", "finite differences"),
             ("cold_start", "SLSQP, no warm start", "no warm start"),
             ("ipopt", "IPOPT, exact gradient, L-BFGS Hessian", "IPOPT")]
    solve = bench["solve"]
    rows = [[label, fmt(solve[k]["p50_us"]), fmt(solve[k]["p99_us"]),
             fmt(solve[k]["iterations_p50"], 0), f"{solve[k]['cost_rel_diff']:.1e}"]
            for k, label, _ in names if k in solve]
    out = table(["solver", "p50 µs", "p99 µs", "evaluations p50", "cost vs default"], rows)
    base = solve["default"]["p50_us"]
    ratios = ", ".join(f"{short} {solve[k]['p50_us'] / base:.1f}×"
                       for k, _, short in names[1:] if k in solve)
    return (f"{out}\n\n{solve['default']['instances']} instances; p50 against the default: "
            f"{ratios}. Heap allocations per steady-state solve: "
            f"{bench['allocations_per_solve']:.3f} (over {bench['allocation_solves']} solves). "
            f"Machine: {bench['machine']}.")


def safe_solve(bench):
    safe = bench["safe"]
    kinds = safe["solve_by_kind"]
    rows = [[f"`{k}`", kinds[k]["instances"], fmt(kinds[k]["p50_us"]), fmt(kinds[k]["p99_us"])]
            for k in sorted(kinds)]
    pooled = safe["solve"]
    rows.append(["all kinds, pooled", pooled["instances"], fmt(pooled["p50_us"]),
                 fmt(pooled["p99_us"])])
    steps = bench.get("allocations_per_step", {})
    per_step = ", ".join(f"{mode} {v['per_step']:.3f} ({v['steps']} steps)"
                         for mode, v in sorted(steps.items()))
    return (table(["safe mode, default solver", "instances", "p50 µs", "p99 µs"], rows) +
            f"\n\nTargets p50 ≤ {safe['targets']['p50_us']:.0f} µs, p99 ≤ "
            f"{safe['targets']['p99_us']:.0f} µs: {'met' if safe['targets']['met'] else 'not met'}."
            f" Heap allocations per solve {safe['allocations_per_solve']:.3f}; per control step: "
            f"{per_step}. Machine: {bench['machine']}.")


def safe_solve_families(bench):
    fams = bench["safe"]["families"]
    rows = []
    for name, f in fams.items():
        s, a = f["solve_every_step"], f["allocations_per_step"]
        rows.append([f"`{name}`", ", ".join(f["sources"]), s["instances"], fmt(s["p50_us"]),
                     fmt(s["p99_us"]), fmt(s["max_us"]), s["time_bound_hits"], s["failures"],
                     f"{a['per_step']:.3f} ({a['steps']} steps)"])
    met = bench["safe"]["targets"].get("met_families")
    return (table(["family (safe mode, every step)", "worlds", "instances", "p50 µs", "p99 µs",
                   "max µs", "stopped by the CPU time bound", "solver failures",
                   "heap allocations per control step"], rows) +
            f"\n\nTargets p50 ≤ {bench['safe']['targets']['p50_us']:.0f} µs, p99 ≤ "
            f"{bench['safe']['targets']['p99_us']:.0f} µs on every family: "
            f"{'met' if met else 'not met'}. Machine: {bench['machine']}.")


def e2e(bench):
    rows = []
    for name in ("relayed", "direct"):
        r = bench["dds_by_plan_exchange"].get(name)
        if r is None:
            continue
        rows.append([name + (" (default)" if name == "relayed" else ""), fmt(r["wall_s"], 2),
                     fmt(r["startup_s"], 2), fmt(r["steps_wall_s"], 2),
                     f"{r['step_latency_us']['p50']:.0f} / {r['step_latency_us']['p99']:.0f}",
                     f"{r['delivery_latency_us']['p50']:.0f} / {r['delivery_latency_us']['p99']:.0f}",
                     fmt(r["cpu_s_per_step"] * 1e3, 2), fmt(r["rss_mb_per_agent"])])
    return (f"`skein-sim {bench['sim']['scenario']}` {bench['sim']['wall_s']:.2f} s wall. "
            f"{rows and bench['dds_by_plan_exchange']['relayed']['agents']}-agent lockstep DDS "
            f"runs, median of {bench['dds_by_plan_exchange']['relayed']['completed_runs']}:\n\n" +
            table(["plans", "wall s", "start-up s", "400 steps s", "step latency p50 / p99 µs",
                   "plan delivery p50 / p99 µs", "CPU ms/step", "RSS MB/agent"], rows))


def scale(bench):
    rows = []
    for r in bench["scale"]:
        key = [r["n"], r["plan_exchange"], r["discovery"], r.get("security", "plain")]
        if not r.get("completed"):
            rows.append(key + [f"did not complete (exit {r.get('exit_code')})"] + [""] * 5)
            continue
        rows.append(key + [fmt(r["wall_s"]), fmt(r["startup_s"]), f"{r['steps_per_s']:.0f}",
                           fmt(r["cpu_s_per_step"] * 1e3), fmt(r["rss_mb_per_agent"]),
                           r["collisions"]])
    return table(["N", "plans", "discovery", "DDS Security", "wall s", "start-up s", "steps/s",
                  "CPU ms/step", "RSS MB/agent", "collisions"], rows)


def security(bench):
    rows = []
    for secure, key in ((False, "dds_by_plan_exchange"), (True, "dds_secure_by_plan_exchange")):
        r = bench.get(key, {}).get("relayed")
        if r:
            rows.append([f"{r['agents']} agents, {'`--security`' if secure else 'plain'} (median of "
                         f"{r['completed_runs']})", f"{r['startup_s']:.2f} s",
                         f"{r['step_latency_us']['p50'] / 1e3:.2f} / "
                         f"{r['step_latency_us']['p99'] / 1e3:.2f} ms",
                         f"{r['steps_wall_s']:.2f} s", fmt(r["cpu_s_per_step"] * 1e3, 2),
                         fmt(r["rss_mb_per_agent"])])
    for r in bench.get("scale", []):
        if (r["plan_exchange"] == "relayed" and r["discovery"] == "simple" and r["n"] > 5 and
                r.get("completed")):
            rows.append([f"{r['n']} agents (V), "
                         f"{'`--security`' if r.get('security') == 'secure' else 'plain'}",
                         f"{r['startup_s']:.2f} s", f"{r['step_latency_us']['p50'] / 1e3:.2f} ms (p50)",
                         f"{r['steps_wall_s']:.2f} s", fmt(r["cpu_s_per_step"] * 1e3, 2),
                         fmt(r["rss_mb_per_agent"])])
    return table(["skein-bench, lockstep, relayed", "start-up", "step latency p50 / p99",
                  "400 steps", "CPU ms/step", "RSS MB/agent"], rows)


def fleet(bench):
    rows = []
    for r in bench["fleet"]:
        step_ms = 1e3 * r["steps_wall_s"] / r["steps"] if r.get("steps") else 0.0
        udp, dds = r.get("udp_floor") or {}, r.get("dds_floor") or {}
        rows.append([r["n"], "loopback" if r.get("hosts", 1) == 1 else f"{r['hosts']} namespace hosts",
                     fmt(r["startup_s"]), fmt(r["wall_s"]), fmt(step_ms),
                     fmt(r["cpu_s_per_step"] * 1e3, 0), fmt(r["rss_mb_per_agent"]), r["collisions"],
                     fmt(udp["step_p50_us"] / 1e3) if udp else "",
                     fmt(dds["step_p50_us"] / 1e3) if dds else "",
                     fmt(r["step_vs_udp_floor"]) if "step_vs_udp_floor" in r else "",
                     fmt(r["step_vs_dds_floor"]) if "step_vs_dds_floor" in r else "",
                     f"{r['dds_floor_vs_udp_floor']:.2f}" if "dds_floor_vs_udp_floor" in r else ""])
    return table(["N", "hosts", "start-up s", "wall s", "ms/step", "CPU ms/step", "RSS MB/agent",
                  "collisions", "UDP floor ms", "Fast DDS floor ms", "× UDP floor", "× DDS floor",
                  "DDS floor × UDP floor"], rows)


def campaign(text):
    lines = text.splitlines()
    body = [l for l in lines if l.startswith("|")]
    notes = [l for l in lines if l and not l.startswith(("|", "#"))]
    title = next((l.lstrip("# ") for l in lines if l.startswith("#")), "")
    return "\n".join([title + ":", ""] + body + ([""] + notes if notes else []))


def families(data):
    def seeds(s):
        return ", ".join(str(x) for x in s[:8]) + (f" (+{len(s) - 8})" if len(s) > 8 else "") if s else "0"
    def worst(w):
        return f"{fmt(w['value'])} (seed {w['seed']})" if w else "-"
    rows = []
    for r in data["families"]:
        p = r["passed"]
        judged = r["runs"] - r["failed"]
        rows.append([f"`{r['family']}`", r["mode"], r["runs"],
                     f"{r['rejected']} ({100 * r['rejected'] / max(judged, 1):.0f} %)",
                     seeds(p["collision_seeds"]), seeds(p["incursion_seeds"]),
                     worst(p["worst_separation_m"]), worst(p["worst_clearance_m"]),
                     f"{r['all']['collision_runs']} / {r['all']['incursion_runs']}",
                     f"{r['formed_runs']} / {judged}",
                     f"{r['time_bound_hits']} in {r['time_bound_runs']} runs" if "time_bound_runs" in r else "-"])
    seeds_run = data["families"][0]["seeds"] if data["families"] else ""
    return (table(["family", "mode", "runs", "rejected by the test",
                   "passed: collision runs (seeds)", "passed: incursion runs (seeds)",
                   "passed: worst separation m", "passed: worst clearance m",
                   "all runs: collision / incursion runs", "every UAV formed",
                   "solves stopped by the CPU time bound"], rows) +
            f"\n\nSeeds {seeds_run}; continuous time: separation below 2 d_M = 40 m is a collision, "
            "clearance below 0 an incursion (the hard margin is 60 m).")


def wind(data):
    def worst(w):
        return f"{fmt(w['value'])} (seed {w['seed']})"
    def err(e):
        return f"{fmt(e['median_m'])} / {fmt(e['worst_m'])}" if e else "-"
    rows = [[r["world"], f"`{r['disturbance']}`", r["mode"], r["runs"], r["collision_runs"],
             r["incursion_runs"], worst(r["worst_separation_m"]), worst(r["worst_clearance_m"]),
             f"{r['formed_runs']} / {r['runs']}", err(r["formation_error_rms"]["straight"]),
             err(r["formation_error_rms"]["turn"])] for r in data["worlds"]]
    seeds_run = data["worlds"][0]["seeds"] if data["worlds"] else ""
    return (table(["world", "disturbance", "mode", "runs", "collision runs", "incursion runs",
                   "worst separation m", "worst clearance m", "every UAV formed",
                   "formation error RMS, straight 180-200 s: median / worst run, m",
                   "in the turn 130-175 s, m"], rows) +
            f"\n\npaper_arrow `--random-init` seeds {seeds_run} (deploy/wind_campaign.sh); continuous "
            "time: separation below 2 d_M = 40 m is a collision, clearance below 0 an incursion.")


def links(data):
    def num(v, digits=1):
        return "-" if v is None else fmt(v, digits)
    rows = [[r["series"], r["model"], r["mode"], r["runs"], r["collision_runs"], r["incursion_runs"],
             f"{num(r['worst_separation_m'])} (seed {r['worst_separation_seed']})",
             f"{r['formed_by_150_runs']} / {r['runs']}",
             f"{num(r['steady_error_p50_m'])} / {num(r['steady_error_max_m'])}",
             f"{num(r['prediction_error_p50_m'])} / {num(r['prediction_error_p99_max_m'])}",
             num(r["plans_lost_per_run"], 0)] for r in data["rows"]]
    seeds_run = data["rows"][0]["seeds"] if data["rows"] else ""
    targets = [r for r in data["rows"] if r["series"] == "target"]
    target_note = ("; series target: safe mode, seeds " +
                   ", ".join(f"{r['model'].split(',')[0]} {r['seeds']}" for r in targets)) if targets else ""
    return (table(["series", "model", "mode", "runs", "collision runs", "incursion runs",
                   "worst separation m", "every UAV formed by 150 s",
                   "steady formation error RMS, median / worst run, m",
                   "prediction error: median run's p50 / worst run's p99, m", "plans lost per run"], rows) +
            f"\n\npaper_arrow `--random-init` seeds {seeds_run} (deploy/link_campaign.sh); series links: "
            f"{data['disturbance']}; series wind: degraded.xml, moderate turbulence{target_note}. Continuous time: "
            "separation below 2 d_M = 40 m is a collision, clearance below 0 an incursion. Steady error: "
            "RMS distance error over the last quarter (150-200 s, which holds the end of the turn).")


TABLES = [  # (name, page, data kind, render)
    ("paper-solve", "docs/performance.md", "bench", paper_solve),
    ("safe-solve", "docs/performance.md", "bench", safe_solve),
    ("e2e", "docs/performance.md", "bench", e2e),
    ("scale", "docs/performance.md", "bench", scale),
    ("fleet", "docs/performance.md", "fleet", fleet),
    ("security", "docs/security.md", "bench", security),
    ("campaign", "docs/campaigns.md", "campaign", campaign),
    ("families", "docs/campaigns.md", "families", families),
    ("safe-solve-families", "docs/performance.md", "bench_families", safe_solve_families),
    ("fleets-n30", "docs/campaigns.md", "fleets_n30", campaign),
    ("fleets-large", "docs/campaigns.md", "fleets_large", campaign),
    ("wind", "docs/campaigns.md", "wind", wind),
    ("links", "docs/campaigns.md", "links", links),
]


def load(root, kind):
    path = os.path.join(root, FIGURES, DATA[kind])
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as f:
        return f.read() if path.endswith(".md") else json.load(f)


def render_page(text, name, block, page):
    pattern = re.compile(r"(<!-- table %s: begin -->\n)(?:.*?\n)?(<!-- table %s: end -->)"
                         % (re.escape(name), re.escape(name)), re.S)
    if not pattern.search(text):
        raise SystemExit(f"docs_tables: {page} has no markers for table '{name}'")
    return pattern.sub(lambda m: m.group(1) + block + "\n" + m.group(2), text, count=1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), ".."))
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--import", dest="imports", nargs=2, action="append", default=[],
                        metavar=("KIND", "FILE"))
    args = parser.parse_args()
    root = os.path.abspath(args.root)
    for kind, src in args.imports:
        if kind not in DATA or not os.path.isfile(src):
            print(f"docs_tables: --import {kind} {src}: expected a kind of {sorted(DATA)} and a "
                  "file", file=sys.stderr)
            return 2
        shutil.copyfile(src, os.path.join(root, FIGURES, DATA[kind]))
    pages, stale = {}, []
    for name, page, kind, render in TABLES:
        data = load(root, kind)
        if data is None:
            continue  # no result of this kind yet: the page says so in prose
        path = os.path.join(root, page)
        if page not in pages:
            with open(path, encoding="utf-8") as f:
                pages[page] = f.read()
        pages[page] = render_page(pages[page], name, render(data), page)
    for page, text in pages.items():
        path = os.path.join(root, page)
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                continue
        stale.append(page)
        if not args.check:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
    if args.check and stale:
        print("docs_tables: not the data in docs/figures/: " + ", ".join(stale) +
              " (run tools/docs_tables.py)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
