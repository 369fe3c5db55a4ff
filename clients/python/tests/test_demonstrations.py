"""upload, import_asr, demonstrations, delete_demonstration."""

from __future__ import annotations

import json
import pathlib
import sqlite3

import pytest

import sightline
from conftest import Server, cli


def test_upload_stores_every_category_and_again_is_a_no_op(server: Server, examples):
    with server.client() as client:
        first = client.upload(examples / "breakfast.json")
        assert [(d.category, d.snapshot_count, d.object_count) for d in first] == [
            ("breakfast_setting", 60, 6), ("coffee_corner", 60, 4)]
        assert all(d.id.startswith("demo-") and d.namespace == "default" for d in first)
        again = client.upload(str(examples / "breakfast.json"))
        assert [d.id for d in again] == [d.id for d in first]
        assert [d.id for d in client.demonstrations()] == [d.id for d in first]
        assert [d.id for d in client.demonstrations("coffee_corner")] == [first[1].id]


def test_the_cli_and_the_client_store_a_file_once(tmp_path: pathlib.Path, examples):
    """Both derive the same idempotency key, so the CLI's upload of the file
    is what the client's upload returns."""
    server = Server(tmp_path)
    try:
        printed = cli("upload", str(examples / "breakfast.json"), server=server)
        with server.client() as client:
            ids = [d.id for d in client.upload(examples / "breakfast.json")]
            assert len(client.demonstrations()) == 2
        assert printed.split()[0] == ids[0] and ids[1] in printed
    finally:
        server.stop()


def test_upload_takes_parsed_scenes_and_the_object_database(client: sightline.Client, examples):
    scene = json.loads((examples / "breakfast.json").read_text())["scenes"][1]
    scene = {"category": "coffee_no_types", "snapshots": scene["snapshots"][:5]}
    [stored] = client.upload(scene, object_db=str(examples / "env/object_database.json"))
    assert stored.snapshot_count == 5
    symmetry = {t.type: t.symmetry for t in stored.proto.object_types}
    axial, none = 2, 1  # SYMMETRY_AXIAL, SYMMETRY_NONE
    assert symmetry == {"CoffeeMachine": none, "Cup": axial, "MilkJug": none, "SugarBowl": axial}
    client.delete_demonstration(stored.id)
    assert stored.id not in [d.id for d in client.demonstrations()]
    with pytest.raises(sightline.NotFound, match=stored.id):
        client.delete_demonstration(stored.id)


def test_a_refused_upload_stores_nothing(client: sightline.Client):
    good = {"category": "part_one", "snapshots": [{"objects": [
        {"type": "Cup", "id": "1", "position": [0, 0, 0], "orientation": [1, 0, 0, 0]}]}]}
    bad = {"category": "part_two", "snapshots": [{"objects": [
        {"type": "Cup", "id": "1", "position": [0, 0, 0], "orientation": [0, 0, 0, 0]}]}]}
    before = len(client.demonstrations())
    with pytest.raises(sightline.InvalidArgument, match="removed the 1 demonstrations"):
        client.upload([good, bad])
    assert len(client.demonstrations()) == before


def test_a_malformed_file_names_the_file_and_path(client: sightline.Client, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"category": "x", "snapshots": [{"objects": [
        {"type": "Cup", "id": "1", "position": [0, 0], "orientation": [1, 0, 0, 0]}]}]}))
    with pytest.raises(sightline.InputError) as refused:
        client.upload(path)
    assert refused.value.message == (
        f"{path}: snapshots[0].objects[0].position: expected an array of 3 numbers, "
        "got an array of 2 elements")


def _write_recording(path: pathlib.Path, scenes: list[dict], schema: int) -> None:
    """An asr-ros recording with the table definitions of docs/formats.md §6."""
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE recorded_patterns (id INTEGER PRIMARY KEY, name TEXT UNIQUE)")
    db.execute("CREATE TABLE recorded_sets (id INTEGER PRIMARY KEY, patternId INTEGER)")
    pose = "px FLOAT, py FLOAT, pz FLOAT, qw FLOAT, qx FLOAT, qy FLOAT, qz FLOAT"
    if schema == 1:
        db.execute("CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, "
                   f"observedId TEXT, setId INTEGER, {pose}, ressourcePath TEXT)")
    else:
        db.execute("CREATE TABLE recorded_objects (id INTEGER PRIMARY KEY, type TEXT, "
                   "observedId TEXT, resourcePath TEXT)")
        db.execute("CREATE TABLE recorded_poses (id INTEGER PRIMARY KEY, objectId INTEGER, "
                   f"setId INTEGER, {pose})")
    objects: dict[tuple[str, str], int] = {}
    for scene in scenes:
        pattern = db.execute("INSERT INTO recorded_patterns (name) VALUES (?)",
                             (scene["category"],)).lastrowid
        for snapshot in scene["snapshots"]:
            set_id = db.execute("INSERT INTO recorded_sets (patternId) VALUES (?)",
                                (pattern,)).lastrowid
            for o in snapshot["objects"]:
                values = (*o["position"], *o["orientation"])
                if schema == 1:
                    db.execute("INSERT INTO recorded_objects (type, observedId, setId, px, py, pz,"
                               " qw, qx, qy, qz) VALUES (?,?,?,?,?,?,?,?,?,?)",
                               (o["type"], o["id"], set_id, *values))
                    continue
                key = (o["type"], o["id"])
                if key not in objects:
                    objects[key] = db.execute("INSERT INTO recorded_objects (type, observedId) "
                                              "VALUES (?, ?)", key).lastrowid
                db.execute("INSERT INTO recorded_poses (objectId, setId, px, py, pz, qw, qx, qy,"
                           " qz) VALUES (?,?,?,?,?,?,?,?,?)", (objects[key], set_id, *values))
    db.commit()
    db.close()


@pytest.mark.parametrize("schema", [1, 2])
def test_import_asr_reads_both_schema_generations(client, examples, tmp_path, schema):
    scenes = json.loads((examples / "breakfast.json").read_text())["scenes"]
    for scene in scenes:
        scene["category"] = f"asr{schema}_{scene['category']}"
    path = tmp_path / f"recording_v{schema}.sqlite"
    _write_recording(path, scenes, schema)
    stored = client.import_asr(str(path), object_db=str(examples / "env/object_database.json"))
    assert [(d.category, d.snapshot_count, d.object_count, d.source) for d in stored] == [
        (f"asr{schema}_breakfast_setting", 60, 6, f"asr-ros recording {path.name}"),
        (f"asr{schema}_coffee_corner", 60, 4, f"asr-ros recording {path.name}")]
    # The snapshots of the JSON file, with the confidence 1 a recording
    # implies: the server's checksum of the snapshots agrees.
    for scene in scenes:
        scene["category"] += "_json"
        for snapshot in scene["snapshots"]:
            for o in snapshot["objects"]:
                o["confidence"] = 1.0
    from_json = client.upload({"scenes": scenes})
    assert [d.sha256 for d in stored] == [d.sha256 for d in from_json]


def test_import_asr_refuses_what_is_not_a_recording(client, tmp_path):
    path = tmp_path / "empty.sqlite"
    sqlite3.connect(path).close()
    with pytest.raises(sightline.InputError, match="missing table recorded_patterns"):
        client.import_asr(str(path))


def test_a_recording_that_repeats_a_stored_category_returns_it_and_uploads_the_rest(
        client, examples, tmp_path):
    """The same demonstration in another file differs only in its source: it
    is returned as stored, not refused, and the rest of the file is stored."""
    scenes = json.loads((examples / "breakfast.json").read_text())["scenes"]
    for scene in scenes:
        scene["category"] = "repeated_" + scene["category"]
    first, second = tmp_path / "first.sqlite", tmp_path / "second.sqlite"
    _write_recording(first, scenes[:1], 2)
    _write_recording(second, scenes, 2)
    [stored] = client.import_asr(str(first))
    both = client.import_asr(str(second))
    assert [d.category for d in both] == [s["category"] for s in scenes]
    assert both[0].id == stored.id and both[0].source == f"asr-ros recording {first.name}"
    assert both[1].source == f"asr-ros recording {second.name}"
    for scene in scenes:
        assert len(client.demonstrations(scene["category"])) == 1


def test_a_key_stored_with_other_content_stops_the_upload_before_anything_is_sent(client):
    scene = {"category": "keyed", "snapshots": [
        {"objects": [{"type": "Cup", "id": "1", "position": [0, 0, 0], "orientation": [1, 0, 0, 0]}]}]}
    client.upload(scene, idempotency_key="recording-7")
    moved = json.loads(json.dumps(scene))
    moved["snapshots"][0]["objects"][0]["position"] = [1, 0, 0]
    other = {"category": "other", "snapshots": scene["snapshots"]}
    with pytest.raises(sightline.AlreadyExists, match="nothing uploaded: category keyed"):
        client.upload({"scenes": [other, {**moved, "idempotency_key": "recording-7"}]})
    assert len(client.demonstrations("keyed")) == 1
    assert client.demonstrations("other") == []
