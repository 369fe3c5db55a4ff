"""recognize, predict_poses, put_environment, next_best_view."""

from __future__ import annotations

import json

import pytest

import sightline


def _world(examples) -> list[dict]:
    return json.loads((examples / "worlds/breakfast_kitchen.json").read_text())["objects"]


def test_recognize_a_query_file(learned: sightline.Client, examples):
    [instance] = learned.recognize(examples / "queries/breakfast_partial.json")
    assert instance.category == "breakfast_setting"
    assert instance.confidence == pytest.approx(4 / 6)
    assert instance.coverage == pytest.approx(4 / 6)
    assert {str(o) for o in instance.missing} == {"Cup#1", "Spoon#1"}
    assert [(m.input_index, str(m.input_object)) for m in instance.matched] == [
        (0, "Placemat#1"), (1, "Plate#1"), (2, "Knife#1"), (3, "Fork#1")]
    x, y, z = instance.reference_pose.position
    assert abs(x + 1.2) < 0.2 and abs(y - 3.4) < 0.4 and 0.7 < z < 0.9
    with pytest.raises(dataclasses_frozen()):
        instance.confidence = 1.0  # type: ignore[misc]


def test_recognize_sends_only_the_declared_noise(learned: sightline.Client, examples):
    query = examples / "queries/breakfast_partial.json"
    assert isinstance(learned.recognize(query, position_noise=0.0, angle_noise=4.0), list)
    with pytest.raises(sightline.InvalidArgument, match="parameters.detector_noise.angle_deg"):
        learned.recognize(query, angle_noise=120.0)
    with pytest.raises(sightline.InvalidArgument, match="parameters.detector_noise.position_m"):
        learned.predict_poses(query, position_noise=-1.0)


def dataclasses_frozen() -> type[Exception]:
    import dataclasses
    return dataclasses.FrozenInstanceError


def test_recognize_observations_and_shapes_alike(learned: sightline.Client, examples):
    shapes = json.loads((examples / "queries/coffee_and_breakfast.json").read_text())["objects"]
    observations = [sightline.Observation(o["type"], o["id"], tuple(o["position"]),
                                          tuple(o["orientation"])) for o in shapes]
    from_shapes = learned.recognize(shapes)
    assert learned.recognize(observations) == from_shapes
    assert sorted((i.category, len(i.matched)) for i in from_shapes) == [
        ("breakfast_setting", 6), ("coffee_corner", 4)]
    assert learned.recognize(shapes, categories=["coffee_corner"])[0].category == "coffee_corner"
    assert learned.recognize(shapes[:3], min_confidence=1.0) == []


def test_predict_poses_of_the_missing_objects(learned: sightline.Client, examples):
    prediction = learned.predict_poses(examples / "queries/breakfast_partial.json",
                                       categories=["breakfast_setting"], pose_budget=200, seed=4)
    assert len(prediction.poses) == 200
    assert {str(p.object) for p in prediction.poses} == {"Cup#1", "Spoon#1"}
    assert prediction.instances[0].category == "breakfast_setting"
    again = learned.predict_poses(examples / "queries/breakfast_partial.json",
                                  categories=["breakfast_setting"], pose_budget=200, seed=4)
    assert again.poses == prediction.poses  # reproducible for a seed


def test_put_environment_and_next_best_view(learned: sightline.Client, examples):
    environment = learned.put_environment(str(examples / "env/lab_map.json"))
    assert (environment.name, environment.width, environment.height) == ("lab_map", 134, 110)
    assert environment.resolution == pytest.approx(0.05) and len(environment.sha256) == 64
    assert learned.put_environment(examples / "env/lab_map.json").version == \
        environment.version + 1
    seen = [o for o in _world(examples) if o["type"] in ("Placemat", "Plate", "Knife", "Fork")]
    prediction = learned.predict_poses(seen, categories=["breakfast_setting"])
    view = learned.next_best_view(prediction, "lab_map", (3.45, 0.45, 90),
                                  object_db=str(examples / "env/object_database.json"))
    assert view.found and view.covered_poses > 0 and 0 < view.rating <= 1
    assert set(view.object_types) <= {"Cup", "Spoon"} and view.object_types
    assert view.robot is not None and view.camera_pose is not None
    # The predicted poses as the file shape give the same view.
    shapes = [{"type": p.object.type, "id": p.object.id, "position": list(p.pose.position),
               "orientation": list(p.pose.orientation), "weight": p.weight}
              for p in prediction.poses]
    same = learned.next_best_view({"poses": shapes}, "lab_map", sightline.RobotState(3.45, 0.45, 90),
                                  object_db=str(examples / "env/object_database.json"))
    assert same.robot == view.robot
    # Once that view is searched, the next one looks elsewhere.
    after = learned.next_best_view(prediction, "lab_map", view.robot, searched_views=[view],
                                   object_db=str(examples / "env/object_database.json"))
    assert not after.found or after.camera_pose != view.camera_pose
