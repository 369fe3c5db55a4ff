"""The documented install, offline: a venv on the system's packages and pip
building the package (stubs included) from the source tree."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

PACKAGE_DIR = pathlib.Path(__file__).resolve().parents[1]
PROTO_DIR = PACKAGE_DIR.parents[1] / "proto"
SYSTEM_PYTHON = "/usr/bin/python3"  # Debian's: it sees python3-grpcio and python3-protobuf


def test_venv_and_pip_install_offline(tmp_path: pathlib.Path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    # No index and no proxy: an install that needed the network fails here.
    env.update(PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1", http_proxy="http://0.0.0.0:9",
               https_proxy="http://0.0.0.0:9", PIP_CACHE_DIR=str(tmp_path / "pip-cache"))
    # A copy of the checkout's two parts the build reads, so pip's in-tree
    # build leaves the source tree alone.
    checkout = tmp_path / "checkout"
    shutil.copytree(PROTO_DIR, checkout / "proto")
    shutil.copytree(PACKAGE_DIR, checkout / "clients/python",
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__", "v1"))
    venv = tmp_path / ".venv"
    subprocess.run([SYSTEM_PYTHON, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True, env=env, timeout=300)
    install = subprocess.run([str(venv / "bin/pip"), "install", "--no-build-isolation",
                              "clients/python"], capture_output=True, text=True, env=env,
                             cwd=checkout, timeout=600)
    assert install.returncode == 0, install.stdout + install.stderr
    probe = ("import sightline, sightline.v1.search_pb2 as s, pathlib; "
             "print(pathlib.Path(sightline.__file__).parent); print(s.SearchSession.DESCRIPTOR.full_name); "
             "print(pathlib.Path(sightline.__file__).with_name('py.typed').exists())")
    done = subprocess.run([str(venv / "bin/python"), "-c", probe], capture_output=True, text=True,
                          env=env, cwd=tmp_path, check=True, timeout=60)
    package, message, typed = done.stdout.split()
    assert pathlib.Path(package).is_relative_to(venv)
    assert (message, typed) == ("sightline.v1.SearchSession", "True")
