// samara dashboard page: follows /api/stream (Server-Sent Events), keeps
// the last window of plot bins on the client, and redraws at most 5 times
// a second. Read-only: it only ever GETs.
'use strict';

(function () {
  const body = document.body;
  let errors = 0;
  function countError() { errors += 1; body.dataset.errors = String(errors); }
  window.addEventListener('error', countError);
  window.addEventListener('unhandledrejection', countError);
  document.addEventListener('securitypolicyviolation', countError);
  const consoleError = console.error.bind(console);
  console.error = function (...args) { countError(); consoleError(...args); };

  const $ = (id) => document.getElementById(id);
  const fmt = (v, digits = 4) => (v === null || v === undefined || !isFinite(v)) ? '–'
      : Math.abs(v) >= 1e4 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(digits - 1)
      : v.toPrecision(digits);
  const fmtSe = (e) => e ? `${fmt(e.value)} ± ${fmt(e.se, 2)}` : '–';

  // ---- client-side plot history: bin ids and one array per column ----
  const COLUMNS = ['rate', 'commanded', 'setpoint', 'tach', 'fx', 'fy', 'fz', 'tx', 'ty', 'tz',
                   'thrust', 'torque', 'voltage', 'current', 'power'];
  let binS = 0.05, windowS = 60;
  let ids = [];
  let cols = Object.fromEntries(COLUMNS.map((c) => [c, []]));

  function appendSeries(s, replace) {
    if (!s || !s.bin) return;
    binS = s.bin_s || binS;
    if (replace) {
      // The history replaces what we have, except the bins that came on the
      // stream after it was built.
      const lastOfHistory = s.bin.length ? s.bin[s.bin.length - 1] : -Infinity;
      const newer = ids.findIndex((id) => id > lastOfHistory);
      const keepIds = newer < 0 ? [] : ids.slice(newer);
      const keepCols = Object.fromEntries(COLUMNS.map((c) => [c, newer < 0 ? [] : cols[c].slice(newer)]));
      ids = [];
      cols = Object.fromEntries(COLUMNS.map((c) => [c, []]));
      appendSeries(s, false);
      appendSeries(Object.assign({ bin: keepIds, bin_s: binS }, keepCols), false);
      return;
    }
    const last = ids.length ? ids[ids.length - 1] : -Infinity;
    for (let k = 0; k < s.bin.length; k += 1) {
      if (s.bin[k] <= last) continue;
      ids.push(s.bin[k]);
      for (const c of COLUMNS) cols[c].push(s[c] ? s[c][k] : null);
    }
    const keep = Math.ceil(windowS / binS);
    if (ids.length > keep) {
      const cut = ids.length - keep;
      ids = ids.slice(cut);
      for (const c of COLUMNS) cols[c] = cols[c].slice(cut);
    }
  }

  // ---- charts ----
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf'];
  Chart.defaults.animation = false;
  Chart.defaults.maintainAspectRatio = false;
  Chart.defaults.font.size = 11;
  function timeChart(id, title, series, yTitles) {
    const scales = {
      x: { type: 'linear', min: -windowS, max: 0,
           title: { display: true, text: 't − newest sample [s] (rig clock)' } },
    };
    yTitles.forEach((t, k) => {
      scales[k === 0 ? 'y' : `y${k}`] = { type: 'linear', position: k === 0 ? 'left' : 'right',
        title: { display: true, text: t }, grid: { drawOnChartArea: k === 0 } };
    });
    return new Chart($(id), {
      type: 'line',
      data: { datasets: series.map((s, k) => ({
        label: s.label, column: s.column, data: [], yAxisID: s.axis || 'y',
        borderColor: palette[k % palette.length], backgroundColor: palette[k % palette.length],
        borderWidth: 1.5, pointRadius: 0, borderDash: s.dash || [], spanGaps: false })) },
      options: { parsing: false, normalized: true, scales,
                 plugins: { title: { display: true, text: title }, legend: { position: 'bottom' } } },
    });
  }
  const charts = {
    rate: timeChart('c-rate', 'Turntable rate', [
      { label: 'measured', column: 'rate' }, { label: 'commanded (wire)', column: 'commanded' },
      { label: 'schedule setpoint', column: 'setpoint', dash: [6, 4] },
      { label: 'tachometer', column: 'tach' }], ['rate [rad/s]']),
    force: timeChart('c-force', 'Load cell forces', [
      { label: 'Fx', column: 'fx' }, { label: 'Fy', column: 'fy' }, { label: 'Fz', column: 'fz' }],
      ['force [N]']),
    torque: timeChart('c-torque', 'Load cell torques', [
      { label: 'Tx', column: 'tx' }, { label: 'Ty', column: 'ty' }, { label: 'Tz', column: 'tz' }],
      ['torque [N·m]']),
    thrust: timeChart('c-thrust', 'Thrust and drag torque (rig geometry)', [
      { label: 'thrust [N]', column: 'thrust' },
      { label: 'drag torque [N·m]', column: 'torque', axis: 'y1' }],
      ['thrust [N]', 'drag torque [N·m]']),
    power: timeChart('c-power', 'Supply or battery', [
      { label: 'voltage [V]', column: 'voltage' },
      { label: 'current [A]', column: 'current', axis: 'y1' },
      { label: 'power [W]', column: 'power', axis: 'y2' }],
      ['voltage [V]', 'current [A]', 'power [W]']),
  };
  // Window means against the fitted curve, one chart per coefficient.
  function pointsChart(id, title, yTitle, color, pointStyle) {
    return new Chart($(id), {
      type: 'scatter',
      data: { datasets: [
        { label: `${yTitle}, window means`, data: [], borderColor: color, backgroundColor: color,
          pointRadius: 4, pointStyle },
        { label: 'fit through the origin', data: [], type: 'line', borderColor: color,
          pointRadius: 0, borderWidth: 1.5, borderDash: [6, 4] }] },
      options: { parsing: false, scales: {
        x: { type: 'linear', min: 0, title: { display: true, text: 'Ω [rad/s]' } },
        y: { min: 0, title: { display: true, text: yTitle } } },
        plugins: { title: { display: true, text: title }, legend: { position: 'bottom' } } },
    });
  }
  const thrustPoints = pointsChart('c-points-t', 'Thrust: points so far against C_T Ω²', 'thrust [N]',
                                   palette[0], 'circle');
  const torquePoints = pointsChart('c-points-q', 'Drag torque: points so far against C_Q Ω²',
                                   'drag torque [N·m]', palette[1], 'rect');

  // Colored (non-grey) pixels in a chart's plot area: data, not axes or text.
  function inkPixels(chart) {
    const area = chart.chartArea;
    const ratio = chart.currentDevicePixelRatio || 1;
    const left = Math.floor(area.left * ratio), top = Math.floor(area.top * ratio);
    const width = Math.floor((area.right - area.left) * ratio);
    const height = Math.floor((area.bottom - area.top) * ratio);
    if (width <= 0 || height <= 0) return 0;
    const px = chart.ctx.getImageData(left, top, width, height).data;
    let n = 0;
    for (let k = 0; k < px.length; k += 16) {
      const r = px[k], g = px[k + 1], b = px[k + 2], a = px[k + 3];
      if (a > 128 && Math.max(r, g, b) - Math.min(r, g, b) > 60) n += 1;
    }
    return n;
  }

  let latest = null;
  let dirty = false;
  function redraw() {
    if (!dirty || !latest) return;
    dirty = false;
    const newest = ids.length ? ids[ids.length - 1] : 0;
    let drawn = 0;
    const ink = [];
    for (const [name, chart] of Object.entries(charts)) {
      let finite = 0;
      for (const ds of chart.data.datasets) {
        // Bins a slow sensor leaves empty (a 5 Hz supply in 50 ms bins) are
        // bridged; a silence over 1 s of rig time breaks the line.
        const y = cols[ds.column];
        const data = [];
        let previous = null;
        for (let k = 0; k < ids.length; k += 1) {
          if (y[k] === null || !isFinite(y[k])) continue;
          const x = (ids[k] - newest) * binS;
          if (previous !== null && x - previous > 1.0) data.push({ x: previous + binS, y: null });
          data.push({ x, y: y[k] });
          previous = x;
          finite += 1;
        }
        ds.data = data;
      }
      chart.update('none');
      if (finite >= 2) drawn += 1;
      ink.push(`${name}:${inkPixels(chart)}`);
    }
    const e = latest.estimates;
    const pts = e && e.points ? e.points.filter((p) => p.thrust_N !== null) : [];
    const top = pts.length ? Math.max(...pts.map((p) => p.omega_rad_per_s)) * 1.1 : 0;
    const curve = (c) => (c && pts.length
      ? Array.from({ length: 41 }, (_, k) => ({ x: top * k / 40, y: c.value * (top * k / 40) ** 2 }))
      : []);
    for (const [name, chart, key, coefficient] of [
      ['points_thrust', thrustPoints, 'thrust_N', e && e.C_T],
      ['points_torque', torquePoints, 'torque_Nm', e && e.C_Q]]) {
      chart.data.datasets[0].data = pts.map((p) => ({ x: p.omega_rad_per_s, y: p[key] }));
      chart.data.datasets[1].data = curve(coefficient);
      chart.update('none');
      if (pts.length) drawn += 1;
      ink.push(`${name}:${inkPixels(chart)}`);
    }
    body.dataset.drawn = String(drawn);
    body.dataset.ink = ink.join(',');
  }
  setInterval(redraw, 200);

  // ---- tables and numbers ----
  function row(cells, bad) {
    const tr = document.createElement('tr');
    if (bad) tr.className = 'bad';
    for (const c of cells) {
      const td = document.createElement('td');
      td.textContent = c;
      tr.appendChild(td);
    }
    return tr;
  }
  function fill(tbody, rows) { tbody.replaceChildren(...rows); }

  function show(s) {
    const p = s.progress;
    const cp = s.campaign_progress;
    $('p-run').textContent = cp
      ? `${cp.run} / ${cp.runs}${cp.eta_wall_s != null ? `, ETA ${fmt(cp.eta_wall_s, 3)} s` : ''}`
      : '–';
    $('p-config').textContent = s.config ?? '–';
    $('p-kind').textContent = p ? p.kind : '–';
    $('p-step').textContent = p ? `${p.step + 1}${p.planned_steps ? ` / ${p.planned_steps}` : ''}` : '–';
    $('p-phase').textContent = s.phase ?? '–';
    $('p-setpoint').textContent = fmt(s.setpoint_rate_rad_per_s);
    $('p-phase-left').textContent = p ? fmt(p.phase_remaining_s, 3) : '–';
    $('p-eta').textContent = p ? fmt(p.eta_wall_s, 3) : '–';
    $('p-clock').textContent = p ? fmt(p.rig_clock_rate, 3) : '–';
    if (p && p.planned_steps) {
      const frac = p.phase === 'done' ? 1 : Math.min(1, (p.step + 0.5) / p.planned_steps);
      $('p-bar').style.width = `${(100 * frac).toFixed(1)}%`;
    }
    $('n-rate').textContent = fmt(s.turntable_rate_rad_per_s);
    $('n-cmd').textContent = fmt(s.turntable_commanded_rad_per_s);
    $('n-force').textContent = s.force_N ? s.force_N.map((v) => fmt(v, 3)).join(', ') : '–';
    $('n-torque').textContent = s.torque_Nm ? s.torque_Nm.map((v) => fmt(v, 3)).join(', ') : '–';
    $('n-thrust').textContent = fmt(s.thrust_N);
    $('n-drag').textContent = fmt(s.drag_torque_Nm);
    $('n-volts').textContent = fmt(s.voltage_V);
    $('n-amps').textContent = fmt(s.current_A);
    $('n-watts').textContent = fmt(s.power_W);

    const rig = s.rig || {};
    $('rig').textContent = rig.source
      ? `rig: ${rig.name || rig.file || '?'} (${rig.command || '?'} on ${rig.hostname || '?'}, from ${rig.source})`
      : 'rig: unknown (no SAMARA_SESSION or SAMARA_LOG_INFO yet)';
    $('thrust-note').textContent = rig.geometry ? '' : (rig.message || 'rig geometry unknown');

    const e = s.estimates;
    $('e-ct').textContent = e ? fmtSe(e.C_T) : '–';
    $('e-cq').textContent = e ? fmtSe(e.C_Q) : '–';
    $('e-n').textContent = e ? String(e.n_points) : '0';
    $('e-message').textContent = e ? e.message : 'estimates after the first completed MEASURE window';
    fill($('campaign').tBodies[0], (s.campaign || []).map((c) => row([
      c.config, c.kind, String(c.n_points), c.C_T ? fmt(c.C_T.value) : '–', c.C_T ? fmt(c.C_T.se, 2) : '–',
      c.C_Q ? fmt(c.C_Q.value) : '–', c.C_Q ? fmt(c.C_Q.se, 2) : '–'])));

    fill($('channels').tBodies[0], Object.entries(s.channels || {}).map(([name, c]) => row([
      name, String(c.count), c.rate_Hz.toFixed(1), String(c.lost), String(c.malformed),
      c.age_s.toFixed(1)], c.stale || c.lost_recent)));
    fill($('devices').tBodies[0], Object.entries(s.devices || {}).map(([name, d]) => row([
      name, d.state, String(d.dropped), String(d.malformed), String(d.timeouts), d.last_fault || ''],
      d.state === 'fault' || d.last_fault)));
  }

  // ---- the stream ----
  let lastVersion = 0;
  let events = 0;
  let historyPending = false;
  function loadHistory() {
    if (historyPending) return;
    historyPending = true;
    fetch('/api/history', { cache: 'no-store' })
      .then((r) => r.json())
      .then((h) => { windowS = h.window_s || windowS; appendSeries(h.series, true); dirty = true; })
      .catch(() => {})
      .finally(() => { historyPending = false; });
  }
  function connect() {
    const source = new EventSource('/api/stream');
    source.onopen = () => { $('link').textContent = 'live'; $('link').className = 'badge'; loadHistory(); };
    source.onerror = () => { $('link').textContent = 'reconnecting'; $('link').className = 'badge bad'; };
    source.onmessage = (ev) => {
      const s = JSON.parse(ev.data);
      // A skipped event leaves a gap in the plot bins: reload the window.
      if (lastVersion && s.version !== lastVersion + 1) loadHistory();
      lastVersion = s.version;
      appendSeries(s.series, false);
      latest = s;
      dirty = true;
      events += 1;
      body.dataset.events = String(events);
      show(s);
    };
  }
  connect();
}());
