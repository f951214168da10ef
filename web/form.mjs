// The case form on the page: reads its controls into plain values for the
// case builder (case_builder.mjs), shows the fields the chosen types need,
// keeps wind-field units consistent, and fills the fields whose defaults the
// contract owns from the JSON Schema the server publishes (GET
// /v1/schema/case): every control marked data-default="schema" takes the
// schema's default for its data-pointer, so index.html repeats none of them.
// The other starting values in index.html (NACA 2412 at 4°, the shear and
// jet of the examples, the seed's flight in ft) are the page's example case:
// the contract has no default for them.
import { $, $$ } from './dom.mjs';
import { build_case as build_case_of, form_state as form_state_of } from './case_builder.mjs';
import { schema_default, control_value } from './schema_defaults.mjs';
import { length_factor, speed_factor } from './fields.mjs';

export const WIND_FIELD_DEFAULT_SIZE = '50';  // the domain with a wind-field onset (the seed's square; schema text)
const JOUKOWSKI_SYMMETRIC = [-0.092376, 0, 1.092376];  // the seed's symmetric section (centre x, y, radius)

// id -> the schema's default, as the control holds it (filled by load_schema_defaults).
export const schema_defaults = {};

// Every control of the form as {id: value}: text for inputs, selects and
// text areas, true/false for check boxes; bad_input names the number inputs
// whose text the browser could not read.
export function read_values() {
  const values = { bad_input: new Set() };
  for (const element of $$('#case-form input[id], #case-form select[id], #case-form textarea[id]')) {
    if (element.type === 'file' || element.type === 'password') continue;
    values[element.id] = element.type === 'checkbox' ? element.checked : element.value;
    if (element.validity && element.validity.badInput) values.bad_input.add(element.id);
  }
  return values;
}

export function form_state() {
  return form_state_of(read_values());
}

// The case document for the form as it is now: {doc, errors}.
export function build_case() {
  return build_case_of(read_values(), schema_defaults);
}

// Sets a control's reset value (the Defaults button is a form reset, which
// restores it) and, unless keep_edits says to leave what is there, its value.
function set_default(element, value, keep_edits) {
  if (element.type === 'checkbox') {
    element.defaultChecked = Boolean(value);
    if (!keep_edits) element.checked = Boolean(value);
  } else if (element.tagName === 'SELECT') {
    for (const option of element.options) option.defaultSelected = option.value === value;
    if (!keep_edits) element.value = value;
  } else {
    element.defaultValue = value;
    if (!keep_edits || element.value.trim() === '') element.value = value;
  }
}

// Fetches the case schema and fills every data-default="schema" control
// with its default. Resolves to the number of controls filled; on failure
// the controls stay empty, and an empty field is left out of the case, which
// the server then fills with the same default. keep_edits (a second try,
// e.g. once an API token is given) fills only the empty inputs.
export async function load_schema_defaults(fetch_schema, keep_edits = false) {
  const schema = await fetch_schema();
  let filled = 0;
  for (const element of $$('[data-default="schema"]')) {
    const value = control_value(schema_default(schema, element.dataset.pointer));
    if (value === undefined) continue;
    schema_defaults[element.id] = value;
    set_default(element, value, keep_edits);
    filled += 1;
  }
  return filled;
}

export function update_visibility() {
  // A flight needs a wind field: offer it only then.
  const flight = $('#sweep-type option[value="flight"]');
  flight.disabled = $('#onset-type').value !== 'wind_field';
  if (flight.disabled && $('#sweep-type').value === 'flight') $('#sweep-type').value = 'none';
  const state = form_state();
  for (const element of $$('[data-show-when]')) {
    const [key, values] = element.dataset.showWhen.split(':');
    element.hidden = !values.split(',').includes(state[key]);
  }
  update_unit_labels();
}

// The unit names shown in labels, and the greyed defaults of the empty
// microburst inputs, follow the chosen units.
function update_unit_labels() {
  const units = { length: $('#wind-length').value, speed: $('#wind-speed').value };
  for (const span of $$('[data-unit]')) span.textContent = units[span.dataset.unit];
  for (const input of $$('input[data-default-si]')) {
    const factor = input.dataset.unitKind === 'speed' ? speed_factor(units.speed) : length_factor(units.length);
    input.placeholder = String(Number((Number(input.dataset.defaultSi) / factor).toPrecision(6)));
  }
}

// Changing a unit converts the values already entered, so the physical
// case stays the same (6 significant digits).
export function convert_units(kind, from, to) {
  const factor_of = kind === 'speed' ? speed_factor : length_factor;
  const factor = factor_of(from) / factor_of(to);
  if (!(factor > 0) || factor === 1) return;
  const convert = (text) => {
    const value = Number(text.trim());
    return text.trim() === '' || !Number.isFinite(value) ? text : String(Number((value * factor).toPrecision(6)));
  };
  for (const input of $$(`input[data-unit-kind="${kind}"]`)) input.value = convert(input.value);
  if (kind === 'length') {
    for (const input of $$('input[data-unit-kind="length-list"]')) {
      input.value = input.value.split(',').map((part) => convert(part)).join(', ');
    }
  }
}

// The seed's 50-chord square is the default domain with a wind field; swap
// the size when the onset type changes and the size is still the default.
export function apply_domain_default(onset_type) {
  const size = $('#domain-size');
  const solver_default = size.defaultValue;
  if (onset_type === 'wind_field' && size.value === solver_default) size.value = WIND_FIELD_DEFAULT_SIZE;
  if (onset_type !== 'wind_field' && size.value === WIND_FIELD_DEFAULT_SIZE && solver_default) size.value = solver_default;
}

// The circle of the chosen Joukowski section: the seed's symmetric one, or
// the contract's default (cambered) circle.
export function apply_joukowski_preset() {
  const kind = $('#airfoil-kind').value;
  const ids = ['jk-center-x', 'jk-center-y', 'jk-radius'];
  if (kind === 'joukowski-symmetric') {
    ids.forEach((id, k) => { document.getElementById(id).value = String(JOUKOWSKI_SYMMETRIC[k]); });
  } else if (kind === 'joukowski-cambered') {
    for (const id of ids) {
      if (schema_defaults[id] !== undefined) document.getElementById(id).value = schema_defaults[id];
    }
  }
}
