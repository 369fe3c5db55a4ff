"""The package build's one custom step: build_py also generates the
protobuf and gRPC modules (sightline.v1) from ../../proto into the build,
with generate_stubs.py, the script CMake runs too. Everything else is in
pyproject.toml."""

import pathlib
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import generate_stubs  # noqa: E402


class BuildPyWithStubs(build_py):
    def run(self) -> None:
        super().run()
        generated = generate_stubs.generate(pathlib.Path(self.build_lib))
        self.announce(f"generated {len(generated)} modules into sightline/v1", level=2)


setup(cmdclass={"build_py": BuildPyWithStubs})
