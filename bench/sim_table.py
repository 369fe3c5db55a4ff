#!/usr/bin/env python3
"""Table of sightline-sim episodes (the --summary-json files of one directory).

One row per world, start pose and strategy, over the seeds: the median
views and travel spent, how many episodes completed the sought scenes and
their median views and travel, how many found every object of the sought
types present in the world and the median views until the last of them;
then asr's medians as a share of coverage's where both have them.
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


def ratio(a, b):
    return "-" if a is None or not b else f"{a / b:.0%}"


def main():
    episodes = [json.loads(p.read_text()) for p in sorted(pathlib.Path(sys.argv[1]).glob("*.json"))]
    groups = {}
    for e in episodes:
        world = pathlib.Path(e["world"]).stem
        groups.setdefault((world, e["start"]), {}).setdefault(e["strategy"], []).append(e)
    print("| world | start | strategy | episodes | views / travel m spent | complete | "
          "views / travel m to complete | all found | views to all found |")
    print("|---|---|---|---|---|---|---|---|---|")
    shares = []
    for (world, start), by in sorted(groups.items()):
        medians = {}
        for strategy in ("asr", "coverage"):
            runs = by.get(strategy, [])
            done = [r for r in runs if r["complete"]]
            found_all = [r for r in runs if r.get("all_sought_found_view", 0) > 0]
            views = median([r["views"] for r in done])
            travel = median([r["travel_m"] for r in done])
            to_all = median([r["all_sought_found_view"] for r in found_all])
            medians[strategy] = (views, travel, to_all)
            spent = f"{cell(median([r['views'] for r in runs]))} / {cell(median([r['travel_m'] for r in runs]), 1)}"
            print(f"| {world} | {start} | {strategy} | {len(runs)} | {spent} | {len(done)} | "
                  f"{cell(views)} / {cell(travel, 1)} | {len(found_all)} | {cell(to_all)} |")
        (av, at, aa), (cv, ct, ca) = medians["asr"], medians["coverage"]
        shares.append((world, start, ratio(av, cv), ratio(at, ct), ratio(aa, ca)))
    print()
    print("| world | start | asr/coverage views to complete | travel to complete | views to all found |")
    print("|---|---|---|---|---|")
    for world, start, views, travel, to_all in shares:
        print(f"| {world} | {start} | {views} | {travel} | {to_all} |")


if __name__ == "__main__":
    main()
