// kinfk's page, part 1: the chain Python hands over, evaluated here, and poses written the way
// `kinfk pose` prints them. Pure functions, no DOM. Matrices are 16 numbers, row by row (float64).
// The conventions are kinfk's (kinfk/solver/, kinfk/transforms.py, kinfk/cli/commands/pose.py and cli/options/joint_values.py).
"use strict";

const kinfkMath = (() => {
  const identity = () => [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

  function multiply(A, B) {
    const out = new Array(16);
    for (let i = 0; i < 4; i++) {
      for (let j = 0; j < 4; j++) {
        let sum = 0;
        for (let k = 0; k < 4; k++) sum += A[4 * i + k] * B[4 * k + j];
        out[4 * i + j] = sum;
      }
    }
    return out;
  }

  // M_i(phi): a rotation by phi about the unit axis (Rodrigues: cI + sK + (1 - c) u u^T, which for
  // a principal axis or its negative is the lecture's R_x, R_y, R_z), or a translation along it.
  function motion(kind, axis, phi) {
    const [x, y, z] = axis;
    if (kind === "prismatic") return [1, 0, 0, x * phi, 0, 1, 0, y * phi, 0, 0, 1, z * phi, 0, 0, 0, 1];
    const c = Math.cos(phi), s = Math.sin(phi), t = 1 - c;
    return [
      c + t * x * x, t * x * y - s * z, t * x * z + s * y, 0,
      t * x * y + s * z, c + t * y * y, t * y * z - s * x, 0,
      t * x * z - s * y, t * y * z + s * x, c + t * z * z, 0,
      0, 0, 0, 1,
    ];
  }

  // T_root_link of every link, in chain order: T_root_child = T_root_parent · C_i · M_i(phi_i),
  // phi_i = scale_i * q[index_i] + shift_i (a mimic follower reads its leader's column). A free
  // (floating, planar) joint's child sits at T_parent_child as Python sent it, else at C_i.
  function evaluate(chain, q, free) {
    const Ts = [];
    for (const link of chain.links) {
      if (link.parent < 0) {
        Ts.push(identity());
      } else if (link.kind === "free") {
        Ts.push(multiply(Ts[link.parent], (free && free[link.name]) || link.C));
      } else {
        const A = multiply(Ts[link.parent], link.C);
        if (link.kind === "fixed") {
          Ts.push(A);
        } else {
          const phi = link.scale * (link.index >= 0 ? q[link.index] : 0) + link.shift;
          Ts.push(multiply(A, motion(link.kind, link.axis, phi)));
        }
      }
    }
    return Ts;
  }

  // Roll, pitch, yaw of R = R_z(yaw) R_y(pitch) R_x(roll); roll 0 at gimbal lock (transforms.as_rpy).
  function rpy(T) {
    const h = Math.hypot(T[0], T[4]);
    const pitch = Math.atan2(-T[8], h);
    if (h < 1e-12) return [0, pitch, Math.atan2(-T[1], T[5])];
    return [Math.atan2(T[9], T[10]), pitch, Math.atan2(T[4], T[0])];
  }

  // Unit quaternion (w, x, y, z), w >= 0, by Shepperd's method as transforms.as_quaternion_wxyz.
  function quatWxyz(T) {
    const [m00, m01, m02, , m10, m11, m12, , m20, m21, m22] = T;
    const squares = [1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22];
    let best = 0;
    for (let i = 1; i < 4; i++) if (squares[i] > squares[best]) best = i; // the first largest, as numpy's argmax
    const r = Math.sqrt(Math.max(squares[best], 0)) * 2;
    const d21 = m21 - m12, d02 = m02 - m20, d10 = m10 - m01, s21 = m21 + m12, s02 = m02 + m20, s10 = m10 + m01;
    const q = [
      [r / 4, d21 / r, d02 / r, d10 / r],
      [d21 / r, r / 4, s10 / r, s02 / r],
      [d02 / r, s10 / r, r / 4, s21 / r],
      [d10 / r, s02 / r, s21 / r, r / 4],
    ][best];
    const norm = Math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const sign = q[0] / norm < 0 ? -1 : 1;
    return q.map((v) => (sign * v) / norm);
  }

  // Python's f"{round(v, 6) + 0.0: .6f}" (kinfk.cli.messages.fmt): toFixed rounds a tie up, round()
  // to even, so an exact tie (only a value with 7 decimals can be one) is settled here; -0 shows as 0.
  function fixed6(v) {
    if (Number.isNaN(v)) return " nan";
    if (!Number.isFinite(v)) return v > 0 ? " inf" : "-inf";
    const a = Math.abs(v);
    let text = a.toFixed(6);
    if (a < 1e20) {
      const exact = a.toFixed(100); // every digit of a pose's numbers (their binary fractions are shorter)
      const point = exact.indexOf(".");
      if (/^50*$/.test(exact.slice(point + 7)) && Number(exact[point + 6]) % 2 === 0) text = exact.slice(0, point + 7);
    }
    return (v < 0 && /[1-9]/.test(text) ? "-" : " ") + text;
  }

  const fmt = (values) => values.map(fixed6).join(" ");

  // One link's block of `kinfk pose FILE --link LINK` (text output).
  function poseText(link, frame, T) {
    return [
      `${link}  (in ${frame})`,
      `  xyz       ${fmt([T[3], T[7], T[11]])}`,
      `  quat_wxyz ${fmt(quatWxyz(T))}`,
      `  rpy       ${fmt(rpy(T))}`,
    ].join("\n");
  }

  // A joint value as -q takes it, rounded as a person would type it: the shortest of 0 and the value
  // at 1 to 17 significant digits (degrees for angles, kinfk multiplying by pi / 180 as math.radians
  // does; metres) that kinfk reads back within Q_TOL of `value` (1e-9 rad or m: a pose within 1e-6
  // for any chain shorter than a kilometre of links). 17 digits give `value` exactly.
  const Q_TOL = 1e-9;
  function qText(joint, value) {
    if (Math.abs(value) <= Q_TOL) return "0";
    const angle = joint.type !== "prismatic";
    const shown = angle ? (value * 180) / Math.PI : value;
    for (let digits = 1; digits <= 17; digits++) {
      const text = String(Number(shown.toPrecision(digits)));
      const read = angle ? Number(text) * (Math.PI / 180) : Number(text);
      if (Math.abs(read - value) <= Q_TOL || digits === 17) return angle ? `${text}deg` : text;
    }
  }

  // The `kinfk pose` command line printing link k at configuration q: Python's quoted words
  // (kinfk/view/command.py: the file and how it was read, `--link NAME`, `-q NAME`) and the values.
  function command(chain, q, k) {
    const words = [chain.command.head, chain.command.links[k]];
    chain.joints.forEach((joint, i) => words.push(`${chain.command.joints[i]}=${qText(joint, q[i])}`));
    return words.join(" ");
  }

  return { identity, multiply, motion, evaluate, rpy, quatWxyz, fixed6, fmt, poseText, qText, command };
})();
