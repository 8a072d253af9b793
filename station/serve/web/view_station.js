// view_station.js — "/": the runs going now, the plans that can be started, the latest runs.
'use strict';

const StationView = (() => {
  const {api, el, table, section, duration, when, stateBadge} = ATS;

  function liveCard(r) {
    const total = (r.time_s || 0) + (r.eta_s || 0);
    const frac = total > 0 && r.time_s !== null ? Math.min(1, r.time_s / total) : 0;
    return el('div', {class: 'card', dataset: {run: r.run_id}},
              el('h3', {}, el('a', {href: '/runs/' + r.run_id}, `run ${r.run_id}`), ' ', stateBadge(r.state)),
              el('p', {}, `${r.plan} · ${r.station} · ${r.operator} · ${r.devices} device(s)`),
              el('p', {}, r.segment ? `segment ${r.segment}/${r.segment_count} ${r.segment_label || ''}` : 'before the profile',
                 r.cycle_count > 1 ? ` · cycle ${r.cycle}/${r.cycle_count}` : ''),
              el('progress', {max: 1, value: frac}),
              el('p', {class: 'muted'}, `run time ${duration(r.time_s)} · ETA ${duration(r.eta_s)} (run clock)`));
  }

  // A run whose process died without ending it (its lease is stale): not running, resumable.
  function interruptedCard(r) {
    return el('div', {class: 'card interrupted', dataset: {run: r.run_id}},
              el('h3', {}, el('a', {href: '/runs/' + r.run_id}, `run ${r.run_id}`), ' ', stateBadge('interrupted')),
              el('p', {}, `${r.plan || ''} · ${r.station || ''} · ${r.operator || ''}`),
              el('p', {class: 'note'}, r.note),
              el('p', {class: 'muted'}, `its process is gone: ${r.holder}`));
  }

  async function refreshLive(box) {
    try {
      const live = await api('GET', '/api/live');
      const cards = live.runs.map(liveCard).concat((live.interrupted || []).map(interruptedCard));
      box.replaceChildren(...(cards.length ? cards : [el('p', {class: 'muted'}, 'No run is going. Start one below.')]));
    } catch (e) {
      box.replaceChildren(el('p', {class: 'error'}, 'live runs: ' + e.message));
    }
  }

  async function render(root) {
    const live = el('div', {class: 'cards', id: 'live-runs'});
    const plans = el('div', {}, el('p', {class: 'muted'}, 'loading plans…'));
    const recent = el('div', {}, el('p', {class: 'muted'}, 'loading runs…'));
    root.replaceChildren(section('Live runs', live), section('Start a run', plans), section('Latest runs', recent,
                         el('p', {}, el('a', {href: '/history'}, 'all runs and filters →'))));
    refreshLive(live);
    setInterval(() => refreshLive(live), 2000);
    try {
      const p = await api('GET', '/api/plans');
      plans.replaceChildren(
        el('p', {class: 'muted'}, `plans in ${p.dir}`),
        table(['plan', 'description', ''], p.plans.map((x) => el('tr', {},
          el('td', {}, x.name), el('td', {}, x.title),
          el('td', {}, x.ok ? el('a', {class: 'button', href: '/start/' + encodeURIComponent(x.name)}, 'prepare…')
                            : el('a', {class: 'error', href: '/start/' + encodeURIComponent(x.name)},
                                 `${x.error_count} error(s)`))))));
    } catch (e) {
      plans.replaceChildren(el('p', {class: 'error'}, e.message));
    }
    try {
      const r = await api('GET', '/api/runs?limit=10');
      recent.replaceChildren(HistoryView.runsTable(r.runs));
    } catch (e) {
      recent.replaceChildren(el('p', {class: 'error'}, e.message));
    }
  }

  return {render};
})();
