// Errors on the page: a problem+json answer's field errors placed beside the
// inputs they name (each input and error element carries data-pointer, the
// JSON pointer of its case field), everything else in the general area.
import { $, $$ } from './dom.mjs';

export function clear_errors() {
  for (const element of $$('.field-error')) {
    element.hidden = true;
    element.textContent = '';
  }
  for (const input of $$('[aria-invalid="true"]')) input.removeAttribute('aria-invalid');
  const general = $('#general-error');
  general.hidden = true;
  general.textContent = '';
}

export function clear_field_error(input) {
  const pointer = input.dataset.pointer;
  if (pointer === undefined) return;
  input.removeAttribute('aria-invalid');
  for (const element of $$('.field-error')) {
    if (element.dataset.pointer === pointer) {
      element.hidden = true;
      element.textContent = '';
    }
  }
}

// The visible error element for a JSON pointer: the one with exactly that
// pointer, or else the nearest ancestor pointer that has one
// ("/airfoil/points/3" lands on "/airfoil/points" or "/airfoil").
function error_element_for(pointer) {
  let candidate = pointer;
  while (candidate !== '') {
    const element = $$('.field-error').find((e) => e.dataset.pointer === candidate &&
      e.parentElement && !e.parentElement.closest('[hidden]'));
    if (element) return { element, matched: candidate };
    candidate = candidate.slice(0, candidate.lastIndexOf('/'));
  }
  return null;
}

function normalise_pointer(pointer) {
  let p = String(pointer ?? '');
  if (p.startsWith('#')) p = p.slice(1);
  if (p === '/') p = '';
  if (p !== '' && !p.startsWith('/')) p = '/' + p;
  return p;
}

// Puts each {pointer, message} next to its field; returns those that fit
// no field, for the general error area.
export function show_field_errors(errors) {
  const unplaced = [];
  let first_input = null;
  for (const error of errors) {
    const pointer = normalise_pointer(error.pointer);
    const message = String(error.message ?? error.detail ?? 'is invalid');
    const target = pointer === '' ? null : error_element_for(pointer);
    if (!target) {
      unplaced.push(pointer ? `${pointer}: ${message}` : message);
      continue;
    }
    const rest = pointer.slice(target.matched.length + 1);
    const line = document.createElement('span');
    line.textContent = rest ? `${rest}: ${message}` : message;
    if (target.element.childNodes.length) target.element.append(document.createElement('br'));
    target.element.append(line);
    target.element.hidden = false;
    const input = $$('[data-pointer]:not(.field-error)').find((e) => e.dataset.pointer === target.matched);
    if (input) {
      input.setAttribute('aria-invalid', 'true');
      first_input = first_input || input;
    }
  }
  if (first_input) first_input.focus({ preventScroll: false });
  return unplaced;
}

export function show_general_error(title, lines = []) {
  const general = $('#general-error');
  general.textContent = '';
  const heading = document.createElement('strong');
  heading.textContent = title;
  general.append(heading);
  if (lines.length) {
    const list = document.createElement('ul');
    for (const text of lines) {
      const item = document.createElement('li');
      item.textContent = text;
      list.append(item);
    }
    general.append(list);
  }
  general.hidden = false;
}

// Shows an unsuccessful API answer: field errors of a problem+json body
// beside their inputs, everything else in the general area.
export function show_problem(response, what) {
  const body = response.body && typeof response.body === 'object' ? response.body : {};
  const field_errors = Array.isArray(body.errors) ? body.errors : [];
  const unplaced = show_field_errors(field_errors);
  if (response.status === 401) {
    show_general_error('This server needs an API token: enter it under "Connection".', unplaced);
    return;
  }
  if (unplaced.length || field_errors.length === 0) {
    const title = body.title || `${what} failed (HTTP ${response.status})`;
    const lines = [];
    if (body.detail) lines.push(String(body.detail));
    else if (typeof response.body === 'string' && response.body.trim()) lines.push(response.body.trim().slice(0, 300));
    show_general_error(title, lines.concat(unplaced));
  }
}
export function error_text(error) {
  if (!error) return '';
  if (typeof error === 'string') return error;
  return String(error.message || error.detail || error.title || JSON.stringify(error));
}
