// gaitopt figure gallery: one card per figure case, its animation (the
// case's own self-contained page, embedded) beside the paper's claim and
// the measured numbers. Plain JS, no network.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('gallery-data').textContent);
  var cases = data.cases;
  function f(v, d) {
    if (v === null || v === undefined || !isFinite(v)) return '—';
    var a = Math.abs(v);
    if (a !== 0 && a < 1e-3) return v.toExponential(2);
    return v.toFixed(d === undefined ? 4 : d);
  }
  function node(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  // Both legs' forces over one stride (t/T from 0 to 1, force in m g), the
  // colours of the gait page's legs.
  var NS = 'http://www.w3.org/2000/svg';
  var LEGS = ['#c0392b', '#1f5fa8'];
  function el(tag, attrs, text) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function thumbnail(lf, peak) {
    var Wt = 300, Ht = 84, L = 34, R = 6, T = 8, B = 20;
    var top = Math.max.apply(null, lf.leg_force_1.concat(lf.leg_force_2, [1e-9]));
    var sx = function (t) { return L + t * (Wt - L - R); };
    var sy = function (f) { return Ht - B - f / top * (Ht - B - T); };
    var s = el('svg', { 'class': 'thumb', viewBox: '0 0 ' + Wt + ' ' + Ht, role: 'img',
      'aria-label': 'leg forces over one stride, peak ' + f(peak, 2) + ' m g' });
    s.appendChild(el('line', { x1: L, y1: sy(0), x2: Wt - R, y2: sy(0), stroke: '#9aa1ad' }));
    s.appendChild(el('line', { x1: L, y1: T, x2: L, y2: sy(0), stroke: '#9aa1ad' }));
    [lf.leg_force_1, lf.leg_force_2].forEach(function (v, k) {
      s.appendChild(el('polyline', { fill: 'none', stroke: LEGS[k], 'stroke-width': 1.6,
        points: v.map(function (x, i) { return sx(lf.t[i]).toFixed(1) + ',' + sy(x).toFixed(1); }).join(' ') }));
    });
    s.appendChild(el('text', { x: L - 4, y: T + 8, 'text-anchor': 'end' }, f(top, 1)));
    s.appendChild(el('text', { x: L - 4, y: sy(0), 'text-anchor': 'end' }, '0'));
    s.appendChild(el('text', { x: L, y: Ht - 4 }, 'F₁, F₂ [m g] over one stride, t/T 0 → 1'));
    return s;
  }
  var ok = cases.filter(function (c) { return c.measured; }).length;
  document.getElementById('intro').textContent = cases.length + ' figure cases of Srinivasan (2011), ' + ok +
    ' solved. Each animation is the case’s own viewer page (open it for the plots, units and controls). ' +
    'Work in m g l per stride; W⁺ and W⁻ are the muscle’s.';
  var root = document.getElementById('cards');
  cases.forEach(function (c) {
    var card = node('section', { 'class': 'card' + (c.measured ? '' : ' failed'), id: 'case-' + c.name, 'data-case': c.name });
    if (c.page) {
      // loaded when the card nears the view (see `watch` below), not all at once
      card.appendChild(node('iframe', { 'data-src': c.page + '#embed', title: c.name + ' animation' }));
    }
    var info = node('div', {});
    var h = node('h2', {});
    var title = (c.figure ? 'fig. ' + c.figure + ' — ' : '') + c.name;
    if (c.page) h.appendChild(node('a', { href: c.page }, title)); else h.textContent = title;
    info.appendChild(h);
    if (c.claim) info.appendChild(node('p', { 'class': 'claim' }, 'Paper: ' + c.claim));
    var m = c.measured;
    if (m && m.claim_verdict) {
      var holds = m.claim_verdict === 'claim holds';
      info.appendChild(node('p', { 'class': 'verdict ' + (holds ? 'holds' : 'differs') }, m.claim_verdict));
    }
    if (m && m.leg_forces && m.leg_forces.t.length > 1) info.appendChild(thumbnail(m.leg_forces, m.peak_leg_force));
    if (m) {
      var rows = [
        ['model · cost', m.model + ' · ' + m.cost_model],
        ['V, D', f(m.speed, 3) + ', ' + f(m.stride_length, 3)],
        ['structure', m.structure + (m.gait_class ? ' (' + m.gait_class + ')' : '')],
        ['metabolic cost', f(m.metabolic_cost) + (m.cost_formulation === 'smoothed' ? '  (solved smoothed, ε = ' + m.cost_smoothing + ': minimised ' + f(m.cost) + ')' : '  (solved exact)')],
        ['cost of transport', f(m.cost_of_transport)],
        ['W⁺ / W⁻ muscle', f(m.positive_work) + ' / ' + f(m.negative_work) + (m.work_free ? '  — work-free' : '')],
        ['W⁺ legs', f(m.leg_positive_work)],
        ['double support · flight', f(100 * m.double_support_fraction, 1) + ' % · ' + f(100 * m.flight_fraction, 1) + ' %'],
        ['peak leg force', f(m.peak_leg_force, 3) + ' m g'],
        ['symmetric', m.symmetric ? 'yes' : 'no'],
        ['active constraints', m.active.length ? m.active.join(', ') : '—'],
        ['solver', c.status + ', ' + f(c.time_s, 1) + ' s']
      ];
      var t = node('table', {});
      rows.forEach(function (r) {
        var tr = node('tr', {});
        tr.appendChild(node('td', {}, r[0]));
        tr.appendChild(node('td', {}, r[1]));
        t.appendChild(tr);
      });
      info.appendChild(t);
    } else {
      info.appendChild(node('p', { 'class': 'err' }, 'No gait: ' + c.status));
    }
    var links = node('div', { 'class': 'links' });
    if (c.page) links.appendChild(node('a', { href: c.page }, 'open viewer'));
    links.appendChild(node('a', { href: c.json }, 'JSON'));
    info.appendChild(links);
    card.appendChild(info);
    root.appendChild(card);
  });
  // Only cards in view animate: a card's page loads when it comes within
  // a screen of the view, plays while any of it is visible and pauses when
  // it leaves. "Pause all" stops every animation until pressed again.
  var paused = false;
  var visible = new Set();
  function tell(frame, what) {
    if (frame.contentWindow) frame.contentWindow.postMessage('gaitopt:' + what, '*');
  }
  function sync(frame) { tell(frame, !paused && visible.has(frame) ? 'play' : 'pause'); }
  var frames = Array.prototype.slice.call(root.querySelectorAll('iframe[data-src]'));
  frames.forEach(function (fr) { fr.addEventListener('load', function () { sync(fr); }); });
  var near = new IntersectionObserver(function (entries) {
    entries.forEach(function (e) {
      var fr = e.target;
      if (e.isIntersecting && !fr.getAttribute('src')) fr.setAttribute('src', fr.getAttribute('data-src'));
    });
  }, { rootMargin: '100% 0px' });
  var seen = new IntersectionObserver(function (entries) {
    entries.forEach(function (e) {
      if (e.isIntersecting) visible.add(e.target); else visible.delete(e.target);
      sync(e.target);
    });
  });
  frames.forEach(function (fr) { near.observe(fr); seen.observe(fr); });
  var button = document.getElementById('pause-all');
  var reduced = window.matchMedia && window.matchMedia('(prefers-reduced-motion: reduce)').matches;
  if (reduced) {
    paused = true;
    button.textContent = 'Animations off (reduced motion)';
    button.disabled = true;
  }
  button.addEventListener('click', function () {
    paused = !paused;
    button.textContent = paused ? 'Play animations in view' : 'Pause all animations';
    button.setAttribute('aria-pressed', paused ? 'true' : 'false');
    frames.forEach(sync);
  });
  window.gaitGallery = {
    cases: cases,
    paused: function () { return paused; },
    loaded: function () { return frames.filter(function (fr) { return fr.getAttribute('src'); }).length; }
  };
})();
