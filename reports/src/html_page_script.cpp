// html_page_script.cpp — the JS written by ATS for its reports (no external code except the
// embedded uPlot): the error collector and the chart builder. The styles are in
// html_page_style.cpp. Kept apart from html_page.cpp so the C++ stays readable.
#include "html_page_script.hpp"

namespace ats::reports::detail {

std::string_view page_error_script() {
  return R"ATSJS(
(function () {
  "use strict";
  var errors = [];
  function note(msg) {
    errors.push(String(msg));
    var st = document.getElementById("ats-status");
    if (st) st.setAttribute("data-errors", errors.join(" | "));
  }
  window.atsNoteError = note;
  window.addEventListener("error", function (e) {
    note((e.message || "error") + (e.filename ? " at " + e.filename + ":" + e.lineno : ""));
  });
  window.addEventListener("unhandledrejection", function (e) { note("unhandled rejection: " + e.reason); });
  var orig = console.error;
  console.error = function () {
    note(Array.prototype.join.call(arguments, " "));
    return orig.apply(console, arguments);
  };
})();
)ATSJS";
}

std::string_view page_chart_script() {
  return R"ATSJS(
(function () {
  "use strict";
  var status = document.getElementById("ats-status");
  var specs = JSON.parse(document.getElementById("ats-chart-data").textContent);
  var palette = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                 "#e377c2", "#17becf", "#7f7f7f", "#bcbd22"];
  var rendered = 0, failed = [], info = {}, built = [];
  var pr = (typeof uPlot !== "undefined" && uPlot.pxRatio) || window.devicePixelRatio || 1;
  var SAFE_LINK = /^[A-Za-z0-9._\/-]+$/;
  function fmt(v) {
    if (v == null || !isFinite(v)) return "\u2014";
    var a = Math.abs(v);
    return (a !== 0 && (a < 1e-3 || a >= 1e6)) ? v.toExponential(4) : String(+v.toPrecision(7));
  }
  function plotHash(u) {
    // Sum of the plot area's pixel bytes: changes when series are drawn over the grid.
    var c = u.ctx.canvas;
    if (!c.width || !c.height) return -1;
    var b = u.bbox;
    var w = Math.max(1, Math.floor(b.width)), h = Math.max(1, Math.floor(b.height));
    var d = u.ctx.getImageData(Math.floor(b.left), Math.floor(b.top), w, h).data, s = 0, nz = 0;
    for (var i = 0; i < d.length; i += 4) {
      s += d[i] + 3 * d[i + 1] + 7 * d[i + 2] + 11 * d[i + 3];
      if (d[i + 3] !== 0) nz++;
    }
    return nz === 0 ? 0 : s;
  }
  function overflowPx() {
    var e = document.documentElement;
    return Math.max(0, e.scrollWidth - e.clientWidth);
  }
  function publish() {
    status.setAttribute("data-charts-rendered", String(rendered));
    status.setAttribute("data-charts-failed", failed.join(" "));
    var list = [];
    specs.forEach(function (s) { if (info[s.id]) list.push(info[s.id]); });
    status.setAttribute("data-chart-info", JSON.stringify(list));
    status.setAttribute("data-overflow-px", String(overflowPx()));
  }
  function font(px, bold) { return (bold ? "600 " : "") + Math.round(px * pr) + "px system-ui,sans-serif"; }
  function inside(v, lo, hi) { return v >= lo - 0.5 && v <= hi + 0.5; }
  // Bands (shaded ranges, reference lines) under the grid and the data; returns how many show.
  function drawBands(u, spec) {
    var ctx = u.ctx, b = u.bbox, n = 0;
    ctx.save();
    ctx.beginPath();
    ctx.rect(b.left, b.top, b.width, b.height);
    ctx.clip();
    spec.bands.forEach(function (band) {
      if (band.from == null || band.to == null) return;
      var color = band.color || "rgba(120,120,120,0.14)", line = band.from === band.to, lx, ly;
      if (band.axis === "x") {
        var x0 = u.valToPos(Math.min(band.from, band.to), "x", true), x1 = u.valToPos(Math.max(band.from, band.to), "x", true);
        var l = Math.max(b.left, x0), r = Math.min(b.left + b.width, x1);
        if (line ? !inside(x0, b.left, b.left + b.width) : r <= l) return;
        if (line) { ctx.strokeStyle = color; ctx.lineWidth = pr; ctx.setLineDash([4 * pr, 3 * pr]);
                    ctx.beginPath(); ctx.moveTo(x0, b.top); ctx.lineTo(x0, b.top + b.height); ctx.stroke(); ctx.setLineDash([]); }
        else { ctx.fillStyle = color; ctx.fillRect(l, b.top, r - l, b.height); }
        lx = (line ? x0 : l) + 3 * pr; ly = b.top + b.height - 4 * pr;
        ctx.textAlign = "left";
      } else {
        var y0 = u.valToPos(Math.max(band.from, band.to), "y", true), y1 = u.valToPos(Math.min(band.from, band.to), "y", true);
        var t = Math.max(b.top, y0), btm = Math.min(b.top + b.height, y1);
        if (line ? !inside(y0, b.top, b.top + b.height) : btm <= t) return;
        if (line) { ctx.strokeStyle = color; ctx.lineWidth = 1.5 * pr; ctx.setLineDash([6 * pr, 4 * pr]);
                    ctx.beginPath(); ctx.moveTo(b.left, y0); ctx.lineTo(b.left + b.width, y0); ctx.stroke(); ctx.setLineDash([]); }
        else { ctx.fillStyle = color; ctx.fillRect(b.left, t, b.width, btm - t); }
        lx = band.label_at_start ? b.left + 4 * pr : b.left + b.width - 4 * pr;
        ly = (line ? y0 : t) + (line ? -3 * pr : 12 * pr);
        ctx.textAlign = band.label_at_start ? "left" : "right";
      }
      n++;
      if (band.label) {
        ctx.font = font(11);
        ctx.fillStyle = "#444";
        ctx.fillText(band.label, lx, ly);
      }
    });
    ctx.restore();
    return n;
  }
  // Vertical event markers over the data, labels staggered in up to three rows.
  function drawMarkers(u, spec) {
    var ctx = u.ctx, b = u.bbox, n = 0, rows = [-1e9, -1e9, -1e9];
    ctx.save();
    ctx.font = font(10.5);
    ctx.textAlign = "left";
    spec.markers.slice().sort(function (p, q) { return p.x - q.x; }).forEach(function (m) {
      var x = u.valToPos(m.x, "x", true);
      if (!inside(x, b.left, b.left + b.width)) return;
      n++;
      ctx.strokeStyle = m.color || "#6e7781";
      ctx.lineWidth = pr;
      ctx.setLineDash(m.dashed ? [3 * pr, 3 * pr] : []);
      ctx.beginPath(); ctx.moveTo(x, b.top); ctx.lineTo(x, b.top + b.height); ctx.stroke();
      if (!m.label) return;
      var w = ctx.measureText(m.label).width;
      for (var r = 0; r < rows.length; r++) {
        if (rows[r] + 4 * pr < x) {
          ctx.fillStyle = "rgba(255,255,255,0.8)";
          ctx.fillRect(x + 2 * pr, b.top + (2 + 13 * r) * pr, w + 2 * pr, 12 * pr);
          ctx.fillStyle = m.color || "#444";
          ctx.fillText(m.label, x + 3 * pr, b.top + (12 + 13 * r) * pr);
          rows[r] = x + w + 3 * pr;
          break;
        }
      }
    });
    ctx.setLineDash([]);
    ctx.restore();
    return n;
  }
  // Text beside labelled points (e.g. the Nelson rule of a flagged run).
  function drawPointLabels(u, spec) {
    var ctx = u.ctx, b = u.bbox, n = 0;
    ctx.save();
    ctx.font = font(11, true);
    ctx.textAlign = "left";
    spec.series.forEach(function (s, si) {
      if (!s.point_labels || !s.point_labels.length) return;
      var ys = u.data[si + 1], scale = s.right_axis ? "y2" : "y";
      ctx.fillStyle = s.color || palette[si % palette.length];
      for (var i = 0; i < s.point_labels.length; i++) {
        var text = s.point_labels[i];
        if (!text || ys[i] == null) continue;
        var x = u.valToPos(u.data[0][i], "x", true), y = u.valToPos(ys[i], scale, true);
        if (!inside(x, b.left, b.left + b.width) || !inside(y, b.top, b.top + b.height)) continue;
        var w = ctx.measureText(text).width;
        var tx = x + 7 * pr + w > b.left + b.width ? x - 7 * pr - w : x + 7 * pr;
        ctx.fillText(text, tx, Math.max(b.top + 11 * pr, y - 5 * pr));
        n++;
      }
    });
    ctx.restore();
    return n;
  }
  function yRange(spec) {
    var lo = null, hi = null;
    spec.bands.forEach(function (band) {
      if (band.axis !== "y" || !band.in_range || band.from == null || band.to == null) return;
      lo = lo == null ? Math.min(band.from, band.to) : Math.min(lo, band.from, band.to);
      hi = hi == null ? Math.max(band.from, band.to) : Math.max(hi, band.from, band.to);
    });
    if (lo == null) return null;
    return function (u, min, max) {
      var a = min == null ? lo : Math.min(min, lo), z = max == null ? hi : Math.max(max, hi);
      var pad = (z - a) * 0.06 || Math.abs(z) * 0.06 || 1;
      return [a - pad, z + pad];
    };
  }
  function countPoints(spec) {
    var n = 0;
    for (var s = 1; s < spec.data.length; s++)
      for (var i = 0; i < spec.data[s].length; i++) if (spec.data[s][i] != null) n++;
    return n;
  }
  function hoverLine(el, spec, idx) {
    while (el.firstChild) el.removeChild(el.firstChild);
    if (idx == null || idx < 0 || idx >= spec.row_info.length) { el.textContent = "\u00a0"; return; }
    el.appendChild(document.createTextNode(spec.row_info[idx]));
    var link = spec.row_links[idx];
    if (link && SAFE_LINK.test(link) && link.indexOf("..") < 0) {
      el.appendChild(document.createTextNode(" \u00b7 "));
      var a = document.createElement("a");
      a.setAttribute("href", link);
      a.textContent = "run report " + link;
      el.appendChild(a);
    }
  }
  function build(spec) {
    var host = document.getElementById("chart-" + spec.id);
    var xs = spec.data[0];
    var xName = spec.x_label.replace(/\s*\(.*$/, "");  // the legend names x without its unit
    var series = [{ label: xName, value: function (u, v) { return fmt(v); } }];
    spec.series.forEach(function (s, i) {
      var color = s.color || palette[i % palette.length];
      var o = {
        label: s.label, stroke: color, width: s.points ? 0 : 1.5, scale: s.right_axis ? "y2" : "y",
        spanGaps: !!s.span_gaps,
        value: function (u, v) { return fmt(v) + (s.unit && v != null ? " " + s.unit : ""); }
      };
      if (s.dashed) o.dash = [6, 4];
      if (s.points) {
        o.paths = function () { return null; };
        o.points = { show: true, size: s.point_size || 3, space: 0, fill: color, stroke: color };
      } else if (s.with_markers) {
        o.points = { show: true, size: s.point_size || 5, space: 0, fill: color, stroke: color };
      } else {
        o.points = { show: false };
      }
      series.push(o);
    });
    var xAxis = { label: spec.x_label };
    var scales = { x: { time: false }, y: { auto: true } };
    if (spec.x_integer) {
      xAxis.incrs = [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 5000, 10000];
      xAxis.values = function (u, splits) { return splits.map(function (v) { return v == null ? "" : String(Math.round(v)); }); };
      scales.x.range = function (u, min, max) { return [min - 0.6, max + 0.6]; };
    }
    var yr = yRange(spec);
    if (yr) scales.y.range = yr;
    var axes = [xAxis, { label: spec.y_label, scale: "y", size: 70 }];
    if (spec.y2_label) {
      axes.push({ label: spec.y2_label, scale: "y2", side: 1, size: 70, grid: { show: false } });
      scales.y2 = { auto: true };
    }
    var checked = false, before = -1, counts = { bands: 0, markers: 0, labels: 0 };
    var hover = host.querySelector(".hover"), pinned = false;
    var opts = {
      title: spec.title, width: Math.max(280, host.clientWidth || 900), height: spec.height_px,
      series: series, axes: axes, scales: scales,
      cursor: { drag: { x: true, y: false, setScale: true } },
      legend: { live: true },
      hooks: {
        drawClear: [function (u) { counts.bands = drawBands(u, spec); }],
        drawAxes: [function (u) { if (!checked) before = plotHash(u); }],
        draw: [function (u) {
          if (!checked) {
            checked = true;
            var after = plotHash(u);
            if (after > 0 && after !== before) { rendered++; host.setAttribute("data-rendered", "1"); }
            else { failed.push(spec.id); host.setAttribute("data-rendered", "0"); }
          }
          counts.markers = drawMarkers(u, spec);
          counts.labels = drawPointLabels(u, spec);
          info[spec.id] = { id: spec.id, points: countPoints(spec), x_label: spec.x_label, y_label: spec.y_label,
                            y2_label: spec.y2_label, bands: counts.bands, markers: counts.markers,
                            labels: counts.labels };
          publish();
        }],
        setCursor: [function (u) { if (hover && !pinned) hoverLine(hover, spec, u.cursor.idx); }]
      }
    };
    var u = new uPlot(opts, spec.data, host.querySelector(".plot"));
    function resetZoom() {
      if (xs.length) u.setScale("x", { min: xs[0] - (spec.x_integer ? 0.6 : 0), max: xs[xs.length - 1] + (spec.x_integer ? 0.6 : 0) });
    }
    u.over.addEventListener("dblclick", resetZoom);
    host.querySelector("button.reset").addEventListener("click", resetZoom);
    if (hover) {
      var down = null;
      u.over.addEventListener("mousedown", function (e) { down = [e.clientX, e.clientY]; });
      u.over.addEventListener("mouseup", function (e) {
        if (down && Math.abs(e.clientX - down[0]) < 4 && Math.abs(e.clientY - down[1]) < 4) {
          pinned = !pinned;
          hover.classList.toggle("pinned", pinned);
          if (!pinned) hoverLine(hover, spec, u.cursor.idx);
        }
        down = null;
      });
    }
    built.push({ u: u, host: host, spec: spec });
  }
  function fit(printing) {
    built.forEach(function (c) {
      var w = Math.max(printing ? 200 : 280, c.host.clientWidth || 900);
      c.u.setSize({ width: w, height: printing ? Math.round(c.spec.height_px * 0.75) : c.spec.height_px });
    });
  }
  specs.forEach(function (spec) {
    try { build(spec); }
    catch (e) { failed.push(spec.id); publish(); window.atsNoteError("chart " + spec.id + ": " + e); }
  });
  publish();
  window.addEventListener("resize", function () { fit(false); publish(); });
  window.addEventListener("beforeprint", function () { fit(true); });
  window.addEventListener("afterprint", function () { fit(false); });
  if (window.matchMedia) {
    var mq = window.matchMedia("print");
    var onChange = function (e) { fit(e.matches); };
    if (mq.addEventListener) mq.addEventListener("change", onChange); else if (mq.addListener) mq.addListener(onChange);
  }
})();
)ATSJS";
}

}  // namespace ats::reports::detail
