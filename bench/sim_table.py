#!/usr/bin/env python3
"""Tables of sightline-sim episodes (the --summary-json files of one directory).

First, one row per world, noise and strategy over every start and seed:
episodes, how many completed the sought scenes, median and worst simulated
time (s), median views and metres, and how many stopped by themselves
(not at the view budget). Then asr against direct per world and noise, with
the issue's targets: where direct completes, asr's median time as a share of
direct's and asr's worst episode against direct's on the same start and
noise; where nothing completes, asr's time against direct's time to cover
every reachable place (target <= 1.25) and what asr reported missing.
Usage: sim_table.py DIR
"""
import json
import pathlib
import statistics
import sys


def median(values):
    return statistics.median(values) if values else None


def cell(value, digits=0):
    return "-" if value is None else f"{value:.{digits}f}"


def noisy(e):
    n = e.get("noise", {})
    return bool(n.get("position") or n.get("angle") or n.get("miss_probability") or n.get("occlusion"))


def by_budget(e):
    return e["stop_reason"].startswith("view budget")


def main():
    episodes = [json.loads(p.read_text()) for p in sorted(pathlib.Path(sys.argv[1]).glob("*.json"))]
    groups = {}
    for e in episodes:
        key = (pathlib.Path(e["world"]).stem, "noisy" if noisy(e) else "clean")
        groups.setdefault(key, {}).setdefault(e["strategy"], []).append(e)

    print("| world | noise | strategy | episodes | complete | simulated s median / worst | "
          "views median | travel m median | stopped by itself |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (world, noise), by in sorted(groups.items()):
        for strategy in ("asr", "direct", "coverage"):
            runs = by.get(strategy, [])
            if not runs:
                continue
            times = [r["simulated_s"] for r in runs]
            done = sum(r["complete"] for r in runs)
            itself = sum(not by_budget(r) for r in runs)
            print(f"| {world} | {noise} | {strategy} | {len(runs)} | {done} | "
                  f"{cell(median(times))} / {cell(max(times))} | "
                  f"{cell(median([r['views'] for r in runs]))} | "
                  f"{cell(median([r['travel_m'] for r in runs]), 1)} | {itself} |")

    print()
    print("| world | noise | direct complete | asr complete | asr/direct median time | "
          "worst asr/direct (same start) | asr missing (any episode) |")
    print("|---|---|---|---|---|---|---|")
    for (world, noise), by in sorted(groups.items()):
        asr, direct = by.get("asr", []), by.get("direct", [])
        if not asr or not direct:
            continue
        direct_by_start = {}
        for d in direct:
            direct_by_start.setdefault(d["start"], []).append(d["simulated_s"])
        worst = max((a["simulated_s"] / median(direct_by_start[a["start"]])
                     for a in asr if a["start"] in direct_by_start), default=None)
        share = median([a["simulated_s"] for a in asr]) / median([d["simulated_s"] for d in direct])
        missing = set()
        for a in asr:
            if a["complete"]:
                continue
            for m in a.get("missing", []):
                missing.add(m["category"] + ": " + (", ".join(m["objects"]) or "nothing found"))
        print(f"| {world} | {noise} | {sum(d['complete'] for d in direct)}/{len(direct)} | "
              f"{sum(a['complete'] for a in asr)}/{len(asr)} | {share:.0%} | "
              f"{cell(worst, 2)} | {'; '.join(sorted(missing)) or '-'} |")


if __name__ == "__main__":
    main()
