// A 3-D view of world-frame things (z up, metres) on three.js: object
// frames and boxes, point clouds, lines, camera frustums and occupancy
// maps. Drag turns it, the wheel or a pinch zooms, a right or two-finger
// drag moves it. It draws only when something changed.
import * as THREE from './three.module.js';

export function poseOf(p) {
  // Both the API's {position: {x,y,z}, orientation: {w,x,y,z}} and the
  // query file's [x,y,z] / [w,x,y,z].
  const pos = p.position || {};
  const ori = p.orientation || {};
  const v = Array.isArray(pos) ? new THREE.Vector3(pos[0], pos[1], pos[2])
    : new THREE.Vector3(pos.x || 0, pos.y || 0, pos.z || 0);
  const q = Array.isArray(ori) ? new THREE.Quaternion(ori[1], ori[2], ori[3], ori[0])
    : new THREE.Quaternion(ori.x || 0, ori.y || 0, ori.z || 0, ori.w === undefined ? 1 : ori.w);
  if (q.lengthSq() === 0) q.set(0, 0, 0, 1);
  return { position: v, quaternion: q.normalize() };
}

export class View3D {
  constructor(container, { hint = true } = {}) {
    this.container = container;
    container.classList.add('view3d');
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0xeef2f6);
    container.append(this.renderer.domElement);
    if (hint) {
      const note = document.createElement('div');
      note.className = 'hint';
      note.textContent = 'drag: turn · wheel/pinch: zoom · right/two-finger drag: move';
      container.append(note);
    }
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.65));
    const sun = new THREE.DirectionalLight(0xffffff, 0.55);
    sun.position.set(3, -4, 8);
    this.scene.add(sun);
    this.content = new THREE.Group();
    this.scene.add(this.content);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
    this.camera.up.set(0, 0, 1);
    this.target = new THREE.Vector3();
    this.orbit = { azimuth: -Math.PI / 3, elevation: 0.8, distance: 4 };
    this.pending = false;
    this.bindControls();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  dispose() {
    this.resizeObserver.disconnect();
    this.clear();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const hgt = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, hgt);
    this.camera.aspect = w / hgt;
    this.camera.updateProjectionMatrix();
    this.draw();
  }

  draw() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      const { azimuth, elevation, distance } = this.orbit;
      this.camera.position.set(
        this.target.x + distance * Math.cos(elevation) * Math.cos(azimuth),
        this.target.y + distance * Math.cos(elevation) * Math.sin(azimuth),
        this.target.z + distance * Math.sin(elevation));
      this.camera.lookAt(this.target);
      this.renderer.render(this.scene, this.camera);
    });
  }

  bindControls() {
    const el = this.renderer.domElement;
    const pointers = new Map();
    let last = null;
    el.addEventListener('contextmenu', (e) => e.preventDefault());
    el.addEventListener('pointerdown', (e) => {
      el.setPointerCapture(e.pointerId);
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, button: e.button });
      last = null;
    });
    const end = (e) => { pointers.delete(e.pointerId); last = null; };
    el.addEventListener('pointerup', end);
    el.addEventListener('pointercancel', end);
    el.addEventListener('pointermove', (e) => {
      if (!pointers.has(e.pointerId)) return;
      const before = pointers.get(e.pointerId);
      const dx = e.clientX - before.x;
      const dy = e.clientY - before.y;
      pointers.set(e.pointerId, { ...before, x: e.clientX, y: e.clientY });
      if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        const spread = Math.hypot(a.x - b.x, a.y - b.y);
        if (last) this.zoom(last / Math.max(spread, 1));
        last = spread;
        this.pan(dx / 2, dy / 2);
      } else if (before.button === 2 || e.shiftKey) {
        this.pan(dx, dy);
      } else {
        this.orbit.azimuth -= dx * 0.008;
        this.orbit.elevation = Math.max(-1.5, Math.min(1.55, this.orbit.elevation + dy * 0.008));
        this.draw();
      }
    });
    el.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.zoom(Math.exp(e.deltaY * 0.001));
    }, { passive: false });
  }

  zoom(factor) {
    this.orbit.distance = Math.max(0.05, Math.min(200, this.orbit.distance * factor));
    this.draw();
  }

  pan(dx, dy) {
    const scale = this.orbit.distance * 0.0015;
    const right = new THREE.Vector3(-Math.sin(this.orbit.azimuth), Math.cos(this.orbit.azimuth), 0);
    const forward = new THREE.Vector3(Math.cos(this.orbit.azimuth), Math.sin(this.orbit.azimuth), 0);
    this.target.addScaledVector(right, dx * scale).addScaledVector(forward, dy * scale);
    this.draw();
  }

  clear(group = this.content) {
    for (const child of [...group.children]) {
      group.remove(child);
      child.traverse((o) => {
        if (o.geometry) o.geometry.dispose();
        if (o.material) {
          if (o.material.map) o.material.map.dispose();
          o.material.dispose();
        }
      });
    }
    this.draw();
  }

  // A group for one layer of a view (e.g. what a poll replaces).
  layer() {
    const g = new THREE.Group();
    this.content.add(g);
    return g;
  }

  // Frames the camera on what was drawn (or on `box`, a THREE.Box3): the
  // objects, or the grid and map when there is nothing else.
  fit(box) {
    let bounds = box;
    if (!bounds) {
      bounds = new THREE.Box3();
      this.content.traverse((o) => {
        if ((o.isMesh || o.isLine || o.isPoints) && !o.userData.backdrop) bounds.expandByObject(o);
      });
      if (bounds.isEmpty()) bounds.setFromObject(this.content);
    }
    if (bounds.isEmpty()) return;
    const centre = bounds.getCenter(new THREE.Vector3());
    const size = bounds.getSize(new THREE.Vector3()).length();
    this.target.copy(centre);
    this.orbit.distance = Math.max(0.3, size * 1.5);
    this.draw();
  }

  // An object's frame: red x, green y, blue z, `length` metres long.
  frame(pose, length = 0.08, parent = this.content, opacity = 1) {
    const { position, quaternion } = poseOf(pose);
    const axes = new THREE.AxesHelper(length);
    axes.position.copy(position);
    axes.quaternion.copy(quaternion);
    if (opacity < 1) { axes.material.transparent = true; axes.material.opacity = opacity; }
    parent.add(axes);
    this.draw();
    return axes;
  }

  // A box of `size` [x, y, z] metres at the pose, as translucent faces and edges.
  box(pose, size, colour, { parent = this.content, opacity = 0.35, edges = true } = {}) {
    const { position, quaternion } = poseOf(pose);
    const geometry = new THREE.BoxBufferGeometry(size[0], size[1], size[2]);
    const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({
      color: colour, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
    }));
    mesh.position.copy(position);
    mesh.quaternion.copy(quaternion);
    if (edges) {
      mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
        new THREE.LineBasicMaterial({ color: colour })));
    }
    parent.add(mesh);
    this.draw();
    return mesh;
  }

  sphere(position, radius, colour, parent = this.content) {
    const mesh = new THREE.Mesh(new THREE.SphereBufferGeometry(radius, 16, 12),
      new THREE.MeshLambertMaterial({ color: colour }));
    mesh.position.copy(position);
    parent.add(mesh);
    this.draw();
    return mesh;
  }

  // The symmetry axis of an axial object (object frame, default y) as a
  // line through it and a ring about it: its spin is not observable.
  symmetryAxis(pose, axis, colour, radius = 0.05, parent = this.content) {
    const { position, quaternion } = poseOf(pose);
    const a = new THREE.Vector3(axis ? axis.x || 0 : 0, axis ? axis.y || 0 : 1, axis ? axis.z || 0 : 0);
    if (a.lengthSq() === 0) a.set(0, 1, 0);
    a.normalize().applyQuaternion(quaternion);
    const group = new THREE.Group();
    group.position.copy(position);
    const material = new THREE.LineBasicMaterial({ color: colour });
    group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints([
      a.clone().multiplyScalar(-radius * 1.5), a.clone().multiplyScalar(radius * 1.5)]), material));
    const ring = [];
    const u = new THREE.Vector3(1, 0, 0);
    if (Math.abs(u.dot(a)) > 0.9) u.set(0, 0, 1);
    const v1 = u.clone().cross(a).normalize();
    const v2 = a.clone().cross(v1).normalize();
    for (let i = 0; i <= 32; ++i) {
      const t = (i / 32) * Math.PI * 2;
      ring.push(v1.clone().multiplyScalar(Math.cos(t) * radius).addScaledVector(v2, Math.sin(t) * radius));
    }
    group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(ring), material));
    parent.add(group);
    this.draw();
    return group;
  }

  // A polyline through THREE.Vector3 points.
  line(points, colour, { parent = this.content, dashed = false, opacity = 1 } = {}) {
    const geometry = new THREE.BufferGeometry().setFromPoints(points);
    const material = dashed
      ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.04, gapSize: 0.03, transparent: opacity < 1, opacity })
      : new THREE.LineBasicMaterial({ color: colour, transparent: opacity < 1, opacity });
    const line = new THREE.Line(geometry, material);
    if (dashed) line.computeLineDistances();
    parent.add(line);
    this.draw();
    return line;
  }

  // Points: [{position: Vector3, colour}], `size` in pixels.
  points(items, size = 4, parent = this.content) {
    const positions = new Float32Array(items.length * 3);
    const colours = new Float32Array(items.length * 3);
    const c = new THREE.Color();
    items.forEach((item, i) => {
      positions.set([item.position.x, item.position.y, item.position.z], i * 3);
      c.set(item.colour);
      colours.set([c.r, c.g, c.b], i * 3);
    });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    const cloud = new THREE.Points(geometry, new THREE.PointsMaterial({
      size, sizeAttenuation: false, vertexColors: THREE.VertexColors,
    }));
    parent.add(cloud);
    this.draw();
    return cloud;
  }

  // A camera's viewing pyramid: x forward, y left, z up (docs/sim.md),
  // full angles in degrees, cut at near and far.
  frustum(cameraPose, { fovX = 30, fovY = 20, near = 0.4, far = 1.5 }, colour, parent = this.content, opacity = 1) {
    const { position, quaternion } = poseOf(cameraPose);
    const tx = Math.tan((fovX * Math.PI) / 360);
    const ty = Math.tan((fovY * Math.PI) / 360);
    const corners = (d) => [[d, d * tx, d * ty], [d, -d * tx, d * ty], [d, -d * tx, -d * ty], [d, d * tx, -d * ty]]
      .map(([x, y, z]) => new THREE.Vector3(x, y, z));
    const n = corners(near);
    const f = corners(far);
    const segments = [];
    for (let i = 0; i < 4; ++i) {
      segments.push(new THREE.Vector3(), f[i], n[i], n[(i + 1) % 4], f[i], f[(i + 1) % 4]);
    }
    const lines = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(segments),
      new THREE.LineBasicMaterial({ color: colour, transparent: opacity < 1, opacity }));
    lines.position.copy(position);
    lines.quaternion.copy(quaternion);
    parent.add(lines);
    this.draw();
    return lines;
  }

  // An occupancy map (the API's OccupancyMap with cells) as a textured
  // plane at z = 0: free light, occupied dark, unknown grey-blue.
  occupancyMap(map, parent = this.content) {
    const width = Number(map.width);
    const height = Number(map.height);
    const cells = atob(map.cells || '');
    const rgba = new Uint8Array(width * height * 4);
    for (let i = 0; i < width * height; ++i) {
      const v = i < cells.length ? cells.charCodeAt(i) : 255;
      const shade = v === 255 ? [196, 205, 216] : new Array(3).fill(Math.round(250 - (v / 100) * 210));
      rgba.set([...shade, 255], i * 4);
    }
    const texture = new THREE.DataTexture(rgba, width, height, THREE.RGBAFormat);
    texture.magFilter = THREE.NearestFilter;
    texture.needsUpdate = true;
    const resolution = Number(map.resolution);
    const plane = new THREE.Mesh(new THREE.PlaneBufferGeometry(width * resolution, height * resolution),
      new THREE.MeshBasicMaterial({ map: texture }));
    const origin = poseOf(map.origin || {});
    const group = new THREE.Group();
    group.position.copy(origin.position);
    group.quaternion.copy(origin.quaternion);
    plane.position.set((width * resolution) / 2, (height * resolution) / 2, -0.002);
    group.add(plane);
    parent.add(group);
    plane.userData.backdrop = true;
    this.draw();
    return group;
  }

  grid(size = 4, parent = this.content) {
    const grid = new THREE.GridHelper(size, size * 4, 0xb8c2cc, 0xd5dbe1);
    grid.rotation.x = Math.PI / 2;
    grid.userData.backdrop = true;
    parent.add(grid);
    this.draw();
    return grid;
  }
}

export { THREE };
