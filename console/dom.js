// Small DOM helpers: every text goes in through textContent, never as
// HTML, so names from the store cannot inject markup.

export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs || {})) {
    if (value === undefined || value === null || value === false) continue;
    if (key.startsWith('on')) el.addEventListener(key.slice(2), value);
    else if (key === 'class') el.className = value;
    else if (key === 'dataset') Object.assign(el.dataset, value);
    else el.setAttribute(key, value === true ? '' : value);
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    el.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return el;
}

const SVG_NS = 'http://www.w3.org/2000/svg';
export function svg(tag, attrs = {}, ...children) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [key, value] of Object.entries(attrs)) el.setAttribute(key, value);
  for (const child of children.flat()) {
    if (child === undefined || child === null) continue;
    el.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return el;
}

export function panel(title, ...children) {
  return h('section', { class: 'panel' }, title ? h('h2', {}, title) : null, ...children);
}

// A table: `columns` are [header, cell(row) => text or Node, class?].
export function table(columns, rows, { onClick, selected, key } = {}) {
  const head = h('tr', {}, columns.map(([title, , cls]) => h('th', { class: cls }, title)));
  const body = rows.map((row) => h('tr', {
    class: [onClick ? 'clickable' : '', selected && selected(row) ? 'selected' : ''].join(' ').trim() || null,
    dataset: key ? { key: key(row) } : undefined,
    onclick: onClick ? (e) => { if (!e.target.closest('a')) onClick(row); } : undefined,  // a link goes where it says
  }, columns.map(([, cell, cls]) => h('td', { class: cls }, cell(row)))));
  return h('div', { class: 'scroll' }, h('table', {}, h('thead', {}, head), h('tbody', {}, body)));
}

export function kv(pairs) {
  return h('dl', { class: 'kv' }, pairs.flatMap(([k, v]) => [h('dt', {}, k), h('dd', {}, v)]));
}

export function fixed(value, digits = 3) {
  const n = Number(value);
  return Number.isFinite(n) ? n.toFixed(digits) : '–';
}
export function percent(value) {
  const n = Number(value);
  return Number.isFinite(n) && n >= 0 ? `${(100 * n).toFixed(1)} %` : '–';
}
export function when(timestamp) {
  return timestamp ? new Date(timestamp).toLocaleString() : '–';
}
export function enumName(value, prefix) {
  const name = String(value || '').replace(prefix, '');
  return !name || name === 'UNSPECIFIED' ? '–' : name.toLowerCase().replace(/_/g, ' ');
}

export function bar(fraction) {
  const fill = h('span');
  fill.style.width = `${Math.max(0, Math.min(1, Number(fraction) || 0)) * 100}%`;
  return h('div', { class: 'bar', title: percent(fraction) }, fill);
}

// A colour per key, stable within a page, distinguishable for a dozen.
const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
  '#17becf', '#bcbd22', '#7f7f7f', '#393b79', '#ad494a', '#637939', '#8c6d31'];
export function colourMap() {
  const seen = new Map();
  return (key) => {
    if (!seen.has(key)) seen.set(key, PALETTE[seen.size % PALETTE.length]);
    return seen.get(key);
  };
}

export function swatch(colour) {
  const s = h('span', { class: 'swatch' });
  s.style.background = colour;
  return s;
}

export function objectName(o) { return o.id ? `${o.type} ${o.id}` : o.type; }
