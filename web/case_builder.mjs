// The case builder: the form's values in, the case document (the JSON
// contract of schema/case.schema.json) and the errors found on the way out.
// Pure: no DOM. `values` maps each form control's id to its value (a string
// for inputs, selects and text areas, a boolean for check boxes);
// `values.bad_input` (optional) is the set of ids whose text the browser could
// not read as a number. form.mjs reads the values from the page; node's unit
// tests (tests/web/unit.test.mjs) call build_case with plain objects.

// The values that decide which parameter fields are shown and which parts of
// the case are built; matched against data-show-when="key:value1,value2" on
// the page's field containers.
export function form_state(values) {
  return {
    airfoil: values['airfoil-kind'],
    onset: values['onset-type'],
    draft: values['draft-on'] ? 'on' : 'off',
    'draft-type': values['draft-type'],
    reference: values['reference-kind'],
    'wind-source': values['wind-source'],
    sweep: values['sweep-type'],
    viscous: values['viscous-on'] ? 'on' : 'off',
  };
}

const text_of = (values, id) => String(values[id] ?? '');

// A number field. Empty means "not given" (the server fills its default or
// says the field is required); text that is not a number is reported at
// `pointer` before anything is sent.
export function read_number(values, id, pointer, errors) {
  if (values.bad_input && values.bad_input.has(id)) {
    errors.push({ pointer, message: 'must be a number' });
    return undefined;
  }
  const text = text_of(values, id).trim();
  if (text === '') return undefined;
  const value = Number(text);
  if (!Number.isFinite(value)) {
    errors.push({ pointer, message: 'must be a number' });
    return undefined;
  }
  return value;
}

// A comma- (or space-) separated list of numbers; an entry that is not a
// number is reported at its index (pointer/k) and kept as text.
export function read_list(values, id, pointer, errors) {
  const parts = text_of(values, id).split(/[\s,;]+/).filter((part) => part !== '');
  return parts.map((part, k) => {
    const value = Number(part);
    if (!Number.isFinite(value)) errors.push({ pointer: `${pointer}/${k}`, message: `"${part}" is not a number` });
    return Number.isFinite(value) ? value : part;
  });
}

// Sets object[key] = value unless value is undefined.
function put(object, key, value) {
  if (value !== undefined) object[key] = value;
  return object;
}

// A choice (a select's value); an empty one is left out, for the server's
// default.
const choice = (values, id) => text_of(values, id) || undefined;

// The case document for the form's values: {doc, errors}. `defaults` (id ->
// the schema's default, from schema_defaults.mjs) lets a NACA trailing edge
// that is the default stay out of the document, as the page always sent it.
export function build_case(values, defaults = {}) {
  const errors = [];
  const state = form_state(values);
  const num = (id, pointer) => read_number(values, id, pointer, errors);
  const doc = {};
  const name = text_of(values, 'case-name').trim();
  if (name) doc.name = name;

  if (state.airfoil === 'naca4') {
    doc.airfoil = { type: 'naca4', code: text_of(values, 'naca-code').trim() };
    const te = choice(values, 'naca-te');
    if (te !== undefined && te !== defaults['naca-te']) doc.airfoil.trailing_edge = te;
  } else if (state.airfoil === 'coordinates') {
    doc.airfoil = { type: 'coordinates', dat: text_of(values, 'dat-text') };
  } else {
    const cx = num('jk-center-x', '/airfoil/center/0');
    const cy = num('jk-center-y', '/airfoil/center/1');
    doc.airfoil = put({ type: 'joukowski' }, 'radius', num('jk-radius', '/airfoil/radius'));
    if (cx !== undefined || cy !== undefined) doc.airfoil.center = [cx ?? 0, cy ?? 0];
  }

  put(doc, 'panels', num('panels', '/panels'));
  put(doc, 'control_point', num('control-point', '/control_point'));
  if (state.sweep !== 'polar') put(doc, 'alpha_deg', num('alpha', '/alpha_deg'));

  if (state.onset === 'wind_field') {
    doc.onset = build_wind_onset(values, state, errors);
  } else {
    doc.onset = put({ type: state.onset }, 'speed', num('onset-speed', '/onset/speed'));
  }
  if (state.onset === 'linear_shear') {
    put(doc.onset, 'shear', num('onset-shear', '/onset/shear'));
  } else if (state.onset === 'gaussian') {
    put(doc.onset, 'amplitude', num('onset-amplitude', '/onset/amplitude'));
    put(doc.onset, 'width', num('onset-width', '/onset/width'));
  }

  if (state.draft === 'on' && state.onset !== 'wind_field') {
    const type = state['draft-type'];
    doc.draft = put({ type }, 'direction', choice(values, 'draft-direction'));
    put(doc.draft, 'speed', num('draft-speed', '/draft/speed'));
    if (type === 'linear') put(doc.draft, 'shear', num('draft-shear', '/draft/shear'));
    if (type === 'gaussian') {
      put(doc.draft, 'amplitude', num('draft-amplitude', '/draft/amplitude'));
      put(doc.draft, 'width', num('draft-width', '/draft/width'));
    }
  }

  const domain = {};
  put(domain, 'size', num('domain-size', '/domain/size'));
  put(domain, 'grid', num('domain-grid', '/domain/grid'));
  if (Object.keys(domain).length) doc.domain = domain;

  const iteration = {};
  put(iteration, 'max', num('iteration-max', '/iteration/max'));
  put(iteration, 'tolerance', num('iteration-tolerance', '/iteration/tolerance'));
  if (Object.keys(iteration).length) doc.iteration = iteration;

  // Station solves reference Cl' to V_air and Cl to the local speed: the
  // reference setting does not apply to wind fields.
  if (state.onset !== 'wind_field') {
    if (state.reference === 'fixed') {
      doc.reference = put({}, 'speed', num('reference-speed', '/reference/speed'));
    } else {
      doc.reference = 'stagnation_streamline';
    }
  }

  if (state.viscous === 'on') {
    const viscous = {};
    put(viscous, 'reynolds', num('reynolds', '/viscous/reynolds'));
    put(viscous, 'ncrit', num('ncrit', '/viscous/ncrit'));
    put(viscous, 'xtr_upper', num('xtr-upper', '/viscous/xtr_upper'));
    put(viscous, 'xtr_lower', num('xtr-lower', '/viscous/xtr_lower'));
    put(viscous, 'coupling', choice(values, 'coupling'));
    doc.viscous = viscous;
  }

  if (state.sweep === 'polar') {
    const range = {};
    put(range, 'from', num('polar-from', '/sweep/alpha_deg/from'));
    put(range, 'to', num('polar-to', '/sweep/alpha_deg/to'));
    put(range, 'step', num('polar-step', '/sweep/alpha_deg/step'));
    doc.sweep = { type: 'polar', alpha_deg: range };
  } else if (state.sweep === 'flight') {
    const x = {};
    put(x, 'from', num('flight-from', '/sweep/x/from'));
    put(x, 'to', num('flight-to', '/sweep/x/to'));
    put(x, 'count', num('flight-count', '/sweep/x/count'));
    doc.sweep = { type: 'flight', x, altitudes: read_list(values, 'flight-altitudes', '/sweep/altitudes', errors),
      compare_uniform: Boolean(values['flight-compare']) };
  } else if (values['output-field']) {
    doc.output = { field: true };
  }
  return { doc, errors };
}

// The wind_field onset: the field (built-in microburst, or a stored one by
// id), units, airspeed, chord, station (not for flights: the sweep names the
// stations), direction, interpolation and station model.
function build_wind_onset(values, state, errors) {
  const num = (id, pointer) => read_number(values, id, pointer, errors);
  const onset = { type: 'wind_field' };
  if (state['wind-source'] === 'stored') {
    const id = text_of(values, 'windfield-id');
    if (!id) errors.push({ pointer: '/onset/field/id', message: 'choose a stored wind field, or upload one' });
    onset.field = { type: 'stored', id };
  } else {
    onset.field = { type: 'microburst' };
    put(onset.field, 'radius', num('mb-radius', '/onset/field/radius'));
    put(onset.field, 'max_outflow', num('mb-max-outflow', '/onset/field/max_outflow'));
    put(onset.field, 'max_outflow_altitude', num('mb-max-altitude', '/onset/field/max_outflow_altitude'));
    put(onset.field, 'outflow_depth', num('mb-depth', '/onset/field/outflow_depth'));
    put(onset.field, 'x_center', num('mb-center', '/onset/field/x_center'));
  }
  const units = put(put({}, 'length', choice(values, 'wind-length')), 'speed', choice(values, 'wind-speed'));
  if (Object.keys(units).length) onset.units = units;
  put(onset, 'airspeed', num('airspeed', '/onset/airspeed'));
  put(onset, 'chord', num('chord', '/onset/chord'));
  if (state.sweep !== 'flight') {
    const station = {};
    put(station, 'x', num('station-x', '/onset/station/x'));
    put(station, 'altitude', num('station-altitude', '/onset/station/altitude'));
    if (Object.keys(station).length) onset.station = station;
  }
  put(onset, 'direction', choice(values, 'direction'));
  put(onset, 'interpolation', choice(values, 'interpolation'));
  put(onset, 'model', choice(values, 'station-model'));
  return onset;
}
