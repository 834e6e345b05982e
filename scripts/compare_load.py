"""Does a change to the reader leave every real file's model and findings as they were?

``dump OUT`` loads every URDF and xacro file below the folders given (default: the real-robot
sweep's description packages, /tmp/real23/pkgs, and example-robot-data's robots) with the kinfk
first on ``sys.path`` (``PYTHONPATH=/tmp/base kinfk`` for the code before a change) and writes,
file by file, a canonical dump of ``robot.model`` and ``robot.findings`` (every field of every
value, arrays as their dtype, shape and bytes, floats by ``repr``) or of the load error (its type,
message and findings). ``compare A B`` prints each file whose dump differs and the first place it
differs; exit 1 when any does.

    PYTHONPATH=/tmp/base27 python scripts/compare_load.py dump /tmp/before.pickle
    python scripts/compare_load.py dump /tmp/after.pickle
    python scripts/compare_load.py compare /tmp/before.pickle /tmp/after.pickle
    python scripts/compare_load.py kinematics    # kinfk.load's first, plain read against the full reader
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import enum
import os
import pathlib
import pickle
import sys
from collections.abc import Mapping
from typing import Any

import numpy as np

import kinfk

ERD = pathlib.Path(sys.prefix) / "lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots"
FOLDERS = (pathlib.Path("/tmp/real23/pkgs"), ERD)
SUFFIXES = (".urdf", ".xacro")


def canonical(value: Any) -> Any:
    """A plain, comparable form of ``value``: nested tuples of names, strings and numbers' reprs."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = tuple((f.name, canonical(getattr(value, f.name))) for f in dataclasses.fields(value))
        return (type(value).__name__, fields)
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape, value.flags.writeable, value.tobytes())
    if isinstance(value, enum.Enum):
        return (type(value).__name__, value.value)
    if isinstance(value, float):
        return ("float", repr(value))
    if isinstance(value, Mapping):
        return ("mapping", tuple((canonical(k), canonical(v)) for k, v in value.items()))  # in insertion order
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, tuple(canonical(v) for v in value))
    if value is None or isinstance(value, (str, int, bool, bytes)):
        return value
    raise TypeError(f"no canonical form for {type(value).__qualname__}")


def dump_file(path: pathlib.Path) -> Any:
    """The canonical dump of loading ``path``: the model and findings, or the error."""
    try:
        robot = kinfk.load(path, kernel="numpy")
    except kinfk.KinfkError as err:
        findings = getattr(err, "findings", ())
        return ("error", type(err).__name__, str(err), canonical(tuple(findings)))
    return ("robot", canonical(robot.model), canonical(tuple(robot.findings)), tuple(robot.joint_names))


def kinematics_of(model: kinfk.RobotModel) -> Any:
    """The part of ``model`` kinfk.load reads first (kinfk.urdf.kinematics): everything but the
    findings, the materials and what the links carry."""
    links = tuple((link.name, link.line) for link in model.links)
    return canonical((model.name, model.file, model.root, links, model.joints, model.joint_names, model.mimic_of))


def compare_kinematics(path: pathlib.Path) -> tuple[str, str | None]:
    """Which read kinfk.load takes of ``path`` ("plain", "full", or "refused") and, when the plain
    read (kinfk.urdf.read_plain) is not the full reader's kinematics, how they differ (else None)."""
    try:
        text = kinfk.urdf.read_robot_file(path)
        plain = kinfk.urdf.read_plain(text)
    except kinfk.KinfkError:
        return "refused", None
    try:
        full = kinfk.urdf.parse(text.data, text.label, False, text.sources)
    except kinfk.KinfkError as err:
        return ("refused", None) if plain is None else ("plain", f"read plainly, but the full reader refuses it: {err}")
    if plain is None:
        return "full", None
    a, b = kinematics_of(plain[0]), kinematics_of(full)
    return "plain", None if a == b else first_difference(a, b)


def robot_files(folders: list[pathlib.Path]) -> list[pathlib.Path]:
    """Every file below ``folders`` whose name ends in .urdf or .xacro (any case), sorted."""
    found = []
    for folder in folders:
        for top, _, names in os.walk(folder):
            found += [pathlib.Path(top, n) for n in names if n.lower().endswith(SUFFIXES)]
    return sorted(found)


def first_difference(a: Any, b: Any, where: str = "") -> str:
    """Where two canonical dumps first differ, as a path of indices, and the two values there."""
    if type(a) is type(b) and isinstance(a, tuple) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            if x != y:
                return first_difference(x, y, f"{where}[{i}]")
    return f"{where}: {a!r:.300} != {b!r:.300}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    dump = sub.add_parser("dump", help="load every robot file below the folders and write the dumps")
    dump.add_argument("out")
    dump.add_argument("folders", nargs="*", type=pathlib.Path, default=list(FOLDERS))
    compare = sub.add_parser("compare", help="compare two dumps file by file")
    compare.add_argument("before")
    compare.add_argument("after")
    kinematics = sub.add_parser("kinematics", help="compare kinfk.load's plain read of each file with the full reader's")
    kinematics.add_argument("folders", nargs="*", type=pathlib.Path, default=list(FOLDERS))
    args = parser.parse_args(argv)
    if args.command == "kinematics":
        files = robot_files(args.folders)
        reads: collections.Counter[str] = collections.Counter()
        differ = []
        for path in files:
            kind, difference = compare_kinematics(path)
            reads[kind] += 1
            if difference is not None:
                differ.append(path)
                print(f"{path}: {difference}")
        print(
            f"{len(files)} files: {reads['plain']} read plainly, {reads['full']} in full, {reads['refused']} refused; {len(differ)} differ"
        )
        return 1 if differ else 0
    if args.command == "dump":
        dumps = {str(p): dump_file(p) for p in robot_files(args.folders)}
        with open(args.out, "wb") as out:
            pickle.dump({"kinfk": kinfk.__file__, "dumps": dumps}, out)
        loaded = sum(d[0] == "robot" for d in dumps.values())
        print(f"{len(dumps)} files ({loaded} loaded, {len(dumps) - loaded} refused) by {kinfk.__file__}")
        return 0
    with open(args.before, "rb") as f:
        before = pickle.load(f)
    with open(args.after, "rb") as f:
        after = pickle.load(f)
    a, b = before["dumps"], after["dumps"]
    differ = [name for name in sorted(a.keys() | b.keys()) if a.get(name) != b.get(name)]
    for name in differ:
        print(f"{name}: {first_difference(a.get(name), b.get(name))}")
    print(f"{len(a.keys() | b.keys())} files compared ({before['kinfk']} vs {after['kinfk']}): {len(differ)} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
