// charts.js — uPlot charts (compiled in from npm, served as /assets/uplot.js) that grow
// as rows arrive. Drag to zoom in, double-click to see everything again; the legend
// shows the values under the cursor.
'use strict';

const Charts = (() => {
  const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f',
                   '#bcbd22', '#17becf'];

  // spec: {title, xLabel, yLabel, height, series: [{label, unit, color, dash, points, marks}]}
  // points: markers only; marks: a line with a marker at every value (few values).
  function make(container, spec) {
    const series = [{label: spec.xLabel}];
    spec.series.forEach((s, i) => series.push({
      label: s.label,
      stroke: s.color || PALETTE[i % PALETTE.length],
      width: s.points ? 0 : 1.5,
      dash: s.dash ? [6, 4] : undefined,
      points: s.points || s.marks ? {show: true, size: 7, fill: s.color || PALETTE[i % PALETTE.length]} : {show: false},
      value: (u, v) => (v === null || v === undefined ? '—' : v.toFixed(3) + (s.unit ? ' ' + s.unit : '')),
    }));
    const data = [[], ...spec.series.map(() => [])];
    const width = () => Math.max(320, container.clientWidth || 900);
    const plot = new uPlot({
      title: spec.title, width: width(), height: spec.height || 300, series,
      scales: {x: {time: false}},
      axes: [{label: spec.xLabel}, {label: spec.yLabel, size: 60}],
      cursor: {drag: {x: true, y: false}},
    }, data, container);
    container.addEventListener('dblclick', () => plot.setData(data, true));
    window.addEventListener('resize', () => plot.setSize({width: width(), height: spec.height || 300}));
    return {
      plot,
      rows: () => data[0].length,
      // Replace everything: x values and one array per series.
      set(x, cols) {
        data[0] = x.slice();
        for (let k = 1; k < data.length; k++) data[k] = (cols[k - 1] || []).slice();
        plot.setData(data);
      },
      // Append rows (x ascending after what is there).
      append(x, cols) {
        for (let i = 0; i < x.length; i++) {
          data[0].push(x[i]);
          for (let k = 1; k < data.length; k++) data[k].push(cols[k - 1] ? cols[k - 1][i] : null);
        }
        plot.setData(data);
      },
    };
  }

  // The run clock in minutes for a run planned under two hours, else in hours.
  function timeAxis(planned_s) {
    const minutes = planned_s !== null && planned_s !== undefined && planned_s < 2 * 3600;
    const div = minutes ? 60 : 3600;
    return {label: minutes ? 'time since start (min)' : 'time since start (h)', of: (ts) => ts.map((t) => t / div)};
  }

  return {make, timeAxis, PALETTE};
})();
