// html_page_script.cpp — CSS and JS written by ATS for its reports (no external code
// except the embedded uPlot). Kept apart from html_page.cpp so the C++ stays readable.
#include "html_page_script.hpp"

namespace ats::reports::detail {

std::string_view page_css() {
  return R"ATSCSS(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1b1f24;background:#fff}
main{max-width:1200px;margin:0 auto;padding:16px 24px 48px}
h1{font-size:1.6em;margin:.4em 0}
h2{font-size:1.25em;margin:1.6em 0 .5em;border-bottom:1px solid #d0d7de;padding-bottom:.2em}
h3{font-size:1.05em;margin:1.2em 0 .4em}
table{border-collapse:collapse;margin:.5em 0 1em;font-size:.9em}
caption{text-align:left;font-weight:600;padding:.2em 0}
th,td{border:1px solid #d0d7de;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#f6f8fa}
td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.pass td{background:#e6f4ea} tr.fail td{background:#fde7e9} tr.warn td{background:#fff4d6}
.note{border-left:4px solid #d4a72c;background:#fff8e1;padding:8px 12px;margin:.8em 0}
.note.fail{border-color:#cf222e;background:#ffebe9}
.chart{margin:.6em 0 1.4em}
.chart .tools{font-size:.8em;color:#57606a;margin:2px 0}
.chart .tools button{font-size:1em;margin-right:8px}
pre{background:#f6f8fa;padding:8px;overflow:auto;font-size:.85em}
nav ul{columns:2;font-size:.9em}
footer{color:#57606a;font-size:.8em;margin-top:3em}
#ats-status{display:none}
)ATSCSS";
}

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
  var rendered = 0, failed = [];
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
  function publish() {
    status.setAttribute("data-charts-rendered", String(rendered));
    status.setAttribute("data-charts-failed", failed.join(" "));
  }
  function build(spec) {
    var host = document.getElementById("chart-" + spec.id);
    var xs = spec.data[0];
    var series = [{ label: spec.x_label, value: function (u, v) { return fmt(v); } }];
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
        o.points = { show: true, size: 3, space: 0, fill: color, stroke: color };
      } else {
        o.points = { show: false };
      }
      series.push(o);
    });
    var axes = [{ label: spec.x_label }, { label: spec.y_label, scale: "y", size: 80 }];
    var scales = { x: { time: false }, y: { auto: true } };
    if (spec.y2_label) {
      axes.push({ label: spec.y2_label, scale: "y2", side: 1, size: 80, grid: { show: false } });
      scales.y2 = { auto: true };
    }
    var checked = false, before = -1;
    var opts = {
      title: spec.title, width: Math.max(320, host.clientWidth || 900), height: spec.height_px,
      series: series, axes: axes, scales: scales,
      cursor: { drag: { x: true, y: false, setScale: true } },
      legend: { live: true },
      hooks: {
        drawAxes: [function (u) { if (!checked) before = plotHash(u); }],
        draw: [function (u) {
          if (checked) return;
          checked = true;
          var after = plotHash(u);
          if (after > 0 && after !== before) { rendered++; host.setAttribute("data-rendered", "1"); }
          else { failed.push(spec.id); host.setAttribute("data-rendered", "0"); }
          publish();
        }]
      }
    };
    var u = new uPlot(opts, spec.data, host.querySelector(".plot"));
    function resetZoom() {
      if (xs.length) u.setScale("x", { min: xs[0], max: xs[xs.length - 1] });
    }
    u.over.addEventListener("dblclick", resetZoom);
    host.querySelector("button.reset").addEventListener("click", resetZoom);
    window.addEventListener("resize", function () {
      u.setSize({ width: Math.max(320, host.clientWidth || 900), height: spec.height_px });
    });
  }
  specs.forEach(function (spec) {
    try { build(spec); }
    catch (e) { failed.push(spec.id); publish(); window.atsNoteError("chart " + spec.id + ": " + e); }
  });
  publish();
})();
)ATSJS";
}

}  // namespace ats::reports::detail
