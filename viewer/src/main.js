// The foliate plan viewer: reads the view bundle embedded in the page
// (<script id="foliate-bundle">, format in docs/viewer.md), builds a three.js
// scene from it and plays the plan. World frame: z up, metres.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';

import { formatTime, segmentIndexAt, stateAt } from './timeline.js';

// One colour per robot, in scene order.
const kRobotColors = [0x8a9bb0, 0xb0a08a, 0x8ab09a, 0xa58ab0];
const kColors = {
  object: 0xe08a1e,
  obstacle: 0x9a9a96,
  // Extra obstacles of a plan's obstacle_tracks (disturbances of an
  // execution log, e.g. a tracked arm): not part of the scene.
  extra: 0xd64541,
  region: 0x3f7fd0,
  goal: 0x2fa84f,
};
// Colours of the segment bands under the slider, by segment label.
const kBandColors = [0x5b8def, 0xef8f3b, 0x8bc34a, 0xab47bc, 0x26a69a, 0xef5350];

// Longest wall-clock step one animation frame advances playback [s].
const kMaxFrameStep = 0.1;

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

function setPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[4], pose[5], pose[6], pose[3]);
}

function material(color, opacity = 1) {
  return new THREE.MeshStandardMaterial({
    color,
    roughness: 0.7,
    metalness: 0.05,
    transparent: opacity < 1,
    opacity,
    depthWrite: opacity >= 1,
  });
}

// Geometry of one collision primitive; cylinders and capsules have their
// axis along z (three.js builds them along y).
function shapeGeometry(shape) {
  switch (shape.type) {
    case 'box':
      return new THREE.BoxGeometry(2 * shape.half_extents[0], 2 * shape.half_extents[1], 2 * shape.half_extents[2]);
    case 'sphere':
      return new THREE.SphereGeometry(shape.radius, 24, 16);
    case 'cylinder':
      return new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 32).rotateX(Math.PI / 2);
    case 'capsule':
      return new THREE.CapsuleGeometry(shape.radius, shape.length, 8, 24).rotateX(Math.PI / 2);
    default:
      throw new Error(`unknown shape type '${shape.type}'`);
  }
}

function shapesGroup(name, shapes, mat) {
  const group = new THREE.Group();
  group.name = name;
  for (const shape of shapes) {
    const mesh = new THREE.Mesh(shapeGeometry(shape), mat);
    setPose(mesh, shape.origin);
    group.add(mesh);
  }
  return group;
}

// A URDF's collision primitives through urdf-loader. A collision element
// named "*_capsule" with cylinder geometry is a capsule (radius, axis segment
// length): urdf-loader draws a cylinder, so its geometry is swapped.
function loadRobot(entry, color) {
  const loader = new URDFLoader();
  loader.parseVisual = false;
  loader.parseCollision = true;
  const robot = loader.parse(entry.urdf);
  const mat = material(color);
  robot.traverse((node) => {
    if (!node.isURDFCollider) return;
    node.visible = true;
    const isCapsule = /_capsule$/.test(node.urdfName || '');
    for (const child of node.children) {
      if (!child.isMesh) continue;
      child.material = mat;
      if (isCapsule && child.geometry.type === 'CylinderGeometry') {
        const radius = child.scale.x;
        const length = child.scale.y;
        child.geometry.dispose();
        child.geometry = new THREE.CapsuleGeometry(radius, length, 8, 24);
        child.scale.set(1, 1, 1);
      }
    }
  });
  robot.name = entry.name;
  setPose(robot, entry.base_pose);
  return robot;
}

function regionMesh(region) {
  const w = region.max[0] - region.min[0];
  const h = region.max[1] - region.min[1];
  const color = region.goal ? kColors.goal : kColors.region;
  const group = new THREE.Group();
  group.name = region.name;
  // Lifted 2 mm above the surface plane so it does not z-fight the table top.
  const plane = new THREE.Mesh(new THREE.PlaneGeometry(w, h), material(color, region.goal ? 0.45 : 0.25));
  plane.material.side = THREE.DoubleSide;
  group.add(plane);
  const edges = new THREE.LineSegments(
    new THREE.EdgesGeometry(new THREE.PlaneGeometry(w, h)),
    new THREE.LineBasicMaterial({ color }),
  );
  group.add(edges);
  group.position.set((region.min[0] + region.max[0]) / 2, (region.min[1] + region.max[1]) / 2, 0.002);
  return group;
}

function element(id) {
  const found = document.getElementById(id);
  if (!found) throw new Error(`page has no #${id}`);
  return found;
}

function readBundle() {
  const text = element('foliate-bundle').textContent;
  const bundle = JSON.parse(text);
  if (bundle.format !== 'foliate-view-bundle') throw new Error('embedded data is not a foliate view bundle');
  if (bundle.version !== 1) throw new Error(`unsupported view bundle version ${bundle.version}`);
  if (!bundle.timeline || !bundle.timeline.samples.length) throw new Error('view bundle has no samples');
  return bundle;
}

class Viewer {
  constructor(bundle) {
    this.bundle = bundle;
    this.t0 = bundle.timeline.t0;
    this.t1 = bundle.timeline.t1;
    this.time = this.t0;
    this.playing = false;
    this.lastFrame = null;

    const view = element('view');
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    view.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef0f3);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 2.0);
    sun.position.set(2, -3, 5);
    this.scene.add(sun);

    this.content = new THREE.Group();
    this.scene.add(this.content);
    this.buildWorld();

    const box = new THREE.Box3().setFromObject(this.content);
    const center = box.isEmpty() ? new THREE.Vector3() : box.getCenter(new THREE.Vector3());
    const size = box.isEmpty() ? 2 : Math.max(0.5, box.getSize(new THREE.Vector3()).length());
    this.addFloor(box, size);

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100 * size);
    this.camera.position.copy(center).add(new THREE.Vector3(0.55, -0.75, 0.5).multiplyScalar(size));
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(center);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    this.buildControls();
    window.addEventListener('resize', () => this.resize());
    this.resize();
    this.setTime(this.t0);
  }

  buildWorld() {
    const b = this.bundle;
    this.robots = b.robots.map((entry, k) => {
      const robot = loadRobot(entry, kRobotColors[k % kRobotColors.length]);
      this.content.add(robot);
      return { entry, robot };
    });
    for (const robot of this.robots) {
      for (const joint of robot.entry.joints) {
        if (!(joint.name in robot.robot.joints)) {
          throw new Error(`robot '${robot.entry.name}': URDF has no joint '${joint.name}'`);
        }
      }
    }
    const obstacleMat = material(kColors.obstacle);
    const extraMat = material(kColors.extra, 0.85);
    this.obstacles = b.obstacles.map((entry) => {
      const group = shapesGroup(entry.name, entry.shapes, entry.extra ? extraMat : obstacleMat);
      setPose(group, entry.pose);
      this.content.add(group);
      return { entry, group };
    });
    this.surfaces = b.surfaces.map((entry) => {
      const group = new THREE.Group();
      group.name = entry.name;
      for (const region of entry.regions) group.add(regionMesh(region));
      setPose(group, entry.pose);
      this.content.add(group);
      return { entry, group };
    });
    const objectMat = material(kColors.object);
    this.objects = b.objects.map((entry, k) => {
      const group = shapesGroup(entry.name, entry.shapes, objectMat);
      setPose(group, b.timeline.samples[0].objects[k]);
      this.content.add(group);
      return { entry, group };
    });
  }

  addFloor(box, size) {
    const extent = Math.ceil(Math.max(2, size * 1.5));
    const grid = new THREE.GridHelper(extent, extent * 10, 0x9aa3ad, 0xd3d8de);
    // The floor is the world's z = 0 plane, centred under the scene.
    grid.rotateX(Math.PI / 2);
    if (!box.isEmpty()) grid.position.set(Math.round(box.getCenter(new THREE.Vector3()).x), Math.round(box.getCenter(new THREE.Vector3()).y), 0);
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.2));
  }

  buildControls() {
    const b = this.bundle;
    this.playButton = element('play');
    this.slider = element('timeline');
    this.modeLabel = element('mode-label');
    this.timeLabel = element('time-label');
    this.speed = element('speed');
    element('title').textContent = b.title;

    this.slider.min = String(this.t0);
    this.slider.max = String(this.t1);
    this.slider.addEventListener('input', () => {
      this.pause();
      this.setTime(parseFloat(this.slider.value));
    });
    this.playButton.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    window.addEventListener('keydown', (event) => {
      if (event.code === 'Space' && event.target === document.body) {
        event.preventDefault();
        this.playing ? this.pause() : this.play();
      }
    });

    const span = Math.max(this.t1 - this.t0, 1e-9);
    const fraction = (t) => `${(100 * (t - this.t0)) / span}%`;
    const bands = element('segments');
    const labels = [...new Set(b.segments.map((s) => s.label || s.kind))];
    for (const segment of b.segments) {
      const band = document.createElement('div');
      band.className = 'segment-band';
      band.style.left = fraction(segment.t0);
      band.style.width = `${(100 * (segment.t1 - segment.t0)) / span}%`;
      const color = kBandColors[labels.indexOf(segment.label || segment.kind) % kBandColors.length];
      band.style.background = `#${color.toString(16).padStart(6, '0')}`;
      band.title = segment.text;
      bands.appendChild(band);
    }
    const marks = element('marks');
    for (const transition of b.transitions) {
      const mark = document.createElement('div');
      mark.className = 'transition-mark';
      mark.style.left = fraction(transition.t);
      mark.title = `${transition.t.toFixed(2)} s: ${transition.text}`;
      marks.appendChild(mark);
    }
  }

  resize() {
    const canvas = this.renderer.domElement;
    const parent = canvas.parentElement;
    const w = Math.max(1, parent.clientWidth);
    const h = Math.max(1, parent.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  setTime(t) {
    const time = Math.min(this.t1, Math.max(this.t0, Number.isFinite(t) ? t : this.t0));
    this.time = time;
    const state = stateAt(this.bundle.timeline, time);
    for (const { entry, robot } of this.robots) {
      for (const joint of entry.joints) robot.setJointValue(joint.name, state.q[joint.q]);
    }
    this.objects.forEach(({ group }, k) => setPose(group, state.objects[k]));
    for (const { entry, group } of [...this.obstacles, ...this.surfaces]) {
      if (entry.track >= 0) setPose(group, state.tracks[entry.track]);
    }
    const segment = this.bundle.segments[segmentIndexAt(this.bundle.segments, time)];
    this.modeLabel.textContent = segment ? segment.text : '';
    this.slider.value = String(time);
    this.timeLabel.textContent = formatTime(time - this.t0, this.t1 - this.t0);
    this.render();
  }

  play() {
    if (this.time >= this.t1) this.setTime(this.t0);
    this.playing = true;
    this.lastFrame = null;
    this.playButton.textContent = 'Pause';
    this.playButton.setAttribute('aria-label', 'pause');
    requestAnimationFrame((now) => this.tick(now));
  }

  pause() {
    this.playing = false;
    this.playButton.textContent = 'Play';
    this.playButton.setAttribute('aria-label', 'play');
  }

  tick(now) {
    if (!this.playing) return;
    if (this.lastFrame !== null) {
      // Plan seconds per wall-clock second times the chosen speed (nominal
      // seconds for geometric plans). A long frame (a hidden tab, a slow
      // machine) advances at most kMaxFrameStep, so playback never skips a
      // whole segment.
      const step = Math.min((now - this.lastFrame) / 1000, kMaxFrameStep);
      this.setTime(this.time + step * (parseFloat(this.speed.value) || 1));
      if (this.time >= this.t1) {
        this.pause();
        return;
      }
    }
    this.lastFrame = now;
    requestAnimationFrame((next) => this.tick(next));
  }

  render() {
    if (this.camera) this.renderer.render(this.scene, this.camera);
  }

  jointValues() {
    const values = {};
    for (const { entry, robot } of this.robots) {
      for (const joint of entry.joints) values[entry.prefix + joint.name] = robot.joints[joint.name].angle;
    }
    return values;
  }
}

// Test hook: tests/viewer drives the page through window.foliateViewer.
const hook = { ready: false, error: null };
window.foliateViewer = hook;

function start() {
  try {
    const viewer = new Viewer(readBundle());
    Object.assign(hook, {
      viewer,
      t0: viewer.t0,
      t1: viewer.t1,
      setTime: (t) => viewer.setTime(t),
      time: () => viewer.time,
      play: () => viewer.play(),
      pause: () => viewer.pause(),
      playing: () => viewer.playing,
      modeText: () => viewer.modeLabel.textContent,
      jointValues: () => viewer.jointValues(),
      objectPosition: (name) => {
        const found = viewer.objects.find((o) => o.entry.name === name);
        return found ? found.group.position.toArray() : null;
      },
      // World position of an obstacle as drawn: scene obstacles, those on
      // moving frames, and the extra obstacles of a plan's obstacle_tracks.
      obstaclePosition: (name) => {
        const found = viewer.obstacles.find((o) => o.entry.name === name);
        return found ? found.group.position.toArray() : null;
      },
      segments: viewer.bundle.segments,
      transitions: viewer.bundle.transitions,
    });
    hook.ready = true;
  } catch (error) {
    hook.error = String(error && error.message ? error.message : error);
    const message = document.getElementById('message');
    if (message) message.textContent = `foliate viewer: ${hook.error}`;
    console.error('foliate viewer:', error);
  }
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
