// report.html's own style and scripts: the error-bar plugin, the script that draws every plot of
// the data block with the inlined Chart.js, and the long tables' filters. They publish what they
// did for tests: window.asbenchRendered, window.asbenchErrors, window.asbenchErrorBars (what each
// chart's bars span, read back from their pixels) and window.asbenchCharts.
#include "report/html_parts.hpp"

namespace asb::report::html {

const char* const page_style = R"css(
* { box-sizing: border-box; }
body { font: 14px/1.35 sans-serif; margin: 0.6em 1.2em 2em; color: #222; }
h1 { font-size: 1.3em; margin: 0 0 0.25em; }
h2 { font-size: 1.12em; margin: 0.8em 0 0.3em; border-bottom: 1px solid #ccc; }
h3 { font-size: 1em; margin: 0.7em 0 0.2em; }
nav { font-size: 0.9em; margin: 0 0 0.3em; }
nav a { margin-right: 0.9em; }
table { border-collapse: collapse; margin: 0.25em 0 0.5em; font-size: 0.88em; }
th, td { border: 1px solid #bbb; padding: 0.12em 0.45em; text-align: left; vertical-align: top; }
th { background: #eee; }
td.num { text-align: right; white-space: nowrap; }
td.method { min-width: 12em; max-width: 16em; font-size: 0.9em; }
td.derived { min-width: 9em; }
table.timings, table.sizes { font-size: 0.84em; }
table.sizes > tbody > tr > td:first-child { max-width: 12em; overflow-wrap: anywhere; }
td.skipped { max-width: 30em; font-size: 0.9em; }
.dim { color: #666; font-weight: normal; font-size: 0.92em; }
.good { color: #1b5e20; margin: 0.2em 0; }
.badge { display: inline-block; padding: 0 0.4em; border-radius: 3px; }
.v-crashed, .v-timed_out, .v-error { background: #ef9a9a; }
.v-oracle_disagreement { background: #d7c4f0; }
.v-failed, .v-regressed, .v-unexpected_pass { background: #f8c4c4; }
.v-warned { background: #ffd982; }
.v-expected_failure { background: #e3ebc9; }
.v-skipped { background: #e4e4e4; color: #555; }
.v-passed { background: #d3f1d3; }
.absent { color: #999; }
table.counts td.count { font-size: 1.3em; font-weight: bold; text-align: center; min-width: 4.2em; }
table.counts td.zero { color: #bbb; font-weight: normal; }
table.identity td, table.identity th { font-size: 0.95em; }
.problem { border-left: 5px solid #c62828; background: #fff6f6; padding: 0.25em 0.6em; margin: 0.3em 0; }
.problem.v-crashed-edge, .problem.v-timed_out-edge, .problem.v-error-edge { border-left-color: #7f0000; }
.problem.v-oracle_disagreement-edge { border-left-color: #5e35b1; }
.problem .reason { white-space: nowrap; overflow: hidden; text-overflow: ellipsis; }
.problem code { background: #f1f1f1; white-space: pre-wrap; word-break: break-all; font-size: 0.88em; }
.problem ul { margin: 0.1em 0 0.1em 1.2em; padding: 0; }
table.warned { margin-top: 0.1em; }
details > summary { cursor: pointer; }
details.long { margin: 0.35em 0; }
details.long > summary { font-weight: bold; }
details.known, details.more { margin: 0.3em 0; }
details.known ul { margin: 0.2em 0 0.2em 1.2em; padding: 0; font-size: 0.9em; }
p.filter { margin: 0.2em 0; }
input.filter { width: 24em; }
.scroll { overflow-x: auto; max-width: 100%; }
tr.group th { background: #dde6f0; }
tr.group .count { color: #555; font-weight: normal; }
tr.family td { background: #f7f7fb; }
tr.parts > td { border-top: none; padding-left: 1.5em; }
table.parts { font-size: 1em; margin: 0.2em 0; }
tr.regression td { background: #fbd3d3; }
.plot { position: relative; }
.plot.wide { height: 340px; max-width: 1320px; margin-bottom: 0.6em; }
.plot.tall { height: 440px; max-width: 1320px; margin-bottom: 0.6em; }
.grid { display: grid; grid-template-columns: repeat(4, minmax(0, 1fr)); gap: 4px 16px; }
.plot.small { height: 200px; }
.series h3 { margin-bottom: 0; }
.series p { margin: 0; }
.banner { background: #ffe08a; font-weight: bold; padding: 0.5em; border: 2px solid #c90; }
.incomplete { background: #ffe08a; }
.notice { background: #eef; padding: 0.5em; border: 1px solid #99c; }
)css";

// Chart.js has no error bars: a vertical line with caps from each point's low to its high, in
// its dataset's colour (Chart.js draws the points; this plugin draws the bars after them).
const char* const error_bar_script = R"js(
(function () {
  function finite(v) { return typeof v === 'number' && isFinite(v); }
  window.asbenchErrorBars = {};
  // What was drawn is recorded, read back from the pixels, for tests.
  window.asbenchErrorBarPlugin = {
    id: 'asbenchErrorBars',
    afterDatasetsDraw: function (chart) {
      var y = chart.scales.y, area = chart.chartArea, ctx = chart.ctx, drawn = [];
      ctx.save();
      ctx.beginPath();
      ctx.rect(area.left, area.top, area.right - area.left, area.bottom - area.top);
      ctx.clip();
      chart.data.datasets.forEach(function (dataset, d) {
        var meta = chart.getDatasetMeta(d);
        if (meta.hidden) return;
        dataset.data.forEach(function (point, i) {
          var element = meta.data[i];
          if (!element || !point || !finite(point.low) || !finite(point.high)) return;
          if (y.type === 'logarithmic' && !(point.low > 0)) return;
          var top = y.getPixelForValue(point.high), bottom = y.getPixelForValue(point.low), x = element.x;
          ctx.strokeStyle = dataset.barColor || dataset.borderColor;
          ctx.lineWidth = 1.5;
          ctx.beginPath();
          ctx.moveTo(x, top); ctx.lineTo(x, bottom);
          ctx.moveTo(x - 4, top); ctx.lineTo(x + 4, top);
          ctx.moveTo(x - 4, bottom); ctx.lineTo(x + 4, bottom);
          ctx.stroke();
          drawn.push({ run: dataset.label, name: point.name, x: x, top: top, bottom: bottom,
                       low: y.getValueForPixel(bottom), high: y.getValueForPixel(top) });
        });
      });
      ctx.restore();
      window.asbenchErrorBars[chart.canvas.id] = drawn;
      chart.canvas.setAttribute('data-error-bars', String(drawn.length));
    }
  };
})();
)js";

// Draws every plot of the data block; publishes what it did.
const char* const page_script = R"js(
(function () {
  var errors = window.asbenchErrors;
  var root = document.documentElement;
  var rendered = 0;
  var data = null;
  window.asbenchCharts = {};
  function message(e) { return e && e.message ? e.message : String(e); }
  try {
    data = JSON.parse(document.getElementById('asbench-data').textContent);
  } catch (e) {
    errors.push('asbench-data: ' + message(e));
  }
  var palette = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#7f7f7f'];
  function color(i) { return palette[i % palette.length]; }
  function finite(v) { return typeof v === 'number' && isFinite(v); }
  function number(v) { return finite(v) ? Number(v.toPrecision(4)).toString() : String(v); }
  // "1e-7", "0.25", "2e6": Chart.js's own labels of small values run to a dozen digits.
  function tick(v) {
    if (!finite(v) || v === 0) return String(v);
    var a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) return v.toExponential(1).replace('.0e', 'e').replace('e+', 'e');
    return Number(v.toPrecision(3)).toString();
  }
  function axis(spec) {
    var a = { type: spec.log ? 'logarithmic' : 'linear' };
    // A log axis labels its powers of ten only.
    a.ticks = { callback: spec.log ? function (v) {
      var e = Math.log10(v);
      return Math.abs(e - Math.round(e)) < 1e-6 ? tick(v) : '';
    } : tick };
    if (spec.label) a.title = { display: true, text: spec.label };
    return a;
  }
  // The y range must hold the error bars, which Chart.js does not know of.
  function widen(scale, plot) {
    var low = Infinity, high = -Infinity;
    plot.datasets.forEach(function (d) {
      d.points.forEach(function (p) {
        [p.y, p.low, p.high].forEach(function (v) {
          if (finite(v) && (!plot.y.log || v > 0)) { low = Math.min(low, v); high = Math.max(high, v); }
        });
      });
    });
    if (!finite(low)) return;
    if (plot.y.fit) {  // values near each other (ratios near 1): span them, not 0..max
      var pad = Math.max((high - low) * 0.1, Math.abs(high) * 0.005);
      scale.suggestedMin = low - pad;
      scale.suggestedMax = high + pad;
      return;
    }
    scale.suggestedMin = plot.y.log ? low / 1.25 : Math.min(0, low);
    scale.suggestedMax = plot.y.log ? high * 1.25 : high;
  }
  function tooltip(plot) {
    return { callbacks: { label: function (ctx) {
      var p = ctx.raw || {};
      var text = (p.name ? p.name + ': ' : '') + number(p.y);
      if (finite(p.low) && finite(p.high)) text += ' (' + number(p.low) + ' to ' + number(p.high) + ')';
      if (plot.chart === 'scatter') text += ' at ' + number(p.x);
      return text;
    } } };
  }
  function config(plot) {
    var small = plot.kind === 'stress';
    var options = { animation: false, responsive: true, maintainAspectRatio: false,
                    plugins: { title: { display: true, text: plot.title, font: { size: small ? 12 : 14 } },
                               legend: { display: plot.legend !== false,
                                         labels: small ? { boxWidth: 10, font: { size: 10 } } : {} },
                               tooltip: tooltip(plot) } };
    var y = axis(plot.y);
    if (small && !plot.y.log) y.beginAtZero = true;
    widen(y, plot);
    var intervals = plot.datasets.some(function (d) {
      return d.points.some(function (p) { return finite(p.low) && finite(p.high); });
    });
    var plugins = intervals ? [window.asbenchErrorBarPlugin] : [];
    var datasets = plot.datasets.map(function (d, i) {
      // Later runs dashed: where two curves coincide, both stay visible.
      return { label: d.label, data: d.points, backgroundColor: color(i), borderColor: color(i),
               showLine: !!plot.line, borderDash: plot.line && i > 0 ? [6, 3] : [],
               pointRadius: small ? 2.5 : 3, borderWidth: small ? 1.5 : 1 };
    });
    if (plot.chart === 'bar') {
      var labels = { autoSkip: false, maxRotation: 60, minRotation: 40 };
      options.scales = { x: { type: 'category', ticks: labels }, y: y };
      datasets.forEach(function (d) { d.barColor = '#222'; });
      return { type: 'bar', options: options, data: { labels: plot.labels, datasets: datasets },
               plugins: plugins };
    }
    if (plot.chart === 'points') {  // category x, a point and its interval each, no bars
      var ticks = { autoSkip: false, maxRotation: 60, minRotation: 40 };
      options.scales = { x: { type: 'category', ticks: ticks }, y: y };
      datasets.forEach(function (d) { d.barColor = d.borderColor; d.showLine = false; d.pointRadius = 4; });
      return { type: 'line', options: options, data: { labels: plot.labels, datasets: datasets },
               plugins: plugins };
    }
    if (plot.chart === 'scatter') {
      options.scales = { x: axis(plot.x), y: y };
      datasets.forEach(function (d) { d.barColor = d.borderColor; });
      return { type: 'scatter', options: options, data: { datasets: datasets }, plugins: plugins };
    }
    throw new Error('unknown chart type ' + plot.chart);
  }
  if (data && typeof Chart !== 'undefined') {
    (data.plots || []).forEach(function (plot) {
      try {
        var canvas = document.getElementById(plot.id);
        if (!canvas) throw new Error('no canvas with id ' + plot.id);
        window.asbenchCharts[plot.id] = new Chart(canvas.getContext('2d'), config(plot));
        canvas.setAttribute('data-rendered', 'true');
        rendered += 1;
      } catch (e) {
        errors.push(plot.id + ': ' + message(e));
      }
    });
  }
  window.asbenchChartJs = typeof Chart !== 'undefined';
  window.asbenchRendered = rendered;
  root.setAttribute('data-asbench-chartjs', String(window.asbenchChartJs));
  root.setAttribute('data-asbench-rendered', String(rendered));
  root.setAttribute('data-asbench-errors', JSON.stringify(errors));
  root.setAttribute('data-asbench-done', 'true');
})();
)js";

// The long tables' text filters.
const char* const filter_script = R"js(
(function () {
  // Filters: a row stays when it, or its group's header, holds every word typed.
  function filter(input) {
    var table = document.getElementById(input.getAttribute('data-table'));
    if (!table) return;
    var words = input.value.toLowerCase().split(/\s+/).filter(function (w) { return w.length > 0; });
    var shown = 0;
    function holds(text) {
      text = text.toLowerCase();
      return words.every(function (w) { return text.indexOf(w) >= 0; });
    }
    Array.prototype.forEach.call(table.tBodies, function (body) {
      var rows = Array.prototype.slice.call(body.rows);
      var head = rows.length > 0 && rows[0].classList.contains('group') ? rows.shift() : null;
      var whole = head !== null && words.length > 0 && holds(head.textContent);
      var any = false;
      rows.forEach(function (row) {
        var keep = whole || holds(row.textContent);
        row.style.display = keep ? '' : 'none';
        if (keep) { any = true; shown += 1; }
      });
      body.style.display = any || words.length === 0 ? '' : 'none';
    });
    var count = document.querySelector('span.filter-count[data-table="' + table.id + '"]');
    if (count) count.textContent = shown + ' rows' + (words.length > 0 ? ' match' : '');
  }
  Array.prototype.forEach.call(document.querySelectorAll('input.filter'), function (input) {
    input.addEventListener('input', function () {
      try {
        filter(input);
      } catch (e) {
        window.asbenchErrors.push('filter: ' + (e && e.message ? e.message : String(e)));
      }
    });
  });
})();
)js";

}  // namespace asb::report::html
