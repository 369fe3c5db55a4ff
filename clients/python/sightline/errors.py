"""The errors the client raises: one class per gRPC status a caller handles.

Each carries the server's message unchanged (it starts with the path of the
offending field) and the status code's name, as the CLI prints them.
"""

from __future__ import annotations

from typing import Any

import grpc


class Error(Exception):
    """A failed call. `code` is the gRPC code name (or INVALID_INPUT for a
    local file or value the client could not read); `message` the server's
    text."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message


class NotFound(Error):
    """No such demonstration, model, job, environment or session (or one of
    another namespace)."""


class InvalidArgument(Error):
    """The server refused a malformed field; the message names it."""


class PermissionDenied(Error):
    """The token's role may not call this; the message names the role needed."""


class Unauthenticated(Error):
    """Auth is on and the call had no token, or an unknown or revoked one."""


class ResourceExhausted(Error):
    """A request above a server limit (the message names the flag), or a token
    over its request rate."""


class Unavailable(Error):
    """The server cannot be reached, or is shutting down."""


class DeadlineExceeded(Error):
    """The call took longer than the client's timeout or the server's limit."""


class FailedPrecondition(Error):
    """The state does not allow it: learning without demonstrations, a report
    to a search session that is complete or ended."""


class AlreadyExists(Error):
    """An idempotency key reused with other content."""


class InputError(Error, ValueError):
    """A file or value the client could not read; the message names the file
    and the JSON path. Nothing was sent."""

    def __init__(self, message: str) -> None:
        super().__init__("INVALID_INPUT", message)


class JobFailed(Error):
    """A learning job ended FAILED or CANCELLED; `job` is the final Job."""

    def __init__(self, code: str, message: str, job: Any) -> None:
        super().__init__(code, message)
        self.job = job


_BY_CODE: dict[grpc.StatusCode, type[Error]] = {
    grpc.StatusCode.NOT_FOUND: NotFound,
    grpc.StatusCode.INVALID_ARGUMENT: InvalidArgument,
    grpc.StatusCode.PERMISSION_DENIED: PermissionDenied,
    grpc.StatusCode.UNAUTHENTICATED: Unauthenticated,
    grpc.StatusCode.RESOURCE_EXHAUSTED: ResourceExhausted,
    grpc.StatusCode.UNAVAILABLE: Unavailable,
    grpc.StatusCode.DEADLINE_EXCEEDED: DeadlineExceeded,
    grpc.StatusCode.FAILED_PRECONDITION: FailedPrecondition,
    grpc.StatusCode.ALREADY_EXISTS: AlreadyExists,
}


def from_rpc_error(error: grpc.RpcError) -> Error:
    """The Error for a failed RPC: the class of its code, the server's text."""
    code: grpc.StatusCode = error.code()  # type: ignore[attr-defined]
    message: str = error.details() or ""  # type: ignore[attr-defined]
    return _BY_CODE.get(code, Error)(code.name, message)


def code_name(number: int) -> str:
    """The name of a numeric gRPC code (a failed job's error_code)."""
    for code in grpc.StatusCode:
        if code.value[0] == number:
            return code.name
    return str(number)
