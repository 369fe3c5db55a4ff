// The console's only way to the server: the same POST /v1/<Service>/<Method>
// JSON API every client uses (docs/http.md), so it can show nothing a robot
// could not get. The token lives in sessionStorage: this tab only, gone
// when it closes, never in a cookie a cross-site request could carry.

const TOKEN_KEY = 'sightline.token';

export class ApiError extends Error {
  constructor(httpStatus, body) {
    super(body && body.message ? body.message : `HTTP ${httpStatus}`);
    this.httpStatus = httpStatus;
    this.status = body && body.status ? body.status : '';
  }
}

const listeners = { unauthenticated: [] };
export function onUnauthenticated(fn) { listeners.unauthenticated.push(fn); }

export function token() { return sessionStorage.getItem(TOKEN_KEY) || ''; }
export function setToken(value) {
  if (value) sessionStorage.setItem(TOKEN_KEY, value);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// One call: `method` is "Service/Method", `body` the request message.
export async function call(method, body = {}) {
  const headers = { 'Content-Type': 'application/json' };
  const secret = token();
  if (secret) headers.Authorization = `Bearer ${secret}`;
  const response = await fetch(`/v1/${method}`, {
    method: 'POST', headers, body: JSON.stringify(body), credentials: 'omit', cache: 'no-store',
  });
  const text = await response.text();
  let json = {};
  try { json = text ? JSON.parse(text) : {}; } catch { json = { message: text }; }
  if (!response.ok) {
    const error = new ApiError(response.status, json);
    if (response.status === 401) listeners.unauthenticated.forEach((fn) => fn(error));
    throw error;
  }
  return json;
}

// Every page of a listing: `field` is the repeated field of its response.
export async function listAll(method, body, field, maxItems = 5000) {
  const items = [];
  let pageToken = '';
  do {
    const page = await call(method, { ...body, pageSize: 1000, pageToken });
    items.push(...(page[field] || []));
    pageToken = page.nextPageToken || '';
  } while (pageToken && items.length < maxItems);
  return items;
}
