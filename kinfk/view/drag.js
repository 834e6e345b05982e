// kinfk's page, part 2: the drag handle of the selected link. The page draws the handle (a ball and
// the link's axes, in meshcat's three.js scene), turns a pointer drag into a target pose and asks
// Python for the joints (an "ik" request on meshcat's websocket, answered by robot.ik in
// kinfk/view/drag.py, seeded from the sliders); each answer sets the sliders (page.js). One request
// is in flight at a time: a move while one is out replaces the one waiting, so the drop is always
// solved, and the Command box then holds the `kinfk ik` line that asks the same. A page without a
// server (--html, Viewer.static_html) draws no handle and says why.
"use strict";

const kinfkDrag = (() => {
  const RADIUS = 0.04; // the ball's radius, of the robot's extent (the largest side of its box)
  const GRAB = 1.5; // a press within GRAB radii of the ball's centre (nearest the ray) takes it
  const TURN = 3; // Shift or Alt: the link turns one radian per TURN radii of pointer travel
  const DECIMALS = 9; // of the target's xyz (m) and rpy (rad), in the request and the kinfk ik line
  const Q_TOL = 1e-9; // a seed value as text reads back within this (rad, m), as kinfkMath.qText

  let api = null, handle = null, note = null, radius = 0, moves = [];
  const drag = { press: null, target: null, flight: null, waiting: null, count: 0, times: [], last: null };

  // Rows of R_z(yaw) R_y(pitch) R_x(roll) and the translation (kinfk.transforms.from_xyz_rpy).
  function fromXyzRpy([x, y, z], [roll, pitch, yaw]) {
    const [cr, sr, cp, sp, cy, sy] = [Math.cos(roll), Math.sin(roll), Math.cos(pitch), Math.sin(pitch), Math.cos(yaw), Math.sin(yaw)];
    return [
      cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, x,
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, y,
      -sp, cp * sr, cp * cr, z,
      0, 0, 0, 1,
    ]; // prettier-ignore
  }

  // A number with at most DECIMALS decimals, no trailing zeros, no exponent (argparse would take
  // -1e-07 for an option), no -0.
  function number(v) {
    let text = v.toFixed(DECIMALS);
    if (text.includes(".")) text = text.replace(/0+$/, "").replace(/\.$/, "");
    return text === "-0" ? "0" : text;
  }

  // The pose asked for: T's xyz and rpy as number() writes them, and the matrix of those values
  // (what Python is sent is what the kinfk ik line says, to the last bit of each number).
  function rounded(T) {
    const xyz = [T[3], T[7], T[11]].map(number);
    const rpy = kinfkMath.rpy(T).map(number);
    return { xyz, rpy, T: fromXyzRpy(xyz.map(Number), rpy.map(Number)) };
  }

  // A seed value as -q takes it: kinfkMath.qText's shortest text, but one that reads back within
  // [lower, upper] (null: unbounded; the box IK keeps the joint in, which kinfk ik checks a seed
  // against); radians to 17 digits at worst.
  function seedText(joint, value, lower, upper) {
    const inside = (v) => (lower === null || v >= lower) && (upper === null || v <= upper);
    const text = kinfkMath.qText(joint, value);
    const angle = joint.type !== "prismatic" && text.endsWith("deg");
    const read = angle ? Number(text.slice(0, -3)) * (Math.PI / 180) : Number(text);
    return inside(read) && Math.abs(read - value) <= Q_TOL ? text : String(value);
  }

  // `kinfk ik FILE ... --link L --xyz X Y Z --rpy R P Y -q J=SEED ...`: the request `done` as typed.
  function ikLine(chain, done, reply) {
    const words = [chain.command.ik_head, chain.command.links[done.link], "--xyz", ...done.target.xyz, "--rpy", ...done.target.rpy];
    chain.joints.forEach((joint, i) => words.push(`${chain.command.joints[i]}=${seedText(joint, reply.seed[i], reply.lower[i], reply.upper[i])}`));
    return words.join(" ");
  }

  const connection = () => (api.viewer() && api.viewer().connection) || null;
  const live = () => connection() !== null;
  const selected = () => api.link();
  const draggable = () => api.chain() !== null && live() && moves[selected()];

  function makeHandle() {
    const THREE = MeshCat.THREE;
    const group = new THREE.Group();
    group.name = "kinfk-drag-handle";
    group.matrixAutoUpdate = false;
    const sized = new THREE.Group();
    const ball = new THREE.Mesh(new THREE.SphereGeometry(1, 24, 16), new THREE.MeshBasicMaterial({ color: 0xffa000, transparent: true, opacity: 0.6, depthTest: false }));
    const axes = new THREE.AxesHelper(2.5);
    axes.material.depthTest = false;
    for (const part of [ball, axes]) part.renderOrder = 10; // drawn over the robot
    sized.add(ball, axes);
    group.add(sized);
    group.userData.sized = sized;
    return group;
  }

  // Where the handle is: at the target while a drag is on, else at the selected link.
  function update() {
    const chain = api.chain(), viewer = api.viewer();
    if (!chain || !viewer) return;
    if (handle === null) {
      handle = makeHandle();
      viewer.scene.add(handle);
    }
    const k = selected(), name = chain.links[k].shown;
    handle.visible = Boolean(draggable());
    const busy = drag.press !== null || drag.flight !== null;
    const T = busy && drag.target ? drag.target.T : api.Ts()[k];
    handle.matrix.fromArray([0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15].map((i) => T[i]));
    handle.userData.sized.scale.setScalar(radius);
    handle.matrixWorldNeedsUpdate = true;
    if (busy || drag.last !== null) return; // the note says how the drag went
    if (!live()) note.textContent = `Dragging ${name} needs the live page (Python solves the joints): this page is a snapshot. Open the robot with kinfk view FILE, or Viewer(robot) in Python.`;
    else if (!moves[k]) note.textContent = `No joint moves ${name}: nothing to drag.`;
    else note.textContent = `Drag the ball on ${name} to move it (Shift or Alt: turn it); the joints follow by inverse kinematics within their limits.`;
  }

  // A new chain: which links a joint moves, and the handle's size from the robot's extent now.
  function chain(c) {
    moves = [];
    c.links.forEach((link, k) => (moves[k] = link.parent >= 0 && (moves[link.parent] || (link.kind !== "fixed" && link.kind !== "free" && link.index >= 0))));
    Object.assign(drag, { press: null, target: null, flight: null, waiting: null, last: null });
    radius = 0;
  }

  function sized() {
    if (radius > 0) return;
    const points = api.points();
    const size = Math.max(...[0, 1, 2].map((i) => points.reduce((m, p) => Math.max(m, p[i]), -Infinity) - points.reduce((m, p) => Math.min(m, p[i]), Infinity)));
    radius = RADIUS * (size > 1e-9 && Number.isFinite(size) ? size : 1);
  }

  // The pointer's ray in the root frame (meshcat's scene is rotated): origin and unit direction.
  function ray(event) {
    const THREE = MeshCat.THREE, viewer = api.viewer(), canvas = viewer.renderer.domElement;
    const box = canvas.getBoundingClientRect();
    const ndc = new THREE.Vector3(((event.clientX - box.left) / box.width) * 2 - 1, 1 - ((event.clientY - box.top) / box.height) * 2, 0.5);
    viewer.scene.updateMatrixWorld(true);
    viewer.camera.updateMatrixWorld(true);
    const inverse = new THREE.Matrix4().copy(viewer.scene.matrixWorld).invert();
    const origin = viewer.camera.getWorldPosition(new THREE.Vector3()).applyMatrix4(inverse);
    const through = ndc.unproject(viewer.camera).applyMatrix4(inverse);
    return { origin, direction: through.sub(origin).normalize() };
  }

  // The target for the pointer at `event` of the drag `press`: moved in the plane through the
  // handle facing the camera, or (turn) rotated about the axis in that plane across the motion.
  function targetAt(press, event) {
    const THREE = MeshCat.THREE, r = ray(event);
    const along = r.direction.dot(press.normal);
    if (Math.abs(along) < 1e-12) return null; // the ray runs in the plane
    const hit = r.origin.clone().addScaledVector(r.direction, press.centre.clone().sub(r.origin).dot(press.normal) / along);
    const d = hit.sub(press.hit);
    const T = press.T.slice();
    if (!press.turn) {
      [T[3], T[7], T[11]] = [press.centre.x + d.x, press.centre.y + d.y, press.centre.z + d.z];
    } else if (d.length() > 0) {
      const axis = new THREE.Vector3().crossVectors(press.normal, d).normalize();
      const R = kinfkMath.multiply(kinfkMath.motion("revolute", [axis.x, axis.y, axis.z], d.length() / (TURN * radius)), press.T);
      for (const i of [0, 1, 2, 4, 5, 6, 8, 9, 10]) T[i] = R[i];
    }
    return T;
  }

  function pointerDown(event) {
    const viewer = api.viewer();
    if (event.button !== 0 || !draggable() || event.target !== viewer.renderer.domElement) return;
    const THREE = MeshCat.THREE, r = ray(event), T = api.Ts()[selected()];
    const centre = new THREE.Vector3(T[3], T[7], T[11]);
    const offset = centre.clone().sub(r.origin);
    if (offset.clone().sub(r.direction.clone().multiplyScalar(offset.dot(r.direction))).length() > GRAB * radius) return;
    event.preventDefault();
    event.stopPropagation(); // meshcat's camera controls (on the same element) never see this drag
    viewer.renderer.domElement.setPointerCapture(event.pointerId);
    const normal = r.direction.clone().negate(); // the plane faces the camera along the ray
    const hit = r.origin.clone().addScaledVector(r.direction, offset.dot(r.direction));
    drag.press = { id: event.pointerId, turn: event.shiftKey || event.altKey, T: T.slice(), centre, normal, hit, link: selected() };
    drag.last = null;
  }

  function pointerMove(event, final) {
    const press = drag.press;
    if (press === null || event.pointerId !== press.id) return;
    event.preventDefault();
    event.stopPropagation();
    if (final) drag.press = null;
    const T = targetAt(press, event);
    if (T !== null) moveTo(T, final, press.link);
    else if (final) update();
  }

  // Ask for the link (index `link`, the selected one by default) at pose T (16 numbers, row-major,
  // in the root frame); `final` for the drop. The pointer's handlers and the tests' hook call this.
  function moveTo(T, final, link = selected()) {
    drag.target = rounded(T);
    drag.last = null;
    const ask = { target: drag.target, link, final };
    if (drag.flight !== null) drag.waiting = ask;
    else send(ask);
    update();
    api.viewer().set_dirty();
  }

  function send(ask) {
    const chain = api.chain(), socket = connection();
    if (socket === null || socket.readyState !== WebSocket.OPEN) {
      note.textContent = "The viewer's server is gone: no inverse kinematics (restart kinfk view).";
      return;
    }
    drag.flight = { ...ask, id: ++drag.count, generation: chain.generation, sent: performance.now() };
    const request = { id: drag.flight.id, generation: chain.generation, link: chain.links[ask.link].name, target: ask.target.T, q: api.q() };
    socket.send(JSON.stringify({ kinfk: "ik", request }));
  }

  // Python's answer: {id, generation, q, seed, success, position_error, rotation_error, iterations}
  // or {id, generation, error}.
  function receive(reply) {
    const done = drag.flight;
    if (done === null || reply.id !== done.id) return;
    drag.flight = null;
    drag.times.push(performance.now() - done.sent);
    const chain = api.chain(), current = chain !== null && reply.generation === chain.generation && done.generation === chain.generation;
    if (current && !reply.error) api.setQ(reply.q);
    if (drag.waiting !== null && current) {
      const next = drag.waiting;
      drag.waiting = null;
      send(next);
      return;
    }
    drag.waiting = null;
    if (!done.final && drag.press !== null) return;
    drag.last = { reply, target: done.target, link: done.link };
    const took = `${Math.round(drag.times[drag.times.length - 1])} ms`;
    if (!current) note.textContent = "The robot was redrawn while the joints were being solved: drag again.";
    else if (reply.error) note.textContent = `Inverse kinematics: ${reply.error}`;
    else {
      api.setCommand(ikLine(chain, done, reply));
      const errors = `position error ${reply.position_error.toExponential(1)} m, rotation error ${reply.rotation_error.toExponential(1)} rad`;
      note.textContent = reply.success ? `Reached in ${took} (${errors}).` : `Not reached: the closest configuration found within the limits (${errors}).`;
    }
    update();
  }

  // page.js hands over what the drag needs of the page; `element`: where the note goes.
  function attach(page, element) {
    api = page;
    note = element;
    const pane = document.getElementById("meshcat-pane");
    pane.addEventListener("pointerdown", pointerDown, { capture: true });
    pane.addEventListener("pointermove", (event) => pointerMove(event, false), { capture: true });
    pane.addEventListener("pointerup", (event) => pointerMove(event, true), { capture: true });
    pane.addEventListener("pointercancel", (event) => pointerMove(event, true), { capture: true });
  }

  // For tests: a point of the root frame in page pixels (clientX, clientY), and the drag's state.
  function screen([x, y, z]) {
    const viewer = api.viewer(), canvas = viewer.renderer.domElement, box = canvas.getBoundingClientRect();
    viewer.scene.updateMatrixWorld(true);
    viewer.camera.updateMatrixWorld(true);
    const p = new MeshCat.THREE.Vector3(x, y, z).applyMatrix4(viewer.scene.matrixWorld).project(viewer.camera);
    return [box.left + ((p.x + 1) / 2) * box.width, box.top + ((1 - p.y) / 2) * box.height];
  }
  const hooks = {
    to: (T, final = true) => moveTo(T, final),
    busy: () => drag.press !== null || drag.flight !== null || drag.waiting !== null,
    done: () => drag.last && { ...drag.last.reply, target: drag.last.target.T, link: api.chain().links[drag.last.link].name },
    sent: () => drag.count,
    times: () => drag.times.slice(),
    shown: () => Boolean(handle && handle.visible),
    radius: () => radius,
    screen,
  };

  return { attach, chain, update: () => (sized(), update()), receive, hooks, fromXyzRpy, number, seedText };
})();
