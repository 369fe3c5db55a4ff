"""The one translation between the JSON-file shapes (and the dataclasses of
sightline.types) and the API's protobuf messages.

Inputs are checked for structure only, with errors naming the JSON path as
the CLI's parsers do; value rules (zero quaternions, names) are the server's.
"""

from __future__ import annotations

import dataclasses
import datetime
from typing import Any, Iterable, Mapping, Optional, Sequence, TypeVar

from google.protobuf import json_format
from google.protobuf.message import Message

from sightline import values
from sightline.errors import InputError
from sightline.v1 import model_pb2, recognition_pb2, search_pb2, types_pb2

M = TypeVar("M", bound=Message)

_SYMMETRIES = {"none": types_pb2.SYMMETRY_NONE, "axial": types_pb2.SYMMETRY_AXIAL,
               "spherical": types_pb2.SYMMETRY_SPHERICAL}
_JOB_STATES = {model_pb2.JOB_STATE_QUEUED: "queued", model_pb2.JOB_STATE_RUNNING: "running",
               model_pb2.JOB_STATE_SUCCEEDED: "succeeded", model_pb2.JOB_STATE_FAILED: "failed",
               model_pb2.JOB_STATE_CANCELLED: "cancelled"}
STRATEGIES = {"star": model_pb2.TOPOLOGY_STRATEGY_STAR,
              "complete": model_pb2.TOPOLOGY_STRATEGY_COMPLETE,
              "heuristic": model_pb2.TOPOLOGY_STRATEGY_HEURISTIC,
              "optimized": model_pb2.TOPOLOGY_STRATEGY_OPTIMIZED,
              "explicit": model_pb2.TOPOLOGY_STRATEGY_EXPLICIT}
OPTIMIZERS = {"hill-climbing": model_pb2.OPTIMIZER_HILL_CLIMBING,
              "annealing": model_pb2.OPTIMIZER_SIMULATED_ANNEALING,
              "record-hunt": model_pb2.OPTIMIZER_RECORD_HUNT}


# --- checked reading of JSON shapes ---------------------------------------

def field(node: Mapping[str, Any], name: str, path: str) -> Any:
    """A required field of a JSON object."""
    if not isinstance(node, Mapping):
        raise InputError(f"{path}: expected an object, got {kind(node)}")
    if name not in node:
        raise InputError(f"{join(path, name)}: missing required field")
    return node[name]


def string(value: Any, path: str) -> str:
    if not isinstance(value, str):
        raise InputError(f"{path}: expected a string, got {kind(value)}")
    return value


def number(value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{path}: expected a number, got {kind(value)}")
    return float(value)


def numbers(value: Any, count: int, path: str) -> tuple[float, ...]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise InputError(f"{path}: expected an array of {count} numbers, got {kind(value)}")
    if len(value) != count:
        raise InputError(f"{path}: expected an array of {count} numbers, "
                         f"got an array of {len(value)} elements")
    return tuple(number(v, f"{path}[{i}]") for i, v in enumerate(value))


def array(value: Any, path: str) -> Sequence[Any]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise InputError(f"{path}: expected an array, got {kind(value)}")
    return value


def object_id(value: Any, path: str) -> str:
    """Ids are strings; an integer is read as its decimal spelling."""
    if isinstance(value, str):
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    raise InputError(f"{path}: expected a string or an integer, got {kind(value)}")


def join(path: str, name: str) -> str:
    return name if path in ("", "$") else f"{path}.{name}"


def kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Mapping):
        return "an object"
    return "an array" if isinstance(value, Sequence) else type(value).__name__


# --- to protobuf ------------------------------------------------------------

def vector3(xyz: Sequence[float]) -> types_pb2.Vector3:
    return types_pb2.Vector3(x=xyz[0], y=xyz[1], z=xyz[2])


def pose(position: Sequence[float], orientation: Sequence[float]) -> types_pb2.Pose:
    w, x, y, z = orientation
    return types_pb2.Pose(position=vector3(position),
                          orientation=types_pb2.Quaternion(w=w, x=x, y=y, z=z))


def observation(value: Any, path: str = "object") -> types_pb2.ObjectObservation:
    """An Observation, a JSON-file object shape, or an ObjectObservation."""
    if isinstance(value, types_pb2.ObjectObservation):
        return value
    if isinstance(value, values.Observation):
        return types_pb2.ObjectObservation(
            type=value.type, id=value.id, confidence=value.confidence,
            pose=pose(value.position, value.orientation))
    message = types_pb2.ObjectObservation(
        type=string(field(value, "type", path), join(path, "type")),
        id=object_id(field(value, "id", path), join(path, "id")),
        pose=pose(numbers(field(value, "position", path), 3, join(path, "position")),
                  numbers(field(value, "orientation", path), 4, join(path, "orientation"))))
    if "confidence" in value:
        message.confidence = number(value["confidence"], join(path, "confidence"))
    return message


def observations(items: Iterable[Any], path: str = "objects") -> list[types_pb2.ObjectObservation]:
    return [observation(v, f"{path}[{i}]") for i, v in enumerate(array(items, path))]


def object_type(value: Any, path: str) -> types_pb2.ObjectType:
    """{"type", "symmetry": "none"|"axial"|"spherical", "axis": [x, y, z]}."""
    message = types_pb2.ObjectType(type=string(field(value, "type", path), join(path, "type")))
    if "symmetry" in value:
        name = string(value["symmetry"], join(path, "symmetry"))
        if name not in _SYMMETRIES:
            raise InputError(f"{join(path, 'symmetry')}: expected one of "
                             f"{', '.join(_SYMMETRIES)}, got \"{name}\"")
        message.symmetry = _SYMMETRIES[name]
    if "axis" in value:
        message.axis.CopyFrom(vector3(numbers(value["axis"], 3, join(path, "axis"))))
    return message


def robot_state(value: Any) -> recognition_pb2.RobotState:
    """A RobotState, (x, y[, yaw[, pan[, tilt]]]) or a dict of its fields."""
    if isinstance(value, recognition_pb2.RobotState):
        return value
    if isinstance(value, values.RobotState):
        return recognition_pb2.RobotState(**dataclasses.asdict(value))
    if isinstance(value, Mapping):
        return recognition_pb2.RobotState(**{k: number(v, f"robot.{k}") for k, v in value.items()})
    given = array(value, "robot")
    if not 2 <= len(given) <= 5:
        raise InputError(f"robot: expected (x, y[, yaw[, pan[, tilt]]]), got {len(given)} numbers")
    names = ("x", "y", "yaw_deg", "pan_deg", "tilt_deg")
    return recognition_pb2.RobotState(**{n: number(v, f"robot[{i}]")
                                    for i, (n, v) in enumerate(zip(names, given))})


def predicted_pose(value: Any, path: str) -> recognition_pb2.PredictedPose:
    """A PredictedPose, or the predicted-poses file's shape (an object with
    optional weight, default 1, and category)."""
    if isinstance(value, recognition_pb2.PredictedPose):
        return value
    if isinstance(value, values.PredictedPose):
        return recognition_pb2.PredictedPose(
            object=types_pb2.ObjectRef(type=value.object.type, id=value.object.id),
            pose=pose(value.pose.position, value.pose.orientation), weight=value.weight,
            category=value.category, instance_index=value.instance_index)
    seen = observation(value, path)
    message = recognition_pb2.PredictedPose(
        object=types_pb2.ObjectRef(type=seen.type, id=seen.id), pose=seen.pose,
        weight=number(value.get("weight", 1.0), join(path, "weight")))
    if "category" in value:
        message.category = string(value["category"], join(path, "category"))
    return message


def message(value: Any, cls: type[M], path: str) -> M:
    """A message given as itself or as a dict in protobuf's JSON mapping
    (camera, robot_model, parameters: every field optional)."""
    if isinstance(value, cls):
        return value
    try:
        return json_format.ParseDict(value, cls())
    except json_format.ParseError as e:
        raise InputError(f"{path}: {e}") from None


def object_ref(text_or_ref: Any, path: str) -> types_pb2.ObjectRef:
    """"TYPE#ID" or "TYPE", an ObjectRef, or (type, id)."""
    if isinstance(text_or_ref, values.ObjectRef):
        return types_pb2.ObjectRef(type=text_or_ref.type, id=text_or_ref.id)
    if isinstance(text_or_ref, str):
        type_, _, id_ = text_or_ref.partition("#")
        if not type_:
            raise InputError(f"{path}: empty type in \"{text_or_ref}\"")
        return types_pb2.ObjectRef(type=type_, id=id_)
    type_, id_ = array(text_or_ref, path)
    return types_pb2.ObjectRef(type=string(type_, path), id=object_id(id_, path))


# --- from protobuf ----------------------------------------------------------

def _time(timestamp: Any) -> Optional[datetime.datetime]:
    return timestamp.ToDatetime(tzinfo=datetime.timezone.utc) if timestamp.seconds or timestamp.nanos else None


def to_pose(message: types_pb2.Pose) -> values.Pose:
    p, q = message.position, message.orientation
    return values.Pose((p.x, p.y, p.z), (q.w, q.x, q.y, q.z))


def to_ref(message: types_pb2.ObjectRef) -> values.ObjectRef:
    return values.ObjectRef(message.type, message.id)


def to_observation(message: types_pb2.ObjectObservation) -> values.Observation:
    p = to_pose(message.pose)
    return values.Observation(message.type, message.id, p.position, p.orientation,
                             message.confidence)


def to_instance(message: recognition_pb2.SceneInstance) -> values.SceneInstance:
    return values.SceneInstance(
        category=message.category, model_version=message.model_version, ism=message.ism,
        confidence=message.confidence, coverage=message.coverage,
        reference_pose=to_pose(message.reference_pose),
        matched=tuple(values.Match(to_ref(m.model_object), m.input_index, to_ref(m.input_object))
                      for m in message.matched_objects),
        missing=tuple(to_ref(m) for m in message.missing_objects),
        sub_instances=tuple(to_instance(s) for s in message.sub_instances),
        proto=message)


def to_demonstration(message: Any) -> values.Demonstration:
    return values.Demonstration(
        id=message.id, category=message.category, source=message.source,
        idempotency_key=message.idempotency_key, snapshot_count=message.snapshot_count,
        object_count=message.object_count, created_at=_time(message.created_at),
        sha256=message.sha256, namespace=message.namespace, proto=message)


def _measured(value: float) -> Optional[float]:
    return None if value < 0 else value


def _enum_name(mapping: Mapping[str, int], value: int) -> Optional[str]:
    return next((name for name, v in mapping.items() if v == value), None)


def to_model(message: model_pb2.SceneModel) -> values.Model:
    s = message.summary
    summary = values.LearnSummary(
        strategy=_enum_name(STRATEGIES, s.strategy) or "unspecified",
        optimizer=_enum_name(OPTIMIZERS, s.optimizer),
        snapshot_count=s.snapshot_count, object_count=s.object_count,
        relation_count=s.relation_count, ism_count=s.ism_count, tree_height=s.tree_height,
        false_positive_rate=_measured(s.false_positive_rate),
        false_negative_rate=_measured(s.false_negative_rate),
        mean_recognition_us=_measured(s.mean_recognition_us),
        evaluations=s.evaluations, iterations=s.iterations, duration_s=s.duration_s,
        termination=s.termination, search_s=s.search_s if s.search_s > 0 else None)
    return values.Model(
        name=message.name, version=message.version, created_at=_time(message.created_at),
        objects=tuple(values.ObjectRef(o.type, o.id) for o in message.objects),
        topology=tuple((to_ref(r.a), to_ref(r.b)) for r in message.topology),
        summary=summary, demonstration_ids=tuple(message.demonstration_ids),
        job_id=message.job_id, namespace=message.namespace, proto=message)


def to_job(message: model_pb2.Job) -> values.Job:
    p = message.progress
    return values.Job(
        id=message.id, state=_JOB_STATES.get(message.state, "unspecified"),
        category=message.category,
        progress=values.JobProgress(p.stage, p.fraction, p.iteration, p.best_cost,
                                   p.false_positive_rate, p.mean_recognition_us, p.message),
        model_version=message.model_version, error_code=message.error_code,
        error_message=message.error_message, proto=message)


def to_prediction(message: recognition_pb2.PredictPosesResponse) -> values.Prediction:
    return values.Prediction(
        instances=tuple(to_instance(i) for i in message.instances),
        poses=tuple(values.PredictedPose(to_ref(p.object), to_pose(p.pose), p.weight, p.category,
                                        p.instance_index) for p in message.poses),
        proto=message)


def to_robot(message: recognition_pb2.RobotState) -> values.RobotState:
    return values.RobotState(message.x, message.y, message.yaw_deg, message.pan_deg,
                            message.tilt_deg)


def to_view(message: recognition_pb2.NextBestViewResponse) -> values.View:
    found = message.found
    return values.View(
        found=found, robot=to_robot(message.view.robot) if found else None,
        camera_pose=to_pose(message.view.camera_pose) if found else None,
        object_types=tuple(message.view.object_types), rating=message.rating.rating,
        utility=message.rating.utility, travel_distance=message.rating.travel_distance,
        covered_poses=message.covered_poses, active_poses=message.active_poses,
        demonstrated=message.demonstrated, reason=message.reason, direct=message.direct,
        direct_places=message.direct_places, direct_places_seen=message.direct_places_seen,
        proto=message)


def to_environment(message: search_pb2.Environment) -> values.Environment:
    return values.Environment(
        name=message.name, version=message.version, width=message.map.width,
        height=message.map.height, resolution=message.map.resolution,
        created_at=_time(message.created_at), sha256=message.sha256,
        namespace=message.namespace, proto=message)


def to_report(message: search_pb2.ReportDetectionsResponse) -> values.Report:
    return values.Report(
        instances=tuple(to_instance(i) for i in message.instances), complete=message.complete,
        new_objects=message.new_objects,
        found_objects=tuple(to_observation(o) for o in message.session.found_objects),
        proto=message)
