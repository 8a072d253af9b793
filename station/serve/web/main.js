// main.js — the header (operator's name, token) and the view chosen by the path.
'use strict';

(() => {
  const {$, token, setToken, me, setMe, takeTokenFromUrl, setStatus} = ATS;

  function showAccess() {
    const ok = token() !== '';
    $('#access').textContent = ok ? 'actions enabled' : 'read-only';
    $('#access').className = 'badge ' + (ok ? 'access-ok' : 'access-ro');
    $('#token-button').textContent = ok ? 'token…' : 'enter token';
    document.dispatchEvent(new Event('ats-token'));
  }

  function header() {
    takeTokenFromUrl();
    $('#me').value = me();
    $('#me').addEventListener('change', () => setMe($('#me').value));
    const d = $('#token-dialog');
    $('#token-button').addEventListener('click', () => { $('#token-input').value = ''; d.showModal(); });
    $('#token-cancel').addEventListener('click', () => d.close());
    $('#token-forget').addEventListener('click', () => { setToken(''); d.close(); showAccess(); });
    $('#token-form').addEventListener('submit', (e) => {
      e.preventDefault();
      const t = $('#token-input').value.trim().toLowerCase();
      if (/^[0-9a-f]{32}$/.test(t)) { setToken(t); d.close(); showAccess(); }
      else $('#token-input').setCustomValidity('32 hex digits, as ats serve printed it');
    });
    $('#token-input').addEventListener('input', () => $('#token-input').setCustomValidity(''));
    showAccess();
  }

  function route() {
    const root = $('#app');
    const path = decodeURIComponent(location.pathname);
    let m;
    const view = (name) => {
      setStatus('view', name);
      const nav = document.querySelector(`[data-nav=${name}]`);
      if (nav) nav.classList.add('current');
    };
    if (path === '/') { view('station'); return StationView.render(root); }
    if ((m = /^\/start\/([^/]+)$/.exec(path))) { view('start'); return StartView.render(root, m[1]); }
    if ((m = /^\/runs\/(\d+)$/.exec(path))) { view('run'); return RunView.render(root, m[1]); }
    if (path === '/history') { view('history'); return HistoryView.render(root); }
    if ((m = /^\/devices\/([^/]+)\/compare$/.exec(path))) { view('compare'); return DeviceView.renderCompare(root, m[1]); }
    if ((m = /^\/devices\/([^/]+)$/.exec(path))) { view('device'); return DeviceView.render(root, m[1]); }
    view('none');
    root.textContent = 'No such page.';
  }

  header();
  Promise.resolve(route()).then(() => setStatus('ready', 'true'));
})();
