'use strict';
// The interactive study report (written by `trunkfes study` into report/ of a results folder;
// src/report/interactive_report.hpp says what each file holds). report/study.js calls
// trunkfesStudy with the study's data; report/case_NN.js calls trunkfesCaseTable with the case
// table's own CSV text, loaded when a case is first shown. Every number shown comes from that
// text unchanged, so the page shows the digits case_NN.csv has.

let study = null;
const tables = {};   // case id -> parsed case table
const waiting = {};  // case id -> callbacks for the loading table

function trunkfesStudy(data) { study = data; }

function trunkfesCaseTable(id, text) {
  tables[id] = parseCaseTable(text);
  for (const resolve of waiting[id] || []) resolve(tables[id]);
  delete waiting[id];
}

// report/hand_force_case_NN.js calls this with hand_force/case_NN_sagittal.csv's text: each grid
// posture's polygon of hand forces held (forward, up; N), its vertices counter-clockwise.
const polygons = {};        // case id -> "pitch,roll" -> [[forward, up], ...]
const polygonWaiting = {};  // case id -> callbacks
function trunkfesHandForce(id, text) {
  const byPosture = {};
  for (const line of text.split('\n').slice(1)) {
    if (!line) continue;
    const c = line.split(',');
    const key = c[1] + ',' + c[2];
    (byPosture[key] = byPosture[key] || []).push([Number(c[4]), Number(c[5])]);
  }
  polygons[id] = byPosture;
  for (const resolve of polygonWaiting[id] || []) resolve(byPosture);
  delete polygonWaiting[id];
}

function loadPolygons(id) {
  if (polygons[id]) return Promise.resolve(polygons[id]);
  return new Promise((resolve, reject) => {
    if (polygonWaiting[id]) { polygonWaiting[id].push(resolve); return; }
    polygonWaiting[id] = [resolve];
    const s = document.createElement('script');
    s.src = caseInfo(id).hand_force_data;
    s.onerror = () => reject(new Error('cannot load ' + s.src));
    document.head.appendChild(s);
  });
}

// The columns of a case table (docs/commands.md, "trunkfes study"), by their header names.
function parseCaseTable(text) {
  const lines = text.split('\n').filter((l) => l.length > 0);
  const header = lines[0].split(',');
  const group = (prefix) => header.map((h, i) => ({ name: h.slice(prefix.length), index: i })).filter((c) => header[c.index].startsWith(prefix));
  return {
    rows: lines.slice(1).map((l) => l.split(',')),
    feasible: header.indexOf('feasible'),
    objective: header.indexOf('objective'),
    load: header.indexOf('max_load_N'),
    required: group('required_moment_Nm:'),
    excitation: group('excitation:'),
    force: group('force_N:'),
    constraint: group('constraint_moment_Nm:'),
  };
}

function caseInfo(id) { return study.cases.find((c) => c.case === id); }

function loadCaseTable(id) {
  if (tables[id]) return Promise.resolve(tables[id]);
  return new Promise((resolve, reject) => {
    if (waiting[id]) { waiting[id].push(resolve); return; }
    waiting[id] = [resolve];
    const s = document.createElement('script');
    s.src = caseInfo(id).data;
    s.onerror = () => reject(new Error('cannot load ' + s.src));
    document.head.appendChild(s);
  });
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"]/g, (ch) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[ch]));
}

// "Case 8, ES, EO+IO, G, IP": every title names the case in full.
function caseTitle(id) { return 'Case ' + id + ', ' + caseInfo(id).name; }

// ---- Both sides: a one-sided roll grid mirrored where the study was found symmetric. ----

function rollIsOneSided() {
  const r = study.roll_deg;
  return (r.every((v) => v >= 0) || r.every((v) => v <= 0)) && r.some((v) => v !== 0);
}

function canMirror() { return study.mirror.symmetric && rollIsOneSided(); }

function mirrorOn() {
  const box = document.getElementById('mirror');
  return canMirror() && box !== null && box.checked;
}

// The roll columns shown: each a roll (deg), the grid column it is read from, and whether mirrored.
function shownRolls() {
  const own = study.roll_deg.map((v, j) => ({ roll: v, source: j, mirrored: false }));
  if (!mirrorOn()) return own;
  const other = own.filter((c) => c.roll !== 0).map((c) => ({ roll: -c.roll, source: c.source, mirrored: true }));
  return other.concat(own).sort((a, b) => a.roll - b.roll);
}

function negated(text) {
  if (text === '' || Number(text) === 0) return text;
  return text.startsWith('-') ? text.slice(1) : '-' + text;
}

// What a case table says at pitch index ip and a shown roll column; mirrored postures read the
// other side's channels and muscles and flip the moments that change sign (study.mirror).
function postureAt(id, table, ip, column) {
  const row = table.rows[ip * study.roll_deg.length + column.source];
  const c = caseInfo(id);
  const m = column.mirrored;
  const pick = (group, k, mirrorOf) => row[group[m ? mirrorOf[k] : k].index];
  return {
    pitch: study.pitch_deg[ip],
    roll: column.roll,
    mirrored: m,
    sourceRoll: study.roll_deg[column.source],
    feasible: row[table.feasible] === '1',
    objective: row[table.objective],
    load: row[table.load],
    excitation: table.excitation.map((col, k) => ({ name: col.name, value: m ? pick(table.excitation, k, c.channel_mirror) : row[col.index] })),
    force: table.force.map((col, k) => ({ name: col.name, value: m ? pick(table.force, k, c.muscle_mirror) : row[col.index] })),
    required: table.required.map((col, j) => ({ name: col.name, value: m && study.mirror.dof_sign[j] < 0 ? negated(row[col.index]) : row[col.index] })),
    constraint: table.constraint.map((col, k) => ({
      name: col.name,
      value: m && study.mirror.constraint_axis_sign[k % 3] < 0 ? negated(row[col.index]) : row[col.index],
    })),
  };
}

// ---- The case table: sortable, a row click shows that case's map. ----

function sortCaseTable(th) {
  const table = document.getElementById('cases');
  const column = Array.from(th.parentNode.children).indexOf(th);
  const numeric = th.dataset.type === 'number';
  const order = th.getAttribute('aria-sort') === (numeric ? 'descending' : 'ascending') ? (numeric ? 'ascending' : 'descending') : (numeric ? 'descending' : 'ascending');
  for (const other of table.querySelectorAll('th')) other.removeAttribute('aria-sort');
  th.setAttribute('aria-sort', order);
  const sign = order === 'ascending' ? 1 : -1;
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const key = (r) => r.cells[column].dataset.value;
  rows.sort((a, b) => {
    const x = key(a);
    const y = key(b);
    if (x === '' || y === '') return (x === '') - (y === '');  // missing values last, either way
    const d = numeric ? Number(x) - Number(y) : x.localeCompare(y);
    return sign * d || Number(a.dataset.case) - Number(b.dataset.case);
  });
  for (const r of rows) body.appendChild(r);
}

function setUpCaseTable() {
  for (const th of document.querySelectorAll('#cases th[data-type]')) th.addEventListener('click', () => sortCaseTable(th));
  for (const tr of document.querySelectorAll('#cases tbody tr')) {
    tr.addEventListener('click', (ev) => {
      if (ev.target.closest('a')) return;
      document.getElementById('case-a').value = tr.dataset.case;
      drawMap();
      document.getElementById('explore').scrollIntoView();
    });
  }
}

// ---- The map of a case, with a second case overlaid. ----

function option(value, text) { return '<option value="' + escapeHtml(value) + '">' + escapeHtml(text) + '</option>'; }

function setUpMapControls() {
  const cases = study.cases.map((c) => option(c.case, caseTitle(c.case))).join('');
  const first = study.cases.find((c) => c.files.excitation_figures.length > 0) || study.cases[0];
  document.getElementById('map-controls').innerHTML =
    '<label>Case <select id="case-a">' + cases + '</select></label>' +
    '<label>map of <select id="quantity"></select></label>' +
    '<label>compared with <select id="case-b">' + option('', 'no other case') + cases + '</select></label>' +
    (canMirror() ? '<label><input type="checkbox" id="mirror" checked> both sides</label>' : '');
  document.getElementById('case-a').value = String(first.case);
  for (const id of ['case-a', 'quantity', 'case-b', 'mirror']) {
    const el = document.getElementById(id);
    if (el) el.addEventListener('change', () => { if (id !== 'quantity') fillQuantities(); drawMap(); });
  }
  fillQuantities();
  let note;
  if (canMirror()) {
    note = 'Roll is computed on one side (' + study.roll_deg[0] + '..' + study.roll_deg[study.roll_deg.length - 1] +
      ' deg) and shown on both: trunkfes checked that this study is left/right symmetric (every case solved at mirrored ' +
      'sample postures gave the same answer with the sides swapped), so the other side is the mirror image, with the ' +
      'left and right channels exchanged. Click a posture to see its values.';
  } else if (rollIsOneSided()) {
    note = 'Only the computed side of roll is shown: ' + (study.mirror.symmetric ? '' : 'the study is not left/right symmetric (' + study.mirror.reason + ').');
  } else {
    note = 'Click a posture to see its values.';
  }
  document.getElementById('mirror-note').textContent = note;
}

function fillQuantities() {
  const c = caseInfo(Number(document.getElementById('case-a').value));
  const select = document.getElementById('quantity');
  const before = select.value;
  select.innerHTML = option('feasible', 'feasible postures') + option('load', 'maximum hand load (N)') +
    option('objective', 'objective, sum of (F/Fmax)^2') + option('difference', 'load difference to the other case (N)') +
    c.channels.map((n, k) => option('excitation:' + k, 'excitation of ' + n)).join('');
  // The load difference needs the other case.
  select.querySelector('option[value="difference"]').disabled = document.getElementById('case-b').value === '';
  const usable = Array.from(select.options).some((o) => o.value === before && !o.disabled);
  select.value = usable ? before : 'load';
}

function numberOrNull(text) { return text === '' ? null : Number(text); }

async function drawMap() {
  const idA = Number(document.getElementById('case-a').value);
  const bValue = document.getElementById('case-b').value;
  const idB = bValue === '' ? null : Number(bValue);
  const quantity = document.getElementById('quantity').value;
  const tableA = await loadCaseTable(idA);
  const tableB = idB === null ? null : await loadCaseTable(idB);
  const columns = shownRolls();
  const x = columns.map((c) => c.roll);
  const y = study.pitch_deg;
  const at = (id, table) => y.map((_, ip) => columns.map((col) => postureAt(id, table, ip, col)));
  const a = at(idA, tableA);
  const b = tableB === null ? null : at(idB, tableB);
  const value = (p, ip, j) => {
    if (quantity === 'feasible') return p.feasible ? 1 : 0;
    if (quantity === 'load') return p.feasible ? numberOrNull(p.load) : null;  // not held: a gap, not 0 N
    if (quantity === 'objective') return numberOrNull(p.objective);
    if (quantity === 'difference') {
      if (b === null || !p.feasible || !b[ip][j].feasible) return null;
      return Number(p.load) - Number(b[ip][j].load);
    }
    return numberOrNull(p.excitation[Number(quantity.split(':')[1])].value);
  };
  const z = a.map((row, ip) => row.map((p, j) => value(p, ip, j)));
  const text = a.map((row, ip) => row.map((p, j) => {
    let t = 'pitch ' + p.pitch + ' deg, roll ' + p.roll + ' deg' + (p.mirrored ? ' (mirror of roll ' + p.sourceRoll + ')' : '') +
      '<br>case ' + idA + ': ' + (p.feasible ? 'held' : 'not held');
    if (p.feasible) t += '<br>objective ' + shown(p.objective) + '<br>maximum hand load ' + shown(p.load) + ' N';
    if (b !== null) {
      const q = b[ip][j];
      t += '<br>case ' + idB + ': ' + (q.feasible ? 'held, maximum hand load ' + q.load + ' N' : 'not held');
    }
    return t;
  }));
  const labels = { feasible: 'held', load: 'N', objective: 'objective', difference: 'N' };
  const heatmap = {
    type: 'heatmap', x, y, z, text, hoverinfo: 'text', hoverongaps: true,
    colorbar: { title: { text: labels[quantity] || 'excitation' } },
  };
  if (quantity === 'feasible') Object.assign(heatmap, { zmin: 0, zmax: 1, colorscale: [[0, '#eeeeee'], [1, '#2c7fb8']], showscale: false });
  else if (quantity === 'difference') Object.assign(heatmap, { colorscale: 'RdBu', zmid: 0 });
  else if (quantity.startsWith('excitation')) Object.assign(heatmap, { zmin: 0, zmax: 1, colorscale: 'Viridis' });
  else Object.assign(heatmap, { colorscale: 'Viridis' });
  const traces = [heatmap];
  if (b !== null) {
    traces.push({
      type: 'contour', x, y, z: b.map((row) => row.map((q) => (q.feasible ? 1 : 0))), hoverinfo: 'skip', showscale: false,
      contours: { start: 0.5, end: 0.5, size: 1, coloring: 'none' }, line: { color: '#d62728', width: 2 },
      name: 'case ' + idB + ' feasible boundary', showlegend: true,
    });
  }
  traces.push({ type: 'scatter', mode: 'markers', x: [0], y: [0], marker: { symbol: 'x', size: 10, color: '#000' }, name: 'nominal', hoverinfo: 'skip' });
  const names = { feasible: 'feasible postures', load: 'maximum hand load', objective: 'objective', difference: 'maximum hand load minus case ' + idB + "'s" };
  const what = names[quantity] || 'excitation of ' + caseInfo(idA).channels[Number(quantity.split(':')[1])];
  const title = escapeHtml(caseTitle(idA) + ': ' + what) + (b !== null ? '<br>red line: feasible boundary of ' + escapeHtml(caseTitle(idB)) : '');
  const layout = {
    title: { text: title, font: { size: 14 } },
    xaxis: { title: { text: 'trunk roll (deg, right bend +)' } },
    yaxis: { title: { text: 'trunk pitch (deg, flexion +)' } },
    legend: { orientation: 'h', y: -0.12 },
    margin: { t: 70 },
  };
  const gd = document.getElementById('map');
  await Plotly.react(gd, traces, layout, { responsive: false, displaylogo: false });
  if (!gd.dataset.clickable) {
    gd.dataset.clickable = '1';
    gd.on('plotly_click', (ev) => {
      const p = ev.points[0];
      showPosture(Number(document.getElementById('case-a').value), Number(p.y), Number(p.x));
    });
  }
}

// ---- One posture: excitations, muscle forces, required and constraint moments. ----

function valueTable(id, headings, rows) {
  return '<table id="' + id + '"><thead><tr>' + headings.map((h, i) => '<th' + (i ? '' : ' class="l"') + '>' + escapeHtml(h) + '</th>').join('') +
    '</tr></thead><tbody>' + rows.join('') + '</tbody></table>';
}

// A value as the page shows it, from its CSV text: 4 significant digits, a value of 10^4 or more
// whole, a rounding residue below 1e-9 as 0, never "-0". The CSV keeps every digit.
function shown(text) {
  if (text === '') return '';
  const v = Number(text);
  if (!Number.isFinite(v)) return text;
  if (Math.abs(v) < 1e-9) return '0';
  if (Math.abs(v) >= 1e4) return String(Math.round(v));
  return String(Number(v.toPrecision(4)));
}

async function showPosture(id, pitch, roll) {
  const table = await loadCaseTable(id);
  const ip = study.pitch_deg.indexOf(pitch);
  const column = shownRolls().find((c) => c.roll === roll);
  const div = document.getElementById('posture');
  if (ip < 0 || column === undefined) {
    div.textContent = 'No grid posture at pitch ' + pitch + ', roll ' + roll + '.';
    return;
  }
  const p = postureAt(id, table, ip, column);
  let h = '<h3>' + escapeHtml(caseTitle(id)) + ': pitch ' + p.pitch + ' deg, roll ' + p.roll + ' deg</h3><p id="posture-summary">' +
    (p.feasible ? 'Held. Objective ' + shown(p.objective) + '; maximum hand load ' + shown(p.load) + ' N.' : 'Not held: no excitations in [0, 1] balance the required moments.') +
    (p.mirrored ? ' Mirror image of roll ' + p.sourceRoll + ' deg (channels of the two sides exchanged).' : '') + '</p>';
  const side = [];
  if (p.feasible) {
    side.push(valueTable('excitations', ['channel', 'excitation'], p.excitation.map((e) => '<tr><td class="l">' + escapeHtml(e.name) +
      '</td><td class="value" data-channel="' + escapeHtml(e.name) + '">' + shown(e.value) + '</td></tr>')));
  }
  side.push(valueTable('required-moments', ['equilibrium DOF', 'required moment (N m)'], p.required.map((r) => '<tr><td class="l">' +
    escapeHtml(r.name) + '</td><td>' + shown(r.value) + '</td></tr>')));
  if (p.feasible && p.constraint.length > 0) {
    const rows = [];
    for (let k = 0; k < p.constraint.length; k += 3) {
      const level = p.constraint[k].name.replace(/_flexion$/, '');
      rows.push('<tr><td class="l">' + escapeHtml(level) + '</td>' + [0, 1, 2].map((a) => '<td>' + shown(p.constraint[k + a].value) + '</td>').join('') + '</tr>');
    }
    side.push(valueTable('constraint-moments', ['lumbar level', 'flexion (N m)', 'lateral bend (N m)', 'axial twist (N m)'], rows));
  }
  h += '<div class="side-by-side">' + side.join('') + '</div>';
  if (p.feasible) h += '<div class="side-by-side"><div id="excitation-bars" class="bars"></div><div id="force-bars" class="bars"></div></div>';
  const withPolygon = caseInfo(id).hand_force_data !== undefined;
  if (withPolygon) h += '<div id="hand-force-polygon" class="bars"></div>';
  div.innerHTML = h;
  // The hand forces held here with no lateral force: the same polygon on the mirrored side (the
  // sagittal components do not change sides).
  if (withPolygon) await drawPolygon(id, p.pitch, p.sourceRoll);
  if (!p.feasible) return;
  const config = { displaylogo: false };
  await Plotly.newPlot('excitation-bars', [{ type: 'bar', x: p.excitation.map((e) => e.name), y: p.excitation.map((e) => Number(e.value)), marker: { color: '#2c7fb8' } }],
    { title: { text: 'Channel excitations', font: { size: 13 } }, yaxis: { range: [0, 1], title: { text: 'excitation' } }, margin: { t: 40, b: 90 } }, config);
  await Plotly.newPlot('force-bars', [{ type: 'bar', x: p.force.map((f) => f.name), y: p.force.map((f) => Number(f.value)), marker: { color: '#e6550d' } }],
    { title: { text: 'Muscle forces', font: { size: 13 } }, yaxis: { title: { text: 'N' } }, margin: { t: 40, b: 90 } }, config);
}

async function drawPolygon(id, pitch, roll) {
  const byPosture = await loadPolygons(id);
  const v = byPosture[pitch + ',' + roll] || [];
  const x = v.map((p) => p[0]), y = v.map((p) => p[1]);
  if (v.length > 0) { x.push(v[0][0]); y.push(v[0][1]); }
  await Plotly.newPlot('hand-force-polygon', [
    { type: 'scatter', mode: 'lines', x: x, y: y, fill: 'toself', name: 'forces held', line: { color: '#2c7fb8' } },
    { type: 'scatter', mode: 'markers', x: [0], y: [0], name: 'no hand force', marker: { color: '#000', symbol: 'cross' } },
  ], {
    title: { text: v.length > 0 ? 'Hand forces held (no lateral force)' : 'No hand force holds this posture', font: { size: 13 } },
    xaxis: { title: { text: 'forward force on the hands (N)' } },
    yaxis: { title: { text: 'upward force on the hands (N)' }, scaleanchor: 'x' },
    margin: { t: 40 }, showlegend: false,
  }, { displaylogo: false });
}

// ---- Which set for which goal: the cases ordered by one headline result. ----

const goals = [
  ['feasible_percent_of_case1', 'feasible postures (% of case 1)'],
  ['max_flexion_deg', 'forward flexion held (deg)'],
  ['max_extension_deg', 'extension held (deg)'],
  ['max_lateral_bend_deg', 'lateral bend held (deg)'],
  ['load_at_nominal_N', 'hand load at nominal (N)'],
];

function setUpGoals() {
  document.getElementById('goal-controls').innerHTML = '<label>Order the cases by <select id="goal">' +
    goals.map(([k, t]) => option(k, t)).join('') + '</select></label>';
  document.getElementById('goal').addEventListener('change', drawGoals);
  drawGoals();
}

function drawGoals() {
  const key = document.getElementById('goal').value;
  const label = goals.find(([k]) => k === key)[1];
  const cases = study.cases.slice().sort((a, b) => {
    const x = a[key];
    const y = b[key];
    if (x === null || y === null) return (x === null) - (y === null);
    return y - x || a.case - b.case;
  });
  const names = cases.map((c) => c.channel_set + ' (case ' + c.case + ')');
  Plotly.react('goal-chart', [{
    type: 'bar', orientation: 'h', y: names, x: cases.map((c) => c[key]), marker: { color: '#2c7fb8' },
    text: cases.map((c) => escapeHtml(caseTitle(c.case)) + '<br>' + (c[key] === null ? 'nominal not held' : label + ': ' + c[key])),
    hoverinfo: 'text', textposition: 'none',
  }], {
    title: { text: 'Cases ordered by ' + label + ', best first', font: { size: 14 } },
    xaxis: { title: { text: label } },
    yaxis: { categoryorder: 'array', categoryarray: names, autorange: 'reversed', automargin: true },
    height: 120 + 22 * cases.length, margin: { t: 50 },
  }, { displaylogo: false });
  document.getElementById('goal-chart').dataset.order = cases.map((c) => c.case).join(',');
}

window.addEventListener('load', () => {
  if (study === null || typeof Plotly === 'undefined') {
    document.getElementById('mirror-note').textContent = 'The report\'s data or Plotly.js did not load (report/ folder missing?).';
    return;
  }
  setUpMapControls();
  setUpCaseTable();
  setUpGoals();
  drawMap();
});
