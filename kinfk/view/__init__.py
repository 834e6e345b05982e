"""The browser view through meshcat: scene building (:mod:`.scene`), the in-process server
(:mod:`.server`) and :class:`Viewer` (:mod:`.viewer`). It draws poses the core computes; it has no
kinematics of its own, and the core never imports it (importing it loads meshcat and trimesh)."""

from .viewer import Viewer as Viewer
