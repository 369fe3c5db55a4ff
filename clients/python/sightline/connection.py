"""The channel to sightlined and how every call is made on it: security
from files, the bearer token, the per-call deadline, and gRPC errors turned
into sightline.Error. Shared by the client and its search sessions.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Iterable, Iterator, Optional

import grpc

from sightline.errors import InputError, from_rpc_error
from sightline.v1 import (demonstration_pb2_grpc, model_pb2_grpc, recognition_pb2_grpc,
                          search_pb2_grpc)

DEFAULT_TARGET = "localhost:50051"  # the CLI's
DEFAULT_TIMEOUT = 30.0  # seconds per call, the CLI's
# Answers of up to 1 GiB: gRPC's default of 4 MB is less than a prediction at
# the server's largest pose budget.
_OPTIONS = [("grpc.max_receive_message_length", 1 << 30)]


def _env(name: str) -> Optional[str]:
    return os.environ.get(name) or None


def _read_pem(what: str, path: str) -> bytes:
    """The file, refused here without a PEM block: gRPC would only report a
    failed handshake."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise InputError(f"{what} {path}: cannot open: {e.strerror}") from None
    if b"-----BEGIN " not in data:
        raise InputError(f"{what} {path}: not a PEM file")
    return data


class Connection:
    """Arguments as sightline.Client's; None takes the environment, as the
    CLI does ($SIGHTLINE_SERVER, $SIGHTLINE_TOKEN, $SIGHTLINE_CA_FILE,
    $SIGHTLINE_CERT, $SIGHTLINE_KEY)."""

    def __init__(self, target: Optional[str], token: Optional[str], ca_file: Optional[str],
                 cert: Optional[str], key: Optional[str], timeout: Optional[float],
                 tls: bool) -> None:
        self.target = target or _env("SIGHTLINE_SERVER") or DEFAULT_TARGET
        token = token or _env("SIGHTLINE_TOKEN")
        ca_file = ca_file or _env("SIGHTLINE_CA_FILE")
        cert = cert or _env("SIGHTLINE_CERT")
        key = key or _env("SIGHTLINE_KEY")
        if (cert is None) != (key is None):
            raise InputError("key needs cert" if cert is None else "cert needs key")
        self.timeout = DEFAULT_TIMEOUT if timeout is None else float(timeout)
        # Waiting for a learning job is unbounded unless a timeout was given.
        self.wait_timeout = None if timeout is None else float(timeout)
        # Sent as metadata rather than call credentials, which gRPC refuses
        # over plaintext (loopback deployments and tests use it).
        self.metadata = (("authorization", f"Bearer {token}"),) if token else ()
        if tls or ca_file or cert:
            credentials = grpc.ssl_channel_credentials(
                root_certificates=_read_pem("ca_file", ca_file) if ca_file else None,
                private_key=_read_pem("key", key) if key else None,
                certificate_chain=_read_pem("cert", cert) if cert else None)
            self.channel = grpc.secure_channel(self.target, credentials, _OPTIONS)
        else:
            self.channel = grpc.insecure_channel(self.target, _OPTIONS)
        self.demonstrations = demonstration_pb2_grpc.DemonstrationServiceStub(self.channel)
        self.models = model_pb2_grpc.ModelServiceStub(self.channel)
        self.recognition = recognition_pb2_grpc.RecognitionServiceStub(self.channel)
        self.environments = search_pb2_grpc.EnvironmentServiceStub(self.channel)
        self.search = search_pb2_grpc.SearchServiceStub(self.channel)

    def call(self, rpc: Callable[..., Any], request: Any) -> Any:
        """A unary call (or a client stream, given an iterator of requests)."""
        try:
            return rpc(request, timeout=self.timeout, metadata=self.metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e) from None

    def stream(self, rpc: Callable[..., Any], request: Any,
               timeout: Optional[float]) -> Iterator[Any]:
        """The messages of a server stream."""
        try:
            yield from rpc(request, timeout=timeout, metadata=self.metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e) from None

    def pages(self, rpc: Callable[..., Any], request: Any, field: str) -> Iterable[Any]:
        """Every element of a paged listing."""
        while True:
            page = self.call(rpc, request)
            yield from getattr(page, field)
            if not page.next_page_token:
                return
            request.page_token = page.next_page_token

    def close(self) -> None:
        self.channel.close()
