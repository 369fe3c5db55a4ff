#!/usr/bin/env python3
"""A minimal robot against a search session, what sightline-sim does: ask
the server where to look, "look" (here: every object of a world file inside
the camera's frustum), report what was seen, until the scenes are complete.

Usage: robot_loop.py WORLD.json --environment NAME [--server HOST:PORT] [--max-views N]
The models to search for and the environment must be on the server.
"""

import argparse
import json
import math

import sightline

CAMERA = {"fovXDeg": 40, "fovYDeg": 30, "near": 0.4, "far": 1.8}  # examples/env/
HEAD = {"panMinDeg": -30, "panMaxDeg": 30, "tiltMinDeg": -45, "tiltMaxDeg": 25}


def in_view(position, camera):
    """Whether a point is inside the camera's frustum (x looks forward)."""
    (w, qx, qy, qz), d = camera.orientation, [p - c for p, c in zip(position, camera.position)]
    q, t = (qx, qy, qz), [2 * c for c in (  # rotate d by the inverse quaternion: v + w t + q x t
        -qy * d[2] + qz * d[1], -qz * d[0] + qx * d[2], -qx * d[1] + qy * d[0])]
    x, y, z = (d[i] + w * t[i] - (q[(i + 1) % 3] * t[(i + 2) % 3] - q[(i + 2) % 3] * t[(i + 1) % 3])
               for i in range(3))
    return (CAMERA["near"] <= x <= CAMERA["far"] and abs(math.degrees(math.atan2(y, x))) <=
            CAMERA["fovXDeg"] / 2 and abs(math.degrees(math.atan2(z, x))) <= CAMERA["fovYDeg"] / 2)


def main() -> None:
    parser = argparse.ArgumentParser(description="Search a world file's scenes.")
    parser.add_argument("world")
    parser.add_argument("--environment", required=True)
    parser.add_argument("--server")
    parser.add_argument("--max-views", type=int, default=30)
    args = parser.parse_args()
    with open(args.world) as f:
        world = [sightline.Observation(o["type"], str(o.get("id", "")), tuple(o["position"]),
                                       tuple(o["orientation"])) for o in json.load(f)["objects"]]

    client = sightline.Client(args.server)
    robot = sightline.RobotState(3.45, 0.45, 90)  # start group 0 of the example kitchen
    with client.search(environment=args.environment, robot=robot, camera=CAMERA,
                       robot_model=HEAD, search_demonstrated_places=True) as search:
        for number in range(1, args.max_views + 1):
            view = search.next_view(robot)
            if not view.found:
                print(f"no view: {view.reason}")
                break
            robot = view.robot  # drive there and point the head
            seen = [o for o in world if o.type in view.object_types
                    and in_view(o.position, view.camera_pose)]
            report = search.report(seen)
            print(f"view {number}: at ({robot.x:.2f}, {robot.y:.2f}) looking for "
                  f"{', '.join(view.object_types)}: saw {len(seen)}, {report.new_objects} new")
            if report.complete:
                break
        print("complete" if search.complete else "not complete", "after", number, "views:",
              ", ".join(f"{i.category} {i.confidence:.0%}" for i in report.instances))


if __name__ == "__main__":
    main()
