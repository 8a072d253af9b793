// app.js — what every view of the station page shares: the API, the token, the
// operator's name, small DOM and number helpers, the confirmation dialog and the
// status element the browser test reads (#ats-status: data-errors collects every
// uncaught error and console.error).
'use strict';

const ATS = (() => {
  const status = () => document.getElementById('ats-status');
  const errors = [];
  function noteError(text) {
    errors.push(String(text).slice(0, 300));
    status().dataset.errors = errors.join(' | ');
  }
  window.addEventListener('error', (e) => noteError(e.message || e));
  window.addEventListener('unhandledrejection', (e) => noteError((e.reason && e.reason.message) || e.reason));
  const consoleError = console.error.bind(console);
  console.error = (...args) => { noteError(args.join(' ')); consoleError(...args); };

  // ---- token (this tab only) and the operator's name (this browser) --------------
  const TOKEN_KEY = 'ats-token', NAME_KEY = 'ats-operator';
  function takeTokenFromUrl() {
    const m = /(?:^|[#&])token=([0-9a-f]{32})/.exec(location.hash);
    if (m) {
      sessionStorage.setItem(TOKEN_KEY, m[1]);
      history.replaceState(null, '', location.pathname + location.search);
    }
  }
  const token = () => sessionStorage.getItem(TOKEN_KEY) || '';
  const setToken = (t) => (t ? sessionStorage.setItem(TOKEN_KEY, t) : sessionStorage.removeItem(TOKEN_KEY));
  const me = () => (localStorage.getItem(NAME_KEY) || '').trim();
  const setMe = (n) => localStorage.setItem(NAME_KEY, n.trim());

  // ---- the API ---------------------------------------------------------------------
  // GET reads; every other method acts and carries the token in X-ATS-Token.
  async function api(method, path, body) {
    const headers = {};
    if (method !== 'GET') {
      headers['X-ATS-Token'] = token();
      headers['Content-Type'] = 'application/json';
    }
    const res = await fetch(path, {method, headers, cache: 'no-store',
                                   body: body === undefined ? undefined : JSON.stringify(body)});
    let data = null;
    try { data = await res.json(); } catch (e) { data = null; }
    if (!res.ok) {
      const err = new Error((data && data.error) || (res.status + ' ' + res.statusText));
      err.status = res.status;
      err.data = data;
      throw err;
    }
    return data;
  }

  // ---- DOM ------------------------------------------------------------------------
  // el('td', {class: 'x', onclick: f}, 'text', child, …): text is always text, never markup.
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null || v === false) continue;
      if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else if (k === 'dataset') Object.assign(e.dataset, v);
      else e.setAttribute(k, v === true ? '' : String(v));
    }
    for (const c of children.flat()) {
      if (c === undefined || c === null || c === false) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }
  const $ = (sel, root) => (root || document).querySelector(sel);
  function table(columns, rows, attrs) {
    return el('table', attrs || {}, el('thead', {}, el('tr', {}, columns.map((c) => el('th', {}, c)))),
              el('tbody', {}, rows));
  }
  function section(title, ...children) { return el('section', {}, el('h2', {}, title), ...children); }

  // ---- numbers and times --------------------------------------------------------
  const num = (v, digits = 2) => (v === null || v === undefined || !isFinite(v) ? '—' : Number(v).toFixed(digits));
  const temp = (v) => (v === null || v === undefined || !isFinite(v) ? '—' : (v >= 0 ? '+' : '') + Number(v).toFixed(2) + ' °C');
  function duration(s) {
    if (s === null || s === undefined || !isFinite(s)) return '—';
    s = Math.max(0, Math.round(s));
    const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
    return h > 0 ? `${h} h ${String(m).padStart(2, '0')} min` : m > 0 ? `${m} min ${String(r).padStart(2, '0')} s` : `${r} s`;
  }
  const when = (iso) => (iso ? String(iso).replace('T', ' ').replace(/\.\d+Z$/, 'Z') : '—');
  const stateBadge = (s) => el('span', {class: 'badge state-' + (s || 'unknown')}, s || 'unknown');

  // ---- confirmation of an action -----------------------------------------------
  // Resolves with the operator's name when confirmed, null when cancelled.
  function confirmAction(title, text) {
    const d = $('#confirm-dialog');
    $('#confirm-title').textContent = title;
    $('#confirm-text').textContent = text;
    $('#confirm-error').textContent = '';
    $('#confirm-who').value = me();
    return new Promise((resolve) => {
      const done = (v) => { d.close(); $('#confirm-yes').onclick = $('#confirm-no').onclick = null; resolve(v); };
      $('#confirm-no').onclick = () => done(null);
      $('#confirm-yes').onclick = (e) => {
        e.preventDefault();
        const who = $('#confirm-who').value.trim();
        if (!who) { $('#confirm-error').textContent = 'say who you are: the action is stored with your name'; return; }
        setMe(who);
        $('#me').value = who;
        done(who);
      };
      d.showModal();
    });
  }

  function setStatus(key, value) { status().dataset[key] = String(value); }

  return {api, el, $, table, section, num, temp, duration, when, stateBadge, token, setToken, me, setMe,
          takeTokenFromUrl, confirmAction, setStatus, noteError};
})();
