// gaitopt sweep map: the phase diagram of a sweep (cells coloured by the
// winner's gait class, iso-cost-of-transport contours, the walk–run
// boundary), or cost-of-transport curves for a one-axis sweep; hover a cell
// for its numbers, click it to animate its winning gait (the point's own
// viewer page, in a frame). Plain JS and SVG, no network. The contours and
// the boundary are computed by gaitopt (crates/sweep/src/plot.rs), as in
// plots/phase.svg.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('sweep-data').textContent);
  var NS = 'http://www.w3.org/2000/svg';
  var colour = {};
  var describe = {};
  var letter = {};
  data.classes.forEach(function (c) { colour[c.name] = c.colour; describe[c.name] = c.description; letter[c.name] = c.letter; });
  var FAILED_FILL = 'url(#hatch-failed)';

  function svg(tag, attrs, text) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function node(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  // four significant digits (costs span 1e-3 to 1 across a map)
  function f(v, d) {
    if (v === null || v === undefined || !isFinite(v)) return '—';
    if (d !== undefined) return v.toFixed(d);
    var a = Math.abs(v);
    if (a === 0) return '0';
    if (a < 1e-4 || a >= 1e4) return v.toExponential(3);
    return v.toFixed(Math.max(0, 3 - Math.floor(Math.log10(a))));
  }
  // a contour level as its label reads: 0.05, 0.002, 5e-6
  function levelText(v) { return Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(0) : short(v); }
  function short(v) { return String(Math.round(v * 1e6) / 1e6); }
  function tick(v) { return String(+v.toPrecision(3)); }
  function axisSym(k) { var a = data.axes[k]; return a.symbol || a.field; }
  function axisTitle(k) {
    var a = data.axes[k];
    return a.field + (a.symbol ? ' ' + a.symbol : '') + (a.unit ? ' [' + a.unit + ']' : '');
  }
  function winnerRow(p) { return p.winner === null || p.winner === undefined ? null : p.rows[p.winner]; }
  function classOf(p) { var w = winnerRow(p); return w ? (w.gait_class || 'other') : 'failed'; }
  // the converged row of least exact metabolic cost, when its class is not
  // the winner's (the smoothing decided the ranking there), else null
  function exactOther(p) {
    var w = winnerRow(p);
    if (!w || p.least_exact === null || p.least_exact === undefined) return null;
    var e = p.rows[p.least_exact];
    return (e.gait_class || 'other') === (w.gait_class || 'other') ? null : e;
  }
  function valuesText(values) {
    return values.map(function (v, k) { return axisSym(k) + ' = ' + short(v); }).join(', ');
  }
  function scale(d0, d1, r0, r1) { return function (v) { return r0 + (v - d0) / (d1 - d0) * (r1 - r0); }; }
  function edges(v) {
    if (v.length === 1) { var h = v[0] === 0 ? 0.5 : 0.05 * Math.abs(v[0]); return [v[0] - h, v[0] + h]; }
    var e = [v[0] - (v[1] - v[0]) / 2];
    for (var i = 0; i + 1 < v.length; i++) e.push((v[i] + v[i + 1]) / 2);
    e.push(v[v.length - 1] + (v[v.length - 1] - v[v.length - 2]) / 2);
    return e;
  }
  function niceTicks(lo, hi, n) {
    var raw = (hi - lo) / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    var step = [1, 2, 5, 10].map(function (m) { return m * p; }).find(function (s) { return s >= raw; });
    var out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + 1e-12; v += step) out.push(Math.round(v / step) * step);
    return out;
  }

  // ---- header ------------------------------------------------------------
  var nPts = data.points.length + data.missing.length;
  var won = data.points.filter(function (p) { return p.winner !== null; }).length;
  var grid = data.axes.map(function (a, k) { return axisSym(k) + ': ' + a.values.length + ' values ' + short(a.values[0]) + '…' + short(a.values[a.values.length - 1]); });
  document.getElementById('intro').textContent =
    'Model ' + data.model + ', ' + data.cost + ' cost, ' + data.intervals + ' intervals per single stance; structures tried at every point: ' +
    data.structures.join(', ') + '. Grid ' + grid.join(' × ') + ' (' + nPts + ' points' + (data.shard ? ', shard ' + data.shard : '') + '; ' + won +
    ' with a converged gait). The winner at a point is the structure of least minimised cost (' + formulationText() + '); its class is read off its actual phases. ' +
    'COT = exact metabolic cost / (m g D). Non-dimensional units: leg length l, body mass m and g are 1.';
  var probs = document.getElementById('problems');
  data.problems.forEach(function (t) { probs.appendChild(node('p', {}, '⚠ ' + t)); });

  // ---- ties ----------------------------------------------------------------
  // the first class the winner ties with (`structure (class)` in tied_with)
  function tiedClass(p) {
    var w = winnerRow(p);
    if (!w || !w.tied_with) return null;
    var m = /\(([^)]*)\)/.exec(w.tied_with);
    return m ? m[1] : null;
  }

  // ---- cost formulation --------------------------------------------------
  // `exact` or `smoothed` per row; a table written before the column says
  // neither, and then the page says it does not know
  function costLabel(w) {
    if (w.cost_formulation === 'exact') return 'minimised cost (exact)';
    if (w.cost_formulation === 'smoothed') return 'minimised cost (smoothed, ε = ' + w.cost_smoothing + ')';
    return 'minimised cost (formulation not recorded)';
  }
  function formulationText() {
    var seen = {};
    data.points.forEach(function (p) { p.rows.forEach(function (r) { if (r.cost_formulation) seen[costLabel(r).replace('minimised cost (', '').replace(')', '')] = 1; }); });
    var k = Object.keys(seen);
    return k.length ? k.join(', ') : 'formulation not recorded';
  }

  // ---- tooltip and details ----------------------------------------------
  var tip = document.getElementById('tip');
  function rowsOf(p) {
    var w = winnerRow(p);
    var r = [];
    p.values.forEach(function (v, k) { r.push([axisTitle(k), short(v)]); });
    if (w) {
      r.push(['gait class', w.gait_class || 'other']);
      r.push(['structure', w.structure]);
      r.push([costLabel(w), f(w.cost) + ' m g l']);
      if (w.tied_with) r.push(['tied with', w.tied_with + ': equal cost within max(2e-5, 0.05 %), another class']);
      r.push(['exact metabolic cost', f(w.metabolic_cost) + ' m g l']);
      r.push(['cost of transport', f(w.cost_of_transport)]);
      if (w.optimal_stride_length !== null) r.push(['optimal D', f(w.optimal_stride_length, 3) + ' l']);
      var e = exactOther(p);
      if (e) r.push(['least exact cost', (e.gait_class || 'other') + ' (' + e.structure + '), ' + f(e.metabolic_cost) + ' m g l: another class than the winner']);
      r.push(['status', w.status]);
      r.push(['start', w.warm ? 'warm (continuation)' : 'cold']);
    } else {
      r.push(['gait class', 'none: no structure converged']);
      p.rows.forEach(function (x) { r.push([x.structure, x.status]); });
    }
    return r;
  }
  function tipTable(rows) {
    var t = node('table', {});
    rows.forEach(function (r) {
      var tr = node('tr', {});
      tr.appendChild(node('td', {}, r[0]));
      tr.appendChild(node('td', {}, r[1]));
      t.appendChild(tr);
    });
    return t;
  }
  function showTip(ev, content) {
    tip.replaceChildren(content);
    tip.style.display = 'block';
    var x = ev.clientX + 14, y = ev.clientY + 14;
    var w = tip.offsetWidth, h = tip.offsetHeight;
    if (x + w > window.innerWidth - 4) x = ev.clientX - w - 14;
    if (y + h > window.innerHeight - 4) y = ev.clientY - h - 14;
    tip.style.left = Math.max(2, x) + 'px';
    tip.style.top = Math.max(2, y) + 'px';
  }
  function hideTip() { tip.style.display = 'none'; }
  // the tooltip beside an element (keyboard focus, a tap), not at a pointer
  function showTipBy(e, content) {
    var b = e.getBoundingClientRect();
    showTip({ clientX: b.right, clientY: b.top }, content);
  }
  function pointTip(p) {
    var d = node('div', {});
    d.appendChild(node('b', {}, p.id));
    d.appendChild(tipTable(rowsOf(p)));
    return d;
  }
  function missingTip(m) {
    var d = node('div', {});
    d.appendChild(node('b', {}, m ? m.id : 'missing'));
    d.appendChild(node('div', {}, (m ? valuesText(m.values) + ': ' : '') + 'no row in points.csv (not solved yet, or a shard not merged)'));
    return d;
  }
  var details = document.getElementById('details');
  function showDetails(p) {
    details.replaceChildren(node('h2', {}, 'Point ' + p.id));
    details.appendChild(node('p', {}, valuesText(p.values)));
    var t = node('table', {});
    var head = node('tr', {});
    ['structure', 'class', 'objective', 'metab.', 'COT', 'status, start'].forEach(function (h) { head.appendChild(node('th', {}, h)); });
    t.appendChild(head);
    p.rows.forEach(function (r) {
      var tr = node('tr', { 'class': r.winner ? 'win' : '' });
      var ok = r.status === 'converged' || r.status === 'acceptable';
      [r.structure, r.gait_class || '—', f(r.cost), f(r.metabolic_cost), f(r.cost_of_transport), r.status + (ok ? (r.warm ? ', warm' : ', cold') : '')]
        .forEach(function (c) { tr.appendChild(node('td', {}, c)); });
      t.appendChild(tr);
    });
    details.appendChild(t);
    details.appendChild(node('p', { 'class': 'desc' }, 'Bold: the winner (least minimised cost). cost: the cost per stride as minimised (' + formulationText() + '); metab.: the cost model\'s exact (unsmoothed) value per stride (b1 W⁺ + b2 W⁻ for the work cost), m g l; start: whether the structure\'s best start was the warm (continuation) one.'));
    p.rows.filter(function (r) { return r.message; }).forEach(function (r) {
      details.appendChild(node('p', { 'class': 'msg' }, r.structure + ': ' + r.message));
    });
  }

  // ---- selection: the gait frame ------------------------------------------
  var frame = document.getElementById('gait-frame');
  var caption = document.getElementById('gait-caption');
  var gaitMsg = document.getElementById('gait-msg');
  var selected = null;
  function mark(id) {
    Array.prototype.forEach.call(document.querySelectorAll('.selected'), function (e) { e.classList.remove('selected'); });
    if (id) Array.prototype.forEach.call(document.querySelectorAll('[data-id="' + id + '"]'), function (e) { e.classList.add('selected'); });
  }
  function select(p) {
    selected = p;
    mark(p.id);
    showDetails(p);
    var w = winnerRow(p);
    caption.replaceChildren();
    if (p.page) {
      caption.appendChild(document.createTextNode(p.id + ' — ' + valuesText(p.values) + ': ' + (w.gait_class || 'other') + ' (' + w.structure + '), exact metabolic cost ' + f(w.metabolic_cost) + ' m g l per stride. '));
      caption.appendChild(node('a', { href: p.page, target: '_blank', id: 'gait-open' }, 'open its full viewer page (plots, units)'));
      gaitMsg.hidden = true;
      frame.hidden = false;
      frame.src = p.page + '#embed';
      // bring the animation into view when the click was far above it
      var box = frame.getBoundingClientRect();
      if (box.top > window.innerHeight - 120 || box.bottom < 0) frame.scrollIntoView({ block: 'nearest' });
    } else {
      frame.hidden = true;
      frame.removeAttribute('src');
      caption.textContent = p.id + ' — ' + valuesText(p.values) + '.';
      gaitMsg.hidden = false;
      gaitMsg.textContent = w ? 'No gait to show: ' + (p.gait_problem || 'its gait file is missing') :
        'No gait to show: no structure converged at this point (' + p.rows.map(function (r) { return r.structure + ': ' + r.status; }).join('; ') + ').';
    }
  }
  function selectMissing(m) {
    selected = null;
    mark(null);
    frame.hidden = true;
    frame.removeAttribute('src');
    caption.textContent = (m ? m.id + ' — ' + valuesText(m.values) : 'this point') + '.';
    gaitMsg.hidden = false;
    gaitMsg.textContent = 'No gait to show: the point has no row in points.csv (not solved yet, or a shard not merged).';
  }
  function hook(e, p) {
    e.addEventListener('mousemove', function (ev) { showTip(ev, pointTip(p)); });
    e.addEventListener('mouseleave', hideTip);
    e.addEventListener('click', function () { select(p); });
  }

  // ---- the phase diagram --------------------------------------------------
  var charts = document.getElementById('charts');
  var W = 780, H = 560, M = { l: 74, r: 14, t: 14, b: 58 };
  // ---- layout: margins that fit the axis text at the size it is drawn ----
  // On a narrow screen the chart shrinks and its text is drawn larger in
  // viewBox units (legible.js: at least 10.5 screen px), so the margins
  // grow with it: the y title stays clear of the tick labels.
  var MIN_PX = 10.5;
  function legibleSize(base, s) { return Math.max(base, MIN_PX / s); }
  function chartScale() {
    var w = charts.getBoundingClientRect().width - 22;   // the panel's padding and border
    return w > 0 ? Math.min(w, W * 2) / W : 1;
  }
  function screenScale(root) {
    var m = root.getScreenCTM();
    var s = m ? Math.sqrt(Math.abs(m.a * m.d - m.b * m.c)) : 0;
    return s > 0 ? s : chartScale();
  }
  var layoutScale = 1;
  function fitMargins(yLabels) {
    var s = chartScale();
    layoutScale = s;
    var fu = legibleSize(12, s), tu = legibleSize(13, s);
    var n = Math.max.apply(null, yLabels.map(function (t) { return t.length; }).concat([1]));
    M.l = Math.ceil(16 + 1.2 * tu + 0.6 * fu * n + 4);
    M.b = Math.ceil(6 + fu + 8 + tu + 8);
  }
  // about `n` round ticks inside [lo, hi], fewer when their labels would crowd
  function roundTicks(lo, hi, n) {
    var t = niceTicks(lo, hi, n).filter(function (v) { return v >= lo - 1e-12 && v <= hi + 1e-12; });
    return t.length >= 2 ? t : [lo, hi];
  }
  function defs(root) {
    var d = svg('defs', {});
    var pat = svg('pattern', { id: 'hatch-failed', width: 8, height: 8, patternUnits: 'userSpaceOnUse', patternTransform: 'rotate(45)' });
    pat.appendChild(svg('rect', { width: 8, height: 8, fill: '#e6e6e6' }));
    pat.appendChild(svg('line', { x1: 0, y1: 0, x2: 0, y2: 8, stroke: '#7a7a7a', 'stroke-width': 2.5 }));
    d.appendChild(pat);
    root.appendChild(d);
  }
  function axes(root, sx, sy, xt, yt, xTitle, yTitle) {
    var g = svg('g', { 'class': 'axis' });
    var y0 = H - M.b, x0 = M.l;
    g.appendChild(svg('line', { x1: M.l, y1: y0, x2: W - M.r, y2: y0 }));
    g.appendChild(svg('line', { x1: x0, y1: M.t, x2: x0, y2: y0 }));
    var fu = legibleSize(12, layoutScale), tu = legibleSize(13, layoutScale);
    xt.forEach(function (v) {
      g.appendChild(svg('line', { x1: sx(v), y1: y0, x2: sx(v), y2: y0 + 5 }));
      g.appendChild(svg('text', { x: sx(v), y: y0 + 6 + fu, 'text-anchor': 'middle' }, tick(v)));
    });
    yt.forEach(function (v) {
      g.appendChild(svg('line', { x1: x0 - 5, y1: sy(v), x2: x0, y2: sy(v) }));
      g.appendChild(svg('text', { x: x0 - 8, y: sy(v) + 4, 'text-anchor': 'end' }, tick(v)));
    });
    var tx = 8 + 0.8 * tu, ty = (M.t + H - M.b) / 2;
    g.appendChild(svg('text', { 'class': 'axis-title', x: (M.l + W - M.r) / 2, y: H - 8, 'text-anchor': 'middle' }, xTitle));
    g.appendChild(svg('text', { 'class': 'axis-title', x: tx, y: ty, 'text-anchor': 'middle', transform: 'rotate(-90 ' + tx + ' ' + ty + ')' }, yTitle));
    root.appendChild(g);
  }
  function piecePath(pieces, sx, sy) {
    return pieces.map(function (p) {
      return p.map(function (q, n) { return (n ? 'L' : 'M') + sx(q[0]).toFixed(1) + ' ' + sy(q[1]).toFixed(1); }).join('');
    }).join('');
  }
  function pathOf(segs, sx, sy) {
    return segs.map(function (s) { return 'M' + sx(s[0][0]).toFixed(1) + ' ' + sy(s[0][1]).toFixed(1) + 'L' + sx(s[1][0]).toFixed(1) + ' ' + sy(s[1][1]).toFixed(1); }).join('');
  }
  var missingById = {};
  data.missing.forEach(function (m) { missingById[m.id] = m; });
  function missingAt(values) {
    for (var id in missingById) {
      var m = missingById[id];
      if (m.values.every(function (v, k) { return values[k] === undefined || v === values[k]; })) return m;
    }
    return null;
  }
  // Keyboard and touch for the map's cells: one cell in the tab order (a
  // roving tabindex), arrow keys move to the neighbouring grid point, Enter
  // or Space opens its gait, and focus (or a tap) shows its tooltip.
  function keyboard(grid) {
    var at = [0, 0];
    function cell(i, j) { return grid[i] && grid[i][j]; }
    function go(i, j, focus) {
      var old = cell(at[0], at[1]), e = cell(i, j);
      if (!e) return;
      if (old) old.setAttribute('tabindex', '-1');
      e.setAttribute('tabindex', '0');
      at = [i, j];
      if (focus) e.focus();
    }
    grid.forEach(function (col, i) {
      col.forEach(function (e, j) {
        e.setAttribute('tabindex', i === 0 && j === 0 ? '0' : '-1');
        e.setAttribute('role', 'button');
        e.addEventListener('focus', function () { go(i, j, false); showTipBy(e, e.gaitoptTip()); });
        e.addEventListener('blur', hideTip);
        e.addEventListener('pointerup', function (ev) { if (ev.pointerType === 'touch') showTipBy(e, e.gaitoptTip()); });
        e.addEventListener('keydown', function (ev) {
          var d = { ArrowRight: [1, 0], ArrowLeft: [-1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[ev.key];
          if (d) { ev.preventDefault(); go(i + d[0], j + d[1], true); }
          else if (ev.key === 'Enter' || ev.key === ' ') { ev.preventDefault(); e.gaitoptOpen(); }
          else if (ev.key === 'Escape') hideTip();
        });
      });
    });
  }
  // ---- contour labels and cell letters, fitted to the drawn size --------
  // where along a piece a label is tried, in order (as plots/phase.svg does)
  // (the middle, then alternately further out, every 2.5 % of the length)
  var ALONG = [0.5];
  for (var k = 1; k <= 19; k++) ALONG.push(0.5 - 0.025 * k, 0.5 + 0.025 * k);
  function arcLength(pts) {
    var L = 0;
    for (var n = 1; n < pts.length; n++) L += Math.hypot(pts[n][0] - pts[n - 1][0], pts[n][1] - pts[n - 1][1]);
    return L;
  }
  function pointAlong(pts, at) {
    var left = Math.max(0, at);
    for (var n = 1; n < pts.length; n++) {
      var d = Math.hypot(pts[n][0] - pts[n - 1][0], pts[n][1] - pts[n - 1][1]);
      if (d > 0 && left <= d) { var t = left / d; return [pts[n - 1][0] + t * (pts[n][0] - pts[n - 1][0]), pts[n - 1][1] + t * (pts[n][1] - pts[n - 1][1])]; }
      left -= d;
    }
    return pts[pts.length - 1];
  }
  // beside a crowded line: gaps nearest first, up and down first (as
  // crates/sweep/src/plot/labels.rs)
  var GAPS = [3, 8, 15, 24, 36];
  var DIRS = [[0, -1], [0, 1], [1, -1], [-1, -1], [1, 1], [-1, 1], [1, 0], [-1, 0]];
  // the first free place of a w × h label: on the line at a point along it,
  // else beside one; {at, anchor, box} or null
  function firstFree(it, w, h, boxes) {
    function free(at) {
      var b = { x0: at[0] - w / 2, x1: at[0] + w / 2, y0: at[1] - h / 2, y1: at[1] + h / 2 };
      if (b.x0 < M.l || b.x1 > W - M.r || b.y0 < M.t || b.y1 > H - M.b) return null;
      return boxes.some(function (o) { return overlaps(b, o, 2); }) ? null : b;
    }
    var pts = ALONG.map(function (f) { return pointAlong(it.pts, f * it.len); });
    for (var k = 0; k < pts.length; k++) { var b = free(pts[k]); if (b) return { at: pts[k], anchor: pts[k], box: b }; }
    for (var gi = 0; gi < GAPS.length; gi++) {
      for (k = 0; k < pts.length; k++) {
        for (var d = 0; d < DIRS.length; d++) {
          var at = [pts[k][0] + DIRS[d][0] * (w / 2 + GAPS[gi]), pts[k][1] + DIRS[d][1] * (h / 2 + GAPS[gi])];
          b = free(at);
          if (b) return { at: at, anchor: pts[k], box: b };
        }
      }
    }
    return null;
  }
  function overlaps(a, b, pad) { return a.x0 < b.x1 + pad && b.x0 < a.x1 + pad && a.y0 < b.y1 + pad && b.y0 < a.y1 + pad; }
  // One label on every contour piece at least as long as its label, at the
  // first point along it (middle first) whose box stays inside the plot and
  // clear of the labels already placed, or where contours crowd, beside
  // one with a leader; longest pieces first. Measured at the size the label
  // is drawn, so a phone's larger text still never overprints.
  function placeContourLabels(v, s) {
    var g = v.root.querySelector('#contour-labels');
    g.replaceChildren();
    var fs = legibleSize(11, s);
    var items = [];
    v.sl.contours.forEach(function (c) {
      c.pieces.forEach(function (p) {
        var px = p.map(function (q) { return [v.sx(q[0]), v.sy(q[1])]; });
        items.push({ level: c.level, pts: px, len: arcLength(px) });
      });
    });
    items.sort(function (a, b) { return b.len - a.len; });
    var boxes = [], tooShort = 0, offLine = 0, blocked = [];
    items.forEach(function (it) {
      var t = svg('text', { 'class': 'contour-label', 'text-anchor': 'middle', 'dominant-baseline': 'central', 'data-base-font-size': 11, 'data-level': it.level }, levelText(it.level));
      t.style.fontSize = fs.toFixed(2) + 'px';
      g.appendChild(t);
      var bb = t.getBBox(), w = bb.width + 4, h = bb.height;
      if (it.len < w) { g.removeChild(t); tooShort++; return; }
      var c = firstFree(it, w, h, boxes);
      if (!c) { g.removeChild(t); blocked.push({ level: it.level, length: Math.round(it.len) }); return; }
      t.setAttribute('x', c.at[0].toFixed(1));
      t.setAttribute('y', c.at[1].toFixed(1));
      t.setAttribute('data-anchor', c.anchor[0].toFixed(1) + ',' + c.anchor[1].toFixed(1));
      if (c.at !== c.anchor) {
        // moved off a crowded line: a leader back to its point on it
        var e = [Math.min(Math.max(c.anchor[0], c.box.x0), c.box.x1), Math.min(Math.max(c.anchor[1], c.box.y0), c.box.y1)];
        g.insertBefore(svg('line', { 'class': 'leader', x1: c.anchor[0].toFixed(1), y1: c.anchor[1].toFixed(1), x2: e[0].toFixed(1), y2: e[1].toFixed(1) }), t);
        g.insertBefore(svg('circle', { 'class': 'leader', cx: c.anchor[0].toFixed(1), cy: c.anchor[1].toFixed(1), r: 2 }), t);
        offLine++;
      }
      boxes.push(c.box);
    });
    v.labels = { pieces: items.length, labelled: boxes.length, off_line: offLine, too_short: tooShort, blocked: blocked };
    var note = document.getElementById('contour-note');
    note.hidden = !blocked.length;
    note.textContent = blocked.length ? blocked.length + ' contour piece' + (blocked.length === 1 ? '' : 's') +
      ' found no free place for a label at this width (left out rather than overprinted); a wider window labels them.' : '';
    return boxes;
  }
  // A cell's class letter shows where it fits in the cell at the size it is
  // drawn and no contour label covers it.
  function fitLetters(v, s, labels) {
    var fs = legibleSize(11, s);
    Array.prototype.forEach.call(v.root.querySelectorAll('.cell-letter'), function (t) {
      var w = +t.getAttribute('data-w'), h = +t.getAttribute('data-h');
      var x = +t.getAttribute('x'), y = +t.getAttribute('y');
      var lw = 0.7 * fs * t.textContent.length, lh = fs;
      var b = { x0: x - lw / 2, x1: x + lw / 2, y0: y - lh / 2, y1: y + lh / 2 };
      var show = lw <= 0.9 * w && lh <= 0.9 * h && !labels.some(function (o) { return overlaps(b, o, 0); });
      t.style.fontSize = fs.toFixed(2) + 'px';
      t.style.display = show ? '' : 'none';
    });
  }
  var view = null;   // the map drawn now: {root, sl, sx, sy, si}
  function relabel() {
    if (!view) return;
    var s = screenScale(view.root);
    fitLetters(view, s, placeContourLabels(view, s));
  }
  var showContours = document.getElementById('show-contours');
  function applyContours() {
    ['contours', 'contour-labels'].forEach(function (id) {
      var e = document.getElementById(id);
      if (e) e.style.display = showContours.checked ? '' : 'none';
    });
  }
  showContours.addEventListener('change', applyContours);

  var counts = {};
  var curveClasses = [];
  function drawMap(si) {
    var kx = data.plane[0], ky = data.plane[1];
    var xs = data.axes[kx].values, ys = data.axes[ky].values, ny = ys.length;
    var ex = edges(xs), ey = edges(ys);
    var xt = roundTicks(ex[0], ex[ex.length - 1], 8), yt = roundTicks(ey[0], ey[ey.length - 1], 8);
    fitMargins(yt.map(tick));
    var sx = scale(ex[0], ex[ex.length - 1], M.l, W - M.r), sy = scale(ey[0], ey[ey.length - 1], H - M.b, M.t);
    var sl = data.slices[si];
    var root = svg('svg', { id: 'map', viewBox: '0 0 ' + W + ' ' + H, role: 'group', 'aria-label': 'phase diagram: winning gait class over ' + axisTitle(kx) + ' and ' + axisTitle(ky) + '; arrow keys move between points, Enter shows the gait' });
    defs(root);
    var cells = svg('g', { id: 'cells' });
    var letters = svg('g', { id: 'cell-letters', 'pointer-events': 'none', 'aria-hidden': 'true' });
    var grid = [];
    var marks = [];
    counts = {};
    for (var i = 0; i < xs.length; i++) {
      for (var j = 0; j < ny; j++) {
        var at = { x: sx(ex[i]), y: sy(ey[j + 1]), width: sx(ex[i + 1]) - sx(ex[i]), height: sy(ey[j]) - sy(ey[j + 1]) };
        var idx = sl.cells[i * ny + j];
        var r;
        if (idx === null || idx === undefined) {
          var vals = [];
          vals[kx] = xs[i]; vals[ky] = ys[j];
          var m = missingAt(vals);
          r = svg('rect', Object.assign(at, { 'class': 'cell missing', 'data-class': 'missing', 'data-id': m ? m.id : '', 'data-x': xs[i], 'data-y': ys[j] }));
          (function (m) {
            r.addEventListener('mousemove', function (ev) { showTip(ev, missingTip(m)); });
            r.addEventListener('mouseleave', hideTip);
            r.addEventListener('click', function () { selectMissing(m); });
          })(m);
          r.gaitoptTip = (function (m) { return function () { return missingTip(m); }; })(m);
          r.gaitoptOpen = (function (m) { return function () { selectMissing(m); }; })(m);
          r.setAttribute('aria-label', 'missing point ' + valuesText(vals));
          counts.missing = (counts.missing || 0) + 1;
        } else {
          var p = data.points[idx];
          var c = classOf(p);
          counts[c] = (counts[c] || 0) + 1;
          r = svg('rect', Object.assign(at, { 'class': 'cell', 'data-class': c, 'data-id': p.id, 'data-x': xs[i], 'data-y': ys[j],
            fill: c === 'failed' ? FAILED_FILL : colour[c] || colour.other, 'fill-opacity': c === 'failed' ? 1 : 0.62 }));
          hook(r, p);
          r.gaitoptTip = (function (p) { return function () { return pointTip(p); }; })(p);
          r.gaitoptOpen = (function (p) { return function () { select(p); }; })(p);
          r.setAttribute('aria-label', p.id + ': ' + valuesText(p.values) + ', ' + c.replace('_', ' '));
          if (letter[c]) letters.appendChild(svg('text', { 'class': 'cell-letter', 'data-id': p.id, 'data-base-font-size': 11, 'text-anchor': 'middle', 'dominant-baseline': 'central',
            x: (at.x + at.width / 2).toFixed(1), y: (at.y + at.height / 2).toFixed(1), 'data-w': at.width.toFixed(1), 'data-h': at.height.toFixed(1) }, letter[c]));
        }
        (grid[i] = grid[i] || [])[j] = r;
        cells.appendChild(r);
        var tie = idx === null || idx === undefined ? null : tiedClass(data.points[idx]);
        if (tie) {
          // a tie: the lower-right half of the cell in the tied class's colour
          var tri = svg('path', { 'class': 'cell tie', 'data-id': data.points[idx].id, 'data-tied-class': tie,
            d: 'M' + (at.x + at.width) + ',' + at.y + 'L' + (at.x + at.width) + ',' + (at.y + at.height) + 'L' + at.x + ',' + (at.y + at.height) + 'Z',
            fill: colour[tie] || colour.other, 'fill-opacity': 0.62 });
          hook(tri, data.points[idx]);
          cells.appendChild(tri);
          counts.tie = (counts.tie || 0) + 1;
        }
        var e = idx === null || idx === undefined ? null : exactOther(data.points[idx]);
        if (e) {
          // a ring in the corner, in the colour of the class of least exact cost
          var rad = Math.max(2.5, Math.min(7, at.width / 6, at.height / 6));
          var ring = svg('circle', { 'class': 'exact-other', 'data-id': data.points[idx].id, 'data-exact-class': e.gait_class || 'other',
            cx: at.x + at.width - rad - 2, cy: at.y + rad + 2, r: rad, fill: colour[e.gait_class] || colour.other, stroke: '#1d2330', 'stroke-width': 1.2 });
          hook(ring, data.points[idx]);
          marks.push(ring);
        }
      }
    }
    root.appendChild(cells);
    root.appendChild(letters);
    keyboard(grid);
    counts.exactOther = marks.length;
    var cg = svg('g', { id: 'contours', 'pointer-events': 'none' });
    sl.contours.forEach(function (c) {
      cg.appendChild(svg('path', { 'class': 'contour', d: piecePath(c.pieces, sx, sy), 'data-level': c.level }));
    });
    root.appendChild(cg);
    root.appendChild(svg('g', { id: 'contour-labels', 'pointer-events': 'none' }));
    root.appendChild(svg('path', { id: 'boundary', 'class': 'boundary', d: pathOf(sl.boundary, sx, sy), 'pointer-events': 'none' }));
    // above the contours and boundary, so they can be hovered and clicked
    var mg = svg('g', { id: 'exact-marks' });
    marks.forEach(function (m) { mg.appendChild(m); });
    root.appendChild(mg);
    axes(root, sx, sy, xt, yt, axisTitle(kx), axisTitle(ky));
    var old = document.getElementById('map');
    if (old) old.replaceWith(root); else charts.insertBefore(root, document.getElementById('contour-note'));
    view = { root: root, sl: sl, sx: sx, sy: sy, si: si };
    relabel();
    applyContours();
    legend();
    if (selected) mark(selected.id);
  }

  // ---- one-axis sweeps: COT per class, the winner strip, optimal D ---------
  function drawCurves() {
    var k = data.curve_axis;
    var pts = data.points.slice().sort(function (a, b) { return a.values[k] - b.values[k]; });
    var xs = data.axes[k].values;
    var ex = edges(xs);
    var sx = scale(ex[0], ex[ex.length - 1], M.l, W - M.r);
    // COT per class: the cheapest converged structure of each class
    var series = {};
    var lo = Infinity, hi = -Infinity;
    pts.forEach(function (p) {
      var best = {};
      p.rows.forEach(function (r) {
        if ((r.status === 'converged' || r.status === 'acceptable') && r.gait_class && r.cost_of_transport !== null) {
          if (!(r.gait_class in best) || r.cost_of_transport < best[r.gait_class]) best[r.gait_class] = r.cost_of_transport;
        }
      });
      for (var c in best) {
        (series[c] = series[c] || []).push([p.values[k], best[c], p]);
        lo = Math.min(lo, best[c]); hi = Math.max(hi, best[c]);
      }
    });
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    var pad = hi > lo ? 0.06 * (hi - lo) : 0.1 * Math.max(Math.abs(lo), 1);
    var STRIP = 26;
    var yt = niceTicks(lo - pad, hi + pad, 6);
    fitMargins(yt.map(tick));
    var xt = roundTicks(ex[0], ex[ex.length - 1], 8);
    sx = scale(ex[0], ex[ex.length - 1], M.l, W - M.r);
    var sy = scale(lo - pad, hi + pad, H - M.b - STRIP - 8, M.t);
    var root = svg('svg', { id: 'map', 'class': 'chart', viewBox: '0 0 ' + W + ' ' + H, role: 'img', 'aria-label': 'cost of transport against ' + axisTitle(k) });
    defs(root);
    counts = {};
    // the winner strip along the bottom: one cell per point, like a 1-D phase diagram
    var strip = svg('g', { id: 'cells' });
    pts.forEach(function (p) {
      var i = xs.indexOf(p.values[k]);
      if (i < 0) return;
      var c = classOf(p);
      counts[c] = (counts[c] || 0) + 1;
      var r = svg('rect', { 'class': 'cell', 'data-class': c, 'data-id': p.id, 'data-x': p.values[k], x: sx(ex[i]), y: H - M.b - STRIP, width: sx(ex[i + 1]) - sx(ex[i]), height: STRIP,
        fill: c === 'failed' ? FAILED_FILL : colour[c] || colour.other, 'fill-opacity': c === 'failed' ? 1 : 0.62 });
      hook(r, p);
      strip.appendChild(r);
    });
    data.missing.forEach(function (m) {
      var i = xs.indexOf(m.values[k]);
      counts.missing = (counts.missing || 0) + 1;
      var r = svg('rect', { 'class': 'cell missing', 'data-class': 'missing', 'data-id': m.id, x: sx(ex[i]), y: H - M.b - STRIP, width: sx(ex[i + 1]) - sx(ex[i]), height: STRIP });
      r.addEventListener('mousemove', function (ev) { showTip(ev, missingTip(m)); });
      r.addEventListener('mouseleave', hideTip);
      r.addEventListener('click', function () { selectMissing(m); });
      strip.appendChild(r);
    });
    root.appendChild(strip);
    root.appendChild(svg('text', { x: M.l + 4, y: H - M.b - STRIP - 2, 'font-size': 11, fill: '#667085', 'pointer-events': 'none' }, 'winner at each value'));
    // the classes that win most are drawn last (on top); curves drawn
    // earlier are wider, so a curve that coincides with another (two
    // structures reaching one optimum) shows as a coloured halo around it
    var wins = {};
    pts.forEach(function (p) { var c = classOf(p); wins[c] = (wins[c] || 0) + 1; });
    var order = Object.keys(series).sort(function (a, b) { return (wins[a] || 0) - (wins[b] || 0) || (a < b ? -1 : 1); });
    curveClasses = order.slice();
    order.forEach(function (c, n) {
      var s = series[c];
      var col = colour[c] || colour.other;
      var wide = 2 + 3 * (order.length - 1 - n);
      root.appendChild(svg('polyline', { 'class': 'curve', 'data-class': c, fill: 'none', stroke: col, 'stroke-width': wide, 'stroke-opacity': 0.9,
        points: s.map(function (q) { return sx(q[0]).toFixed(1) + ',' + sy(q[1]).toFixed(1); }).join(' ') }));
      s.forEach(function (q) {
        var d = svg('circle', { 'class': 'dot', 'data-id': q[2].id, 'data-class': c, cx: sx(q[0]), cy: sy(q[1]), r: 3 + wide / 2, fill: col });
        hook(d, q[2]);
        root.appendChild(d);
      });
    });
    axes(root, sx, sy, xt, yt, axisTitle(k), 'cost of transport (exact metabolic cost / (m g D)), per class');
    charts.appendChild(root);
    if (data.free_stride) drawStride(pts, k, xs, ex, sx);
    legend();
  }
  function drawStride(pts, k, xs, ex, sx) {
    var q = pts.filter(function (p) { var w = winnerRow(p); return w && w.optimal_stride_length !== null; });
    var ds = q.map(function (p) { return winnerRow(p).optimal_stride_length; });
    var lo = Math.min.apply(null, ds), hi = Math.max.apply(null, ds);
    var bounds = data.stride_bounds || [null, null];
    // a flat curve (D* on a bound) gets a readable range around it
    if (hi - lo < 0.02 * Math.max(Math.abs(lo), 0.1)) { var mid = (lo + hi) / 2; lo = mid - 0.1 * Math.max(mid, 0.5); hi = mid + 0.1 * Math.max(mid, 0.5); }
    var pad = 0.08 * (hi - lo);
    var H2 = 360;
    var sy = scale(lo - pad, hi + pad, H2 - M.b, M.t);
    var root = svg('svg', { id: 'stride', 'class': 'chart', viewBox: '0 0 ' + W + ' ' + H2, role: 'img', 'aria-label': 'optimal stride length against ' + axisTitle(k) });
    root.appendChild(svg('polyline', { fill: 'none', stroke: '#1d2330', 'stroke-width': 1,
      points: q.map(function (p, i) { return sx(p.values[k]).toFixed(1) + ',' + sy(ds[i]).toFixed(1); }).join(' ') }));
    q.forEach(function (p, i) {
      var c = classOf(p);
      var d = svg('circle', { 'class': 'dot', 'data-id': p.id, 'data-class': c, cx: sx(p.values[k]), cy: sy(ds[i]), r: 5, fill: colour[c] || colour.other });
      hook(d, p);
      root.appendChild(d);
    });
    bounds.forEach(function (b, n) {
      if (b === null || !isFinite(b) || b < lo - pad || b > hi + pad) return;
      root.appendChild(svg('line', { 'class': 'bound', 'pointer-events': 'none', x1: M.l, x2: W - M.r, y1: sy(b), y2: sy(b), stroke: '#667085', 'stroke-dasharray': '5 4' }));
      root.appendChild(svg('text', { x: W - M.r - 4, y: sy(b) + (n === 0 ? 14 : -5), 'text-anchor': 'end', 'font-size': 11, fill: '#667085', 'pointer-events': 'none' },
        (n === 0 ? 'lower bound stride_length_min = ' : 'upper bound stride_length_max = ') + short(b)));
    });
    var atMin = bounds[0] !== null && ds.every(function (d) { return Math.abs(d - bounds[0]) <= 1e-3 * Math.max(1, bounds[0]); });
    var saveH = H; H = H2;
    axes(root, sx, sy, roundTicks(ex[0], ex[ex.length - 1], 8), niceTicks(lo - pad, hi + pad, 5), axisTitle(k), 'optimal stride length D [l] (winner)');
    H = saveH;
    charts.appendChild(node('h2', { style: 'margin-top:8px' }, 'Optimal stride length of the winning gait' +
      (atMin ? ' — at its lower bound at every speed (an active constraint, not an interior optimum)' : '')));
    charts.appendChild(root);
  }

  // ---- legend ---------------------------------------------------------------
  function legend() {
    var lg = document.getElementById('legend');
    lg.replaceChildren(node('h2', {}, 'Winning gait class'));
    function item(swatch, name, desc, count) {
      var it = node('div', { 'class': 'item', 'data-legend': name });
      it.appendChild(swatch);
      var t = node('div', {});
      t.appendChild(node('span', { 'class': 'name' }, name));
      if (count !== undefined) t.appendChild(node('span', { 'class': 'count' }, '  ' + count + (count === 1 ? ' point' : ' points')));
      t.appendChild(node('div', { 'class': 'desc' }, desc));
      it.appendChild(t);
      lg.appendChild(it);
    }
    function box(fill, extra, text) {
      var s = svg('svg', { width: 18, height: 14 });
      if (fill === FAILED_FILL) defs(s);
      s.appendChild(svg('rect', Object.assign({ width: 18, height: 14, rx: 3, fill: fill, 'fill-opacity': fill === FAILED_FILL ? 1 : 0.62 }, extra || {})));
      if (text) s.appendChild(svg('text', { 'class': 'cell-letter', x: 9, y: 7.5, 'text-anchor': 'middle', 'dominant-baseline': 'central' }, text));
      return s;
    }
    data.classes.forEach(function (c) {
      if (counts[c.name]) item(box(c.colour, null, c.letter), c.name, c.description, counts[c.name]);
    });
    var curveOnly = data.classes.filter(function (c) { return !counts[c.name] && curveClasses.indexOf(c.name) >= 0; });
    if (curveOnly.length) lg.appendChild(node('h2', { style: 'margin-top:8px' }, 'Also a curve (winning nowhere)'));
    curveOnly.forEach(function (c) { item(box(c.colour, null, c.letter), c.name, c.description, 0); });
    var absent = data.classes.filter(function (c) { return !counts[c.name] && curveClasses.indexOf(c.name) < 0; }).map(function (c) { return c.name; });
    if (counts.failed) item(box(FAILED_FILL), 'no converged gait', 'every structure failed here (hover for each one\'s status); never shown as a class', counts.failed);
    if (counts.missing) item(box('#ffffff', { stroke: '#c0392b', 'stroke-dasharray': '3 2' }), 'missing', 'no row in points.csv: not solved, or a shard not merged', counts.missing);
    if (counts.tie) {
      var tl = svg('svg', { width: 18, height: 14 });
      tl.appendChild(svg('rect', { x: 1, y: 1, width: 16, height: 12, fill: '#ffffff', stroke: '#1d2330' }));
      tl.appendChild(svg('path', { d: 'M17,1L17,13L1,13Z', fill: '#1d2330', 'fill-opacity': 0.5 }));
      item(tl, 'tie', 'two classes within max(2e-5, 0.05 %) of each other: the cell is split, the winner\'s colour upper left, the tied class lower right (hover for both)', counts.tie);
    }
    if (counts.exactOther) {
      var lr = svg('svg', { width: 18, height: 14 }); lr.appendChild(svg('circle', { cx: 9, cy: 7, r: 5, fill: '#ffffff', stroke: '#1d2330', 'stroke-width': 1.2 }));
      item(lr, 'exact cost ranks another class first', 'the cell\'s colour is the winner by the smoothed objective; the ring, in its class colour, marks the class of least exact metabolic cost, where the two differ (the smoothing ε decided the ranking: read such cells with care, or sweep a smaller smoothing)', counts.exactOther);
    }
    if (data.plane) {
      var l1 = svg('svg', { width: 18, height: 14 }); l1.appendChild(svg('line', { x1: 0, y1: 7, x2: 18, y2: 7, stroke: '#3c3c3c', 'stroke-width': 1 }));
      item(l1, 'iso-COT', 'contours of the winner\'s cost of transport, a label on every piece long enough to hold one (the box above the map turns them off)');
      var l2 = svg('svg', { width: 18, height: 14 }); l2.appendChild(svg('line', { x1: 0, y1: 7, x2: 18, y2: 7, stroke: '#000', 'stroke-width': 3 }));
      item(l2, 'walk–run boundary', 'where the cheapest walk and the cheapest run (pendular, bouncing or grounded) cost the same, interpolated between grid points');
    }
    if (absent.length) lg.appendChild(node('p', { 'class': 'desc' }, 'Winning nowhere here: ' + absent.join(', ') + '.'));
  }

  // ---- build --------------------------------------------------------------
  if (data.plane) {
    document.getElementById('map-controls').hidden = false;
    if (data.slices.length > 1) {
      var row = document.getElementById('slice-row');
      var sel = document.getElementById('slice');
      row.hidden = false;
      data.slices.forEach(function (s, i) { sel.appendChild(node('option', { value: i }, s.title)); });
      sel.addEventListener('change', function () { drawMap(+sel.value); });
    }
    if (data.slices.length) drawMap(0);
  } else if (data.curve_axis !== null && data.curve_axis !== undefined) {
    drawCurves();
  } else {
    charts.appendChild(node('p', {}, 'This sweep has no varied axis: nothing to map.'));
    legend();
  }
  document.getElementById('notes').textContent = 'gaitopt ' + data.version + ' · sweep directory ' + data.dir +
    ' · the same cells, contours and boundary as plots/phase.svg (gaitopt sweep plot).';

  // a resize that changes the drawn size of the text lays the map out again
  var resizing = false;
  window.addEventListener('resize', function () {
    if (resizing || !view) return;
    resizing = true;
    requestAnimationFrame(function () {
      resizing = false;
      if (Math.abs(chartScale() - layoutScale) > 0.02) drawMap(view.si); else relabel();
    });
  });

  window.sweepMap = {
    contourLabels: function () { return view && view.labels ? Object.assign({}, view.labels) : null; },
    data: data,
    select: function (id) {
      var p = data.points.find(function (q) { return q.id === id; });
      if (p) select(p); else selectMissing(missingById[id] || null);
    },
    selected: function () { return selected ? selected.id : null; },
    classOf: classOf,
    counts: function () { return Object.assign({}, counts); }
  };
})();
