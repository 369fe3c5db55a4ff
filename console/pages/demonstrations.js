// Demonstrations: the stored demonstrations by category, and one of them in
// 3-D: every object's trajectory over the snapshots, its frame in each, a
// box and frame for the chosen snapshot, and the symmetry axis of axially
// symmetric objects (from the demonstration's object types, else the
// category's model, which carries the server's object database).
// #/demonstrations/<id>
import { call, listAll } from '../api.js';
import { colourMap, h, objectName, panel, swatch, table, when } from '../dom.js';
import { View3D, poseOf } from '../view3d.js';

const key = (o) => `${o.type}#${o.id}`;

async function symmetries(demo) {
  const byType = new Map();
  try {
    const model = await call('ModelService/GetModel', { name: demo.category });
    for (const o of model.objects || []) byType.set(o.type, { symmetry: o.symmetry, axis: o.axis, source: 'model' });
  } catch (error) {
    if (error.httpStatus !== 404) throw error;  // a category not learned yet has no model
  }
  for (const t of demo.objectTypes || []) {
    if (t.symmetry && t.symmetry !== 'SYMMETRY_UNSPECIFIED') byType.set(t.type, { symmetry: t.symmetry, axis: t.axis, source: 'demonstration' });
  }
  return byType;
}

// #/demonstrations/<id>: one demonstration; #/demonstrations/category/<name>:
// every demonstration of the category, their snapshots one after another.
export async function render(root, [id, category]) {
  const demos = await listAll('DemonstrationService/ListDemonstrations', {}, 'demonstrations');
  const wholeCategory = id === 'category' && category;
  const counts = new Map();
  for (const d of demos) counts.set(d.category, (counts.get(d.category) || 0) + 1);
  root.append(panel('Demonstrations', demos.length ? table([
    ['category', (d) => h('a', { href: `#/demonstrations/category/${encodeURIComponent(d.category)}`,
      title: `all ${counts.get(d.category)} demonstration(s) of ${d.category}` }, d.category)],
    ['id', (d) => h('a', { href: `#/demonstrations/${encodeURIComponent(d.id)}` }, d.id)],
    ['snapshots', (d) => d.snapshotCount, 'num'],
    ['objects', (d) => d.objectCount, 'num'],
    ['source', (d) => d.source || '–'],
    ['uploaded', (d) => when(d.createdAt)],
  ], demos, {
    onClick: (d) => { location.hash = `#/demonstrations/${encodeURIComponent(d.id)}`; },
    selected: (d) => (wholeCategory ? d.category === category : d.id === (id || demos[0].id)),
    key: (d) => d.id,
  }) : h('p', { class: 'muted' }, 'No demonstrations yet (sightline upload FILE.json).')));
  if (!demos.length) return null;

  const chosen = wholeCategory ? demos.filter((d) => d.category === category) : [{ id: id || demos[0].id }];
  if (!chosen.length) throw new Error(`category: no demonstration of '${category}'`);
  const loaded = await Promise.all(chosen.map((d) => call('DemonstrationService/GetDemonstration',
    { id: d.id, includeSnapshots: true })));
  const demo = { ...loaded[0], objectTypes: loaded.flatMap((d) => d.objectTypes || []),
    snapshots: loaded.flatMap((d) => d.snapshots || []) };
  const symmetry = await symmetries(demo);
  const snapshots = demo.snapshots || [];
  const colour = colourMap();
  const tracks = new Map();
  snapshots.forEach((s, i) => {
    for (const o of s.objects || []) {
      if (!tracks.has(key(o))) tracks.set(key(o), { object: o, poses: [] });
      tracks.get(key(o)).poses.push({ index: i, pose: o.pose });
    }
  });
  for (const k of tracks.keys()) colour(k);

  const container = h('div', { id: 'demo-view' });
  const slider = h('input', { type: 'range', min: 0, max: Math.max(0, snapshots.length - 1), value: 0, 'aria-label': 'snapshot' });
  const label = h('span', { class: 'muted' });
  const showAll = h('input', { type: 'checkbox', checked: true });
  const legend = h('div', { class: 'legend' }, [...tracks.values()].map(({ object }) => {
    const s = symmetry.get(object.type);
    const axial = s && (s.symmetry === 'SYMMETRY_AXIAL' || s.symmetry === 'SYMMETRY_SPHERICAL');
    return h('span', { dataset: { object: key(object) } }, swatch(colour(key(object))), objectName(object),
      axial ? h('span', { class: 'tag axial', title: `from the ${s.source}` }, ' axial') : null);
  }));
  root.append(panel(wholeCategory ? `${demo.category}: ${loaded.length} demonstration(s)` : `${demo.category}: ${demo.id}`,
    h('p', { class: 'muted', id: 'demo-summary' }, `${snapshots.length} snapshots of ${tracks.size} objects · ${demo.source || ''}`),
    h('div', { class: 'row' }, h('label', {}, 'snapshot', slider), label,
      h('label', {}, showAll, 'trajectories and every snapshot\'s frames')),
    legend, container,
    h('p', { class: 'muted' }, 'Lines: each object\'s trajectory over the snapshots. Boxes and long axes (x red, y green, z blue): the chosen snapshot. Rings: the symmetry axis of axially symmetric objects.')));

  const view = new View3D(container);
  view.grid(10);
  const history = view.layer();
  const current = view.layer();
  for (const [k, track] of tracks) {
    view.line(track.poses.map((p) => poseOf(p.pose).position), colour(k), { parent: history, opacity: 0.8 });
    for (const p of track.poses) view.frame(p.pose, 0.03, history, 0.5);
  }
  const drawSnapshot = (i) => {
    view.clear(current);
    label.textContent = `${i + 1} of ${snapshots.length}`;
    for (const o of (snapshots[i] && snapshots[i].objects) || []) {
      view.box(o.pose, [0.05, 0.05, 0.05], colour(key(o)), { parent: current });
      view.frame(o.pose, 0.1, current);
      const s = symmetry.get(o.type);
      if (s && s.symmetry === 'SYMMETRY_AXIAL') view.symmetryAxis(o.pose, s.axis, '#9a6700', 0.07, current);
    }
  };
  slider.addEventListener('input', () => drawSnapshot(Number(slider.value)));
  showAll.addEventListener('change', () => { history.visible = showAll.checked; view.draw(); });
  drawSnapshot(0);
  view.fit();
  return () => view.dispose();
}
