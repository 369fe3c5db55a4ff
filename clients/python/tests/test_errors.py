"""Every error class, each from a real refusal, with the server's message."""

from __future__ import annotations

import socket

import pytest

import sightline

CUP = {"type": "Cup", "id": "1", "position": [0, 0, 0.7], "orientation": [1, 0, 0, 0]}


def test_not_found(client: sightline.Client):
    with pytest.raises(sightline.NotFound) as refused:
        client.model("kitchen_sink")
    assert refused.value.code == "NOT_FOUND" and "kitchen_sink" in refused.value.message
    assert isinstance(refused.value, sightline.Error)


def test_invalid_argument_names_the_field(client: sightline.Client):
    with pytest.raises(sightline.InvalidArgument) as refused:
        client.recognize([dict(CUP, orientation=[0, 0, 0, 0])])
    assert refused.value.message.startswith("objects[0].pose.orientation")


def test_resource_exhausted_names_the_flag(client: sightline.Client):
    many = [dict(CUP, id=str(i)) for i in range(41)]  # the fixture's --max-objects 40
    with pytest.raises(sightline.ResourceExhausted, match=r"--max-objects"):
        client.recognize(many)


def test_failed_precondition_and_already_exists(client: sightline.Client):
    with pytest.raises(sightline.FailedPrecondition):
        client.learn("never_demonstrated", topology="star")
    scene = {"category": "keyed", "idempotency_key": "k1", "snapshots": [{"objects": [CUP]}]}
    client.upload(scene)
    with pytest.raises(sightline.AlreadyExists):
        client.upload(dict(scene, snapshots=[{"objects": [CUP, dict(CUP, id="2")]}]))


def test_deadline_exceeded(server):
    # A deadline already past: gRPC rounds deadlines up to the millisecond,
    # within which a loopback call may finish (1 µs did, once in 13 calls).
    with server.client(timeout=-1) as hurried:
        with pytest.raises(sightline.DeadlineExceeded):
            hurried.models()


def test_unavailable_when_nothing_listens():
    with socket.socket() as s:  # a port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with sightline.Client(f"127.0.0.1:{port}", timeout=5) as nowhere:
        with pytest.raises(sightline.Unavailable):
            nowhere.models()


def test_the_default_target_is_the_clis(monkeypatch):
    monkeypatch.delenv("SIGHTLINE_SERVER", raising=False)
    assert sightline.Client().target == "localhost:50051"
    monkeypatch.setenv("SIGHTLINE_SERVER", "robot-server:6000")
    assert sightline.Client().target == "robot-server:6000"
    assert sightline.Client("given:1").target == "given:1"
