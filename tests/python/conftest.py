"""Shared fixtures of the Python tests: the repository's data, the hexdual CLI (a second
way to the same numbers), and the external clients (VTK, meshio, Gmsh).

The module is imported from the build tree (PYTHONPATH=build/python, set by CTest). The
client packages are installed by tools/test.sh; without them their tests are skipped,
unless HEXDUAL_REQUIRE_CLIENTS=1 (CI) makes a missing one an error."""
import json
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = os.path.join(ROOT, "tools", "examples")
DATA = os.path.join(ROOT, "tests", "data")


def cli_path():
    p = os.environ.get("HEXDUAL_CLI") or os.path.join(ROOT, "build", "tools", "hexdual")
    if not os.path.exists(p):
        pytest.fail("the hexdual CLI is not built (%s); set HEXDUAL_CLI" % p)
    return p


def cli(*args, check=True):
    """Runs the CLI; returns the CompletedProcess."""
    r = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode not in (0, 1):
        raise AssertionError("hexdual %s: exit %d: %s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    return r


def cli_json(*args):
    """The JSON object a CLI command prints with --json."""
    return json.loads(cli(*args, "--json").stdout)


def require(module):
    """Imports a client package, or skips (fails under HEXDUAL_REQUIRE_CLIENTS=1)."""
    if os.environ.get("HEXDUAL_REQUIRE_CLIENTS") == "1":
        return __import__(module)
    return pytest.importorskip(module)


def require_gmsh():
    exe = shutil.which("gmsh")
    if exe is None:
        if os.environ.get("HEXDUAL_REQUIRE_CLIENTS") == "1":
            pytest.fail("gmsh is not installed (Debian: gmsh)")
        pytest.skip("gmsh is not installed")
    return exe
