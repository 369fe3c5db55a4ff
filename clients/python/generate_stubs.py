#!/usr/bin/env python3
"""Generates the protobuf and gRPC modules of proto/sightline/v1/.

The one way to make them: the package build (setup.py) and CMake
(clients/python/CMakeLists.txt) both run this script. The modules land in
OUT/sightline/v1/, so the imports protoc writes (`from sightline.v1 import
types_pb2`) resolve inside the `sightline` package without rewriting.

Usage: generate_stubs.py --out DIR [--proto-dir DIR] [--protoc PATH] [--plugin PATH]
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_PROTO_DIR = HERE.parent.parent / "proto"
PACKAGE = pathlib.PurePosixPath("sightline/v1")


def find_tool(given: str | None, name: str) -> str:
    """The tool's path: as given, else on PATH; a clear error if missing."""
    path = given or shutil.which(name)
    if not path:
        raise SystemExit(
            f"generate_stubs.py: {name} not found (Debian: apt-get install "
            f"{'protobuf-compiler' if name == 'protoc' else 'protobuf-compiler-grpc'})")
    return path


def generate(out: pathlib.Path, proto_dir: pathlib.Path = DEFAULT_PROTO_DIR,
             protoc: str | None = None, plugin: str | None = None) -> list[pathlib.Path]:
    """Writes OUT/sightline/v1/*_pb2.py, *_pb2_grpc.py and __init__.py."""
    protos = sorted((proto_dir / PACKAGE).glob("*.proto"))
    if not protos:
        raise SystemExit(f"generate_stubs.py: no .proto files in {proto_dir / PACKAGE}")
    out = out.resolve()
    target = out / PACKAGE
    target.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [find_tool(protoc, "protoc"), f"--proto_path={proto_dir}",
         f"--python_out={out}", f"--grpc_python_out={out}",
         f"--plugin=protoc-gen-grpc_python={find_tool(plugin, 'grpc_python_plugin')}",
         *(str(p.relative_to(proto_dir)) for p in protos)],
        check=True, cwd=proto_dir)
    init = target / "__init__.py"
    init.write_text('"""Generated from proto/sightline/v1/ by generate_stubs.py."""\n')
    return sorted(target.glob("*.py"))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, required=True,
                        help="directory that receives sightline/v1/")
    parser.add_argument("--proto-dir", type=pathlib.Path, default=DEFAULT_PROTO_DIR)
    parser.add_argument("--protoc")
    parser.add_argument("--plugin", help="grpc_python_plugin")
    args = parser.parse_args(argv)
    generate(args.out, args.proto_dir, args.protoc, args.plugin)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
