// kinfk's page, part 3: the joint panel next to meshcat's view. Python's messages arrive as meshcat
// set_property commands on /kinfk-page/<name> (kinfk/view/page.py), taken here before meshcat sees
// them; sliders re-pose the robot by evaluating the chain (kinematics.js) and setting each link's
// matrix in meshcat's scene. Every text from the robot goes in with textContent, never as HTML.
"use strict";

(() => {
  const PREFIX = "/kinfk-page/";
  const ELEVATION = (27 * Math.PI) / 180; // the first view: from above the robot's middle ...
  const AZIMUTH = (-40 * Math.PI) / 180; // ... and to its side (from +x towards -y)
  const FILL = 0.8; // of the view's height (and width) the robot's bounding box spans
  const state = { viewer: null, chain: null, q: [], degrees: [], start: [], free: {}, Ts: [], pending: null, held: new Map(), framed: false, trajectory: null, playing: null };

  const el = (tag, props = {}, children = []) => {
    const node = Object.assign(document.createElement(tag), props);
    node.append(...children);
    return node;
  };
  const panel = el("aside", { id: "kinfk-panel" });
  const title = el("h1", { id: "kinfk-title", textContent: "kinfk view" });
  const error = el("pre", { id: "kinfk-error", hidden: true });
  error.setAttribute("role", "alert");
  const joints = el("div", { id: "kinfk-joints" });
  const notes = el("p", { id: "kinfk-notes", className: "kinfk-note" });
  const reset = el("button", { id: "kinfk-reset", type: "button", textContent: "Reset" });
  const frameButton = el("button", { id: "kinfk-frame", type: "button", textContent: "Frame robot" });
  const select = el("select", { id: "kinfk-link" });
  select.setAttribute("aria-label", "link");
  const pose = el("pre", { id: "kinfk-pose" });
  const dragNote = el("p", { id: "kinfk-drag", className: "kinfk-note" }); // the drag handle's (drag.js)
  const command = el("textarea", { id: "kinfk-command", readOnly: true, rows: 3 });
  command.setAttribute("aria-label", "kinfk pose command line");
  const copy = el("button", { id: "kinfk-copy", type: "button", textContent: "Copy" });
  const frameSlider = el("input", { id: "kinfk-frame-slider", type: "range", min: "0", max: "0", step: "1", value: "0" });
  frameSlider.setAttribute("aria-label", "trajectory frame");
  const frameShown = el("output", { id: "kinfk-frame-shown" });
  const play = el("button", { id: "kinfk-play", type: "button", textContent: "Play" });
  const trajectoryBox = el("section", { id: "kinfk-trajectory", hidden: true }, [el("label", { textContent: "Frame " }, [frameShown]), frameSlider, play]);
  const findingsTitle = el("h2", { textContent: "Findings" });
  const findings = el("ul", { id: "kinfk-findings" });
  const findingsBox = el("section", { id: "kinfk-findings-box", hidden: true }, [findingsTitle, findings]);
  panel.append(
    title, error, trajectoryBox, joints, notes, el("p", { className: "kinfk-buttons" }, [reset, frameButton]),
    el("section", { id: "kinfk-readout" }, [el("label", {}, ["Pose of ", select]), pose, dragNote, el("label", { className: "kinfk-command" }, ["Command ", copy, command])]),
    findingsBox,
  ); // prettier-ignore
  const pane = document.getElementById("meshcat-pane");
  document.body.insertBefore(panel, pane);

  // meshcat column-major <-> kinfk row-major
  const transpose = (M) => [0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15].map((i) => M[i]);
  const isRevolute = (joint) => joint.type !== "prismatic";
  const shown = (joint, value) => (isRevolute(joint) ? `${((value * 180) / Math.PI).toFixed(1)}°` : `${(value * 1000).toFixed(1)} mm`);

  // A slider's range in its units (degrees, millimetres): the joint's limits, -pi..pi for an
  // unbounded side, widened to hold the value it starts at.
  function range(joint, value) {
    let lower = joint.lower === null ? -Math.PI : joint.lower;
    let upper = joint.upper === null ? Math.PI : joint.upper;
    if (!(lower < upper)) [lower, upper] = [Math.min(lower, upper, value) - Math.PI, Math.max(lower, upper, value) + Math.PI];
    const scale = isRevolute(joint) ? 180 / Math.PI : 1000;
    return [Math.min(lower, value) * scale, Math.max(upper, value) * scale];
  }

  function buildPanel(chain) {
    title.textContent = chain.robot;
    joints.replaceChildren();
    chain.joints.forEach((joint, i) => {
      const slider = el("input", { type: "range", step: "any", id: `kinfk-q-${i}` });
      slider.setAttribute("aria-label", joint.name);
      slider.dataset.index = String(i);
      slider.addEventListener("input", () => {
        const value = slider.valueAsNumber;
        state.q[i] = isRevolute(joint) ? value * (Math.PI / 180) : value / 1000;
        state.degrees[i] = isRevolute(joint) ? value : undefined;
        apply(i);
      });
      const output = el("output", { className: "kinfk-value" });
      const name = el("label", { className: "kinfk-name", htmlFor: slider.id, textContent: joint.name });
      joints.append(el("div", { className: "kinfk-joint" }, [name, output, slider]));
    });
    const free = chain.free.map((j) => `${j.name} (${j.type})`);
    notes.textContent = free.length ? `No slider for ${free.join(", ")}: held where Python set it; kinfk pose sets it at identity.` : "";
    if (!chain.joints.length) notes.textContent = `${chain.robot} has no joint to move. ${notes.textContent}`;
    const chosen = select.value;
    select.replaceChildren(...chain.links.map((link) => el("option", { value: link.name, textContent: link.name })));
    // the end effector, as far as the chain can tell: the deepest link (most joints from the root;
    // the first of equals), the tip of the longest chain (links come parents first)
    const depth = [];
    chain.links.forEach((link, k) => (depth[k] = link.parent < 0 ? 0 : depth[link.parent] + 1));
    const tip = chain.links[depth.reduce((best, d, k) => (d > depth[best] ? k : best), 0)];
    select.value = chain.links.some((link) => link.name === chosen) ? chosen : tip.name;
  }

  // Sliders and values at state.q; only `moved` (the one being dragged) when given.
  function showSliders(moved) {
    state.chain.joints.forEach((joint, i) => {
      if (moved !== undefined && i !== moved) return;
      const row = joints.children[i];
      const [slider, output] = [row.querySelector("input"), row.querySelector("output")];
      const [low, high] = range(joint, state.q[i]).map(String);
      if (slider.min !== low) slider.min = low;
      if (slider.max !== high) slider.max = high;
      if (moved === undefined) slider.value = String(isRevolute(joint) ? (state.degrees[i] ?? (state.q[i] * 180) / Math.PI) : state.q[i] * 1000);
      output.textContent = shown(joint, state.q[i]);
    });
  }

  const selected = () => Math.max(0, state.chain.links.findIndex((link) => link.name === select.value)); // its index

  function showPose() {
    const chain = state.chain;
    const k = selected();
    pose.textContent = kinfkMath.poseText(chain.links[k].shown, chain.root_shown, state.Ts[k]);
    command.value = kinfkMath.command(chain, state.q, k);
  }

  // Pose every link at state.q in meshcat's scene, then the panel (`moved`: only that slider changed).
  function apply(moved) {
    const viewer = state.viewer;
    state.Ts = kinfkMath.evaluate(state.chain, state.q, state.free);
    state.chain.links.forEach((link, k) => viewer.set_transform(link.path, transpose(state.Ts[k])));
    state.chain.joints.forEach((joint, i) => state.held.set(joint.name, [state.q[i], state.degrees[i]]));
    showSliders(moved);
    showPose();
    if (!state.framed) frame();
    kinfkDrag.update();
    viewer.set_dirty();
  }

  function receiveChain(chain) {
    state.chain = chain;
    kinfkDrag.chain(chain);
    buildPanel(chain);
    if (state.pending && state.pending.generation === chain.generation) receiveQ(state.pending);
    showTrajectory();
  }

  // A trajectory (Viewer.animate): its frames' q (and free joints' T_parent_child), played here by
  // posing the chain at each frame, so the drawing, the sliders and the readout show one frame.
  function receiveTrajectory(message) {
    state.trajectory = message;
    showTrajectory();
  }

  function showTrajectory() {
    const trajectory = state.trajectory;
    const shown = trajectory !== null && state.chain !== null && trajectory.generation === state.chain.generation;
    trajectoryBox.hidden = !shown;
    stop();
    if (!shown) return;
    frameSlider.max = String(trajectory.q.length - 1);
    frameSlider.value = "0";
    showFrame(0, false);
  }

  // Frame k of the trajectory: its label, and (with `pose`) the robot, sliders and readout there.
  function showFrame(k, pose) {
    const trajectory = state.trajectory;
    frameShown.textContent = `${k} of 0-${trajectory.q.length - 1} (${(k / trajectory.fps).toFixed(2)} s)`;
    if (!pose) return;
    state.q = trajectory.q[k].slice();
    state.degrees = state.q.map(() => undefined);
    if (trajectory.free.length) state.free = trajectory.free[k];
    apply();
  }

  function stop() {
    if (state.playing !== null) cancelAnimationFrame(state.playing);
    state.playing = null;
    play.textContent = "Play";
  }

  // Play from the frame shown (from 0 at the end) at the trajectory's fps, once.
  function start() {
    const trajectory = state.trajectory, last = trajectory.q.length - 1;
    const first = Number(frameSlider.value) >= last ? 0 : Number(frameSlider.value);
    const began = performance.now();
    play.textContent = "Pause";
    const step = (now) => {
      const k = Math.min(last, first + Math.floor(((now - began) / 1000) * trajectory.fps));
      if (String(k) !== frameSlider.value || k === first) {
        frameSlider.value = String(k);
        showFrame(k, true);
      }
      state.playing = k < last ? requestAnimationFrame(step) : null;
      if (state.playing === null) play.textContent = "Play";
    };
    state.playing = requestAnimationFrame(step);
  }

  // A configuration for the chain of the same generation (kept until that chain arrives). With
  // `keep` (a new robot), joints this page already had keep the values it shows.
  function receiveQ(message) {
    if (!state.chain || state.chain.generation !== message.generation) {
      state.pending = message;
      return;
    }
    state.pending = null;
    const names = state.chain.joints.map((joint) => joint.name);
    const kept = names.map((name) => (message.keep ? state.held.get(name) : undefined));
    state.q = names.map((name, i) => (kept[i] ? kept[i][0] : message.q[i]));
    state.degrees = names.map((name, i) => (kept[i] ? kept[i][1] : undefined));
    state.start = message.start;
    state.free = message.free;
    state.held = new Map();
    apply();
  }

  function receiveFindings(lines) {
    findings.replaceChildren(...lines.map((line) => el("li", { textContent: line })));
    findingsTitle.textContent = `Findings (${lines.length})`;
    findingsBox.hidden = lines.length === 0;
  }

  function receiveError(message) {
    error.textContent = message === null ? "" : message;
    error.hidden = message === null;
  }

  const receivers = { chain: receiveChain, q: receiveQ, trajectory: receiveTrajectory, findings: receiveFindings, error: receiveError, ik: kinfkDrag.receive };
  const handle = MeshCat.Viewer.prototype.handle_command;
  MeshCat.Viewer.prototype.handle_command = function (cmd) {
    if (typeof cmd.path === "string" && cmd.path.startsWith(PREFIX)) {
      state.viewer = this;
      const receive = receivers[cmd.path.slice(PREFIX.length)];
      if (cmd.type === "set_property" && receive) receive(cmd.value);
      return;
    }
    handle.call(this, cmd);
  };

  // Every drawn part's bounding-box corners (and every link origin) in the root frame, as posed now.
  function robotPoints() {
    const points = [];
    state.chain.links.forEach((link, k) => {
      const T = state.Ts[k];
      points.push([T[3], T[7], T[11]]);
      for (let c = 0; c < link.corners.length; c += 3) {
        const [x, y, z] = link.corners.slice(c, c + 3);
        points.push([0, 4, 8].map((r) => T[r] * x + T[r + 1] * y + T[r + 2] * z + T[r + 3]));
      }
    });
    return points;
  }

  // The first view: the robot's points seen from ELEVATION above and AZIMUTH aside, centred and as
  // far as needed for them to span FILL of the view's height (or width, for a robot wider than the
  // view); then the ground grid under it.
  function frame() {
    const viewer = state.viewer, THREE = MeshCat.THREE;
    const points = robotPoints();
    const low = [0, 1, 2].map((i) => points.reduce((m, p) => Math.min(m, p[i]), Infinity)); // no spread: 10^5 points
    const high = [0, 1, 2].map((i) => points.reduce((m, p) => Math.max(m, p[i]), -Infinity));
    const size = Math.max(high[0] - low[0], high[1] - low[1], high[2] - low[2], 1e-3);
    const three = ([x, y, z]) => new THREE.Vector3(x, z, -y); // under meshcat's rotated scene: y is up
    const cloud = points.map(three);
    const back = three([Math.cos(ELEVATION) * Math.cos(AZIMUTH), Math.cos(ELEVATION) * Math.sin(AZIMUTH), Math.sin(ELEVATION)]);
    const right = new THREE.Vector3().crossVectors(back, new THREE.Vector3(0, -1, 0)).normalize();
    const up = new THREE.Vector3().crossVectors(back, right);
    const camera = viewer.camera;
    const aspect = viewer.dom_element.offsetWidth / window.innerHeight || 1;
    const tan = Math.tan((camera.fov * Math.PI) / 360);
    const target = three(low.map((v, i) => (v + high[i]) / 2));
    // the points' bounds on screen (x min, x max, y min, y max; the view spans -1..1) from a distance
    const bounds = (distance) => {
      const b = [Infinity, -Infinity, Infinity, -Infinity];
      for (const point of cloud) {
        const v = point.clone().sub(target);
        const depth = distance - v.dot(back);
        const [x, y] = [v.dot(right) / (depth * tan * aspect), v.dot(up) / (depth * tan)];
        [b[0], b[1], b[2], b[3]] = [Math.min(b[0], x), Math.max(b[1], x), Math.min(b[2], y), Math.max(b[3], y)];
      }
      return b;
    };
    const fits = (d) => cloud.every((p) => d - p.clone().sub(target).dot(back) > 0) && ((b) => b[1] - b[0] <= 2 * FILL && b[3] - b[2] <= 2 * FILL)(bounds(d));
    let distance = size;
    for (let pass = 0; pass < 3; pass++) {
      let [near, far] = [size * 1e-3, size * 1e3]; // bisection (in log): far fits, near does not
      for (let i = 0; i < 50; i++) [near, far] = fits(Math.sqrt(near * far)) ? [near, Math.sqrt(near * far)] : [Math.sqrt(near * far), far];
      distance = far;
      const b = bounds(distance); // re-centre on what the view shows
      target.addScaledVector(right, ((b[0] + b[1]) / 2) * distance * tan * aspect).addScaledVector(up, ((b[2] + b[3]) / 2) * distance * tan);
    }
    camera.position.copy(target).addScaledVector(back, distance);
    camera.near = distance / 100;
    camera.far = distance * 100;
    camera.updateProjectionMatrix();
    viewer.controls.target.copy(target);
    viewer.controls.update();
    placeGrid(low, high, size, distance);
    state.framed = true;
  }

  // meshcat's /Grid replaced by one at the robot's lowest point (or z = 0 when that is above), under
  // its middle, cells of 1, 2 or 5 x 10^k about a quarter of its size, reaching as far as stays in
  // front of the camera (WebGL on SwiftShader drops a line with an end behind it).
  function placeGrid(low, high, size, distance) {
    const viewer = state.viewer;
    const cell = [1, 2, 5].map((m) => m * 10 ** Math.floor(Math.log10(size / 4))).find((c, i, all) => i === 2 || all[i + 1] > size / 4);
    const cells = 2 * Math.max(2, Math.floor((0.5 * distance) / cell));
    const grid = new MeshCat.THREE.GridHelper(cells * cell, cells);
    grid.rotateX(Math.PI / 2);
    viewer.set_object(["Grid"], grid);
    const middle = [0, 1].map((i) => Math.round((low[i] + high[i]) / 2 / cell) * cell);
    viewer.scene_tree.find(["Grid"]).object.position.set(middle[0], middle[1], Math.min(0, low[2]));
    viewer.scene_tree.find(["Axes"]).object.scale.setScalar(Math.min(1, size / 2)); // meshcat's: 0.5 m
  }

  select.addEventListener("change", () => state.chain && state.Ts.length && (showPose(), kinfkDrag.update(), state.viewer.set_dirty()));
  // The drag handle (drag.js): the page's state it reads, and how an answer of robot.ik sets the sliders.
  kinfkDrag.attach({
    viewer: () => state.viewer, chain: () => state.chain, q: () => state.q.slice(), Ts: () => state.Ts, link: selected, points: robotPoints,
    setQ(q) {
      stop();
      state.q = q.slice();
      state.degrees = state.q.map(() => undefined);
      apply();
    },
    setCommand: (text) => (command.value = text),
  }, dragNote); // prettier-ignore
  frameSlider.addEventListener("input", () => {
    stop();
    showFrame(Number(frameSlider.value), true);
  });
  play.addEventListener("click", () => (state.playing === null ? start() : stop()));
  reset.addEventListener("click", () => {
    if (!state.chain) return;
    state.q = state.start.slice();
    state.degrees = state.q.map(() => undefined);
    apply();
  });
  frameButton.addEventListener("click", () => state.chain && (frame(), state.viewer.set_dirty()));
  copy.addEventListener("click", () => {
    command.select();
    if (navigator.clipboard) navigator.clipboard.writeText(command.value).catch(() => document.execCommand("copy"));
    else document.execCommand("copy");
  });

  // For tests and the curious: T_root_link (row-major) of every link as three.js holds it now.
  window.kinfk = {
    ready: () => state.chain !== null && state.Ts.length === state.chain.links.length,
    generation: () => state.chain && state.chain.generation, // counts the robots Python drew (Viewer.set_robot)
    q: () => state.q.slice(),
    drag: kinfkDrag.hooks,
    matrices() {
      const viewer = state.viewer;
      viewer.scene.updateMatrixWorld(true);
      const inverse = new MeshCat.THREE.Matrix4().copy(viewer.scene.matrixWorld).invert();
      const out = {};
      for (const link of state.chain.links) {
        const node = viewer.scene_tree.find(link.path);
        out[link.name] = transpose(new MeshCat.THREE.Matrix4().multiplyMatrices(inverse, node.object.matrixWorld).elements);
      }
      return out;
    },
  };
})();
