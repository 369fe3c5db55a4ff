// Environments and searches: the stored occupancy maps, and a search
// session followed live while a robot (e.g. sightline-sim) runs it: the
// robot, the views it took with their frustums, the last predictions and
// the objects found, redrawn whenever the session's revision changes.
// #/search/<environment>, #/search/session/<session id>
import { call, listAll } from '../api.js';
import { colourMap, enumName, fixed, h, kv, objectName, panel, swatch, table, when } from '../dom.js';
import { View3D, poseOf, THREE } from '../view3d.js';

const POLL_MS = 400;

function cameraOf(session) {
  const c = session.camera || {};
  return { fovX: c.fovXDeg || 30, fovY: c.fovYDeg || 20, near: c.near || 0.4, far: c.far || 1.5 };
}

function drawRobot(view, robot, parent) {
  const yaw = ((robot.yawDeg || 0) * Math.PI) / 180;
  const pose = { position: { x: robot.x || 0, y: robot.y || 0, z: 0.15 },
    orientation: { w: Math.cos(yaw / 2), x: 0, y: 0, z: Math.sin(yaw / 2) } };
  view.box(pose, [0.5, 0.4, 0.3], '#1f6feb', { parent, opacity: 0.6 });
  const from = new THREE.Vector3(robot.x || 0, robot.y || 0, 0.32);
  view.line([from, from.clone().add(new THREE.Vector3(Math.cos(yaw) * 0.45, Math.sin(yaw) * 0.45, 0))], '#0d1b2a', { parent });
}

async function mapOf(name, version) {
  return call('EnvironmentService/GetEnvironment', { name, version: version || 0, includeCells: true });
}

async function sessionView(root, id) {
  const info = h('div', { id: 'session-info' });
  const pollError = h('p', { class: 'bad', hidden: true });
  const found = h('div', { id: 'session-found' });
  const container = h('div', { id: 'search-view' });
  const legend = h('div', { class: 'legend' });
  root.append(h('div', { class: 'columns' },
    panel(`Search session ${id}`, pollError, info, h('h3', {}, 'Found objects'), found),
    panel('3-D view', legend, container, h('p', { class: 'muted' },
      'Blue box: the robot. Orange: the newest view\'s frustum, grey: earlier ones; the dashed line is the robot\'s path. Points: the last prediction. Boxes and frames: objects found.'))));
  let session = await call('SearchService/GetSearch', { sessionId: id });
  const env = await mapOf(session.environment, session.environmentVersion);
  const view = new View3D(container);
  const map = view.occupancyMap(env.map);
  const live = view.layer();
  let shown = null;
  let fitted = false;

  const draw = () => {
    view.clear(live);
    const colour = colourMap();
    const views = session.searchedViews || [];
    const camera = cameraOf(session);
    views.forEach((v, i) => view.frustum(v.cameraPose || {}, camera, i === views.length - 1 ? '#ff7f0e' : '#8c959f', live,
      i === views.length - 1 ? 1 : 0.5));
    if (views.length > 1) {
      view.line(views.map((v) => new THREE.Vector3((v.robot && v.robot.x) || 0, (v.robot && v.robot.y) || 0, 0.02)),
        '#1f6feb', { parent: live, dashed: true });
    }
    drawRobot(view, session.robot || {}, live);
    const predictions = session.predictions || [];
    if (predictions.length) {
      view.points(predictions.map((p) => ({ position: poseOf(p.pose).position, colour: colour(p.object.type) })), 3, live);
    }
    for (const o of session.foundObjects || []) {
      view.box(o.pose, [0.06, 0.06, 0.06], colour(o.type), { parent: live, opacity: 0.8 });
      view.frame(o.pose, 0.1, live);
    }
    legend.replaceChildren(...[...new Set([...predictions.map((p) => p.object.type),
      ...(session.foundObjects || []).map((o) => o.type)])].map((t) => h('span', {}, swatch(colour(t)), t)));
    if (!fitted) {
      view.fit(new THREE.Box3().setFromObject(map));
      view.orbit.elevation = 1.0;
      fitted = true;
    }
    const instances = session.instances || [];
    info.replaceChildren(kv([
      ['state', h('b', { class: session.state === 'SEARCH_COMPLETE' ? 'good' : '' }, enumName(session.state, 'SEARCH_'))],
      ['sought', (session.categories || []).join(', ')],
      ['environment', `${session.environment} version ${session.environmentVersion}`],
      ['revision', session.revision],
      ['views taken', views.length],
      ['views asked for', session.viewsRequested],
      ['objects found', (session.foundObjects || []).length],
      ['predicted poses', predictions.length],
      ['robot', `(${fixed(session.robot && session.robot.x, 2)}, ${fixed(session.robot && session.robot.y, 2)}) m, yaw ${fixed(session.robot && session.robot.yawDeg, 0)}°`],
      ['updated', when(session.updatedAt)],
      ...instances.map((i) => [i.category, `${fixed(i.confidence, 2)} confidence, missing ${(i.missingObjects || []).map(objectName).join(', ') || 'none'}`]),
    ]));
    found.replaceChildren(table([
      ['object', (o) => objectName(o)],
      ['x', (o) => fixed(o.pose.position.x, 2), 'num'],
      ['y', (o) => fixed(o.pose.position.y, 2), 'num'],
      ['z', (o) => fixed(o.pose.position.z, 2), 'num'],
    ], session.foundObjects || []));
    document.body.dataset.searchRevision = session.revision;
    document.body.dataset.searchViews = views.length;
    document.body.dataset.searchState = session.state;
  };
  draw();
  shown = session.revision;

  let stopped = false;
  let timer = null;
  const poll = async () => {
    if (stopped) return;
    try {
      session = await call('SearchService/GetSearch', { sessionId: id });
      if (session.revision !== shown) { shown = session.revision; draw(); }
      pollError.hidden = true;
    } catch (error) {
      // Kept polling: a replica restarting or a lost connection passes.
      pollError.textContent = `${error.message} (retrying)`;
      pollError.hidden = false;
    }
    // A session that is no longer active does not change again.
    if (!stopped && session.state === 'SEARCH_ACTIVE') timer = setTimeout(poll, POLL_MS);
  };
  timer = setTimeout(poll, POLL_MS);
  return () => { stopped = true; clearTimeout(timer); view.dispose(); };
}

export async function render(root, args) {
  if (args[0] === 'session' && args[1]) return sessionView(root, args[1]);
  const envs = await listAll('EnvironmentService/ListEnvironments', {}, 'environments');
  const sessionInput = h('input', { type: 'text', id: 'session-id', placeholder: 'session id', spellcheck: 'false' });
  const watch = () => { if (sessionInput.value.trim()) location.hash = `#/search/session/${encodeURIComponent(sessionInput.value.trim())}`; };
  sessionInput.addEventListener('keydown', (e) => { if (e.key === 'Enter') watch(); });
  root.append(panel('Follow a search session',
    h('p', { class: 'muted' }, 'A robot\'s session id (sightline-sim prints it in its summary; StartSearch returns it). The view follows the session while it is active.'),
    h('div', { class: 'row' }, sessionInput, h('button', { type: 'button', onclick: watch }, 'Follow'))));
  const chosen = args[0] || (envs[0] && envs[0].name);
  root.append(panel('Environments', envs.length ? table([
    ['name', (e) => h('a', { href: `#/search/${encodeURIComponent(e.name)}` }, e.name)],
    ['version', (e) => e.version, 'num'],
    ['cells', (e) => `${e.map.width} × ${e.map.height}`, 'num'],
    ['resolution', (e) => `${fixed(e.map.resolution, 3)} m`, 'num'],
    ['size', (e) => `${fixed(e.map.width * e.map.resolution, 2)} × ${fixed(e.map.height * e.map.resolution, 2)} m`, 'num'],
    ['stored', (e) => when(e.createdAt)],
  ], envs, {
    onClick: (e) => { location.hash = `#/search/${encodeURIComponent(e.name)}`; },
    selected: (e) => e.name === chosen,
    key: (e) => e.name,
  }) : h('p', { class: 'muted' }, 'No environments yet (sightline put-env MAP.json).')));
  if (!chosen) return null;
  const env = await mapOf(chosen, 0);
  const container = h('div', { id: 'map-view' });
  root.append(panel(`${env.name} version ${env.version}`, container,
    h('p', { class: 'muted' }, 'Light: free, dark: occupied, blue-grey: unknown.')));
  const view = new View3D(container);
  view.occupancyMap(env.map);
  view.fit();
  view.orbit.elevation = 1.2;
  view.draw();
  return () => view.dispose();
}
