"""A search session kept by the server: the robot asks where to look next,
looks, and reports what it found, until the sought scenes are complete.

    with client.search(environment="kitchen", robot=(3.45, 0.45, 90)) as s:
        view = s.next_view()
        report = s.report(detections)   # the objects seen from that view

Leaving the block ends the session on the server.
"""

from __future__ import annotations

from types import TracebackType
from typing import Any, Iterable, Optional

from sightline import conversion
from sightline.connection import Connection
from sightline.errors import Error
from sightline.values import Report, View
from sightline.v1 import recognition_pb2, search_pb2

_STATES = {search_pb2.SEARCH_ACTIVE: "active", search_pb2.SEARCH_COMPLETE: "complete",
           search_pb2.SEARCH_ENDED: "ended", search_pb2.SEARCH_EXPIRED: "expired"}


class Search:
    """Made by Client.search(); the session is started already."""

    def __init__(self, connection: Connection, session: search_pb2.SearchSession) -> None:
        self._connection = connection
        self.id: str = session.id
        self.categories: tuple[str, ...] = tuple(session.categories)
        self.complete: bool = session.complete
        self._view: Optional[recognition_pb2.View] = None

    def __enter__(self) -> "Search":
        return self

    def __exit__(self, kind: Optional[type[BaseException]], error: Optional[BaseException],
                 trace: Optional[TracebackType]) -> None:
        try:
            self.end()
        except Error:
            if error is None:  # never hide the error that left the block
                raise

    def next_view(self, robot: Any = None) -> View:
        """Where to stand and look next, from the robot's state now (a
        RobotState or (x, y[, yaw[, pan[, tilt]]]); None: as last reported).
        A view with found false says why there is none."""
        request = search_pb2.NextViewRequest(session_id=self.id)
        if robot is not None:
            request.robot.CopyFrom(conversion.robot_state(robot))
        view = conversion.to_view(self._connection.call(self._connection.search.NextView,
                                                        request))
        self._view = view.proto.view if view.found else None
        return view

    def report(self, detections: Iterable[Any], view: Optional[View] = None) -> Report:
        """The objects localized from `view` (default: the last one next_view
        gave), as Observations or JSON-file shapes; its object types count as
        searched there."""
        request = search_pb2.ReportDetectionsRequest(
            session_id=self.id, objects=conversion.observations(list(detections), "detections"))
        taken = view.proto.view if view is not None else self._view
        if taken is not None:
            request.view.CopyFrom(taken)
        report = conversion.to_report(self._connection.call(
            self._connection.search.ReportDetections, request))
        self.complete = report.complete
        return report

    def state(self) -> str:
        """"active", "complete", "ended" or "expired" (idle too long)."""
        return self._state(self._connection.call(
            self._connection.search.GetSearch, search_pb2.GetSearchRequest(session_id=self.id)))

    def end(self) -> str:
        """Ends the session (again: no change); its final state."""
        return self._state(self._connection.call(
            self._connection.search.EndSearch, search_pb2.EndSearchRequest(session_id=self.id)))

    @staticmethod
    def _state(session: search_pb2.SearchSession) -> str:
        return _STATES.get(session.state, "unspecified")
