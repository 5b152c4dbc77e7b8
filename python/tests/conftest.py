import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cirl_tool(root):
    """The `cirl` command-line tool (the Rust API's answers), built if missing; set
    CIRL_BIN to use another build."""
    path = pathlib.Path(os.environ.get("CIRL_BIN", root / "target" / "release" / "cirl"))
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "cirl-cli"], cwd=root, check=True)
    return str(path)
