// Models: every model's newest version with its learning summary; one
// version's relation topology (a graph) and ISM tree; two versions side by
// side. #/models/<name>/<version>[/<other version>]
import { call, listAll } from '../api.js';
import { enumName, fixed, h, kv, objectName, panel, percent, svg, table, when } from '../dom.js';

const refKey = (r) => `${r.type}#${r.id}`;
const edgeKey = (rel) => [refKey(rel.a), refKey(rel.b)].sort().join(' — ');

// The learning summary as label/value pairs; the topology search's own
// figures say "not measured" (-1) or "–" for strategies without a search.
function summaryRows(m) {
  const s = m.summary || {};
  const searched = Number(s.evaluations) > 0;
  const measured = (v, f) => (Number(v) < 0 ? 'not measured' : f(v));
  const ifSearched = (v) => (searched ? v : '–');
  return [
    ['strategy', enumName(s.strategy, 'TOPOLOGY_STRATEGY_')],
    ['optimizer', enumName(s.optimizer, 'OPTIMIZER_')],
    ['snapshots', s.snapshotCount],
    ['objects', s.objectCount],
    ['relations', s.relationCount],
    ['ISMs', s.ismCount],
    ['tree height', s.treeHeight],
    ['stored relation poses', s.storedRelationPoses],
    ['false positives', measured(s.falsePositiveRate, percent)],
    ['false negatives', measured(s.falseNegativeRate, percent)],
    ['recognition', measured(s.meanRecognitionUs, (v) => `${fixed(v, 1)} µs`)],
    ['test set', ifSearched(`${s.testValid} valid / ${s.testInvalid} invalid`)],
    ['topologies evaluated', ifSearched(s.evaluations)],
    ['search moves', ifSearched(s.iterations)],
    ['learning took', `${fixed(s.durationS, 3)} s${searched ? ` (search ${fixed(s.searchS, 3)} s)` : ''}`],
    ['termination', s.termination || '–'],
  ];
}

// The relation topology: objects on a circle, a line per related pair.
// With `other`, pairs only in this version are green, only in the other red.
function topologyGraph(model, other) {
  const objects = model.objects || [];
  const size = 420;
  const c = size / 2;
  const r = size / 2 - 70;
  const at = new Map(objects.map((o, i) => {
    const t = (2 * Math.PI * i) / Math.max(objects.length, 1) - Math.PI / 2;
    return [refKey(o), { x: c + r * Math.cos(t), y: c + r * Math.sin(t), o, t }];
  }));
  const mine = new Set((model.topology || []).map(edgeKey));
  const theirs = other ? new Set((other.topology || []).map(edgeKey)) : mine;
  const edges = [];
  const pairs = new Map();
  for (const rel of [...(model.topology || []), ...((other && other.topology) || [])]) pairs.set(edgeKey(rel), rel);
  for (const [key, rel] of pairs) {
    const a = at.get(refKey(rel.a));
    const b = at.get(refKey(rel.b));
    if (!a || !b) continue;
    const inMine = mine.has(key);
    const inTheirs = theirs.has(key);
    const cls = inMine && inTheirs ? 'both' : inMine ? 'added' : 'removed';
    const colour = { both: '#57606a', added: '#1a7f37', removed: '#cf222e' }[cls];
    edges.push(svg('line', {
      x1: a.x, y1: a.y, x2: b.x, y2: b.y, stroke: colour, 'stroke-width': cls === 'both' ? 2 : 3,
      'stroke-dasharray': cls === 'removed' ? '6 4' : 'none', 'data-edge': key, 'data-diff': cls,
    }, svg('title', {}, key)));
  }
  const nodes = [...at.values()].map(({ x, y, o, t }) => {
    const axial = o.symmetry === 'SYMMETRY_AXIAL' || o.symmetry === 'SYMMETRY_SPHERICAL';
    const lx = x + 16 * Math.cos(t);
    const ly = y + 16 * Math.sin(t);
    return svg('g', { 'data-object': refKey(o) },
      svg('circle', { cx: x, cy: y, r: 9, fill: axial ? '#fff1e5' : '#ddf4ff', stroke: '#1f6feb', 'stroke-width': 1.5 }),
      axial ? svg('circle', { cx: x, cy: y, r: 4, fill: 'none', stroke: '#9a6700' }) : null,
      svg('text', { x: lx, y: ly + 4, 'text-anchor': Math.cos(t) > 0.2 ? 'start' : Math.cos(t) < -0.2 ? 'end' : 'middle' },
        objectName(o)));
  });
  return svg('svg', { class: 'graph', viewBox: `0 0 ${size} ${size}`, role: 'img',
    'aria-label': `relation topology of ${model.name} version ${model.version}` }, edges, nodes);
}

// The ISM tree from the root: each ISM with its reference and members.
function ismTree(model) {
  const isms = model.isms || [];
  const objects = model.objects || [];
  const name = (i) => (objects[i] ? objectName(objects[i]) : `object ${i}`);
  const poses = (m) => h('span', { class: 'muted' }, ` · ${m.relationCount} relation poses`);
  // `via`: the member of the parent ISM this sub-scene is.
  const node = (index, depth, via) => {
    const ism = isms[index];
    if (!ism || depth > 16) return h('li', {}, 'ISM ?');  // a cycle: the store checks models, but be safe
    const members = (ism.members || []).map((m) => (m.subIsm !== undefined
      ? node(m.subIsm, depth + 1, m)
      : h('li', { class: 'leaf' }, name(m.object), poses(m))));
    return h('li', { dataset: { ism: ism.name } },
      h('span', { class: 'tag ism' }, ism.name), ' reference ', h('b', {}, name(ism.referenceObject)),
      ism.anchorObject >= 0 ? h('span', { class: 'muted' }, ` (anchor ${name(ism.anchorObject)})`) : null,
      h('span', { class: 'muted' }, ` · ${ism.leafCount} leaf slots`), via ? poses(via) : null,
      h('ul', {}, members));
  };
  return isms.length ? h('ul', { class: 'tree' }, node(0, 0, null)) : h('p', { class: 'muted' }, 'no ISMs');
}

function compareTable(a, b) {
  const ra = summaryRows(a);
  const rb = summaryRows(b);
  const rows = ra.map(([k, va], i) => ({ k, va: String(va), vb: String(rb[i][1]) }));
  const ea = new Set((a.topology || []).map(edgeKey));
  const eb = new Set((b.topology || []).map(edgeKey));
  rows.push({ k: 'relations only here', va: [...ea].filter((e) => !eb.has(e)).join(', ') || '–',
    vb: [...eb].filter((e) => !ea.has(e)).join(', ') || '–' });
  return table([
    ['', (r) => r.k],
    [`version ${a.version}`, (r) => r.va],
    [`version ${b.version}`, (r) => h('span', { class: r.va !== r.vb ? 'warn' : '' }, r.vb)],
  ], rows);
}

export async function render(root, [name, version, otherVersion]) {
  const models = await listAll('ModelService/ListModels', {}, 'models');
  const list = panel('Models',
    models.length ? table([
      ['name', (m) => h('a', { href: `#/models/${encodeURIComponent(m.name)}` }, m.name)],
      ['version', (m) => m.version, 'num'],
      ['objects', (m) => (m.objects || []).length, 'num'],
      ['strategy', (m) => enumName(m.summary && m.summary.strategy, 'TOPOLOGY_STRATEGY_')],
      ['relations', (m) => m.summary && m.summary.relationCount, 'num'],
      ['height', (m) => m.summary && m.summary.treeHeight, 'num'],
      ['false pos.', (m) => (m.summary && m.summary.falsePositiveRate >= 0 ? percent(m.summary.falsePositiveRate) : '–'), 'num'],
      ['learned', (m) => when(m.createdAt)],
    ], models, {
      onClick: (m) => { location.hash = `#/models/${encodeURIComponent(m.name)}`; },
      selected: (m) => m.name === (name || models[0].name),
      key: (m) => m.name,
    }) : h('p', { class: 'muted' }, 'No models yet: upload demonstrations and learn one (docs/cli.md).'));
  root.append(list);
  if (!models.length) return null;

  const chosen = name || models[0].name;
  const versions = await listAll('ModelService/ListModels', { name: chosen }, 'models');
  versions.sort((x, y) => Number(y.version) - Number(x.version));
  const v = version || (versions[0] && versions[0].version);
  const model = await call('ModelService/GetModel', { name: chosen, version: v });
  const other = otherVersion ? await call('ModelService/GetModel', { name: chosen, version: otherVersion }) : null;

  const pick = (current, onChange, allowNone) => h('select', { onchange: (e) => onChange(e.target.value) },
    allowNone ? h('option', { value: '' }, '—') : null,
    versions.map((x) => h('option', { value: x.version, selected: String(x.version) === String(current) }, `version ${x.version}`)));
  const go = (a, b) => { location.hash = `#/models/${encodeURIComponent(chosen)}/${a}${b ? `/${b}` : ''}`; };

  const detail = panel(`${model.name} version ${model.version}`,
    h('div', { class: 'row' },
      h('label', {}, 'version', pick(model.version, (x) => go(x, otherVersion))),
      h('label', {}, 'compare with', pick(otherVersion || '', (x) => go(model.version, x), true)),
      h('span', { class: 'muted' }, `${versions.length} version(s) · learned ${when(model.createdAt)} · from ${(model.demonstrationIds || []).length} demonstration(s)`)),
    model.damage ? h('p', { class: 'bad' }, `damaged: ${model.damage}`) : null,
    h('div', { class: 'columns' },
      h('div', {},
        h('h3', {}, other ? `Topology: version ${model.version} against ${other.version}` : 'Relation topology'),
        topologyGraph(model, other),
        other ? h('p', { class: 'legend' }, h('span', { class: 'good' }, '— only in this version'), ' ',
          h('span', { class: 'bad' }, '- - only in the other'), ' ', h('span', { class: 'muted' }, '— both')) : null,
        h('p', { class: 'muted' }, 'Rings: axially symmetric objects (their spin about the axis is not observed).')),
      h('div', {},
        h('h3', {}, 'ISM tree'), ismTree(model),
        h('h3', {}, 'Learning summary'), kv(summaryRows(model)),
        model.summary && model.summary.briefReport ? h('p', { class: 'muted' }, model.summary.briefReport) : null)));
  root.append(detail);
  if (other) root.append(panel(`Version ${model.version} and version ${other.version}`, compareTable(model, other)));
  return null;
}
