"""Fixtures: the real sightlined on a free port with a fresh SQLite store,
as the C++ integration tests start it (tests/integration/server_process.cc).

The binaries come from $SIGHTLINED and $SIGHTLINE_CLI (CMake sets them to
the build's), else build/asan; the example data from $SIGHTLINE_EXAMPLES,
else the repository's examples/.
"""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import time
from typing import Iterator, Optional

import pytest

import sightline

REPO = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = pathlib.Path(os.environ.get("SIGHTLINE_EXAMPLES", REPO / "examples"))
SIGHTLINED = os.environ.get("SIGHTLINED", str(REPO / "build/asan/server/sightlined"))
SIGHTLINE_CLI = os.environ.get("SIGHTLINE_CLI", str(REPO / "build/asan/clients/sightline"))
STARTUP_SECONDS = 90  # sanitizer builds start slowly


class Server:
    """One sightlined; stopped (SIGTERM, then SIGKILL) by stop()."""

    def __init__(self, directory: pathlib.Path, *args: str) -> None:
        self.store = f"sqlite://{directory / 'sightline.db'}"
        self.log = directory / "sightlined.log"
        with open(self.log, "wb") as log:
            self.process = subprocess.Popen(
                [SIGHTLINED, "--listen", "127.0.0.1:0", "--store", self.store,
                 "--log-format", "json", *args],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=log)
        self.port = self._wait_for_port()
        self.address = f"127.0.0.1:{self.port}"

    def _wait_for_port(self) -> int:
        deadline = time.monotonic() + STARTUP_SECONDS
        while time.monotonic() < deadline:
            for line in self.log.read_text(errors="replace").splitlines():
                record = _json_line(line)
                if record and record.get("event") == "startup.serving" and record.get("port"):
                    return int(record["port"])
            if self.process.poll() is not None:
                break
            time.sleep(0.05)
        self.stop()
        raise RuntimeError(f"sightlined did not start; its log:\n{self.log.read_text()}")

    def client(self, **kwargs: object) -> sightline.Client:
        return sightline.Client(self.address, **kwargs)  # type: ignore[arg-type]

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def _json_line(line: str) -> Optional[dict]:
    try:
        record = json.loads(line)
    except ValueError:  # a line still being written
        return None
    return record if isinstance(record, dict) else None


def cli(*args: str, server: Optional[Server] = None, token: str = "") -> str:
    """Runs the real `sightline` CLI; its stdout."""
    env = {k: v for k, v in os.environ.items() if k not in ("SIGHTLINE_SERVER", "SIGHTLINE_TOKEN")}
    if token:
        env["SIGHTLINE_TOKEN"] = token
    command = [SIGHTLINE_CLI, *(["--server", server.address] if server else []), *args]
    done = subprocess.run(command, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, f"{command}: {done.stderr}"
    return done.stdout


@pytest.fixture(scope="session")
def examples() -> pathlib.Path:
    return EXAMPLES


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server with the example object database and a small --max-objects
    (a real ResourceExhausted refusal)."""
    running = Server(tmp_path_factory.mktemp("server"), "--object-db",
                     str(EXAMPLES / "env/object_database.json"), "--max-objects", "40")
    yield running
    running.stop()


@pytest.fixture(scope="module")
def client(server: Server) -> Iterator[sightline.Client]:
    with server.client() as c:
        yield c


@pytest.fixture(scope="module")
def learned(client: sightline.Client, examples: pathlib.Path) -> sightline.Client:
    """The example demonstrations uploaded, both categories learned (star),
    and the example kitchen stored as environment "kitchen"."""
    client.upload(examples / "breakfast.json")
    client.learn("breakfast_setting", topology="star")
    client.learn("coffee_corner", topology="star")
    client.put_environment(examples / "env/lab_map.json", name="kitchen")
    return client
