"""``kinfk check``: every finding for a robot file (:mod:`.engine`) and the report formats
(:mod:`.report`: text, JSON, GitHub annotations, SARIF), after the file's own ``kinfk: ignore``
comments (:mod:`.suppress`); which rules a run reports comes from config files (:mod:`.config`),
and which files a folder holds from :mod:`.files`. :func:`check_file` is also
``kinfk.check_file``, imported on first use (a plain ``load`` needs none of this)."""

from .engine import check_file as check_file
from .engine import check_text as check_text
from .engine import mesh_findings as mesh_findings
from .report import FORMATS as FORMATS
from .report import render as render
from .report import summary as summary
