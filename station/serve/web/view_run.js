// view_run.js — "/runs/ID": one run, live while it goes (Server-Sent Events from
// /api/runs/ID/stream: a snapshot first, then progress, rows, events, verdicts), as
// stored once it has ended. Pause / resume / abort ask for confirmation and the
// operator's name; the server stores each as an operator event.
'use strict';

const RunView = (() => {
  const {api, el, $, table, section, num, temp, duration, when, stateBadge, token, confirmAction} = ATS;
  const ALARM_KINDS = new Set(['fault', 'warning']);

  function eventRow(e) {
    return el('tr', {class: 'event-' + e.kind},
              el('td', {}, duration(e.time_s)), el('td', {}, el('span', {class: 'badge kind-' + e.kind}, e.kind)),
              el('td', {}, e.message));
  }

  function verdictBlock(v) {
    // A check's own detail says the measured value against its limit; without one, the numbers.
    const numbers = (c) => (c.value !== undefined && c.value !== null
      ? ` (${num(c.value, 3)} ${c.unit || ''}` + (c.limit !== null && c.limit !== undefined ? ` vs ${num(c.limit, 3)})` : ')') : '');
    const checks = (v.checks || []).map((c) => el('li', {class: 'check-' + c.status},
      `${c.name}: ${c.status}` + (c.detail ? ` — ${c.detail}` : numbers(c))));
    const verdict = String(v.verdict || '').toLowerCase();
    return el('div', {class: 'verdict verdict-' + verdict, dataset: {serial: v.serial}},
              el('h3', {}, el('a', {href: '/devices/' + encodeURIComponent(v.serial)}, v.serial), ' ',
                 el('span', {class: 'badge verdict-' + verdict}, verdict.toUpperCase())),
              el('ul', {}, checks));
  }

  async function render(root, id) {
    let snap;
    try { snap = await api('GET', '/api/runs/' + id); } catch (e) {
      root.replaceChildren(el('p', {class: 'error'}, e.message));
      return;
    }
    const ui = {
      state: el('span', {id: 'run-state'}), segment: el('span', {id: 'run-segment'}), cycle: el('span', {id: 'run-cycle'}),
      time: el('span', {id: 'run-time'}), eta: el('span', {id: 'run-eta'}), samples: el('span', {id: 'run-samples'}),
      message: el('p', {id: 'run-message', class: 'muted'}), alarm: el('p', {id: 'run-alarm', class: 'alarm', hidden: true}),
      devices: el('div', {id: 'devices'}), events: el('tbody', {id: 'events'}),
      verdicts: el('div', {id: 'verdicts', class: 'verdicts'}), links: el('div', {id: 'run-links'}),
      tempChart: el('div', {class: 'chart', id: 'chart-temperatures'}),
      devTempChart: el('div', {class: 'chart', id: 'chart-device-temps'}),
      outputChart: el('div', {class: 'chart', id: 'chart-outputs'}),
    };
    const buttons = {
      pause: el('button', {id: 'pause', type: 'button'}, 'Pause'),
      resume: el('button', {id: 'resume', type: 'button'}, 'Resume'),
      abort: el('button', {id: 'abort', type: 'button', class: 'danger'}, 'Abort'),
    };
    const run = snap.run;
    root.replaceChildren(
      el('h1', {}, `Run ${run.run_id} `, ui.state),
      el('p', {class: 'muted'}, `${run.plan} · station ${run.station} · operator ${run.operator} · started ${when(run.started_at)} · ${run.guid}`),
      el('div', {class: 'panel'},
         el('p', {}, 'segment ', ui.segment, ' · cycle ', ui.cycle, ' · run time ', ui.time, ' · ETA ', ui.eta, ' · ', ui.samples),
         ui.alarm, ui.message,
         el('p', {class: 'actions'}, buttons.pause, ' ', buttons.resume, ' ', buttons.abort,
            ' ', el('span', {id: 'action-note', class: 'muted'}))),
      section('Verdicts', ui.verdicts, ui.links),
      section('Temperatures', ui.tempChart),
      section('Devices', ui.devices, ui.devTempChart, ui.outputChart),
      section('Events and alarms', table(['run time', 'kind', 'message'], [], {id: 'events-table'})));
    $('#events-table tbody').replaceWith(ui.events);

    const names = snap.devices.map((d) => d.serial);
    const time = Charts.timeAxis(run.planned_s);
    const charts = {
      temps: Charts.make(ui.tempChart, {title: 'Chamber and devices', xLabel: time.label, yLabel: 'temperature (°C)',
        series: [{label: 'air', unit: '°C', color: '#d62728'}, {label: 'setpoint', unit: '°C', color: '#ff7f0e', dash: true},
                 {label: run.fixture_channel ? 'fixture' : 'devices (mean)', unit: '°C', color: '#1f77b4'},
                 {label: 'plan target', unit: '°C', color: '#2ca02c', dash: true}]}),
      devTemps: Charts.make(ui.devTempChart, {title: 'Each device: temperature', xLabel: time.label,
        yLabel: 'temperature (°C)', height: 240, series: names.map((n) => ({label: n, unit: '°C'}))}),
      outputs: Charts.make(ui.outputChart, {title: 'Each device: output at its first angle θ0', xLabel: time.label,
        yLabel: 'output (mA)', height: 240, series: names.map((n) => ({label: n, unit: 'mA'}))}),
    };
    // device_rows columns: temperature and output of device 0, of device 1, …
    const split = (cols) => [cols.filter((_, k) => k % 2 === 0), cols.filter((_, k) => k % 2 === 1)];
    let state = snap.state, ended = snap.ended, live = snap.live, events = 0, speed = null, lastProgress = null;
    const verdicts = new Map();

    function setButtons() {
      const canAct = live && !ended && token() !== '';
      buttons.pause.disabled = !canAct || !['running', 'preconditioning'].includes(state);
      buttons.resume.disabled = !canAct || state !== 'paused';
      buttons.abort.disabled = !canAct;
      $('#action-note').textContent = ended ? (state === 'interrupted' ? 'its process is gone' : 'the run has ended') : !live ? 'not supervised by this ats serve'
                                      : token() === '' ? 'read-only: enter the token to act' : '';
    }
    function showState(s) {
      state = s;
      ui.state.replaceChildren(stateBadge(s));
      ATS.setStatus('state', s);
      setButtons();
    }
    function showProgress(p) {
      if (!p || p.state === undefined) return;
      const now = performance.now() / 1000;
      if (lastProgress && p.time_s > lastProgress.time_s && now > lastProgress.wall)
        speed = (p.time_s - lastProgress.time_s) / (now - lastProgress.wall);  // run s per wall s
      lastProgress = {time_s: p.time_s, wall: now};
      showState(p.state);
      ui.segment.textContent = p.segment ? `${p.segment}/${p.segment_count} ${p.segment_label || ''}` : 'before the profile';
      ui.cycle.textContent = p.cycle ? `${p.cycle}/${p.cycle_count}` : '—';
      ui.time.textContent = duration(p.time_s);
      ui.eta.textContent = p.eta_s === null || p.eta_s === undefined ? '—' : duration(p.eta_s) + ' (run clock)' +
        (speed && speed > 1.5 ? `, ≈ ${duration(p.eta_s / speed)} at ×${num(speed, 0)}` : '');
      ui.samples.textContent = `${p.samples} samples, ${p.missed_deadlines} missed`;
    }
    function showDevices(devs) {
      ui.devices.replaceChildren(table(['slot', 'serial', 'model', 'lot', 'outputs (mA) by angle', 'temperature', 'readings', 'verdict'],
        devs.map((d) => el('tr', {dataset: {serial: d.serial}},
          el('td', {}, d.slot), el('td', {}, el('a', {href: '/devices/' + encodeURIComponent(d.serial)}, d.serial)),
          el('td', {}, d.model), el('td', {}, d.lot),
          el('td', {}, d.outputs.map((o) => `${num(o.angle_deg, 0)}°: ${num(o.output_ma, 4)}`).join('  ')),
          el('td', {}, temp(d.temp_c)), el('td', {}, d.readings),
          el('td', {}, verdicts.has(d.serial) ? String(verdicts.get(d.serial).verdict).toUpperCase() : '—')))));
    }
    function addEvents(list) {
      for (const e of list) {
        ui.events.prepend(eventRow(e));
        if (ALARM_KINDS.has(e.kind)) {
          ui.alarm.hidden = false;
          ui.alarm.className = 'alarm alarm-' + e.kind;
          ui.alarm.textContent = `${e.kind} at ${duration(e.time_s)}: ${e.message}`;
        }
      }
      events += list.length;
      ATS.setStatus('events', events);
    }
    function showVerdict(v) {
      verdicts.set(v.serial, v);
      ui.verdicts.replaceChildren(...[...verdicts.values()].map(verdictBlock));
      ATS.setStatus('verdicts', verdicts.size);
    }
    async function showLinks() {
      const blocks = [el('p', {}, el('a', {href: '/reports/run/' + run.run_id, id: 'report-link'}, 'run report'),
                              ' (ats report, built now from the database)')];
      for (const serial of names) {
        try {
          const d = await api('GET', '/api/devices/' + encodeURIComponent(serial));
          const sets = d.exports.map((x) => el('a', {href: '/exports/' + x.id}, `export ${x.id} (fit ${x.fit_id}, ${x.format})`));
          blocks.push(el('p', {}, el('a', {href: '/devices/' + encodeURIComponent(serial)}, serial), ': ',
            sets.length ? sets.flatMap((s, i) => (i ? [', ', s] : [s]))
                        : `no export yet — ats fit --run ${run.run_id}, then ats export --device ${serial} --format bin`));
        } catch (e) { blocks.push(el('p', {class: 'error'}, `${serial}: ${e.message}`)); }
      }
      ui.links.replaceChildren(...blocks);
    }
    function showAll(s) {
      live = s.live !== false;
      ended = s.ended;
      verdicts.clear();
      s.verdicts.forEach(showVerdict);
      if (!s.verdicts.length) ui.verdicts.replaceChildren(el('p', {class: 'muted'}, ended ? 'no verdict stored (the run did not complete)' : 'when the run ends'));
      showState(s.state);
      showProgress(s.progress);
      ui.message.textContent = s.ended_why ? 'ended: ' + s.ended_why : '';
      showDevices(s.devices);
      ui.events.replaceChildren();
      events = 0;
      addEvents(s.events);
      charts.temps.set(time.of(s.chart.t_s), s.chart.cols);
      const [t, o] = split(s.device_rows.cols);
      charts.devTemps.set(time.of(s.device_rows.t_s), t);
      charts.outputs.set(time.of(s.device_rows.t_s), o);
      ATS.setStatus('chartRows', charts.temps.rows());
      if (ended) showLinks();
    }
    showAll(snap);

    for (const [what, button] of Object.entries(buttons)) {
      button.addEventListener('click', async () => {
        const text = {pause: 'The profile clock stops and the chamber keeps its setpoint; sampling goes on.',
                      resume: 'The profile continues where it was paused.',
                      abort: 'The chamber goes to its safe state and the run ends as aborted. This cannot be undone.'}[what];
        const who = await confirmAction(`${what[0].toUpperCase() + what.slice(1)} run ${run.run_id}?`, text);
        if (!who) return;
        try {
          await api('POST', `/api/runs/${run.run_id}/${what}`, {by: who});
          $('#action-note').textContent = `${what} requested by ${who}`;
        } catch (e) { $('#action-note').textContent = `${what}: ${e.message}`; }
      });
    }
    document.addEventListener('ats-token', setButtons);
    if (!live || ended) return;

    const es = new EventSource(`/api/runs/${id}/stream`);
    const on = (name, f) => es.addEventListener(name, (m) => f(JSON.parse(m.data)));
    on('snapshot', showAll);
    on('progress', showProgress);
    on('state', (s) => showState(s.state));
    on('message', (m) => (ui.message.textContent = m.text));
    on('rows', (r) => { charts.temps.append(time.of(r.t_s), r.cols); ATS.setStatus('chartRows', charts.temps.rows()); });
    on('device_rows', (r) => {
      const [t, o] = split(r.cols);
      charts.devTemps.append(time.of(r.t_s), t);
      charts.outputs.append(time.of(r.t_s), o);
    });
    on('devices', showDevices);
    on('events', addEvents);
    on('verdict', showVerdict);
    on('summary', (s) => (ui.message.textContent = `summary: ${s.status} (${s.reason}), ${s.samples} samples`));
    on('ended', (e) => {
      ended = true;
      es.close();
      showState(e.status);
      ui.message.textContent = 'ended: ' + e.status + (e.why ? ' — ' + e.why : '');
      showLinks();
    });
  }

  return {render};
})();
