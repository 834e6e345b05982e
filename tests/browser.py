"""A real headless Chromium for the viewer tests: launching it offline, and reading meshcat's page.

The flags are the ones measured in /work/shared/notes/meshcat-and-browser.md: WebGL on SwiftShader,
no first-run or background traffic, and a resolver that maps every host but loopback to NOTFOUND,
so the browser cannot reach anything but 127.0.0.1 even if a page asked it to.

meshcat's page keeps ``window.viewer`` (a ``MeshCat.Viewer``): ``viewer.scene_tree`` mirrors the
scene paths (``/meshcat/kinfk/<link>/visual_<i>/<object>``, each node with ``.object`` and
``.children``) and ``viewer.scene`` is the three.js scene, rotated -90 degrees about x so that
z is up on screen. Poses here are read relative to ``viewer.scene``, i.e. in the robot's root frame.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import BrowserContext, Frame, Page, Playwright
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

import kinfk
from kinfk.model import RobotModel

CHROMIUM = Path("/usr/lib/chromium/chromium")  # the real binary; /usr/bin/chromium is a wrapper script
INSTALL_HINT = "apt-get update && apt-get install -y chromium chromium-driver"
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--disable-dev-shm-usage",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost",
)
VIEWPORT = {"width": 640, "height": 480}
WAIT_MS = 20_000  # generous: a wait that times out is a failure, never a pass
ROOT_PATH = ("meshcat", "kinfk")  # meshcat.Visualizer's own "/meshcat" prefix, then kinfk.view.viewer.ROOT

# -(pi/2) about x, as meshcat's create_default_scene() rotates the scene.
R_THREE_SCENE = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])

# The kinfk subtree of meshcat's scene tree, walked without SceneNode.find() (which creates
# the nodes it does not find).
_JS_ROOT = """
    function kinfkRoot() {
        let node = window.viewer && window.viewer.scene_tree;
        for (const name of ROOT_PATH) { node = node && node.children[name]; }
        return node;
    }
""".replace("ROOT_PATH", str(list(ROOT_PATH)).replace("'", '"'))

_JS_HAS_PARTS = (
    """(parts) => {"""
    + _JS_ROOT
    + """
    const root = kinfkRoot();
    if (!root) return false;
    return Object.entries(parts).every(([link, names]) => {
        const node = root.children[link];
        return node !== undefined && names.every((name) => {
            const part = node.children[name];
            const drawn = part && part.children["<object>"];
            return drawn !== undefined && drawn.object.isMesh === true;
        });
    });
}"""
)

_JS_MATRICES = (
    """(links) => {"""
    + _JS_ROOT
    + """
    const root = kinfkRoot();
    viewer.scene.updateMatrixWorld(true);  // three.js updates world matrices only when it renders
    const out = {"<scene>": Array.from(viewer.scene.matrixWorld.elements)};
    for (const link of links) {
        const node = root && root.children[link];
        out[link] = node ? Array.from(node.object.matrixWorld.elements) : null;
    }
    return out;
}"""
)

_JS_POSE_IS = (
    """([expected, tol]) => {"""
    + _JS_ROOT
    + """
    const root = kinfkRoot();
    if (!root) return false;
    viewer.scene.updateMatrixWorld(true);
    const sceneInverse = new MeshCat.THREE.Matrix4().copy(viewer.scene.matrixWorld).invert();
    return Object.entries(expected).every(([link, elements]) => {
        const node = root.children[link];
        if (!node) return false;
        const actual = new MeshCat.THREE.Matrix4().multiplyMatrices(sceneInverse, node.object.matrixWorld).elements;
        return elements.every((value, i) => Math.abs(actual[i] - value) <= tol);
    });
}"""
)

_JS_MESHES = (
    """() => {"""
    + _JS_ROOT
    + """
    const root = kinfkRoot();
    let meshes = 0, empty = 0;
    if (root) root.object.traverse((o) => {
        if (o.isMesh) { meshes += 1; if (!(o.geometry.attributes.position.count > 0)) empty += 1; }
    });
    return [meshes, empty];
}"""
)


def launch(playwright: Playwright, user_data_dir: Path) -> BrowserContext:
    """Headless Chromium with a fresh profile in ``user_data_dir``; skips when it is not installed."""
    if not CHROMIUM.exists():
        pytest.skip(f"headless Chromium not found at {CHROMIUM}; install it with `{INSTALL_HINT}` (.ci/run does)")
    return playwright.chromium.launch_persistent_context(
        str(user_data_dir), executable_path=str(CHROMIUM), headless=True, args=list(FLAGS), viewport=VIEWPORT
    )


def random_q(robot: kinfk.Robot, rng: np.random.Generator, count: int | None = None) -> np.ndarray:
    """Configurations inside the limits (and inside [-pi, pi], so poses differ visibly)."""
    lower, upper = robot.limits
    return rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi), size=None if count is None else (count, robot.dof))


def visual_parts(model: RobotModel) -> dict[str, list[str]]:
    """Link -> the scene names kinfk.view.viewer gives its visuals (``visual_<i>``, in URDF order)."""
    return {link.name: [f"visual_{i}" for i in range(len(link.visuals))] for link in model.links}


def wait_drawn(page: Page, model: RobotModel) -> None:
    """Until every link's node holds a mesh for each of its visuals."""
    parts = visual_parts(model)
    try:
        page.wait_for_function(_JS_HAS_PARTS, arg=parts, timeout=WAIT_MS)
    except PlaywrightTimeoutError:
        missing = page.evaluate(_JS_MESHES)
        pytest.fail(f"{page.url}: after {WAIT_MS} ms the scene has {missing[0]} meshes, expected {parts}")


def scene_poses(page: Page, links: list[str]) -> dict[str, np.ndarray]:
    """``T_root_link`` (4, 4) of each link as three.js holds it, computed here from world matrices.

    Also checks that the scene itself is meshcat's rotation, so that "relative to viewer.scene"
    means what the tests think it means.
    """
    raw = page.evaluate(_JS_MATRICES, links)
    missing = [link for link in links if raw[link] is None]
    assert not missing, f"no scene node for links {missing}"
    T_three_scene = np.array(raw["<scene>"]).reshape(4, 4).T  # three.js stores column-major
    np.testing.assert_allclose(T_three_scene, R_THREE_SCENE, atol=1e-12)
    return {link: np.linalg.solve(T_three_scene, np.array(raw[link]).reshape(4, 4).T) for link in links}


def wait_for_pose(page: Page, expected: Mapping[str, np.ndarray], tol: float = 1e-4) -> None:
    """Until each link's matrix in the page is within ``tol`` of ``expected`` (``T_root_link``).

    Poses arrive as one websocket message per link; a loose ``tol`` only tells that the last one
    has arrived (the tests then assert tighter). On time-out, fails with the largest difference.
    """
    payload = {link: np.asarray(T, dtype=float).T.reshape(-1).tolist() for link, T in expected.items()}
    try:
        page.wait_for_function(_JS_POSE_IS, arg=[payload, tol], timeout=WAIT_MS)
    except PlaywrightTimeoutError:
        actual = scene_poses(page, list(expected))
        errors = {link: float(np.abs(actual[link] - expected[link]).max()) for link in expected}
        pytest.fail(f"{page.url}: after {WAIT_MS} ms the page's poses differ from the expected ones by {errors}")


def mesh_count(page: Page) -> tuple[int, int]:
    """Number of three.js meshes under the kinfk root, and how many of them have no vertices."""
    meshes, empty = page.evaluate(_JS_MESHES)
    return int(meshes), int(empty)


def set_robot_visible(page: Page, visible: bool) -> None:
    """Show or hide the whole robot the way the page's own checkbox does."""
    page.evaluate(
        "([path, visible]) => { viewer.set_property(path, 'visible', visible); viewer.set_dirty(); }", [list(ROOT_PATH), visible]
    )


def look_at_robot(page: Page) -> None:
    """Move meshcat's camera, as a user would, to 1.3 m from the base, looking at it from above at
    an angle (meshcat's default view, 3 m off along x, leaves a 1 m arm well under 1 % of the picture).

    three.js coordinates: y is up (the robot's z), z is the robot's -y."""
    page.evaluate(
        "() => { viewer.camera.position.set(0.9, 0.8, 0.9); viewer.controls.target.set(0, 0.3, 0); viewer.set_dirty(); }"
    )


def next_frames(page: Page, count: int = 2) -> None:
    """Let ``count`` animation frames pass, so meshcat's render loop has drawn what it holds."""
    page.evaluate(
        """(count) => new Promise((resolve) => {
            const step = (left) => left === 0 ? resolve() : requestAnimationFrame(() => step(left - 1));
            step(count);
        })""",
        count,
    )


def screenshot(page: Page) -> np.ndarray:
    """The page as an (H, W, 3) uint8 array."""
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"))


def changed_fraction(a: np.ndarray, b: np.ndarray, threshold: int = 8) -> float:
    """Fraction of pixels where some channel differs by more than ``threshold`` (of 255)."""
    assert a.shape == b.shape, (a.shape, b.shape)
    return float((np.abs(a.astype(int) - b.astype(int)) > threshold).any(axis=-1).mean())


# --- kinfk's joint panel (kinfk/view/page.js) -----------------------------------------------------
def wait_kinfk(page: Page, model: RobotModel) -> None:
    """Until the page's panel holds the chain and a configuration, and every link's mesh is drawn."""
    page.wait_for_function("window.kinfk !== undefined && window.kinfk.ready()", timeout=WAIT_MS)
    wait_drawn(page, model)


def kinfk_poses(page: Page | Frame) -> dict[str, np.ndarray]:
    """``T_root_link`` (4, 4) of every link as the page holds it (``window.kinfk.matrices()``)."""
    return {link: np.array(rows).reshape(4, 4) for link, rows in page.evaluate("kinfk.matrices()").items()}


def kinfk_q(page: Page | Frame) -> np.ndarray:
    """The configuration the page's sliders stand at (radians, metres; ``joint_names`` order)."""
    return np.array(page.evaluate("kinfk.q()"), dtype=float)


def slider_units(joint_type: str, value: float) -> float:
    """A joint value as its slider shows it: degrees, millimetres for a prismatic joint."""
    return float(value) * 1000.0 if joint_type == "prismatic" else float(np.degrees(value))


def move_sliders(page: Page | Frame, values: Mapping[str, float]) -> None:
    """Set the slider of each joint (found by its aria-label) to a value in its units and send the
    input event a user's drag sends."""
    page.evaluate(
        """(values) => {
            const sliders = Array.from(document.querySelectorAll("#kinfk-panel input[type=range]"));
            for (const [name, value] of Object.entries(values)) {
                const slider = sliders.find((s) => s.getAttribute("aria-label") === name);
                slider.value = String(value);
                slider.dispatchEvent(new Event("input", { bubbles: true }));
            }
        }""",
        dict(values),
    )


def robot_extent(page: Page) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the view where hiding the robot changes the picture: (row_min, row_max),
    (col_min, col_max) in pixels of the page."""
    set_robot_visible(page, True)
    next_frames(page)
    shown = screenshot(page)
    set_robot_visible(page, False)
    next_frames(page)
    hidden = screenshot(page)
    set_robot_visible(page, True)
    changed = (np.abs(shown.astype(int) - hidden.astype(int)) > 8).any(axis=-1)
    rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
    assert rows.size and cols.size, "hiding the robot changes nothing on screen"
    return np.array([rows[0], rows[-1]]), np.array([cols[0], cols[-1]])
