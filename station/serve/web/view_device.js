// view_device.js — "/devices/SN": a unit's runs, its current fit, its trend of bias and
// scale factor at T_ref; "/devices/SN/compare?a=&b=": two of its runs side by side.
'use strict';

const DeviceView = (() => {
  const {api, el, $, table, section, num, when, stateBadge} = ATS;
  const verdictText = (v) => (v ? String(v.verdict).toUpperCase() : '—');

  function trendChart(box, trend, title, scale, unit) {
    if (!trend.points.length) {
      box.replaceChildren(el('p', {class: 'muted'}, `${title}: no fitted value yet (ats fit --device ...)`));
      return;
    }
    const c = Charts.make(box, {title, xLabel: 'run of the device', yLabel: unit, height: 240,
                                series: [{label: trend.parameter, unit, points: true},
                                         {label: '+1σ', unit, dash: true, color: '#7f7f7f'},
                                         {label: '−1σ', unit, dash: true, color: '#7f7f7f'}]});
    const v = trend.points.map((p) => p.value * scale);
    const s = trend.points.map((p) => (p.sigma === null ? null : p.sigma * scale));
    c.set(trend.points.map((p) => p.index), [v, v.map((x, i) => (s[i] === null ? null : x + s[i])),
                                            v.map((x, i) => (s[i] === null ? null : x - s[i]))]);
  }

  function fitTable(fit) {
    if (!fit) return el('p', {class: 'muted'}, 'No fit stored for this device yet.');
    if (fit.error) return el('p', {class: 'error'}, fit.error);
    return el('div', {},
      el('p', {}, `fit ${fit.fit_id} (${fit.fit_model}), ${when(fit.created_at)}, T_ref ${num(fit.t_ref_c, 1)} °C, ` +
                  `range ${fit.temp_range_c ? fit.temp_range_c.map((t) => num(t, 1)).join(' … ') : '—'} °C, ` +
                  `temperature ${fit.temperature_source}, residual ${num(fit.residual_rms_ug, 2)} µg rms, runs ${fit.runs.join(', ')}`),
      table(['coefficient', 'status', 'value', 'σ', 'unit'], fit.coefficients.map((c) => el('tr', {class: c.status === 'estimated' ? '' : 'muted'},
        el('td', {}, c.name), el('td', {}, c.status + (c.reason ? ` (${c.reason})` : '')),
        el('td', {}, c.value === null ? '—' : Number(c.value).toPrecision(6)),
        el('td', {}, c.sigma === null ? '—' : Number(c.sigma).toPrecision(3)), el('td', {}, c.unit)))));
  }

  async function render(root, serial) {
    let d;
    try { d = await api('GET', '/api/devices/' + encodeURIComponent(serial)); } catch (e) {
      root.replaceChildren(el('p', {class: 'error'}, e.message));
      return;
    }
    const runs = d.runs.slice().reverse();
    const pick = (name, r, i) => el('input', {type: 'radio', name, value: r.run_id, checked: i === (name === 'a' ? 1 : 0)});
    const compare = el('button', {type: 'button', id: 'compare-button', disabled: runs.length < 2}, 'compare A with B');
    compare.addEventListener('click', () => {
      const a = root.querySelector('input[name=a]:checked'), b = root.querySelector('input[name=b]:checked');
      if (a && b) location.assign(`/devices/${encodeURIComponent(serial)}/compare?a=${a.value}&b=${b.value}`);
    });
    const bias = el('div', {class: 'chart'}), sf = el('div', {class: 'chart'});
    root.replaceChildren(
      el('h1', {}, `Device ${d.device.serial}`),
      el('p', {}, `model ${d.device.model || '—'} · lot ${d.device.lot || '—'} · ${d.runs.length} run(s) · `,
         el('a', {href: '/reports/device/' + encodeURIComponent(serial)}, 'device report')),
      section('Current fit', fitTable(d.current_fit)),
      section('Trend at T_ref', bias, sf),
      section('Runs', table(['A', 'B', 'run', 'started (UTC)', 'station', 'plan', 'status', 'verdict', ''],
        runs.map((r, i) => el('tr', {}, el('td', {}, pick('a', r, i)), el('td', {}, pick('b', r, i)),
          el('td', {}, el('a', {href: '/runs/' + r.run_id}, r.run_id)), el('td', {}, when(r.started_at)),
          el('td', {}, r.station), el('td', {}, r.plan), el('td', {}, stateBadge(r.status)),
          el('td', {}, verdictText(r.verdict)), el('td', {}, el('a', {href: '/reports/run/' + r.run_id}, 'report'))))),
        el('p', {}, compare)),
      section('Exported coefficient sets', d.exports.length
        ? table(['set', 'fit', 'format', 'bytes', 'CRC-32', 'by', 'when', ''], d.exports.map((x) => el('tr', {},
            el('td', {}, x.id), el('td', {}, x.fit_id), el('td', {}, x.format), el('td', {}, x.bytes),
            el('td', {}, x.crc32 === null ? '—' : x.crc32.toString(16).padStart(8, '0')), el('td', {}, x.exported_by),
            el('td', {}, when(x.exported_at)), el('td', {}, el('a', {href: '/exports/' + x.id}, 'download')))))
        : el('p', {class: 'muted'}, 'None yet.')));
    trendChart(bias, d.trend.bias_tref_g, 'Bias at T_ref', 1e6, 'µg');
    trendChart(sf, d.trend.sf_tref, 'Scale factor at T_ref', 1, d.trend.sf_tref.unit || '');
  }

  async function renderCompare(root, serial) {
    const p = new URLSearchParams(location.search);
    let c;
    try { c = await api('GET', `/api/devices/${encodeURIComponent(serial)}/compare?a=${p.get('a')}&b=${p.get('b')}`); } catch (e) {
      root.replaceChildren(el('p', {class: 'error'}, e.message));
      return;
    }
    const [a, b] = c.runs;
    const pm = (x) => (x ? `${Number(x.value).toPrecision(6)}` + (x.sigma !== null ? ` ± ${Number(x.sigma).toPrecision(2)}` : '') : '—');
    const curve = el('div', {class: 'chart'}), diff = el('div', {class: 'chart'});
    root.replaceChildren(
      el('h1', {}, `Device ${serial}: run ${a.run_id} (A) and run ${b.run_id} (B)`),
      table(['', 'run', 'started (UTC)', 'plan', 'status', 'verdict'], [a, b].map((r, i) => el('tr', {},
        el('td', {}, i ? 'B' : 'A'), el('td', {}, el('a', {href: '/runs/' + r.run_id}, r.run_id)), el('td', {}, when(r.started_at)),
        el('td', {}, r.plan), el('td', {}, stateBadge(r.status)), el('td', {}, verdictText(r.verdict))))),
      section('Fitted parameters', c.parameters.length ? table(['parameter', 'A', 'B', 'A − B', '|A − B| / σ'],
        c.parameters.map((r) => el('tr', {class: r.z !== null && r.z > 3 ? 'warn' : ''}, el('td', {}, r.name),
          el('td', {}, pm(r.a)), el('td', {}, pm(r.b)),
          el('td', {}, r.difference === null ? '—' : Number(r.difference).toPrecision(3)), el('td', {}, num(r.z, 1)))))
        : el('p', {class: 'muted'}, 'No fitted parameters in one of the runs (ats fit --run ID).')),
      section(`Output at θ = ${num(c.curve.angle_deg, 0)}° against temperature (${c.curve.bin_width_c} °C bins)`, curve, diff));
    Charts.make(curve, {title: 'output', xLabel: 'temperature (°C)', yLabel: 'output (mA)',
                        series: [{label: `A: run ${a.run_id}`, unit: 'mA', marks: true}, {label: `B: run ${b.run_id}`, unit: 'mA', marks: true}]})
      .set(c.curve.temp_c, [c.curve.a_ma, c.curve.b_ma]);
    Charts.make(diff, {title: 'A − B', xLabel: 'temperature (°C)', yLabel: 'difference (µA)', height: 220,
                       series: [{label: 'A − B', unit: 'µA', marks: true}]}).set(c.curve.temp_c, [c.curve.difference_ua]);
  }

  return {render, renderCompare};
})();
