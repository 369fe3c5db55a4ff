"""asr-ros scene recordings (SQLite, both schema generations of
docs/formats.md §6), read into demonstration scenes: one per recorded
pattern, one snapshot per recorded set, in recording order.
"""

from __future__ import annotations

import os
import sqlite3

from sightline import conversion as c
from sightline.errors import InputError
from sightline.files import PathLike, Scene
from sightline.v1 import demonstration_pb2, types_pb2

_POSE = ("px", "py", "pz", "qw", "qx", "qy", "qz")


def read_recording(path: PathLike) -> list[Scene]:
    """The recording's patterns; the file is opened read-only."""
    name = os.fspath(path)
    if not os.path.isfile(name):
        raise InputError(f"{name}: cannot open: no such file")
    try:
        db = sqlite3.connect(f"file:{name}?mode=ro", uri=True)
    except sqlite3.Error as e:
        raise InputError(f"{name}: cannot open: {e}") from None
    try:
        return _read(db, name)
    except sqlite3.DatabaseError as e:
        raise InputError(f"{name}: not an SQLite database ({e})") from None
    finally:
        db.close()


def _text(value: object) -> str:
    """NULL reads as "", as in the original; numbers as their spelling."""
    return "" if value is None else str(value)


def _columns(db: sqlite3.Connection, table: str) -> set[str]:
    return {row[1] for row in db.execute(f"PRAGMA table_info({table})")}


def _require(db: sqlite3.Connection, name: str, table: str, columns: tuple[str, ...]) -> None:
    have = _columns(db, table)
    if not have:
        raise InputError(f"{name}: not an asr-ros recording: missing table {table}")
    for column in columns:
        if column not in have:
            raise InputError(f"{name}: not an asr-ros recording: table {table} has no column "
                             f"{column}")


def _read(db: sqlite3.Connection, name: str) -> list[Scene]:
    _require(db, name, "recorded_patterns", ("id", "name"))
    _require(db, name, "recorded_sets", ("id", "patternId"))
    if _columns(db, "recorded_poses"):  # schema v2: objects normalized out of the poses
        _require(db, name, "recorded_objects", ("id", "type", "observedId"))
        _require(db, name, "recorded_poses", ("id", "objectId", "setId", *_POSE))
        rows = db.execute(
            "SELECT p.id, p.setId, o.id, o.type, o.observedId, " +
            ", ".join(f"p.{k}" for k in _POSE) +
            " FROM recorded_poses p LEFT JOIN recorded_objects o ON o.id = p.objectId"
            " ORDER BY p.id").fetchall()
        table = "recorded_poses"
    else:
        _require(db, name, "recorded_objects", ("id", "type", "observedId", "setId", *_POSE))
        rows = db.execute("SELECT id, setId, id, type, observedId, " + ", ".join(_POSE) +
                          " FROM recorded_objects ORDER BY id").fetchall()
        table = "recorded_objects"
    patterns = db.execute("SELECT id, name FROM recorded_patterns ORDER BY id").fetchall()
    sets = db.execute("SELECT id, patternId FROM recorded_sets ORDER BY id").fetchall()
    known = {pid for pid, _ in patterns}
    snapshots: dict[int, types_pb2.Snapshot] = {}
    by_pattern: dict[int, list[types_pb2.Snapshot]] = {pid: [] for pid in known}
    for set_id, pattern_id in sets:
        if pattern_id not in known:
            raise InputError(f"{name}: inconsistent asr-ros recording: recorded_sets id {set_id}: "
                             f"patternId {pattern_id} is not in recorded_patterns")
        snapshots[set_id] = types_pb2.Snapshot()
        by_pattern[pattern_id].append(snapshots[set_id])
    for row_id, set_id, object_id, type_, observed, *pose in rows:
        where = f"{name}: inconsistent asr-ros recording: {table} id {row_id}"
        if set_id not in snapshots:
            raise InputError(f"{where}: setId {set_id} is not in recorded_sets")
        if object_id is None:
            raise InputError(f"{where}: objectId is not in recorded_objects")
        for key, value in zip(_POSE, pose):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{where}: {key} is not a number")
        snapshots[set_id].objects.append(types_pb2.ObjectObservation(
            type=_text(type_), id=_text(observed), confidence=1.0,
            pose=c.pose(pose[:3], pose[3:])))
    source = f"asr-ros recording {os.path.basename(name)}"
    return [(demonstration_pb2.DemonstrationHeader(category=_text(pattern), source=source),
             by_pattern[pid]) for pid, pattern in patterns]
