// Recognize: paste or drop a query (the query file of docs/formats.md §4,
// a demonstration file's first snapshot, or a RecognizeRequest as JSON) and
// see the recognized instances in 3-D: reference poses, matched and missing
// objects, sub-scenes, confidence and coverage; or PredictPoses' cloud of
// where the missing objects should be.
import { call, listAll } from '../api.js';
import { bar, colourMap, fixed, h, objectName, panel, percent, swatch, table } from '../dom.js';
import { View3D, poseOf } from '../view3d.js';

// The request's objects from any of the accepted forms; throws naming the
// offending entry.
function queryObjects(text) {
  let doc;
  try { doc = JSON.parse(text); } catch (e) { throw new Error(`query: not JSON: ${e.message}`); }
  let objects = doc && doc.objects;
  if (!objects && doc && Array.isArray(doc.scenes)) objects = doc.scenes[0] && doc.scenes[0].snapshots && doc.scenes[0].snapshots[0] && doc.scenes[0].snapshots[0].objects;
  if (!objects && doc && Array.isArray(doc.snapshots)) objects = doc.snapshots[0] && doc.snapshots[0].objects;
  if (!Array.isArray(objects)) throw new Error('query: expected {"objects": [...]} (docs/formats.md §4), a demonstration file or a RecognizeRequest');
  return objects.map((o, i) => {
    if (!o || typeof o.type !== 'string') throw new Error(`objects[${i}].type: missing`);
    const out = { type: o.type, id: o.id === undefined ? '' : String(o.id) };
    if (o.confidence) out.confidence = o.confidence;
    if (o.pose) { out.pose = o.pose; return out; }
    const p = o.position;
    const q = o.orientation;
    if (!Array.isArray(p) || p.length !== 3) throw new Error(`objects[${i}].position: expected [x, y, z]`);
    if (!Array.isArray(q) || q.length !== 4) throw new Error(`objects[${i}].orientation: expected [w, x, y, z]`);
    out.pose = { position: { x: p[0], y: p[1], z: p[2] }, orientation: { w: q[0], x: q[1], y: q[2], z: q[3] } };
    return out;
  });
}

function flatten(instances, depth = 0, out = []) {
  for (const inst of instances || []) {
    out.push({ inst, depth });
    flatten(inst.subInstances, depth + 1, out);
  }
  return out;
}

export async function render(root) {
  const models = await listAll('ModelService/ListModels', {}, 'models');
  const input = h('textarea', { id: 'query', rows: 10, spellcheck: 'false',
    placeholder: '{"objects": [{"type": "Cup", "id": "1", "position": [x, y, z], "orientation": [w, x, y, z]}]}' });
  const file = h('input', { type: 'file', accept: '.json,application/json' });
  const drop = h('div', { class: 'drop' }, input, h('div', { class: 'row' }, h('span', { class: 'muted' }, 'paste, drop a file here, or'), file));
  const categories = h('div', { class: 'row' }, h('span', { class: 'muted' }, 'categories:'),
    models.map((m) => h('label', {}, h('input', { type: 'checkbox', value: m.name, checked: true }), m.name)));
  const minConfidence = h('input', { type: 'number', min: 0, max: 1, step: 0.05, value: 0 });
  const maxInstances = h('input', { type: 'number', min: -1, step: 1, value: 1 });
  const budget = h('input', { type: 'number', min: 1, max: 100000, step: 100, value: 1000 });
  const recognizeButton = h('button', { type: 'button', id: 'recognize' }, 'Recognize');
  const predictButton = h('button', { type: 'button', id: 'predict' }, 'Predict poses');
  const message = h('p', { class: 'muted', id: 'recognize-message' });
  const results = h('div', { id: 'results' });
  const container = h('div', { id: 'recognize-view' });
  const legend = h('div', { class: 'legend' });

  root.append(h('div', { class: 'columns' },
    panel('Query', drop, categories,
      h('div', { class: 'row' },
        h('label', {}, 'min confidence', minConfidence),
        h('label', {}, 'instances per category', maxInstances),
        h('label', {}, 'pose budget', budget)),
      h('div', { class: 'row' }, recognizeButton, predictButton), message, results),
    panel('3-D view', legend, container,
      h('p', { class: 'muted' }, 'Boxes: the query\'s objects (grey: in no instance). Large frames and spheres: reference poses, lines to the objects they matched. Points: predicted poses of missing objects.'))));

  const view = new View3D(container);
  view.grid(10);
  const layer = view.layer();

  const load = async (f) => { input.value = await f.text(); };
  file.addEventListener('change', () => file.files[0] && load(file.files[0]));
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    if (e.dataTransfer.files[0]) load(e.dataTransfer.files[0]);
  });

  const request = () => {
    const objects = queryObjects(input.value);
    const chosen = [...categories.querySelectorAll('input:checked')].map((c) => c.value);
    return { objects, categories: chosen, minConfidence: Number(minConfidence.value) || 0,
      maxInstancesPerCategory: Number(maxInstances.value) || 0 };
  };

  const show = (objects, instances, poses) => {
    view.clear(layer);
    legend.replaceChildren();
    const colour = colourMap();
    const owner = new Map();
    const rows = flatten(instances);
    // A colour per top-level instance, shared by its sub-scenes.
    let top = -1;
    const colourOf = rows.map(({ depth }) => colour(`instance ${depth === 0 ? ++top : top}`));
    rows.forEach(({ inst, depth }, row) => {
      const c = colourOf[row];
      const ref = poseOf(inst.referencePose || {});
      view.frame(inst.referencePose || {}, depth === 0 ? 0.2 : 0.12, layer);
      view.sphere(ref.position, depth === 0 ? 0.025 : 0.015, c, layer);
      for (const m of inst.matchedObjects || []) {
        const o = objects[m.inputIndex];
        if (!o) continue;
        if (depth === 0) owner.set(m.inputIndex, c);
        view.line([ref.position, poseOf(o.pose).position], c, { parent: layer, dashed: depth > 0, opacity: depth > 0 ? 0.6 : 1 });
      }
    });
    objects.forEach((o, i) => {
      view.box(o.pose, [0.05, 0.05, 0.05], owner.get(i) || '#9aa4ae', { parent: layer });
      view.frame(o.pose, 0.07, layer);
    });
    if (poses && poses.length) {
      const byType = (t) => colour(`type ${t}`);
      view.points(poses.map((p) => ({ position: poseOf(p.pose).position, colour: byType(p.object.type) })), 3, layer);
      const types = [...new Set(poses.map((p) => p.object.type))];
      legend.append(...types.map((t) => h('span', {}, swatch(byType(t)), `${t} (predicted)`)));
    }
    rows.forEach(({ inst, depth }, row) => {
      if (depth === 0) legend.append(h('span', {}, swatch(colourOf[row]), `${inst.category} ${percent(inst.confidence)}`));
    });
    view.fit();
    results.replaceChildren(rows.length ? table([
      ['instance', ({ inst, depth }) => h('span', {}, '\u00a0\u00a0'.repeat(depth), depth ? inst.ism : inst.category)],
      ['version', ({ inst }) => inst.modelVersion, 'num'],
      ['confidence', ({ inst }) => h('span', {}, fixed(inst.confidence, 3), bar(inst.confidence)), 'num'],
      ['coverage', ({ inst }) => percent(inst.coverage), 'num'],
      ['matched', ({ inst }) => (inst.matchedObjects || []).map((m) => objectName(m.modelObject)).join(', ') || '–'],
      ['missing', ({ inst }) => h('span', { class: (inst.missingObjects || []).length ? 'bad' : 'good' },
        (inst.missingObjects || []).map(objectName).join(', ') || 'none')],
    ], rows, { key: ({ inst }) => inst.ism }) : h('p', { class: 'muted' }, 'No instance recognized.'));
  };

  const run = async (predict) => {
    message.textContent = '';
    message.className = 'muted';
    let body;
    try { body = request(); } catch (e) { message.textContent = e.message; message.className = 'bad'; return; }
    recognizeButton.disabled = predictButton.disabled = true;
    const started = performance.now();
    try {
      if (predict) {
        const { minConfidence: mc, maxInstancesPerCategory: mi, ...rest } = body;
        const answer = await call('RecognitionService/PredictPoses', { ...rest, minConfidence: mc,
          maxInstancesPerCategory: mi, poseBudget: Number(budget.value) || 0 });
        show(body.objects, answer.instances, answer.poses || []);
        message.textContent = `${(answer.poses || []).length} predicted poses from ${(answer.instances || []).length} instance(s) in ${(performance.now() - started).toFixed(0)} ms`;
      } else {
        const answer = await call('RecognitionService/Recognize', body);
        show(body.objects, answer.instances, []);
        message.textContent = `${(answer.instances || []).length} instance(s) among ${body.objects.length} objects in ${(performance.now() - started).toFixed(0)} ms`;
      }
      document.body.dataset.result = predict ? 'predict' : 'recognize';
    } catch (e) {
      message.textContent = e.message;
      message.className = 'bad';
    } finally {
      recognizeButton.disabled = predictButton.disabled = false;
    }
  };
  recognizeButton.addEventListener('click', () => run(false));
  predictButton.addEventListener('click', () => run(true));
  return () => view.dispose();
}
