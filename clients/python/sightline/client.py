"""sightline.Client: every call a robot developer makes, named after what it
does, with the CLI's defaults. Inputs are files, JSON-file shapes or the
dataclasses of sightline.values; results are those dataclasses.
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import time
from typing import Any, Callable, Iterable, Literal, Mapping, Optional, Sequence, Union, overload

from sightline import asr, conversion, files
from sightline.connection import Connection
from sightline.errors import AlreadyExists, Error, InputError, JobFailed, Unavailable, code_name
from sightline.search import Search
from sightline.values import (Demonstration, Environment, Job, Model, Prediction, SceneInstance,
                              View)
from sightline.v1 import (demonstration_pb2, model_pb2, recognition_pb2, search_pb2,
                          types_pb2)

Objects = Union[str, "os.PathLike[str]", Mapping[str, Any], Iterable[Any]]
SNAPSHOTS_PER_BATCH = 64  # as the CLI streams them
_COMPLETION = {"all": search_pb2.ALL_CATEGORIES, "any": search_pb2.ANY_CATEGORY}


class Client:
    """A connection to sightlined.

    target: HOST:PORT, default $SIGHTLINE_SERVER, else localhost:50051.
    token: bearer token, default $SIGHTLINE_TOKEN. ca_file (TLS trusting that
    CA; default $SIGHTLINE_CA_FILE), cert and key (mTLS; $SIGHTLINE_CERT,
    $SIGHTLINE_KEY), tls (TLS trusting the system's CAs). Plaintext without
    any. timeout: seconds per call, default 30; waiting for a learning job is
    bounded only when it is given.
    """

    def __init__(self, target: Optional[str] = None, *, token: Optional[str] = None,
                 ca_file: Optional[str] = None, cert: Optional[str] = None,
                 key: Optional[str] = None, timeout: Optional[float] = None,
                 tls: bool = False) -> None:
        self._c = Connection(target, token, ca_file, cert, key, timeout, tls)

    @property
    def target(self) -> str:
        return self._c.target

    def close(self) -> None:
        self._c.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    # --- demonstrations -----------------------------------------------------

    def upload(self, path_or_scenes: Any, object_db: Optional[str] = None,
               idempotency_key: Optional[str] = None) -> list[Demonstration]:
        """Uploads every scene category of a demonstration file (a path, or
        its parsed JSON: one scene, {"scenes": [...]} or a list of scenes),
        one demonstration each. Uploading the same again is a no-op (each
        demonstration's idempotency key defaults to the CLI's SHA-256 of its
        category and snapshots), and one stored from another file is
        returned as it is stored. All or nothing: a key stored with other
        content raises AlreadyExists before anything is sent, and if the
        server refuses one, those this call stored are deleted again."""
        if isinstance(path_or_scenes, (str, os.PathLike)):
            path = path_or_scenes
            scenes = files.in_file(path, lambda: files.scenes(files.read_json(path)))
        elif isinstance(path_or_scenes, Mapping):
            scenes = files.scenes(path_or_scenes)
        else:
            scenes = files.scenes({"scenes": list(path_or_scenes)})
        return self._upload_all(scenes, object_db, idempotency_key)

    def import_asr(self, path: str, object_db: Optional[str] = None) -> list[Demonstration]:
        """Uploads every recorded pattern of an asr-ros SQLite recording, as
        upload() does."""
        return self._upload_all(asr.read_recording(path), object_db, None)

    def demonstrations(self, category: Optional[str] = None) -> list[Demonstration]:
        """Every stored demonstration (of one category), oldest first."""
        request = demonstration_pb2.ListDemonstrationsRequest(category=category or "")
        return [conversion.to_demonstration(d) for d in self._c.pages(
            self._c.demonstrations.ListDemonstrations, request, "demonstrations")]

    def delete_demonstration(self, id: str) -> None:
        """Models learned from it stay."""
        self._c.call(self._c.demonstrations.DeleteDemonstration,
                     demonstration_pb2.DeleteDemonstrationRequest(id=id))

    def _upload_all(self, scenes: list[files.Scene], object_db: Optional[str],
                    idempotency_key: Optional[str]) -> list[Demonstration]:
        if not scenes:
            raise InputError("no demonstrations to upload")
        if idempotency_key is not None and len(scenes) != 1:
            raise InputError(f"idempotency_key needs one category; there are {len(scenes)}")
        database = (files.in_file(object_db, lambda: files.object_database(
            files.read_json(object_db))) if object_db else [])
        for header, snapshots in scenes:
            _add_types(header, snapshots, database)
            header.idempotency_key = (idempotency_key or header.idempotency_key or
                                      default_idempotency_key(header.category, snapshots))
        # As the CLI does: what is stored already (the same demonstration in
        # another file, say) is returned, not sent; a key stored with other
        # content stops the upload before anything is sent.
        by_key = {d.idempotency_key: d for d in self.demonstrations() if d.idempotency_key}
        plan: list[Optional[Demonstration]] = []
        conflicts: list[str] = []
        for header, snapshots in scenes:
            existing = by_key.get(header.idempotency_key)
            if existing is not None and not _same_content(existing, header, snapshots):
                conflicts.append(f"category {header.category}: idempotency_key "
                                 f"'{header.idempotency_key}' names {existing.id}, which has "
                                 "other content")
                existing = None
            plan.append(existing)
        if conflicts:
            raise AlreadyExists("ALREADY_EXISTS", "nothing uploaded: " + "; ".join(conflicts))
        results: list[Demonstration] = []
        created: list[Demonstration] = []
        for (header, snapshots), existing in zip(scenes, plan):
            if existing is not None:
                results.append(existing)
                continue
            try:
                created.append(conversion.to_demonstration(self._c.call(
                    self._c.demonstrations.UploadDemonstration, _messages(header, snapshots))))
            except Error as e:
                raise type(e)(e.code, e.message + self._remove(created)) from None
            results.append(created[-1])
        return results

    def _remove(self, stored: list[Demonstration]) -> str:
        """Deletes what a failed upload had stored; says so, for the error."""
        if not stored:
            return "; nothing uploaded"
        for demonstration in reversed(stored):
            self.delete_demonstration(demonstration.id)
        return (f"; nothing uploaded (removed the {len(stored)} demonstrations this upload "
                "had stored)")

    # --- models -------------------------------------------------------------

    @overload
    def learn(self, category: str, topology: Any = ..., optimizer: Optional[str] = ...,
              time_budget: Optional[float] = ..., wait: Literal[True] = ...,
              on_progress: Optional[Callable[[Job], None]] = ..., **options: Any) -> Model: ...

    @overload
    def learn(self, category: str, topology: Any = ..., optimizer: Optional[str] = ...,
              time_budget: Optional[float] = ..., *, wait: Literal[False],
              on_progress: Optional[Callable[[Job], None]] = ..., **options: Any) -> Job: ...

    def learn(self, category: str, topology: Any = None, optimizer: Optional[str] = None,
              time_budget: Optional[float] = None, wait: bool = True,
              on_progress: Optional[Callable[[Job], None]] = None, *,
              seed: Optional[int] = None, max_evaluations: Optional[int] = None,
              bin_size: Optional[float] = None, max_angle: Optional[float] = None,
              position_noise: Optional[float] = None,
              angle_noise: Optional[float] = None) -> Union[Model, Job]:
        """Learns a new model version from every demonstration of the category.

        topology: None (the server's default, "optimized"), "star",
        "complete", "heuristic", "optimized", or explicit pairs as the CLI
        writes them ("Cup#1:Plate#1,Plate#1:Knife#1") or a list of pairs.
        optimizer ("hill-climbing", "annealing", "record-hunt"), time_budget
        (s), seed and max_evaluations: topology selection only.
        position_noise (m) and angle_noise (degrees): the detector noise the
        model is stored with; bin_size (m) and max_angle (degrees): fixed
        tolerances instead of those derived from it. None: the server's.
        wait: follow
        the job (WatchJob), calling on_progress(job) with every change, and
        return the model; else return the started job at once. A job that
        fails raises JobFailed."""
        request = model_pb2.LearnRequest(category=category)
        _set_topology(request, topology)
        selection = {"optimizer": optimizer, "time_budget": time_budget, "seed": seed,
                     "max_evaluations": max_evaluations}
        given = [name for name, value in selection.items() if value is not None]
        if given and request.strategy not in (model_pb2.TOPOLOGY_STRATEGY_UNSPECIFIED,
                                              model_pb2.TOPOLOGY_STRATEGY_OPTIMIZED):
            raise InputError(f"{given[0]}: only for topology \"optimized\" (the default)")
        if optimizer is not None:
            if optimizer not in conversion.OPTIMIZERS:
                raise InputError(f"optimizer: {optimizer} not in "
                                 f"{{{','.join(conversion.OPTIMIZERS)}}}")
            request.optimizer = conversion.OPTIMIZERS[optimizer]
        request.time_budget_s = time_budget or 0.0
        request.seed = seed or 0
        request.max_evaluations = max_evaluations or 0
        request.parameters.bin_size = bin_size or 0.0
        request.parameters.max_angle_deg = max_angle or 0.0
        _set_noise(request.parameters, position_noise, angle_noise)
        job = conversion.to_job(self._c.call(self._c.models.Learn, request))
        return self.wait(job, on_progress) if wait else job

    def job(self, id: str) -> Job:
        return conversion.to_job(self._c.call(self._c.models.GetJob,
                                              model_pb2.GetJobRequest(id=id)))

    def cancel(self, job: Union[Job, str]) -> Job:
        """Cancels a queued or running learning job: it stops within a second, writing nothing."""
        id = job if isinstance(job, str) else job.id
        return conversion.to_job(self._c.call(self._c.models.CancelJob,
                                              model_pb2.CancelJobRequest(id=id)))

    def wait(self, job: Union[Job, str],
             on_progress: Optional[Callable[[Job], None]] = None) -> Model:
        """Follows a learning job to its end and returns the model it wrote.

        A watch the server ends with UNAVAILABLE (it shuts down, or the job
        has not changed for its --watch-idle-seconds) is watched again at
        once; a server that does not answer is tried four more times, 1, 2,
        4 and 8 s apart."""
        id = job if isinstance(job, str) else job.id
        last: Optional[Job] = None
        unanswered = 0
        while last is None or not last.done:
            answered = False
            try:
                for message in self._c.stream(self._c.models.WatchJob,
                                              model_pb2.WatchJobRequest(id=id),
                                              self._c.wait_timeout):
                    answered = True
                    last = conversion.to_job(message)
                    if on_progress is not None:
                        on_progress(last)
                    if last.done:
                        break
                break  # ended cleanly: done, or early
            except Unavailable:
                unanswered = 0 if answered else unanswered + 1
                if unanswered > 4:
                    raise
                if unanswered:
                    time.sleep(2 ** (unanswered - 1))
        if last is None or not last.done:
            last = self.job(id)  # the stream ended early: ask once more
        if last.state != "succeeded":
            raise JobFailed(code_name(last.error_code) if last.error_code else last.state.upper(),
                            f"job {last.id} {last.state}: {last.error_message}", last)
        return self.model(last.category, version=last.model_version)

    def models(self, name: Optional[str] = None) -> list[Model]:
        """The newest version of every model, or every version of one."""
        request = model_pb2.ListModelsRequest(name=name or "")
        return [conversion.to_model(m)
                for m in self._c.pages(self._c.models.ListModels, request, "models")]

    def model(self, name: str, version: int = 0) -> Model:
        """One version (0: the newest)."""
        return conversion.to_model(self._c.call(
            self._c.models.GetModel, model_pb2.GetModelRequest(name=name, version=version)))

    def delete_model(self, name: str, version: int = 0) -> int:
        """Deletes one version, or every version with 0; how many went."""
        return self._c.call(self._c.models.DeleteModel, model_pb2.DeleteModelRequest(
            name=name, version=version)).deleted_versions

    # --- recognition --------------------------------------------------------

    def recognize(self, objects: Objects, categories: Optional[Sequence[str]] = None,
                  min_confidence: float = 0.0, max_instances: int = 1,
                  model_versions: Optional[Mapping[str, int]] = None, *,
                  position_noise: Optional[float] = None,
                  angle_noise: Optional[float] = None) -> list[SceneInstance]:
        """The scene instances among the objects (a query or demonstration
        file, {"objects": [...]}, or a list of Observations or object shapes),
        best first. categories: default every model; max_instances per
        category, -1 for all. position_noise (m), angle_noise (degrees): the
        detector's noise for this call; None: the token's, else the model's."""
        request = recognition_pb2.RecognizeRequest(
            objects=_objects(objects), categories=categories or (),
            model_versions=model_versions or {}, min_confidence=min_confidence,
            max_instances_per_category=max_instances)
        _set_noise(request.parameters, position_noise, angle_noise)
        response = self._c.call(self._c.recognition.Recognize, request)
        return [conversion.to_instance(i) for i in response.instances]

    def predict_poses(self, objects: Objects, categories: Optional[Sequence[str]] = None,
                      pose_budget: int = 1000, seed: int = 1, min_confidence: float = 0.0,
                      max_instances: int = 3, *, position_noise: Optional[float] = None,
                      angle_noise: Optional[float] = None) -> Prediction:
        """Where the missing objects of the recognized scenes should be:
        pose_budget poses in all, reproducible for a seed. position_noise,
        angle_noise: as recognize()."""
        request = recognition_pb2.PredictPosesRequest(
            objects=_objects(objects), categories=categories or (), pose_budget=pose_budget,
            seed=seed, min_confidence=min_confidence, max_instances_per_category=max_instances)
        _set_noise(request.parameters, position_noise, angle_noise)
        return conversion.to_prediction(self._c.call(self._c.recognition.PredictPoses, request))

    def next_best_view(self, prediction_or_poses: Any, environment: str, robot: Any, *,
                       environment_version: int = 0, searched_views: Iterable[View] = (),
                       camera: Any = None, robot_model: Any = None, parameters: Any = None,
                       object_db: Optional[str] = None) -> View:
        """Where the robot (a RobotState or (x, y[, yaw[, pan[, tilt]]]))
        should drive and look next to find predicted poses (a Prediction, a
        predicted-poses file or its {"poses": [...]}, or a list of poses), on
        a stored environment. camera, robot_model and parameters: messages or
        dicts in protobuf's JSON mapping (unset fields: the server's
        defaults); object_db: normals overriding the server's."""
        request = recognition_pb2.NextBestViewRequest(
            environment=environment, environment_version=environment_version,
            robot=conversion.robot_state(robot), poses=_poses(prediction_or_poses),
            searched_views=[v.proto.view for v in searched_views])
        _set_models(request, camera, robot_model, parameters)
        if object_db:
            request.object_types.extend(files.in_file(
                object_db, lambda: files.object_database(files.read_json(object_db))))
        return conversion.to_view(self._c.call(self._c.recognition.NextBestView, request))

    # --- environments and search sessions -----------------------------------

    def put_environment(self, path_or_map: Any, name: Optional[str] = None) -> Environment:
        """Stores an occupancy map (a map JSON file, or its parsed JSON) as
        the next version of environment `name` (default: the file's stem)."""
        if isinstance(path_or_map, (str, os.PathLike)):
            path = path_or_map
            grid = files.in_file(path, lambda: files.occupancy_map(files.read_json(path)))
            name = name or pathlib.Path(path).stem
        else:
            grid = files.occupancy_map(path_or_map)
        if not name:
            raise InputError("name: needed for a map that is not a file")
        request = search_pb2.PutEnvironmentRequest(
            environment=search_pb2.Environment(name=name, map=grid))
        return conversion.to_environment(self._c.call(self._c.environments.PutEnvironment,
                                                      request))

    def search(self, environment: str, robot: Any = None, *,
               categories: Optional[Sequence[str]] = None, min_confidence: float = 0.85,
               completion: str = "all", camera: Any = None, robot_model: Any = None,
               parameters: Any = None, pose_budget: int = 1000, seed: int = 1,
               objects: Objects = (), searched_views: Iterable[View] = (),
               search_demonstrated_places: bool = False,
               position_noise: Optional[float] = None,
               angle_noise: Optional[float] = None) -> Search:
        """Starts a search session for the categories (default: every model)
        on a stored environment, the robot starting at `robot`. A category is
        complete when its best instance has every object at min_confidence;
        completion "all" or "any" of them. search_demonstrated_places: with
        nothing to predict from, look where the missing objects were
        demonstrated (demonstrations recorded in the map's frame).
        position_noise, angle_noise: as recognize(), for the whole session."""
        if completion not in _COMPLETION:
            raise InputError(f"completion: expected \"all\" or \"any\", got \"{completion}\"")
        request = search_pb2.StartSearchRequest(
            categories=categories or [m.name for m in self.models()], environment=environment,
            min_confidence=min_confidence, completion=_COMPLETION[completion],
            pose_budget=pose_budget, seed=seed, objects=_objects(objects),
            searched_views=[v.proto.view for v in searched_views],
            search_demonstrated_places=search_demonstrated_places)
        if robot is not None:
            request.robot.CopyFrom(conversion.robot_state(robot))
        _set_models(request, camera, robot_model, parameters)
        _set_noise(request.recognition_parameters, position_noise, angle_noise)
        return Search(self._c, self._c.call(self._c.search.StartSearch, request))


def default_idempotency_key(category: str, snapshots: Sequence[types_pb2.Snapshot]) -> str:
    """The CLI's: hex SHA-256 of the category and each snapshot's
    deterministic serialization, each part preceded by its length (8 bytes,
    little endian), so the CLI and this client store a file once."""
    digest = hashlib.sha256()
    for part in [category.encode(), *(s.SerializeToString(deterministic=True)
                                      for s in snapshots)]:
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)
    return digest.hexdigest()


def _same_content(stored: Demonstration, header: demonstration_pb2.DemonstrationHeader,
                  snapshots: Sequence[types_pb2.Snapshot]) -> bool:
    """Whether `stored` holds this category, these object types and these
    snapshots (by the server's checksum of their canonical serialization);
    its source may differ."""
    batch = demonstration_pb2.SnapshotBatch(snapshots=snapshots)
    sha256 = hashlib.sha256(batch.SerializeToString(deterministic=True)).hexdigest()
    return (stored.category == header.category and stored.sha256 == sha256 and
            list(stored.proto.object_types) == list(header.object_types))


def _add_types(header: demonstration_pb2.DemonstrationHeader,
               snapshots: Sequence[types_pb2.Snapshot],
               database: Sequence[types_pb2.ObjectType]) -> None:
    """The database's entry for every type in the snapshots that the file
    does not list: the file's own types win."""
    listed = {t.type for t in header.object_types}
    occurring = {o.type for s in snapshots for o in s.objects}
    header.object_types.extend(t for t in database if t.type in occurring - listed)


def _messages(header: demonstration_pb2.DemonstrationHeader,
              snapshots: Sequence[types_pb2.Snapshot]
              ) -> Iterable[demonstration_pb2.UploadDemonstrationRequest]:
    yield demonstration_pb2.UploadDemonstrationRequest(header=header)
    for begin in range(0, len(snapshots), SNAPSHOTS_PER_BATCH):
        yield demonstration_pb2.UploadDemonstrationRequest(batch=demonstration_pb2.SnapshotBatch(
            snapshots=snapshots[begin:begin + SNAPSHOTS_PER_BATCH]))


def _objects(objects: Objects) -> list[types_pb2.ObjectObservation]:
    if isinstance(objects, (str, os.PathLike)):
        path = objects
        return files.in_file(path, lambda: files.query_objects(files.read_json(path)))
    if isinstance(objects, Mapping):
        return files.query_objects(objects)
    return conversion.observations(list(objects))


def _poses(given: Any) -> list[recognition_pb2.PredictedPose]:
    if isinstance(given, Prediction):
        return list(given.proto.poses)
    if isinstance(given, (str, os.PathLike)):
        path = given
        return files.in_file(path, lambda: files.predicted_poses(files.read_json(path)))
    if isinstance(given, Mapping):
        return files.predicted_poses(given)
    return [conversion.predicted_pose(p, f"poses[{i}]") for i, p in enumerate(given)]


def _set_topology(request: model_pb2.LearnRequest, topology: Any) -> None:
    if topology is None:
        return
    if isinstance(topology, str) and topology in conversion.STRATEGIES:
        if topology == "explicit":
            raise InputError("topology: give the pairs themselves for an explicit topology")
        request.strategy = conversion.STRATEGIES[topology]
        return
    pairs = topology.split(",") if isinstance(topology, str) else list(topology)
    request.strategy = model_pb2.TOPOLOGY_STRATEGY_EXPLICIT
    for i, pair in enumerate(pairs):
        ends = pair.split(":") if isinstance(pair, str) else list(pair)
        if len(ends) != 2:
            raise InputError(f"topology: pair {i} \"{pair}\" is not A:B")
        request.relations.add(a=conversion.object_ref(ends[0], f"topology[{i}]"),
                              b=conversion.object_ref(ends[1], f"topology[{i}]"))


def _set_noise(parameters: model_pb2.RecognitionParameters, position_noise: Optional[float],
               angle_noise: Optional[float]) -> None:
    # A field left unset takes the next source's value (the token's, the
    # model's, the server's); 0 is a value: an exact detector.
    if position_noise is not None:
        parameters.detector_noise.position_m = position_noise
    if angle_noise is not None:
        parameters.detector_noise.angle_deg = angle_noise


def _set_models(request: Any, camera: Any, robot_model: Any, parameters: Any) -> None:
    if camera is not None:
        request.camera.CopyFrom(conversion.message(camera, recognition_pb2.CameraModel, "camera"))
    if robot_model is not None:
        request.robot_model.CopyFrom(conversion.message(robot_model, recognition_pb2.RobotModel,
                                                        "robot_model"))
    if parameters is not None:
        request.parameters.CopyFrom(conversion.message(parameters, recognition_pb2.NbvParameters,
                                                       "parameters"))
