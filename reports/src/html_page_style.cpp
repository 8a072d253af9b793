// html_page_style.cpp — the styles of every ATS page: screen (readable at 1280 px without
// horizontal scrolling) and print (A4 portrait, charts at the printed width, tables wrapped).
#include "html_page_script.hpp"

namespace ats::reports::detail {

std::string_view page_css() {
  return R"ATSCSS(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1b1f24;background:#fff;font-size:15px}
main{max-width:1200px;margin:0 auto;padding:16px 24px 48px;box-sizing:border-box}
h1{font-size:1.6em;margin:.4em 0}
h2{font-size:1.3em;margin:1.6em 0 .5em;border-bottom:1px solid #d0d7de;padding-bottom:.2em}
h3{font-size:1.1em;margin:1.2em 0 .4em}
p{max-width:62em;line-height:1.4}
table{border-collapse:collapse;margin:.5em 0 1em;font-size:.92em;max-width:100%}
caption{text-align:left;font-weight:600;padding:.2em 0}
th,td{border:1px solid #d0d7de;padding:3px 8px;text-align:left;vertical-align:top;overflow-wrap:anywhere}
th{background:#f6f8fa;overflow-wrap:break-word}  /* headers break between words, not inside them */
td.num,th.num{text-align:right;font-variant-numeric:tabular-nums}
td.num{white-space:nowrap}
tr.pass td,td.pass{background:#e6f4ea} tr.fail td,td.fail{background:#fde7e9} tr.warn td,td.warn{background:#fff4d6}
table.kv th{width:16em}
.note{border-left:4px solid #d4a72c;background:#fff8e1;padding:8px 12px;margin:.8em 0}
.note.fail{border-color:#cf222e;background:#ffebe9}
.note.info{border-color:#57606a;background:#f6f8fa}
.chart{margin:.6em 0 1.4em;min-width:0}
.chart .tools{font-size:.8em;color:#57606a;margin:2px 0}
.chart .tools button{font-size:1em;margin-right:8px}
.chart .hover{font-size:.85em;color:#1b1f24;min-height:1.3em;padding:2px 4px;background:#f6f8fa}
.chart .hover.pinned{outline:1px solid #1f5fa8}
.chart-row{display:grid;grid-template-columns:1fr 1fr;gap:0 24px}
@media (max-width:900px){.chart-row{grid-template-columns:1fr}}
.u-legend{font-size:.85em}
.u-title{font-size:1.05em !important}
pre{background:#f6f8fa;padding:8px;overflow:auto;font-size:.85em;white-space:pre-wrap}
nav ul{columns:2;font-size:.9em}
footer{color:#57606a;font-size:.8em;margin-top:3em}
#ats-status{display:none}
@page{size:A4 portrait;margin:12mm}
@media print{
 body{font-size:10pt}
 main{max-width:none;padding:0}
 nav,.chart .tools,.chart .hover,footer{display:none}
 h2{break-after:avoid;margin-top:1em}
 h3{break-after:avoid}
 .chart{break-inside:avoid;margin:.2em 0 .6em}
 .chart-row{grid-template-columns:1fr 1fr;gap:0 4mm}  /* A4 is narrower than 900 px: keep pairs side by side */
 table{font-size:8.5pt;break-inside:auto}
 tr{break-inside:avoid}
 th,td{padding:1px 4px}
 details{display:none}
 .u-legend{font-size:7.5pt}
}
)ATSCSS";
}

}  // namespace ats::reports::detail
