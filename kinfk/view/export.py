"""Where :meth:`kinfk.Robot.scene` found the export before it moved to :mod:`kinfk.parts.export`
(issue 24: export without the viewer). Kept only until ``Robot.scene`` imports that module; then
this file goes."""

from ..parts.export import posed_scene as posed_scene
