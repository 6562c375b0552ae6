// jerkplan's 3-D motion viewer: plays the scene document of jerkplan.output.viewer.scene.
// Inertial frame, z up, metres, seconds. The shown instant t is interpolated between the
// document's samples (points linearly, the base attitude by slerp). `#t=SECONDS` in the URL
// sets it; the slider, play and the limit marks move it. The shown instant and the
// end-effector position there are written into <output id="state"> (data-time, data-ee), and
// every resource the page asked for but its own data: modules (data-requests: none expected),
// and how the arm is drawn (data-arm: "meshes", the URDF's visuals, or "links", cylinders).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const scene = JSON.parse(document.getElementById("scene").textContent);
const times = scene.times;
const N = times.length;
const P = scene.points[0].length;
const t0 = times[0];
const t1 = times[N - 1];
const EE = P - 1;

const COLORS = {
  link: 0x1f5fa8, joint: 0x173f6e, ee: 0xe07b00, path: 0xe07b00, basePath: 0x8a8f99,
  box: 0x8a8f99, worst: 0xc00000, com: 0x222222, background: 0xf4f5f7,
};

// ------------------------------------------------------------------ the instant
/** [i, f]: t lies at fraction f from sample i to sample i + 1 (f = 0 at a repeated time). */
function locate(t) {
  if (!(t > t0)) return [0, 0];
  if (t >= t1) return [N - 1, 0];
  let lo = 0, hi = N - 1; // times[lo] <= t < times[hi]
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  const span = times[hi] - times[lo];
  return [lo, span > 0 ? (t - times[lo]) / span : 0];
}

function pointAt(k, i, f, out) {
  const a = scene.points[i][k];
  if (f === 0) return out.set(a[0], a[1], a[2]);
  const b = scene.points[i + 1][k];
  return out.set(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]));
}

function attitude(i) {
  const r = scene.base_rotation[i];
  const m = new THREE.Matrix4().set(
    r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0, 0, 0, 0, 1);
  return new THREE.Quaternion().setFromRotationMatrix(m);
}
const attitudes = Array.from({ length: N }, (_, i) => attitude(i));

function attitudeAt(i, f, out) {
  if (f === 0) return out.copy(attitudes[i]);
  return out.slerpQuaternions(attitudes[i], attitudes[i + 1], f);
}

// ------------------------------------------------------------------ the 3-D scene
const view = document.getElementById("view");
const message = document.getElementById("message");
let renderer = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
} catch (err) {
  message.textContent = "This browser gives the page no WebGL, so the robot is not drawn; " +
    "the slider and the state below still work. (" + err.message + ")";
  message.style.display = "block";
}

const world = new THREE.Scene();
world.background = new THREE.Color(COLORS.background);
world.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 4);
world.add(sun);

// Bounds of everything that moves, for the camera and the sizes.
const bounds = new THREE.Box3();
const armBounds = new THREE.Box3();
const v = new THREE.Vector3();
for (let i = 0; i < N; i++) {
  for (let k = 0; k < P; k++) armBounds.expandByPoint(pointAt(k, i, 0, v));
}
bounds.union(armBounds);
const armSize = Math.max(armBounds.getSize(new THREE.Vector3()).length(), 1e-3);
const linkRadius = 0.012 * armSize;

// The base body: its frame, its inertia box; posed at the base frame each instant.
const base = new THREE.Group();
world.add(base);
function axes(size) {
  const helper = new THREE.AxesHelper(size);
  helper.setColors(new THREE.Color(0xd00000), new THREE.Color(0x00a000), new THREE.Color(0x0040e0));
  return helper;
}
base.add(axes(0.25 * armSize));
if (scene.box) {
  const [sx, sy, sz] = scene.box.size.map((s) => Math.max(s, 1e-3 * armSize));
  const geometry = new THREE.BoxGeometry(sx, sy, sz);
  const holder = new THREE.Group();
  const ax = scene.box.axes; // columns: the box's edges in base axes
  holder.quaternion.setFromRotationMatrix(new THREE.Matrix4().set(
    ax[0][0], ax[0][1], ax[0][2], 0, ax[1][0], ax[1][1], ax[1][2], 0,
    ax[2][0], ax[2][1], ax[2][2], 0, 0, 0, 0, 1));
  holder.position.fromArray(scene.box.centre);
  holder.add(new THREE.Mesh(geometry, new THREE.MeshStandardMaterial(
    { color: COLORS.box, transparent: true, opacity: 0.18, depthWrite: false })));
  holder.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
    new THREE.LineBasicMaterial({ color: 0x5c616b })));
  base.add(holder);
  for (let i = 0; i < N; i++) {
    base.position.fromArray(scene.points[i][0]);
    base.quaternion.copy(attitudes[i]);
    base.updateMatrixWorld(true);
    bounds.expandByObject(holder);
  }
}

// The inertial frame, a floor grid under the motion for depth.
world.add(axes(0.12 * armSize));
const sizeAll = bounds.getSize(new THREE.Vector3());
const centre = bounds.getCenter(new THREE.Vector3());
const reach = Math.max(sizeAll.x, sizeAll.y, sizeAll.z, 1e-3);
const grid = new THREE.GridHelper(2 * reach, 20, 0xb8bcc6, 0xd9dce2);
grid.rotation.x = Math.PI / 2;
grid.position.set(centre.x, centre.y, bounds.min.z - 0.02 * reach);
world.add(grid);

// Paths: the end effector (orange), the base frame origin (grey).
function path(k, color) {
  const xyz = new Float32Array(3 * N);
  for (let i = 0; i < N; i++) xyz.set(scene.points[i][k], 3 * i);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(xyz, 3));
  world.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color })));
}
path(EE, COLORS.path);
if (!scene.fixed_base) path(0, COLORS.basePath);

const ball = new THREE.SphereGeometry(1, 20, 14);
function marker(color, radius, at) {
  const mesh = new THREE.Mesh(ball, new THREE.MeshStandardMaterial({ color }));
  mesh.scale.setScalar(radius);
  if (at) mesh.position.copy(at);
  world.add(mesh);
  return mesh;
}
marker(COLORS.com, 0.8 * linkRadius, new THREE.Vector3().fromArray(scene.com));
for (const mark of scene.worst) {
  const [i, f] = locate(mark.time);
  marker(COLORS.worst, 1.1 * linkRadius, pointAt(EE, i, f, new THREE.Vector3()));
}

// The arm: the URDF's visual meshes on their frames where the scene has them, else a
// cylinder per link and a ball per joint frame; a ball at the end effector either way.
const meshed = Array.isArray(scene.meshes) && scene.meshes.length > 0;
const rod = new THREE.CylinderGeometry(1, 1, 1, 16); // along +y, length 1
const linkMaterial = new THREE.MeshStandardMaterial({ color: COLORS.link, metalness: 0.1 });
const links = meshed ? [] : scene.links.map(([a, b]) => {
  const mesh = new THREE.Mesh(rod, linkMaterial);
  world.add(mesh);
  return { a, b, mesh };
});
const joints = [];
for (let k = 0; k < P; k++) {
  const color = k === EE ? COLORS.ee : COLORS.joint;
  const ball = marker(color, (k === EE ? 1.8 : 1.5) * linkRadius);
  ball.visible = k === EE || !meshed;
  joints.push(ball);
}

/** A little-endian base64 array of the scene as a typed array of `Kind`. */
function decoded(text, Kind) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return new Kind(bytes.buffer);
}

// One group per frame that carries meshes (0 the base frame, k the k-th joint's), posed at
// the frame each instant: its origin from `points`, its attitude from `frame_rotations`.
const carriers = new Map();
if (meshed) {
  const rotations = scene.frame_rotations;
  for (const item of scene.meshes) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position",
      new THREE.BufferAttribute(decoded(item.vertices, Float32Array), 3));
    geometry.setIndex(new THREE.BufferAttribute(decoded(item.triangles, Uint32Array), 1));
    const [r, g, b, a] = item.color;
    const material = new THREE.MeshStandardMaterial({
      color: new THREE.Color().setRGB(r, g, b, THREE.SRGBColorSpace), flatShading: true, side: THREE.DoubleSide,
      metalness: 0.05, roughness: 0.7, transparent: a < 1, opacity: a,
    });
    if (!carriers.has(item.frame)) {
      const group = new THREE.Group();
      world.add(group);
      const quaternions = rotations.map((row) => new THREE.Quaternion().fromArray(row[item.frame]));
      carriers.set(item.frame, { group, quaternions });
    }
    carriers.get(item.frame).group.add(new THREE.Mesh(geometry, material));
  }
  const legend = document.getElementById("legend-arm");
  const swatch = legend.querySelector("span");
  const [r, g, b] = scene.meshes[0].color; // sRGB, as URDF colours are meant
  swatch.style.background = `rgb(${255 * r}, ${255 * g}, ${255 * b})`;
  legend.replaceChildren(swatch, document.createTextNode("arm (its URDF's visual meshes)"));
}

const Y = new THREE.Vector3(0, 1, 0);
const pa = new THREE.Vector3();
const pb = new THREE.Vector3();
const along = new THREE.Vector3();
const q = new THREE.Quaternion();

function pose(t) {
  const [i, f] = locate(t);
  for (let k = 0; k < P; k++) pointAt(k, i, f, joints[k].position);
  for (const { a, b, mesh } of links) {
    pointAt(a, i, f, pa);
    pointAt(b, i, f, pb);
    along.subVectors(pb, pa);
    const length = along.length();
    mesh.visible = length > 1e-9;
    if (!mesh.visible) continue;
    mesh.position.addVectors(pa, pb).multiplyScalar(0.5);
    mesh.quaternion.setFromUnitVectors(Y, along.divideScalar(length));
    mesh.scale.set(linkRadius, length, linkRadius);
  }
  for (const [k, { group, quaternions }] of carriers) {
    group.position.copy(joints[k].position);
    if (f === 0) group.quaternion.copy(quaternions[i]);
    else group.quaternion.slerpQuaternions(quaternions[i], quaternions[i + 1], f);
  }
  base.position.copy(joints[0].position);
  attitudeAt(i, f, base.quaternion);
  return joints[EE].position;
}

// The camera: from the side, a little above, at the arm (key "a", button "arm") or at
// everything (key "f", button "all"), which the spacecraft can dwarf.
const camera = new THREE.PerspectiveCamera(40, 1, 1e-3 * reach, 100 * reach);
camera.up.set(0, 0, 1);
const direction = (scene.planar ? new THREE.Vector3(0.0, -0.25, 1.0)
  : new THREE.Vector3(1.0, -1.3, 0.8)).normalize();
const framings = {
  arm: [armBounds.getCenter(new THREE.Vector3()), 0.5 * armSize * 1.25],
  all: [centre, 0.5 * sizeAll.length()],
};
function frameOn(name) {
  const [target, r] = framings[name];
  const distance = Math.max(r, 1e-3) / Math.sin(THREE.MathUtils.degToRad(20)) * 1.05;
  camera.position.copy(target).addScaledVector(direction, distance);
  camera.lookAt(target);
  if (controls) { controls.target.copy(target); controls.update(); }
  draw();
}

let controls = null;
if (renderer) {
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  controls = new OrbitControls(camera, renderer.domElement);
  controls.addEventListener("change", draw);
}
frameOn("arm");
for (const name of ["arm", "all"]) {
  document.getElementById("frame-" + name).addEventListener("click", () => frameOn(name));
}

function resize() {
  const width = Math.max(view.clientWidth, 1);
  const height = Math.max(view.clientHeight, 1);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(width, height);
  draw();
}

function draw() {
  if (renderer) renderer.render(world, camera);
}

// ------------------------------------------------------------------ the controls
const slider = document.getElementById("slider");
const play = document.getElementById("play");
const speed = document.getElementById("speed");
const clock = document.getElementById("clock");
const state = document.getElementById("state");
slider.min = String(t0);
slider.max = String(t1);
slider.step = "any";

const info = document.getElementById("info");
const objective = scene.objective
  ? `${scene.objective.kind} ${Number(scene.objective.value).toPrecision(4)}` : "";
info.innerHTML = "";
const lines = [["robot", scene.robot], ["status", scene.status ?? "-"],
  ["objective", objective || "-"]];
if (scene.arm_note) lines.push(["arm", scene.arm_note]);
for (const [label, value] of lines) {
  const line = document.createElement("div");
  const key = document.createElement("b");
  key.textContent = label + ": ";
  line.append(key, document.createTextNode(String(value)));
  info.append(line);
}

let now = t0;
function show(t, remember) {
  now = Math.min(Math.max(Number.isFinite(t) ? t : t0, t0), t1);
  const ee = pose(now);
  slider.value = String(now);
  clock.textContent = `t = ${now.toFixed(3)} s of ${t1.toFixed(3)} s`;
  state.dataset.time = String(now);
  state.dataset.ee = [ee.x, ee.y, ee.z].map(String).join(",");
  state.dataset.webgl = renderer ? "1" : "0";
  state.dataset.arm = meshed ? "meshes" : "links";
  state.dataset.requests = performance.getEntriesByType("resource").map((e) => e.name)
    .filter((name) => !name.startsWith("data:")).join(" ");
  state.textContent = `${now} ${state.dataset.ee}`;
  if (remember) {
    try { history.replaceState(null, "", "#t=" + now.toFixed(3)); } catch (err) { /* file: */ }
  }
  draw();
}

function fragmentTime() {
  const match = /(?:^#|&)t=([-+0-9.eE]+)/.exec(location.hash);
  return match ? Number(match[1]) : t0;
}

const marks = document.getElementById("marks");
for (const mark of scene.worst) {
  const button = document.createElement("button");
  button.type = "button";
  const margin = mark.margin == null ? "" : `, margin ${Number(mark.margin).toPrecision(3)} ${mark.unit}`;
  const what = mark.channel === mark.kind ? mark.kind : `${mark.kind} ${mark.channel}`;
  button.textContent = `${what} worst at ${Number(mark.time).toFixed(3)} s`;
  button.title = `${mark.kind} (${mark.channel}): worst instant${margin}` +
    (mark.violated ? ", violated" : "");
  button.addEventListener("click", () => { stop(); show(mark.time, true); });
  marks.append(button);
}

let playing = false;
let last = 0;
function frame(stamp) {
  if (!playing) return;
  const dt = last ? (stamp - last) / 1000 : 0;
  last = stamp;
  const next = now + dt * Number(speed.value);
  show(next, false);
  if (next >= t1) { stop(); return; }
  requestAnimationFrame(frame);
}
function start() {
  if (now >= t1) show(t0, false);
  playing = true;
  last = 0;
  play.textContent = "pause";
  requestAnimationFrame(frame);
}
function stop() {
  if (playing) {
    playing = false;
    play.textContent = "play";
    show(now, true);
  }
}
play.addEventListener("click", () => (playing ? stop() : start()));
slider.addEventListener("input", () => { stop(); show(Number(slider.value), true); });
window.addEventListener("hashchange", () => { stop(); show(fragmentTime(), false); });
window.addEventListener("keydown", (e) => {
  if (e.target !== document.body) return;
  if (e.key === " ") { e.preventDefault(); playing ? stop() : start(); }
  if (e.key === "a") frameOn("arm");
  if (e.key === "f") frameOn("all");
});
window.addEventListener("resize", resize);

show(fragmentTime(), false);
resize();
state.dataset.ready = "1";
