// view_start.js — "/start/PLAN": the plan's timeline and plan-check verdict, one serial
// field per fixture slot (typed, or scanned: a barcode scanner types the serial and
// Enter, which moves to the next slot), the operator and the lot. Every change is
// checked by the server against the plan (GET /api/plans/PLAN/check) and its errors are
// shown in place, with the plan's file:line; Start stays disabled until it validates.
'use strict';

const StartView = (() => {
  const {api, el, $, table, section, num, temp, duration, token, me} = ATS;

  function timelineChart(box, tl) {
    const time = Charts.timeAxis(tl.total_s);
    const x = [0], y = [tl.start_temp_c];
    for (const s of tl.segments) { x.push(s.end_s); y.push(s.to_c); }
    const c = Charts.make(box, {title: 'Planned device temperature (nominal; soaks are estimates)',
                                xLabel: time.label.replace('since start', 'from the profile start'), yLabel: 'target (°C)', height: 240,
                                series: [{label: 'target', unit: '°C'}]});
    c.set(time.of(x), [y]);
  }

  function errorList(errors) {
    return el('ul', {class: 'errors', id: 'plan-errors'}, errors.map((e) => el('li', {}, e.text ||
      `${e.file}${e.line ? ':' + e.line : ''}${e.column ? ':' + e.column : ''}: ${e.key ? e.key + ': ' : ''}${e.message}`)));
  }

  function checkLine(check) {
    if (!check) return el('p', {class: 'muted'}, 'plan check: —');
    if (check.error) return el('p', {class: 'warn'}, 'plan check could not run: ' + check.error);
    return el('p', {class: check.good_enough ? 'ok' : 'warn', id: 'plan-check'},
              `plan check: ${check.verdict} (predicted residual max ${num(check.residual_max_ug, 2)} µg` +
              (check.residual_limit_ug !== null ? `, limit ${num(check.residual_limit_ug, 2)} µg)` : ')'));
  }

  async function render(root, name) {
    root.replaceChildren(el('p', {class: 'muted'}, 'reading the plan…'));
    let plan;
    try { plan = await api('GET', '/api/plans/' + encodeURIComponent(name)); } catch (e) {
      root.replaceChildren(el('p', {class: 'error'}, e.message));
      return;
    }
    const head = el('h1', {}, `Start: ${plan.name}`);
    if (!plan.ok) {
      root.replaceChildren(head, el('p', {class: 'error'}, 'This plan does not validate; fix the file first:'),
                           errorList(plan.errors));
      return;
    }
    const res = plan.resources;
    const serialRows = plan.slots.map((s) => el('tr', {},
      el('td', {}, s.slot), el('td', {}, s.output_channel), el('td', {}, s.model),
      el('td', {}, el('input', {name: 'serial-' + s.slot, class: 'serial', autocomplete: 'off', maxlength: 64,
                                placeholder: s.serial, 'aria-label': 'serial of slot ' + s.slot}),
         el('div', {class: 'field-error', id: 'err-serial[' + s.slot + ']'}))));
    const form = el('form', {id: 'start-form', onsubmit: (e) => { e.preventDefault(); start(); }},
      table(['slot', 'channel', 'model', 'serial (type or scan)'], serialRows),
      el('p', {}, el('label', {}, 'operator ', el('input', {id: 'operator', maxlength: 64, value: me() || plan.operator})),
         el('span', {class: 'field-error', id: 'err-operator'})),
      el('p', {}, el('label', {}, 'lot ', el('input', {id: 'lot', maxlength: 64, value: plan.slots[0] ? plan.slots[0].lot : ''})),
         el('span', {class: 'field-error', id: 'err-lot'})),
      el('div', {id: 'form-errors'}),
      el('p', {}, el('button', {id: 'start-button', type: 'submit', disabled: true}, 'Start run'),
         ' ', el('span', {id: 'start-why', class: 'muted'})));
    const chart = el('div', {class: 'chart'});
    root.replaceChildren(head,
      section('Plan', el('p', {}, plan.title),
              el('p', {}, `station ${plan.station} · chamber ${res.chamber} · scanner ${res.scanner}` +
                 (res.positioner ? ` · positioner ${res.positioner}` : '') + ` · one sample every ${plan.interval_s} s`),
              plan.busy ? el('p', {class: 'error', id: 'busy'}, 'busy: ' + plan.busy) : null,
              chart,
              el('p', {}, `${plan.timeline.segments.length} segment(s), about ${duration(plan.timeline.total_s)} ` +
                 `from ${temp(plan.timeline.start_temp_c)} (plus bringing the chamber there)`),
              checkLine(plan.check)),
      section('Devices and operator', form));
    timelineChart(chart, plan.timeline);

    let valid = false, seq = 0;
    const inputs = [...root.querySelectorAll('input.serial')];
    const values = () => ({serials: inputs.map((i) => i.value), operator: $('#operator').value, lot: $('#lot').value});
    function why() {
      if (plan.busy) return 'the chamber or an instrument is busy';
      if (!token()) return 'read-only: enter the token (top right) to start';
      if (!valid) return 'fill in every field; errors are shown in place';
      return '';
    }
    function update() {
      const w = why();
      $('#start-button').disabled = w !== '';
      $('#start-why').textContent = w;
    }
    async function check() {
      const mine = ++seq;
      const v = values();
      const q = new URLSearchParams();
      v.serials.forEach((s) => q.append('serial', s));
      q.set('operator', v.operator);
      q.set('lot', v.lot);
      const r = await api('GET', `/api/plans/${encodeURIComponent(name)}/check?${q}`);
      if (mine !== seq) return;  // a newer check is on its way
      root.querySelectorAll('.field-error').forEach((e) => (e.textContent = ''));
      for (const f of r.field_errors) {
        const box = document.getElementById('err-' + f.field);
        if (box) box.textContent = f.message;
      }
      const fieldless = r.field_errors.filter((f) => !document.getElementById('err-' + f.field));
      $('#form-errors').replaceChildren(...(r.plan_errors.length || fieldless.length
        ? [errorList([...fieldless.map((f) => ({text: f.message})), ...r.plan_errors])] : []));
      valid = r.ok;
      ATS.setStatus('formValid', r.ok);
      update();
    }
    let timer = null;
    form.addEventListener('input', () => { valid = false; update(); clearTimeout(timer); timer = setTimeout(check, 250); });
    inputs.forEach((input, i) => input.addEventListener('keydown', (e) => {
      if (e.key !== 'Enter') return;
      e.preventDefault();
      (inputs[i + 1] || $('#operator')).focus();
    }));
    document.addEventListener('ats-token', update);

    async function start() {
      if (why()) return;
      $('#start-button').disabled = true;
      $('#start-why').textContent = 'starting: connecting the chamber and the instruments…';
      try {
        const r = await api('POST', '/api/runs', {plan: name, ...values()});
        location.assign(r.page);
      } catch (e) {
        $('#start-why').textContent = '';
        $('#form-errors').replaceChildren(el('p', {class: 'error', id: 'start-error'}, 'not started: ' + e.message),
                                          e.data && e.data.plan_errors ? errorList(e.data.plan_errors) : '');
        update();
      }
    }
    inputs[0] && inputs[0].focus();
    check();
  }

  return {render};
})();
