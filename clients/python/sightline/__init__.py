"""Python client of Sightline, the scene-recognition server for robots.

    import sightline
    client = sightline.Client("localhost:50051")
    for instance in client.recognize("query.json"):
        print(instance.category, instance.confidence, instance.missing)

docs/python.md has the whole API.
"""

from sightline.client import Client, default_idempotency_key
from sightline.errors import (AlreadyExists, DeadlineExceeded, Error, FailedPrecondition,
                              InputError, InvalidArgument, JobFailed, NotFound, PermissionDenied,
                              ResourceExhausted, Unauthenticated, Unavailable)
from sightline.search import Search
from sightline.values import (Demonstration, Environment, Job, JobProgress, LearnSummary, Match,
                              Model, ObjectRef, Observation, Pose, PredictedPose, Prediction,
                              Report, RobotState, SceneInstance, View)

__all__ = [
    "AlreadyExists", "Client", "DeadlineExceeded", "Demonstration", "Environment", "Error",
    "FailedPrecondition", "InputError", "InvalidArgument", "Job", "JobFailed", "JobProgress",
    "LearnSummary", "Match", "Model", "NotFound", "ObjectRef", "Observation", "PermissionDenied",
    "Pose", "PredictedPose", "Prediction", "Report", "ResourceExhausted", "RobotState",
    "SceneInstance", "Search", "Unauthenticated", "Unavailable", "View",
    "default_idempotency_key",
]
__version__ = "0.1.0"
