// The page's HTTP client of the API: one request with the API token of the
// "Connection" box, JSON in and out, and the links a job answer carries.
import { $ } from './dom.mjs';
import { show_general_error } from './errors.mjs';

// One request to the API; resolves to {status, headers, body} where body is
// parsed JSON when the answer is JSON. A body is sent as JSON, unless
// content_type is given: then it is sent as it is (an uploaded file).
// Rejects only on network failure.
export async function api(method, path, body, content_type) {
  const headers = { Accept: 'application/json, application/problem+json' };
  const token = api_token();
  if (token) headers.Authorization = `Bearer ${token}`;
  const init = { method, headers, cache: 'no-store' };
  if (body !== undefined) {
    headers['Content-Type'] = content_type || 'application/json';
    init.body = content_type ? body : JSON.stringify(body);
  }
  const response = await fetch(path, init);
  const text = await response.text();
  let parsed = text;
  const type = response.headers.get('Content-Type') || '';
  if (type.includes('json') && text) {
    try { parsed = JSON.parse(text); } catch { parsed = text; }
  }
  return { status: response.status, headers: response.headers, body: parsed };
}

export function link_href(links, name, fallback) {
  const link = links && links[name];
  if (typeof link === 'string') return link;
  if (link && typeof link.href === 'string') return link.href;
  return fallback;
}

// The token typed under "Connection", or '' (links to the API need it when
// the server was started with one).
export function api_token() {
  return $('#api-token').value.trim();
}

// Links to the API need the token when the server has one: fetch with it
// and hand the browser the bytes; without a token the link works as is.
export async function open_api_link(event) {
  const token = api_token();
  const anchor = event.currentTarget;
  if (!token || anchor.getAttribute('href') === '#') return;
  event.preventDefault();
  const response = await fetch(anchor.href, { headers: { Authorization: `Bearer ${token}` }, cache: 'no-store' });
  if (!response.ok) {
    show_general_error(`Reading ${anchor.textContent} failed (HTTP ${response.status})`);
    return;
  }
  const url = URL.createObjectURL(await response.blob());
  const temporary = document.createElement('a');
  temporary.href = url;
  if (anchor.hasAttribute('download')) temporary.download = anchor.getAttribute('download');
  else temporary.target = '_blank';
  temporary.click();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}
