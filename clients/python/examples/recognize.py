#!/usr/bin/env python3
"""Recognizes the scenes in a query file and prints every instance: what
`sightline recognize` shows, from Python.

Usage: recognize.py QUERY.json [--server HOST:PORT] [--min-confidence X]
(server default: $SIGHTLINE_SERVER, else localhost:50051; token: $SIGHTLINE_TOKEN)
"""

import argparse

import sightline


def main() -> None:
    parser = argparse.ArgumentParser(description="Recognize the scenes in a query file.")
    parser.add_argument("query", help="query file {\"objects\": [...]} or demonstration file")
    parser.add_argument("--server")
    parser.add_argument("--min-confidence", type=float, default=0.0)
    args = parser.parse_args()

    with sightline.Client(args.server) as client:
        instances = client.recognize(args.query, min_confidence=args.min_confidence)
    if not instances:
        print("no scene recognized")
    for instance in instances:
        total = len(instance.matched) + len(instance.missing)
        x, y, z = instance.reference_pose.position
        print(f"{instance.category}  version {instance.model_version}  "
              f"confidence {instance.confidence:.1%}  coverage {len(instance.matched)}/{total}")
        print(f"  reference  ({x:.3f}, {y:.3f}, {z:.3f}) m")
        print("  matched   ", ", ".join(str(m.model_object) for m in instance.matched))
        print("  missing   ", ", ".join(str(o) for o in instance.missing) or "-")


if __name__ == "__main__":
    main()
