"""The findings of one buffer, as ``kinfk check FILE`` reports them for the file with that text.

Runs in the worker process (:mod:`.worker`): xacro expansion holds a process-wide lock and may run
up to its time limit, so the server's own process never expands anything. The settings are the
command line's: the nearest ``kinfk.toml`` or ``[tool.kinfk.check]`` above the file, read anew
for every check (an edited config file counts at the next change), else the working directory's.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from .. import urdf
from ..catalogue import finding
from ..check.config import ConfigFinder, Settings
from ..check.engine import _check_data, check_text
from ..errors import Finding, InputFileError, InvalidRobotError, KinfkError, Location
from ..model import RobotModel
from ..urdf.read_options import ReadOptions
from ..urdf.robot_text import RobotText
from ..urdf.safexml import MAX_FILE_BYTES
from ..urdf.xacro.budget import DEADLINE_S
from . import hover


@dataclass(frozen=True)
class Outcome:
    """What one check of a buffer gives: the findings kept (sorted by line), the hover texts of
    its model by ``(kind, name)`` ("link" or "joint"; none when the model could not be built), and
    a config file's error ("" when none: the defaults were used instead)."""

    findings: tuple[Finding, ...]
    hovers: dict[tuple[str, str], str] = field(default_factory=dict)
    config_error: str = ""


def check_buffer(path: str, data: bytes, seconds: float) -> Outcome:
    """The findings ``kinfk check`` reports for the file at ``path`` if its text were ``data``
    (a xacro file's includes are read from disk, relative to ``path``), the run ending by the
    ``seconds`` from now; never raises for a bad buffer."""
    deadline = time.monotonic() + seconds
    config_error = ""
    try:
        settings = ConfigFinder().for_file(path)
    except KinfkError as err:  # a broken config file: say so once, and check with every rule
        settings, config_error = Settings(), str(err)
    options = ReadOptions()
    found, text = _findings(path, data, options, settings.inline, deadline, seconds)
    off = settings.ignored(path)
    kept = tuple(f for f in found if settings.keeps(f, off))
    model = _model(text) if text is not None else None
    return Outcome(kept, hover.texts(model, _placed(text)) if model is not None else {}, config_error)


def _findings(
    path: str, data: bytes, options: ReadOptions, inline: bool, deadline: float, seconds: float
) -> tuple[list[Finding], RobotText | None]:
    """``check_path``'s findings with the file's text taken from ``data``, and the URDF text
    checked (None when there was none)."""
    if not options.expands(path):
        return check_text(data, path, options, inline=inline, deadline=deadline), RobotText(data, path)
    where = options.search()
    shared = deadline if deadline < time.monotonic() + DEADLINE_S else None
    try:
        text = urdf.read_robot_file(path, options, where, data=data, deadline=shared)
    except InputFileError as err:
        return [finding("file-unreadable", Location(path, 0, ""), err.reason)], None
    except InvalidRobotError as err:  # as check_path: an expansion the deadline stopped was not checked
        if shared is not None and time.monotonic() >= shared and [f.code for f in err.findings] == ["xacro-error"]:
            return [over_budget(path, seconds)], None
        return list(err.findings), None
    found = _check_data(text.data, text.label, path, where, inline, options.mesh_access, text.sources)
    return found, text


def _placed(text: RobotText | None) -> Callable[[int], tuple[str, int] | None] | None:
    """For xacro's output (the text with a source map), a line of it -> the source file and line
    of the element whose start tag holds it."""
    sources = text.sources if text is not None else None
    if sources is None:
        return None

    def placed(line: int) -> tuple[str, int] | None:
        found = sources.at(line)
        return (found[0].file, found[0].line) if found is not None else None

    return placed


def _model(text: RobotText) -> RobotModel | None:
    try:
        return urdf.analyse(text.data, text.label, text.sources).model
    except KinfkError:
        return None


def too_large(path: str, size: int) -> Finding | None:
    """The finding of a buffer of ``size`` bytes past the size limit, as the reader says it of a
    file (None when it is within): such a buffer is not handed to the worker at all."""
    if size <= MAX_FILE_BYTES:
        return None
    return finding("file-too-large", Location(path, 0, ""), f"file is {size} bytes", f"expected at most {MAX_FILE_BYTES}")


def over_budget(path: str, seconds: float) -> Finding:
    """The finding of a buffer whose check the server stopped after ``seconds``."""
    return finding(
        "check-budget",
        Location(os.fspath(path), 0, ""),
        f"not checked: its check ran past the language server's time budget ({seconds:g} s)",
        "kinfk check FILE says what it finds, with its own time budget (--time-budget SECONDS)",
    )
