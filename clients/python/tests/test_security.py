"""TLS (server certificate, then client certificates) and bearer tokens."""

from __future__ import annotations

import pathlib
import subprocess

import pytest

import sightline
from conftest import Server, cli


def _openssl(*args: str) -> None:
    subprocess.run(["openssl", *args], check=True, capture_output=True, timeout=60)


def _ca(directory: pathlib.Path, name: str) -> tuple[pathlib.Path, pathlib.Path]:
    cert, key = directory / f"{name}.pem", directory / f"{name}.key"
    _openssl("req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
             "-keyout", str(key), "-out", str(cert), "-days", "2", "-subj", f"/CN=test {name}",
             "-addext", "basicConstraints=critical,CA:TRUE",
             "-addext", "keyUsage=critical,keyCertSign,cRLSign")
    return cert, key


def _leaf(directory: pathlib.Path, name: str, ca: tuple[pathlib.Path, pathlib.Path],
          usage: str, san: str) -> tuple[pathlib.Path, pathlib.Path]:
    cert, key, csr = (directory / f"{name}.pem", directory / f"{name}.key",
                      directory / f"{name}.csr")
    extensions = directory / f"{name}.ext"
    extensions.write_text(f"extendedKeyUsage={usage}\n{san}\n")
    _openssl("req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:P-256", "-nodes",
             "-keyout", str(key), "-out", str(csr), "-subj", f"/CN={name}")
    _openssl("x509", "-req", "-in", str(csr), "-CA", str(ca[0]), "-CAkey", str(ca[1]),
             "-CAcreateserial", "-days", "2", "-out", str(cert), "-extfile", str(extensions))
    return cert, key


@pytest.fixture(scope="module")
def pki(tmp_path_factory: pytest.TempPathFactory) -> dict:
    """A throwaway CA, a server certificate for 127.0.0.1, a client
    certificate of that CA and one of another CA."""
    d = tmp_path_factory.mktemp("pki")
    ca, other = _ca(d, "ca"), _ca(d, "other")
    return {"ca": ca, "other": other,
            "server": _leaf(d, "server", ca, "serverAuth", "subjectAltName=IP:127.0.0.1"),
            "robot": _leaf(d, "robot", ca, "clientAuth", ""),
            "stranger": _leaf(d, "stranger", other, "clientAuth", "")}


def test_tls_trusting_the_ca_file(tmp_path, pki, monkeypatch):
    server = Server(tmp_path, "--tls-cert", str(pki["server"][0]),
                    "--tls-key", str(pki["server"][1]))
    try:
        with server.client(ca_file=str(pki["ca"][0])) as client:
            assert client.models() == []
        monkeypatch.setenv("SIGHTLINE_CA_FILE", str(pki["ca"][0]))  # the CLI's variable
        with server.client() as client:
            assert client.demonstrations() == []
        monkeypatch.delenv("SIGHTLINE_CA_FILE")
        with server.client(timeout=5) as plaintext:
            with pytest.raises(sightline.Unavailable):
                plaintext.models()
        with server.client(ca_file=str(pki["other"][0]), timeout=5) as wrong_ca:
            with pytest.raises(sightline.Unavailable):
                wrong_ca.models()
    finally:
        server.stop()


def test_mutual_tls(tmp_path, pki):
    server = Server(tmp_path, "--tls-cert", str(pki["server"][0]),
                    "--tls-key", str(pki["server"][1]), "--tls-client-ca", str(pki["ca"][0]))
    try:
        cert, key = pki["robot"]
        with server.client(ca_file=str(pki["ca"][0]), cert=str(cert), key=str(key)) as client:
            assert client.models() == []
        for who in ({}, {"cert": str(pki["stranger"][0]), "key": str(pki["stranger"][1])}):
            with server.client(ca_file=str(pki["ca"][0]), timeout=5, **who) as refused:
                with pytest.raises(sightline.Unavailable):
                    refused.models()
    finally:
        server.stop()


def test_files_that_are_not_pem_are_refused_before_connecting(tmp_path):
    not_pem = tmp_path / "ca.txt"
    not_pem.write_text("hello")
    with pytest.raises(sightline.InputError, match="not a PEM file"):
        sightline.Client("127.0.0.1:1", ca_file=str(not_pem))
    with pytest.raises(sightline.InputError, match="cert needs key"):
        sightline.Client("127.0.0.1:1", cert=str(not_pem))


def test_tokens_and_roles(tmp_path, examples, monkeypatch):
    server = Server(tmp_path, "--auth", "on")
    try:
        admin = cli("admin", "token", "create", "--role", "admin", "--namespace", "default",
                    "--store", server.store).strip()
        robot = cli("admin", "token", "create", "--role", "robot", "--namespace", "default",
                    server=server, token=admin).strip()
        assert admin.startswith("sl_") and robot.startswith("sl_")
        monkeypatch.delenv("SIGHTLINE_TOKEN", raising=False)
        with server.client() as anonymous:
            with pytest.raises(sightline.Unauthenticated):
                anonymous.models()
        with server.client(token=admin + "x") as wrong:
            with pytest.raises(sightline.Unauthenticated):
                wrong.models()
        with server.client(token=robot) as robot_client:
            assert robot_client.models() == []  # robots may read
            with pytest.raises(sightline.PermissionDenied, match="trainer"):
                robot_client.upload(examples / "breakfast.json")
        monkeypatch.setenv("SIGHTLINE_TOKEN", admin)  # the CLI's variable
        with server.client() as trainer:
            assert [d.category for d in trainer.upload(examples / "breakfast.json")] == [
                "breakfast_setting", "coffee_corner"]
    finally:
        server.stop()
