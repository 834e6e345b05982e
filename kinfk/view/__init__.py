"""The browser view through meshcat: scene building (:mod:`.scene`), the in-process server
(:mod:`.server`), the page's joint panel (:mod:`.page`) and :class:`Viewer` (:mod:`.viewer`). It
draws poses the core computes and has no kinematics of its own in Python (the page evaluates the
chain it is handed when a slider moves); the core never imports it (importing it loads meshcat and
trimesh): ``kinfk.view.Viewer`` after a plain ``import kinfk`` imports it on first access.

>>> viewer = kinfk.view.Viewer(robot)   # viewer.url is the page to open
>>> viewer.update(q)                    # the first call sends geometry, later calls only transforms
"""

from .viewer import Viewer as Viewer
