// The console's shell: the hash router (#/page/argument), the token panel
// and the status line. Each page is a module whose render(root, args)
// fills `root` and may return a function that stops what it started
// (polling, 3-D views) when another page is shown.
import { onUnauthenticated, setToken, token } from './api.js';

const pages = {
  models: () => import('./pages/models.js'),
  demonstrations: () => import('./pages/demonstrations.js'),
  recognize: () => import('./pages/recognize.js'),
  search: () => import('./pages/search.js'),
};

const root = document.getElementById('page');
const status = document.getElementById('status');
const panel = document.getElementById('token-panel');
const tokenInput = document.getElementById('token-input');
let stopCurrent = null;
let generation = 0;

function showError(error) {
  status.textContent = error ? String(error.message || error) : '';
  status.className = error ? 'status error' : 'status';
}

function showTokenPanel(reason) {
  document.getElementById('token-reason').textContent = reason;
  panel.hidden = false;
  tokenInput.focus();
}

onUnauthenticated((error) => showTokenPanel(`${error.message} Enter a token: it is kept for this tab only.`));
document.getElementById('token-button').addEventListener('click', () => {
  if (!panel.hidden) { panel.hidden = true; return; }
  showTokenPanel(token() ? 'A token is set for this tab.' : 'No token set: calls go without one.');
});
document.getElementById('token-save').addEventListener('click', () => {
  setToken(tokenInput.value.trim());
  tokenInput.value = '';
  panel.hidden = true;
  route();
});
tokenInput.addEventListener('keydown', (e) => { if (e.key === 'Enter') document.getElementById('token-save').click(); });
document.getElementById('token-clear').addEventListener('click', () => {
  setToken('');
  panel.hidden = true;
  route();
});

async function route() {
  const [name, ...args] = (location.hash.replace(/^#\/?/, '') || 'models').split('/').map(decodeURIComponent);
  const load = pages[name] || pages.models;
  const mine = ++generation;
  if (stopCurrent) { stopCurrent(); stopCurrent = null; }
  showError(null);
  document.body.dataset.ready = '';
  for (const link of document.querySelectorAll('#nav a')) link.classList.toggle('active', link.dataset.page === name);
  root.replaceChildren();
  try {
    const page = await load();
    const stop = await page.render(root, args);
    if (mine !== generation) { if (stop) stop(); return; }
    stopCurrent = stop || null;
    // The tests wait for this: the page has drawn what it loaded.
    document.body.dataset.ready = name in pages ? name : 'models';
  } catch (error) {
    if (mine === generation) showError(error);
  }
}

window.addEventListener('hashchange', route);
route();
