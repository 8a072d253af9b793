// view_history.js — "/history?status=&plan=&serial=&lot=&from=&to=": every run, newest
// first, filtered; links to the run page, its report and the device pages.
'use strict';

const HistoryView = (() => {
  const {api, el, $, table, section, when, stateBadge} = ATS;
  const FILTERS = ['status', 'plan', 'serial', 'lot', 'from', 'to'];

  // "4 pass, 1 fail"; a run without verdicts (imported, or ended early) shows "—".
  function verdictCounts(v) {
    const parts = [['pass', v.pass], ['fail', v.fail], ['inconclusive', v.inconclusive]]
      .filter(([, n]) => n).map(([what, n]) => `${n} ${what}`);
    return parts.length ? parts.join(', ') : '—';
  }

  function runsTable(runs) {
    if (!runs.length) return el('p', {class: 'muted', id: 'no-runs'}, 'No run matches.');
    return table(['run', 'started (UTC)', 'station', 'plan', 'operator', 'status', 'devices', 'lot', 'verdicts', ''],
      runs.map((r) => el('tr', {dataset: {run: r.run_id}},
        el('td', {}, el('a', {href: '/runs/' + r.run_id}, r.run_id)), el('td', {}, when(r.started_at)),
        el('td', {}, r.station), el('td', {}, r.plan), el('td', {}, r.operator),
        el('td', {title: r.note || ''}, stateBadge(r.live ? 'live' : r.status)),
        el('td', {}, (r.serials || '').split(' ').filter(Boolean).flatMap((s, i) =>
          [i ? ' ' : '', el('a', {href: '/devices/' + encodeURIComponent(s)}, s)])),
        el('td', {}, (r.lots || '').split(',').join(', ')),
        el('td', {}, verdictCounts(r.verdicts)),
        el('td', {}, el('a', {href: '/reports/run/' + r.run_id}, 'report')))), {id: 'runs-table'});
  }

  async function render(root) {
    const params = new URLSearchParams(location.search);
    const field = (name, attrs) => el('label', {}, name + ' ', el('input', {name, value: params.get(name) || '', ...attrs}));
    const status = el('select', {name: 'status'}, ['', 'running', 'completed', 'aborted', 'interrupted'].map((s) =>
      el('option', {value: s, selected: params.get('status') === s}, s || 'any')));
    const form = el('form', {id: 'filters', class: 'filters'}, el('label', {}, 'status ', status),
                    field('plan', {size: 14}), field('serial', {size: 12}), field('lot', {size: 12}),
                    field('from', {type: 'date'}), field('to', {type: 'date'}), el('button', {type: 'submit'}, 'filter'),
                    ' ', el('a', {href: '/history'}, 'clear'));
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      const q = new URLSearchParams();
      for (const f of FILTERS) {
        const v = form.elements[f].value.trim();
        if (v) q.set(f, v);
      }
      location.assign('/history' + (q.toString() ? '?' + q : ''));
    });
    const out = el('div', {}, el('p', {class: 'muted'}, 'loading…'));
    root.replaceChildren(el('h1', {}, 'History'), form, out);
    const q = new URLSearchParams();
    for (const f of FILTERS) if (params.get(f)) q.set(f, params.get(f));
    try {
      const r = await api('GET', '/api/runs?' + q);
      out.replaceChildren(el('p', {class: 'muted'}, `${r.runs.length} run(s)` + (r.truncated ? ` (the newest ${r.limit})` : '')),
                          runsTable(r.runs));
    } catch (e) {
      out.replaceChildren(el('p', {class: 'error'}, e.message));
    }
  }

  return {render, runsTable};
})();
