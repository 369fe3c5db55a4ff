"""What the client returns and takes: frozen dataclasses with named fields.

Results keep the message they were made from in `.proto` (not compared, not
printed), for the fields this layer leaves out.
"""

from __future__ import annotations

import dataclasses
import datetime
from typing import Any, Optional

Vector = tuple[float, float, float]
Quaternion = tuple[float, float, float, float]  # (w, x, y, z)


def _proto_field() -> Any:
    return dataclasses.field(default=None, repr=False, compare=False)


@dataclasses.dataclass(frozen=True)
class Observation:
    """One localized object, as in the JSON files: type, id, position (m) and
    orientation as a quaternion (w, x, y, z). Confidence 0 means 1."""

    type: str
    id: str = ""
    position: Vector = (0.0, 0.0, 0.0)
    orientation: Quaternion = (1.0, 0.0, 0.0, 0.0)
    confidence: float = 0.0


@dataclasses.dataclass(frozen=True)
class Pose:
    position: Vector
    orientation: Quaternion


@dataclasses.dataclass(frozen=True)
class ObjectRef:
    """One object of a scene category: type and id ("" matches any id)."""

    type: str
    id: str = ""

    def __str__(self) -> str:
        return f"{self.type}#{self.id}" if self.id else self.type


@dataclasses.dataclass(frozen=True)
class Match:
    """Which input object (index into the request) filled which model slot."""

    model_object: ObjectRef
    input_index: int
    input_object: ObjectRef


@dataclasses.dataclass(frozen=True)
class SceneInstance:
    category: str
    model_version: int
    ism: str
    confidence: float
    coverage: float
    reference_pose: Pose
    matched: tuple[Match, ...]
    missing: tuple[ObjectRef, ...]
    sub_instances: tuple["SceneInstance", ...]
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class Demonstration:
    id: str
    category: str
    source: str
    idempotency_key: str
    snapshot_count: int
    object_count: int
    created_at: Optional[datetime.datetime]
    sha256: str
    namespace: str
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class LearnSummary:
    """How a model was learned. Rates and times are None where the server did
    not measure them (every strategy but optimized)."""

    strategy: str
    optimizer: Optional[str]
    snapshot_count: int
    object_count: int
    relation_count: int
    ism_count: int
    tree_height: int
    false_positive_rate: Optional[float]
    false_negative_rate: Optional[float]
    mean_recognition_us: Optional[float]
    evaluations: int
    iterations: int
    duration_s: float
    termination: str
    search_s: Optional[float] = None  # the search's own share of duration_s; None: no search


@dataclasses.dataclass(frozen=True)
class Model:
    """One version of a scene category's model (basic view)."""

    name: str
    version: int
    created_at: Optional[datetime.datetime]
    objects: tuple[ObjectRef, ...]
    topology: tuple[tuple[ObjectRef, ObjectRef], ...]
    summary: LearnSummary
    demonstration_ids: tuple[str, ...]
    job_id: str
    namespace: str
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class JobProgress:
    stage: str
    fraction: float
    iteration: int
    best_cost: float
    false_positive_rate: float
    mean_recognition_us: float
    message: str


@dataclasses.dataclass(frozen=True)
class Job:
    """A learning job; state is "queued", "running", "succeeded", "failed" or
    "cancelled"."""

    id: str
    state: str
    category: str
    progress: JobProgress
    model_version: int
    error_code: int
    error_message: str
    proto: Any = _proto_field()

    @property
    def done(self) -> bool:
        return self.state in ("succeeded", "failed", "cancelled")


@dataclasses.dataclass(frozen=True)
class PredictedPose:
    """Where a missing object would be if the instance it came from is there."""

    object: ObjectRef
    pose: Pose
    weight: float
    category: str
    instance_index: int


@dataclasses.dataclass(frozen=True)
class Prediction:
    instances: tuple[SceneInstance, ...]
    poses: tuple[PredictedPose, ...]
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class RobotState:
    """Base position (m) and yaw, pan and tilt of the head (degrees)."""

    x: float
    y: float
    yaw_deg: float = 0.0
    pan_deg: float = 0.0
    tilt_deg: float = 0.0


@dataclasses.dataclass(frozen=True)
class View:
    """A next-best-view answer. When `found` is false, `reason` says why and
    robot/camera_pose are None."""

    found: bool
    robot: Optional[RobotState]
    camera_pose: Optional[Pose]
    object_types: tuple[str, ...]
    rating: float
    utility: float
    travel_distance: float
    covered_poses: int
    active_poses: int
    demonstrated: bool
    reason: str
    # A search session's view from its direct search (no prediction or
    # demonstrated place was worth one), with how many of the places it
    # can reach have been seen.
    direct: bool = False
    direct_places: int = 0
    direct_places_seen: int = 0
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class Environment:
    """An occupancy map as stored (without its cells)."""

    name: str
    version: int
    width: int
    height: int
    resolution: float
    created_at: Optional[datetime.datetime]
    sha256: str
    namespace: str
    proto: Any = _proto_field()


@dataclasses.dataclass(frozen=True)
class Report:
    """The answer to a search session's detections: the best instance per
    sought category, whether the search is complete, and how many detections
    were new."""

    instances: tuple[SceneInstance, ...]
    complete: bool
    new_objects: int
    found_objects: tuple[Observation, ...]
    proto: Any = _proto_field()
