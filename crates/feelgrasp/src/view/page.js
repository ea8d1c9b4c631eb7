// The page's module: builds the three.js scene from the embedded data
// (crates/feelgrasp/src/view/scene.rs documents every field; lengths in
// metres, the table frame: the table is z = 0, +z up) and draws the
// elimination funnel. The layers are named groups, listed with what they hold
// in #feelgrasp-status once the first frame is drawn.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('feelgrasp-data').textContent);

const COLOURS = {
  object: 0xd9962b, hand: 0x3a66d6, table: 0xcfcfca, contact: 0xd41c1c, normal: 0x1b6e2a,
  cone: 0x2ea043, force: 0xb0179c, workspace: 0x2a9fd6, collision: 0xe8590c, felt: 0x7a2bd9,
};
// The layers a reader can switch, in the panel's order, and whether each starts shown.
const LAYERS = [
  ['hand', true], ['contacts', true], ['normals', true], ['cones', true], ['forces', true],
  ['taxels', true], ['felt contacts', true], ['workspace', false], ['collision space', false],
];
const hash = new URLSearchParams(location.hash.replace(/^#/, ''));
const shown = new Map(LAYERS);
for (const name of (hash.get('show') || '').split(',').filter(Boolean)) shown.set(name.replace(/_/g, ' '), true);
for (const name of (hash.get('hide') || '').split(',').filter(Boolean)) shown.set(name.replace(/_/g, ' '), false);

const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setSize(view.clientWidth, view.clientHeight);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f0);
const camera = new THREE.PerspectiveCamera(40, view.clientWidth / view.clientHeight, 0.001, 50);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(0.6, -0.8, 1.5);
scene.add(sun);

function render() { renderer.render(scene, camera); }
controls.addEventListener('change', render);
window.addEventListener('resize', () => {
  camera.aspect = view.clientWidth / view.clientHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(view.clientWidth, view.clientHeight);
  render();
});

function meshGeometry(m) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(m.positions, 3));
  g.setIndex(m.indices);
  g.computeVertexNormals();
  return g;
}
function matrix(a) { return new THREE.Matrix4().fromArray(a); }
function v3(a) { return new THREE.Vector3(a[0], a[1], a[2]); }
function group(name) { const g = new THREE.Group(); g.name = name; return g; }
function material(colour, extra) { return new THREE.MeshStandardMaterial(Object.assign({ color: colour, roughness: 0.6 }, extra || {})); }

// The hand's link meshes are shared by every grasp of every object.
const linkGeometry = data.hand.links.map((l) => (l.mesh ? meshGeometry(l.mesh) : null));
const handMaterial = material(COLOURS.hand, { metalness: 0.15, flatShading: true });

// Pressure colours: white at zero, then yellow for the least pressure read
// to red at the largest reading on the page; grey without a reading.
let maxPressure = 0;
for (const s of data.scenes) for (const g of s.grasps) for (const t of g.taxels) maxPressure = Math.max(maxPressure, t.pressure || 0);
function pressureColour(p) {
  if (p === null || p === undefined) return new THREE.Color(0x9a9a9a);
  if (!(p > 0) || !(maxPressure > 0)) return new THREE.Color(0xf2f2f2);
  const t = Math.min(1, p / maxPressure);
  return new THREE.Color().setHSL(0.16 * (1 - t), 1.0, 0.6 - 0.15 * t);
}

function cloud(name, flat, colour, palm) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(flat, 3));
  const p = new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size: 0.0025, transparent: true, opacity: 0.45, depthWrite: false }));
  p.name = name;
  p.matrixAutoUpdate = false;
  p.matrix.copy(palm);
  return p;
}

// One grasp: the hand's links posed, contacts, normals, cones, forces, taxels, clouds.
function graspLayers(s, g) {
  const out = {};
  const hand = out['hand'] = group('hand');
  g.links.forEach((m, i) => {
    if (!linkGeometry[i]) return;
    const link = new THREE.Mesh(linkGeometry[i], handMaterial);
    link.name = data.hand.links[i].name;
    link.matrixAutoUpdate = false;
    link.matrix.copy(matrix(m));
    hand.add(link);
  });
  const contacts = out['contacts'] = group('contacts');
  const normals = out['normals'] = group('normals');
  const cones = out['cones'] = group('cones');
  const forces = out['forces'] = group('forces');
  const size = s.size;
  const maxForce = Math.max(1e-9, ...g.contacts.map((c) => v3(c.force || [0, 0, 0]).length()));
  const ball = new THREE.SphereGeometry(0.018 * size, 16, 12);
  const cone = new THREE.ConeGeometry(1, 1, 24, 1, true);
  cone.translate(0, -0.5, 0); // apex at the origin, opening along -y
  g.contacts.forEach((c, k) => {
    const p = v3(c.point), n = v3(c.normal).normalize();
    const dot = new THREE.Mesh(ball, material(COLOURS.contact));
    dot.name = 'contact ' + (k + 1) + ' ' + c.finger;
    dot.position.copy(p);
    contacts.add(dot);
    // The normal points into the object: drawn outside it, ending at the contact.
    const len = 0.2 * size;
    const line = new THREE.ArrowHelper(n, p.clone().addScaledVector(n, -len), len, COLOURS.normal, 0.25 * len, 0.12 * len);
    line.name = 'normal ' + (k + 1);
    normals.add(line);
    // The friction cone of the forces the finger may push with, apex at the
    // contact, drawn outside the object (its axis along -n).
    const h = 0.16 * size;
    const c3 = new THREE.Mesh(cone, material(COLOURS.cone, { transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }));
    c3.name = 'cone ' + (k + 1);
    c3.scale.set(h * s.mu, h, h * s.mu);
    c3.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), n.clone().negate());
    c3.position.copy(p);
    cones.add(c3);
    const f = v3(c.force || [0, 0, 0]);
    if (f.length() > 0) {
      const flen = 0.3 * size * f.length() / maxForce;
      const arrow = new THREE.ArrowHelper(f.clone().normalize(), p.clone().addScaledVector(f.clone().normalize(), -flen), flen, COLOURS.force, 0.25 * flen, 0.15 * flen);
      arrow.name = 'force ' + (k + 1);
      forces.add(arrow);
    }
  });
  const taxels = out['taxels'] = group('taxels');
  for (const t of g.taxels) {
    const n = v3(t.normal).normalize(), a = v3(t.along).normalize();
    const b = new THREE.Vector3().crossVectors(n, a);
    const box = new THREE.Mesh(new THREE.BoxGeometry(t.size[0], t.size[1], 0.0006),
      new THREE.MeshStandardMaterial({ color: pressureColour(t.pressure), roughness: 0.8, emissive: pressureColour(t.pressure), emissiveIntensity: 0.35 }));
    box.name = t.name;
    box.userData.pressure = t.pressure;
    box.matrixAutoUpdate = false;
    const c = v3(t.position).addScaledVector(n, 0.0004);
    box.matrix.makeBasis(a, b, n).setPosition(c);
    taxels.add(box);
  }
  const felt = out['felt contacts'] = group('felt contacts');
  const small = new THREE.SphereGeometry(0.009 * size, 8, 6);
  (s.felt || []).forEach((p, k) => {
    const m = new THREE.Mesh(small, material(COLOURS.felt));
    m.name = 'felt ' + (k + 1);
    m.position.copy(v3(p));
    felt.add(m);
  });
  if (data.clouds) {
    out['workspace'] = cloud('workspace', data.clouds.workspace, COLOURS.workspace, matrix(g.palm));
    out['collision space'] = cloud('collision space', data.clouds.collision, COLOURS.collision, matrix(g.palm));
  }
  return out;
}

let current = { scene: null, grasp: null, layers: {} };
const fixed = group('scene');
scene.add(fixed);

function showScene(si, gi) {
  const s = data.scenes[si];
  fixed.clear();
  for (const l of Object.values(current.layers)) scene.remove(l);
  const table = new THREE.Mesh(new THREE.BoxGeometry(2 * s.table.half_size, 2 * s.table.half_size, 0.004), material(COLOURS.table));
  table.name = 'table';
  table.position.set(s.table.center[0], s.table.center[1], -0.002);
  fixed.add(table);
  const object = new THREE.Mesh(meshGeometry(s.object), material(COLOURS.object, { roughness: 0.5 }));
  object.name = 'object';
  fixed.add(object);
  current = { scene: si, grasp: gi, layers: {} };
  if (s.grasps.length > 0) {
    current.layers = graspLayers(s, s.grasps[gi]);
    for (const [name, l] of Object.entries(current.layers)) { l.visible = !!shown.get(name); scene.add(l); }
  }
  info(s, s.grasps[gi]);
  funnel(s);
  frame(s);
  render();
  status();
}

// The camera looks at the object and the hand from the front, right and above.
function frame(s) {
  const box = new THREE.Box3().setFromBufferAttribute(new THREE.Float32BufferAttribute(s.object.positions, 3));
  if (current.layers.hand) { scene.updateMatrixWorld(true); box.union(new THREE.Box3().setFromObject(current.layers.hand)); }
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(0.03, 0.5 * box.getSize(new THREE.Vector3()).length());
  const dist = 1.15 * radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  camera.position.copy(centre).add(new THREE.Vector3(0.9, -1.25, 0.75).normalize().multiplyScalar(dist));
  camera.near = dist / 100;
  camera.far = dist * 100;
  camera.updateProjectionMatrix();
  controls.target.copy(centre);
  controls.update();
}

function info(s, g) {
  const lines = [s.name + ' (goal ' + s.goal + ', mu ' + s.mu + ')'];
  if (!g) lines.push('no grasp: ' + (s.empty_because || 'the plan is empty'));
  else lines.push(g.info);
  for (const n of s.notes || []) lines.push(n);
  document.getElementById('info').textContent = lines.join('\n');
}

// The funnel: per stage, the items in (light bar) and out (dark bar) on a
// log scale, and the commonest reason of elimination.
function funnel(s) {
  const box = document.getElementById('funnel');
  box.innerHTML = '';
  const top = Math.max(10, ...s.funnel.map((st) => st.input));
  const percent = (n) => (n > 0 ? 100 * Math.log10(1 + n) / Math.log10(1 + top) : 0) + '%';
  for (const st of s.funnel) {
    const row = document.createElement('div');
    row.className = 'stage';
    row.dataset.stage = st.name;
    const label = document.createElement('div');
    label.textContent = st.name + ': ' + st.input + ' ' + st.unit + ' \u2192 ' + st.output + (st.not_tried ? ' (' + st.not_tried + ' not tried)' : '');
    const bar = document.createElement('div');
    bar.className = 'bar-in';
    bar.style.width = percent(st.input);
    const out = document.createElement('div');
    out.className = 'bar-out';
    out.style.width = st.input > 0 ? (100 * Math.log10(1 + st.output) / Math.log10(1 + st.input)) + '%' : '0';
    bar.appendChild(out);
    row.append(label, bar);
    if (st.reason) { const r = document.createElement('div'); r.className = 'reason'; r.textContent = st.reason; row.appendChild(r); }
    box.appendChild(row);
  }
}

// What the page shows, for tests and other readers: the named objects and layers.
function status() {
  const named = [];
  scene.traverse((o) => { if (o.name) named.push(o.name); });
  const layers = {};
  for (const [name, l] of Object.entries(current.layers)) layers[name] = { visible: l.visible, children: l.children.length, points: l.isPoints ? l.geometry.attributes.position.count : undefined };
  if (layers.taxels) layers.taxels.lit = current.layers.taxels.children.filter((t) => t.userData.pressure > 0).length;
  const s = data.scenes[current.scene];
  document.getElementById('feelgrasp-status').textContent = JSON.stringify({
    ready: true, scene: s.name, grasp: s.grasps[current.grasp] ? s.grasps[current.grasp].label : null,
    grasps: s.grasps.length, layers, named, webgl: renderer.getContext() ? true : false,
  });
  document.body.dataset.ready = '1';
}

// The panel: object and grasp choices, layer switches, the pressure legend.
const sceneSelect = document.getElementById('scene');
data.scenes.forEach((s, k) => sceneSelect.add(new Option(s.name, String(k))));
if (data.scenes.length < 2) document.getElementById('scene-choice').classList.add('hidden');
const graspSelect = document.getElementById('grasp');
function fillGrasps(si) {
  graspSelect.innerHTML = '';
  data.scenes[si].grasps.forEach((g, k) => graspSelect.add(new Option(g.label, String(k))));
}
sceneSelect.addEventListener('change', () => { const si = +sceneSelect.value; fillGrasps(si); showScene(si, data.scenes[si].default_grasp); graspSelect.value = String(data.scenes[si].default_grasp); });
graspSelect.addEventListener('change', () => showScene(current.scene, +graspSelect.value));
const layers = document.getElementById('layers');
for (const [name] of LAYERS) {
  if ((name === 'workspace' || name === 'collision space') && !data.clouds) continue;
  if (name === 'felt contacts' && !data.scenes.some((s) => s.felt.length > 0)) continue;
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = !!shown.get(name);
  box.dataset.layer = name;
  box.addEventListener('change', () => { shown.set(name, box.checked); if (current.layers[name]) current.layers[name].visible = box.checked; render(); status(); });
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  const key = { hand: 'hand', contacts: 'contact', normals: 'normal', cones: 'cone', forces: 'force', taxels: 'table', 'felt contacts': 'felt', workspace: 'workspace', 'collision space': 'collision' }[name];
  swatch.style.background = '#' + new THREE.Color(COLOURS[key]).getHexString();
  label.append(box, swatch, name);
  layers.appendChild(label);
}
const legend = document.getElementById('legend');
legend.style.background = 'linear-gradient(to right, #' + [0, 0.25, 0.5, 0.75, 1].map((t) => pressureColour(t * maxPressure || 0).getHexString()).join(', #') + ')';
document.getElementById('legend-text').textContent = maxPressure > 0
  ? '0 to ' + (maxPressure / 1000).toFixed(1) + ' kPa (grey: no reading)'
  : 'no readings (a plan: taxels grey; feel --out or feel --html colours them)';

const si0 = Math.min(data.scenes.length - 1, Math.max(0, +(hash.get('scene') || 1) - 1));
fillGrasps(si0);
const gCount = data.scenes[si0].grasps.length;
const gi0 = hash.get('grasp') ? Math.min(Math.max(0, +hash.get('grasp') - 1), Math.max(0, gCount - 1)) : data.scenes[si0].default_grasp;
sceneSelect.value = String(si0);
graspSelect.value = String(gi0);
showScene(si0, gi0);
