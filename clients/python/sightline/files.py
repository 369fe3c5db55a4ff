"""The JSON files of docs/formats.md, read into API messages: demonstration
files, query files, the object database, occupancy maps and predicted poses.

Every error names the file and the JSON path, as the CLI's do.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Mapping, Union

from sightline import conversion as c
from sightline.errors import InputError
from sightline.v1 import demonstration_pb2, recognition_pb2, search_pb2, types_pb2

PathLike = Union[str, "os.PathLike[str]"]


def read_json(path: PathLike) -> Any:
    """The parsed document; NaN and Infinity are refused as JSON has neither."""
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f, parse_constant=_refuse_constant)
    except OSError as e:
        raise InputError(f"{os.fspath(path)}: cannot open file: {e.strerror}") from None
    except ValueError as e:
        raise InputError(f"{os.fspath(path)}: $: invalid JSON: {e}") from None


def _refuse_constant(name: str) -> None:
    raise ValueError(f"{name} is not JSON")


def in_file(path: PathLike, read: Any) -> Any:
    """Runs read(); an InputError from it is prefixed with the file's name."""
    try:
        return read()
    except InputError as e:
        raise InputError(f"{os.fspath(path)}: {e.message}") from None


Scene = tuple[demonstration_pb2.DemonstrationHeader, list[types_pb2.Snapshot]]


def scenes(document: Any) -> list[Scene]:
    """The categories of a demonstration file, single- or multi-scene form."""
    if not isinstance(document, Mapping):
        raise InputError(f"$: expected an object, got {c.kind(document)}")
    if "scenes" in document and "category" in document:
        raise InputError("$: both \"scenes\" and \"category\" at the top level")
    _check_order(document, "")
    if "scenes" not in document:
        return [_scene(document, "", "", [])]
    shared = [c.object_type(t, f"object_types[{i}]")
              for i, t in enumerate(c.array(document.get("object_types", []), "object_types"))]
    source = c.string(document.get("source", ""), "source")
    return [_scene(s, f"scenes[{i}]", source, shared)
            for i, s in enumerate(c.array(document["scenes"], "scenes"))]


def _check_order(node: Mapping[str, Any], path: str) -> None:
    if "quaternion_order" in node and node["quaternion_order"] != "wxyz":
        raise InputError(f"{c.join(path, 'quaternion_order')}: only \"wxyz\" is supported, "
                         f"got {json.dumps(node['quaternion_order'])}")


def _scene(node: Any, path: str, source: str, shared: list[types_pb2.ObjectType]) -> Scene:
    category = c.string(c.field(node, "category", path), c.join(path, "category"))
    _check_order(node, path)
    snapshots = [types_pb2.Snapshot(objects=c.observations(
                     c.field(s, "objects", f"{c.join(path, 'snapshots')}[{i}]"),
                     f"{c.join(path, 'snapshots')}[{i}].objects"))
                 for i, s in enumerate(c.array(c.field(node, "snapshots", path),
                                               c.join(path, "snapshots")))]
    object_types = list(shared)
    for i, t in enumerate(c.array(node.get("object_types", []), c.join(path, "object_types"))):
        own = c.object_type(t, f"{c.join(path, 'object_types')}[{i}]")
        at = next((k for k, known in enumerate(object_types) if known.type == own.type), None)
        if at is None:
            object_types.append(own)
        else:
            object_types[at] = own  # in place, keeping the shared order
    header = demonstration_pb2.DemonstrationHeader(
        category=category, source=c.string(node.get("source", source), c.join(path, "source")),
        idempotency_key=c.string(node.get("idempotency_key", ""),
                                 c.join(path, "idempotency_key")),
        object_types=object_types)
    return header, snapshots


def query_objects(document: Any) -> list[types_pb2.ObjectObservation]:
    """A query file's objects, or the first snapshot of a demonstration file's
    first scene (as `sightline recognize` reads it)."""
    if isinstance(document, Mapping) and "objects" in document:
        return c.observations(document["objects"], "objects")
    found = scenes(document)
    if not found or not found[0][1]:
        raise InputError("$: neither \"objects\" nor a scene with a snapshot")
    return list(found[0][1][0].objects)


def object_database(document: Any) -> list[types_pb2.ObjectType]:
    """One ObjectType per type, sorted: axial if any entry says
    rotation_invariant, normals from the first entry that has any (the type's
    own `<Type>.nv.txt` list when it is there)."""
    objects = c.field(document, "objects", "$")
    if not isinstance(objects, Mapping):
        raise InputError("objects: expected an object keyed by recognizer/type")
    axial: dict[str, bool] = {}
    normals: dict[str, list[tuple[float, ...]]] = {}
    for key, entry in objects.items():
        path = f"objects.{key}"
        type_ = c.string(c.field(entry, "type", path), f"{path}.type")
        invariant = c.field(entry, "rotation_invariant", path)
        if not isinstance(invariant, bool):
            raise InputError(f"{path}.rotation_invariant: expected a boolean")
        axial[type_] = axial.get(type_, False) or invariant
        if not normals.get(type_):
            normals[type_] = _entry_normals(entry, type_, path)
    result = []
    for type_ in sorted(axial):
        message = types_pb2.ObjectType(
            type=type_, symmetry=types_pb2.SYMMETRY_AXIAL if axial[type_] else
            types_pb2.SYMMETRY_NONE, normals=[c.vector3(n) for n in normals[type_]])
        if axial[type_]:
            message.axis.CopyFrom(types_pb2.Vector3(y=1.0))
        result.append(message)
    return result


def _entry_normals(entry: Mapping[str, Any], type_: str, path: str) -> list[tuple[float, ...]]:
    files = entry.get("normals")
    if not files:
        return []
    if not isinstance(files, Mapping):
        raise InputError(f"{path}.normals: expected an object keyed by normals file")
    chosen = f"{type_}.nv.txt" if f"{type_}.nv.txt" in files else next(iter(files))
    where = f"{path}.normals.{chosen}"
    return [c.numbers(n, 3, f"{where}[{i}]") for i, n in enumerate(c.array(files[chosen], where))]


def occupancy_map(document: Any) -> search_pb2.OccupancyMap:
    """A ROS map_server grid: width, height, resolution, origin [x, y, yaw]
    and data_rle [[value, count], ...] or data; -1 (unknown) becomes 255."""
    width = _integer(c.field(document, "width", "$"), "width")
    height = _integer(c.field(document, "height", "$"), "height")
    resolution = c.number(c.field(document, "resolution", "$"), "resolution")
    x, y, yaw = c.numbers(c.field(document, "origin", "$"), 3, "origin")
    if "data_rle" in document:
        cells = bytearray()
        for i, run in enumerate(c.array(document["data_rle"], "data_rle")):
            value, count = c.array(run, f"data_rle[{i}]")
            cells += bytes([_cell(value, f"data_rle[{i}][0]")]) * _integer(count,
                                                                           f"data_rle[{i}][1]")
    else:
        cells = bytearray(_cell(v, f"data[{i}]")
                          for i, v in enumerate(c.array(c.field(document, "data", "$"), "data")))
    if len(cells) != width * height:
        raise InputError(f"$: {len(cells)} cells, but width x height is {width * height}")
    return search_pb2.OccupancyMap(
        width=width, height=height, resolution=resolution, cells=bytes(cells),
        origin=c.pose((x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))))


def _integer(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{path}: expected an integer, got {c.kind(value)}")
    return value


def _cell(value: Any, path: str) -> int:
    v = _integer(value, path)
    if not -1 <= v <= 100:
        raise InputError(f"{path}: expected -1 or 0..100, got {v}")
    return 255 if v < 0 else v


def predicted_poses(document: Any) -> list[recognition_pb2.PredictedPose]:
    """{"poses": [...]}, as `sightline predict --out` writes."""
    return [c.predicted_pose(p, f"poses[{i}]")
            for i, p in enumerate(c.array(c.field(document, "poses", "$"), "poses"))]
