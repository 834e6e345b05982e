"""kinfk installs and runs on a machine without a C compiler: a fresh venv, the compiler hidden
(``CC=false CXX=false``), ``pip install`` of a copy of the checkout.

The fresh venv sees this environment's packages (numpy, lxml, setuptools, Cython, wheel) through
a .pth file naming this interpreter's site-packages: ``--system-site-packages`` would show the base
interpreter's instead where this environment is itself a venv. So the install needs no index and
no network (``--no-deps --no-build-isolation --no-index``), and the venv's own kinfk comes first on
its path. setup.py turns the failed compile into one warning line; the installed kinfk must say it
runs the NumPy kernel and print the same poses as this one.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import site
import subprocess
import sys

import pytest

from conftest import ORACLE_TOL, REPO, ROBOTS, run_cli

POSE = ["pose", str(ROBOTS / "ur5.urdf"), "-q", "shoulder_pan_joint=30deg", "-q", "elbow_joint=1.2", "-q", "wrist_2_joint=-0.4"]
WARNING = "kinfk: WARNING: the compiled kernel was not built ("


def run(cmd: list[str], cwd: pathlib.Path, **env: str) -> subprocess.CompletedProcess[str]:
    environ = {k: v for k, v in os.environ.items() if k not in ("KINFK_KERNEL", "PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=environ | env, timeout=600)


@pytest.fixture(scope="module")
def venv(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """A fresh venv holding kinfk installed from a copy of the checkout with CC=false: its bin/."""
    root = tmp_path_factory.mktemp("no-compiler")
    if shutil.which("false") is None:
        pytest.skip("no 'false' command to stand in for a compiler that fails")
    source = root / "source"
    shutil.copytree(REPO / "kinfk", source / "kinfk", ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.pyd", "*.c"))
    for name in ("setup.py", "pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    made = run([sys.executable, "-m", "venv", "--without-pip", str(root / "venv")], root)
    assert made.returncode == 0, made.stderr
    python = root / "venv" / "bin" / "python"
    purelib = run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"], root).stdout.strip()
    parents = [*site.getsitepackages(), *([site.getusersitepackages()] if site.ENABLE_USER_SITE else [])]
    (pathlib.Path(purelib) / "parent_environment.pth").write_text("\n".join(parents) + "\n")
    install = [str(python), "-m", "pip", "install", "-v", "--no-deps", "--no-build-isolation", "--no-index", str(source)]
    done = run(install, root, CC="false", CXX="false", PIP_DISABLE_PIP_VERSION_CHECK="1")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    warnings = [line.strip() for line in (done.stdout + done.stderr).splitlines() if WARNING in line]
    assert len(warnings) == 1 and "NumPy kernel" in warnings[0], warnings
    return root / "venv" / "bin"


def test_the_install_has_no_compiled_kernel_and_says_numpy(venv: pathlib.Path) -> None:
    version = run([str(venv / "kinfk"), "--version"], venv)
    assert version.returncode == 0, version.stderr
    assert version.stdout.endswith("(kernel: numpy)\n")
    where = run(
        [str(venv / "python"), "-c", "import kinfk, kinfk.solver as s; print(kinfk.__file__); print(list(s.KERNELS))"], venv
    )
    file, kernels = where.stdout.splitlines()
    assert pathlib.Path(file).is_relative_to(venv.parent) and kernels == "['numpy']", where.stdout + where.stderr
    assert not list(pathlib.Path(file).parent.rglob("_kernel*.so"))
    assert (pathlib.Path(file).parent / "solver" / "_kernel.pyx").is_file()  # the source ships, as package data


def test_kinfk_kernel_compiled_says_this_install_has_no_compiled_kernel(venv: pathlib.Path) -> None:
    done = run([str(venv / "kinfk"), "pose", str(REPO / "robots" / "ur5.urdf")], venv, KINFK_KERNEL="compiled")
    assert done.returncode == 2
    assert done.stderr == (
        "kinfk: KINFK_KERNEL=compiled, but this kinfk was installed without its compiled kernel (no C compiler at "
        "install time); unset KINFK_KERNEL to run the NumPy kernel\n"
    )


def test_kinfk_pose_prints_the_compiled_kernels_pose(venv: pathlib.Path) -> None:
    text = run([str(venv / "kinfk"), *POSE], venv)
    expected = run_cli(*POSE)  # this checkout, with the compiled kernel where it was built
    assert text.returncode == expected.returncode == 0, text.stderr
    assert (text.stdout, text.stderr) == (expected.stdout, expected.stderr)
    poses = json.loads(run([str(venv / "kinfk"), *POSE, "--all", "--json"], venv).stdout)
    assert_same(poses, json.loads(run_cli(*POSE, "--all", "--json").stdout))


def assert_same(actual: object, expected: object, where: str = "") -> None:
    """Equal JSON trees, numbers within ORACLE_TOL (the kernels may differ in the last bits)."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and actual.keys() == expected.keys(), where
        for key, value in expected.items():
            assert_same(actual[key], value, f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            assert_same(a, e, f"{where}[{i}]")
    elif isinstance(expected, float):
        assert isinstance(actual, (int, float)) and abs(actual - expected) <= ORACLE_TOL, f"{where}: {actual} != {expected}"
    else:
        assert actual == expected, where
