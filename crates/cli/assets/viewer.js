// gaitopt gait viewer: animates one optimal stride (repeated over several
// strides) from the gait JSON inlined in #gait-data, with linked plots.
// Plain JS, no network; works from file://. Exposes window.gaitViewer.
(function () {
  'use strict';
  var NS = 'http://www.w3.org/2000/svg';
  var G = 9.81;
  var W = 960, H = 400, GROUND = 352, PX = 190; // animation frame, px per leg length
  var FORCE_LEN = 0.2; // arrow length per body weight, leg lengths
  var SPRING_REST = 0.34; // drawn rest length of a series spring, leg lengths
  var COLORS = ['#c0392b', '#1f5fa8'];
  var PHASE_FILL = { s1: '#fbeae8', s2: '#e6eef9', d: '#efe7f6', f: '#fdf8e4' };
  var PHASE_DESC = {
    s1: 'single stance, leg 1', s2: 'single stance, leg 2', d: 'double stance', f: 'flight'
  };

  var data = JSON.parse(document.getElementById('gait-data').textContent);
  var S = data.samples;
  var N = S.t.length;
  var T = data.period, D = data.stride_length, V = data.speed;
  var phases = data.phases;
  var spec = data.spec || {};
  var modelSpec = spec.model;
  var modelKind = (typeof modelSpec === 'string' ? modelSpec : modelSpec && modelSpec.kind) || data.model || 'telescoping';
  var kneed = !!(S.knee_angle_1 && S.knee_angle_1.length === N && S.knee_angle_2 && S.knee_angle_2.length === N);
  var springy = /^springy/.test(modelKind);
  var stiffness = (modelSpec && typeof modelSpec === 'object' && isFinite(modelSpec.stiffness)) ? modelSpec.stiffness : 16;
  var embed = /(^|[#&])embed(&|$)/.test(location.hash.replace(/^#/, '#'));
  if (embed) document.body.classList.add('embed');

  var FORCE = [S.leg_force_1, S.leg_force_2];
  var LEN = [S.leg_length_1, S.leg_length_2];
  var ALPHA = kneed ? [S.knee_angle_1, S.knee_angle_2] : null;
  var MOMENT = kneed ? [S.knee_moment_1, S.knee_moment_2] : null;

  // ---- derived per-sample quantities: foot of each stance leg, l̇, P = F l̇
  var FOOT = [[], []], LDOT = [[], []], POWER = [[], []];
  (function () {
    for (var k = 0; k < 2; k++) {
      for (var i = 0; i < N; i++) {
        var l = LEN[k][i];
        if (l > 0) {
          var best = NaN, err = Infinity;
          for (var j = -2; j <= 2; j++) {
            var c = data.foot_positions[k] + j * D;
            var e = Math.abs(Math.hypot(S.x[i] - c, S.y[i]) - l);
            if (e < err) { err = e; best = c; }
          }
          var ld = ((S.x[i] - best) * S.vx[i] + S.y[i] * S.vy[i]) / l;
          FOOT[k].push(best); LDOT[k].push(ld); POWER[k].push(FORCE[k][i] * ld);
        } else {
          FOOT[k].push(NaN); LDOT[k].push(0); POWER[k].push(0);
        }
      }
    }
  })();

  function contact(kind, k) {
    return kind === 'd' || (kind === 's1' && k === 0) || (kind === 's2' && k === 1);
  }

  // Stance intervals of each leg in one stride: {t0, t1, x}.
  var STANCES = [[], []];
  (function () {
    for (var k = 0; k < 2; k++) {
      phases.forEach(function (p) {
        if (!contact(p.kind, k)) return;
        var t0 = p.start, t1 = p.start + p.duration, mid = 0.5 * (t0 + t1), tol = 1e-9 + 1e-9 * T;
        var x = NaN, dist = Infinity;
        for (var i = 0; i < N; i++) {
          if (S.t[i] < t0 - tol || S.t[i] > t1 + tol || !(LEN[k][i] > 0)) continue;
          var dd = Math.abs(S.t[i] - mid);
          if (dd < dist) { dist = dd; x = FOOT[k][i]; }
        }
        if (!isFinite(x)) x = data.foot_positions[k];
        var list = STANCES[k], last = list[list.length - 1];
        if (last && Math.abs(last.t1 - t0) < 1e-6 * T && Math.abs(last.x - x) < 1e-3) last.t1 = t1;
        else list.push({ t0: t0, t1: t1, x: x });
      });
    }
  })();

  // Stances unrolled over strides -1 .. n (so every swing has both ends).
  function unrolled(k, n) {
    var out = [];
    for (var s = -1; s <= n; s++) {
      STANCES[k].forEach(function (st) {
        var a = { t0: st.t0 + s * T, t1: st.t1 + s * T, x: st.x + s * D };
        var last = out[out.length - 1];
        if (last && Math.abs(last.t1 - a.t0) < 1e-6 * T && Math.abs(last.x - a.x) < 1e-3) last.t1 = a.t1;
        else out.push(a);
      });
    }
    return out;
  }

  // ---- time and samples
  /** Phase kind at stride time t (taken modulo T). */
  function phaseAt(t) {
    var tt = ((t % T) + T) % T;
    for (var i = 0; i < phases.length; i++) {
      var p = phases[i];
      if (tt >= p.start && tt < p.start + p.duration) return p.kind;
    }
    return phases[phases.length - 1].kind;
  }

  /** Index i of the sample interval [t_i, t_i+1] holding t (right limits at boundaries). */
  function sampleIndex(t) {
    var lo = 0, hi = N - 1;
    if (t <= S.t[0]) return 0;
    if (t >= S.t[N - 1]) return N - 1;
    while (hi - lo > 1) {
      var m = (lo + hi) >> 1;
      if (S.t[m] <= t) lo = m; else hi = m;
    }
    return lo;
  }

  function lerp(arr, i, w) { return w === 0 || i + 1 >= N ? arr[i] : arr[i] + (arr[i + 1] - arr[i]) * w; }

  /** Interpolated state at stride time t in [0, T]. */
  function stateAt(t) {
    var i = sampleIndex(t);
    var w = 0;
    if (i + 1 < N && S.t[i + 1] > S.t[i]) w = Math.min(1, Math.max(0, (t - S.t[i]) / (S.t[i + 1] - S.t[i])));
    var st = {
      t: t, index: i, x: lerp(S.x, i, w), y: lerp(S.y, i, w), vx: lerp(S.vx, i, w), vy: lerp(S.vy, i, w),
      force: [lerp(FORCE[0], i, w), lerp(FORCE[1], i, w)],
      length: [lerp(LEN[0], i, w), lerp(LEN[1], i, w)],
      power: [lerp(POWER[0], i, w), lerp(POWER[1], i, w)],
      phase: phaseAt(t)
    };
    if (kneed) {
      st.kneeAngle = [lerp(ALPHA[0], i, w), lerp(ALPHA[1], i, w)];
      st.kneeMoment = [lerp(MOMENT[0], i, w), lerp(MOMENT[1], i, w)];
    }
    return st;
  }

  // Offset of the body from the constant-speed camera, averaged over the stride.
  var CAM0 = (function () {
    var s = 0;
    for (var i = 0; i < N; i++) s += S.x[i] - V * S.t[i];
    return s / N;
  })();

  // ---- units
  // a gait solved for a robot (`units.robot`) opens in SI for that robot;
  // the toggle still offers non-dimensional
  var units = { sys: 'nd', l: 1, m: 70 };
  var robot = data.units && (data.units.robot || data.units);
  var posNum = function (v) { return typeof v === 'number' && isFinite(v) && v > 0; };
  if (robot && posNum(robot.leg_length_m) && posNum(robot.body_mass_kg)) {
    units = { sys: 'si', l: +robot.leg_length_m, m: +robot.body_mass_kg };
    if (posNum(robot.gravity_mps2)) G = +robot.gravity_mps2;
  }
  function U() {
    var si = units.sys === 'si', l = units.l, m = units.m;
    return si ? {
      si: true,
      length: { f: l, u: 'm' }, time: { f: Math.sqrt(l / G), u: 's' }, speed: { f: Math.sqrt(G * l), u: 'm/s' },
      force: { f: m * G, u: 'N' }, moment: { f: m * G * l, u: 'N·m' }, work: { f: m * G * l, u: 'J' },
      power: { f: m * G * Math.sqrt(G * l), u: 'W' }
    } : {
      si: false,
      length: { f: 1, u: 'l' }, time: { f: 1, u: '√(l/g)' }, speed: { f: 1, u: '√(g l)' },
      force: { f: 1, u: 'm g' }, moment: { f: 1, u: 'm g l' }, work: { f: 1, u: 'm g l' },
      power: { f: 1, u: 'm g √(g l)' }
    };
  }

  function fmt(v, digits) {
    if (v === null || v === undefined || !isFinite(v)) return '—';
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
    var d = digits === undefined ? (a >= 100 ? 1 : a >= 10 ? 2 : a >= 1 ? 3 : 4) : digits;
    return v.toFixed(d);
  }
  function pct(v) { return isFinite(v) ? (100 * v).toFixed(1) + ' %' : '—'; }
  function q(v, dim) { var u = U()[dim]; return fmt(v * u.f) + ' ' + u.u; }

  // ---- SVG helpers
  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var a in attrs) if (Object.prototype.hasOwnProperty.call(attrs, a)) e.setAttribute(a, attrs[a]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function txt(parent, x, y, s, attrs) {
    var a = attrs || {};
    a.x = x; a.y = y;
    var e = el('text', a, parent);
    e.textContent = s;
    return e;
  }

  // ---- header
  var meta = spec.meta || null;
  function gaitClass() {
    var c = data.gait_class;
    if (c === undefined || c === null) return null;
    if (typeof c === 'string') return c;
    if (typeof c === 'object') return c.name || c['class'] || c.label || JSON.stringify(c);
    return String(c);
  }
  function costIsWork() { return data.cost_model === 'work'; }
  // The cost by what it is: its integral (§5) and its units. Only the work
  // cost is an energy; the others are non-dimensional integrals of force
  // (or knee moment) powers.
  function costName() {
    var c = (data.cost_model || '').trim(), b = isFinite(spec.beta) ? +spec.beta : 2;
    var pw = b === 2 ? '²' : '^' + fmt(b, 2);
    if (c === 'work') return { integral: 'C_w = ∫ (b₁[P]⁺ + b₂[P]⁻) dt', units: 'm g l' };
    if (c === 'force-power') {
      return kneed ? { integral: '∫ |M|' + pw + ' dt (knee moment M)', units: '(m g l)' + pw + ' √(l/g)' }
        : { integral: '∫ |F|' + pw + ' dt (leg force F)', units: '(m g)' + pw + ' √(l/g)' };
    }
    if (c === 'generalized') return { integral: 'C_g = ∫ F g(v) dt, g = ' + (spec.g || 'v^2'), units: 'm g l (for g = v²)' };
    if (c === 'minetti-alexander') return { integral: 'C_AM = ∫ F v_max γ/φ dt (Minetti–Alexander)', units: 'm g l' };
    return { integral: c, units: 'non-dimensional' };
  }

  function renderHeader() {
    var title = document.getElementById('title');
    if (meta && meta.name) title.textContent = meta.name + (meta.figure ? ' — fig. ' + meta.figure : '');
    else title.textContent = 'gait: V = ' + fmt(V, 3) + ', D = ' + fmt(D, 3)
      + (units.sys === 'si' ? ' (' + fmt(V * Math.sqrt(G * units.l), 2) + ' m/s, ' + fmt(D * units.l, 2) + ' m)' : '');
    var claim = document.getElementById('claim');
    if (meta && meta.claim) { claim.hidden = false; claim.textContent = 'Paper’s claim: ' + meta.claim; }
    var badge = document.getElementById('status-badge');
    badge.textContent = 'solver: ' + (data.status || '?');
    badge.className = 'badge' + (data.status === 'converged' ? '' : ' warn');

    var u = U();
    var mc = data.metabolic_cost;
    var headline = document.getElementById('headline');
    headline.innerHTML = '';
    var d1 = document.createElement('div'); d1.className = 'lbl';
    var cn = costName();
    d1.textContent = 'metabolic cost per stride';
    var d1b = document.createElement('div'); d1b.className = 'sub'; d1b.id = 'cost-integral';
    d1b.textContent = cn.integral + ', in ' + cn.units;
    var d2 = document.createElement('div'); d2.className = 'big'; d2.id = 'metabolic-cost';
    d2.textContent = costIsWork() ? q(mc, 'work') : fmt(mc);
    var d3 = document.createElement('div'); d3.className = 'sub';
    d3.textContent = 'cost of transport ' + fmt(data.cost_of_transport) + ' (metabolic cost / m g D)';
    var d4 = document.createElement('div'); d4.className = 'sub';
    d4.id = 'cost-formulation';
    var form = data.cost_formulation === 'exact' ? 'exact cost (no smoothing)'
      : data.cost_formulation === 'smoothed' ? 'smoothed cost (ε = ' + data.cost_smoothing + ')'
      : 'cost formulation not recorded';
    d4.textContent = 'solved: ' + form + ', minimised cost ' + fmt(data.cost) +
      (data.objective !== undefined ? ', objective ' + fmt(data.objective) : '');
    var d5 = document.createElement('div'); d5.className = 'sub';
    var walk = V * V * D * D / 16, run = D * D / (16 * V * V);
    d5.textContent = 'muscle W⁺ ' + q(data.positive_work, 'work') + '; impulsive limits: walking V²D²/16 = ' +
      q(walk, 'work') + ', running D²/16V² = ' + q(run, 'work');
    // the impulsive limits are the work cost's (appendix C): shown for it only
    var lines = costIsWork() ? [d1, d1b, d2, d3, d4, d5] : [d1, d1b, d2, d3, d4];
    if (data.work_free) {
      var d6 = document.createElement('div'); d6.className = 'sub';
      d6.textContent = 'work-free: the springs do the legs’ work (legs W⁺ ' + q(data.leg_positive_work, 'work') + ')';
      lines.push(d6);
    }
    lines.forEach(function (d) { headline.appendChild(d); });

    var facts = [
      ['model', modelKind + (springy ? ', k = ' + stiffness : '')],
      ['cost model', data.cost_model || '—'],
      ['speed V', q(V, 'speed')],
      ['stride D', q(D, 'length')],
      ['period T', q(T, 'time')],
      ['structure', data.structure || '—']
    ];
    var gc = gaitClass();
    if (gc) facts.push(['gait class', gc]);
    facts.push(
      ['W⁺ (muscle)', q(data.positive_work, 'work')],
      ['W⁻ (muscle)', q(data.negative_work, 'work')]
    );
    if (springy && isFinite(data.leg_positive_work)) facts.push(['W⁺ (legs)', q(data.leg_positive_work, 'work')]);
    facts.push(
      ['peak leg force', q(data.peak_leg_force, 'force')],
      ['double support', pct(data.double_support_fraction) + ' of T'],
      ['flight', pct(data.flight_fraction) + ' of T']
    );
    if (data.symmetric !== undefined) facts.push(['symmetric', data.symmetric ? 'yes' : 'no (' + pct(data.symmetry_error) + ')']);
    var sv = data.solver || {};
    facts.push(['solver', (sv.status || data.status || '?') + (sv.iterations !== undefined ? ', ' + sv.iterations + ' it.' : '')]);
    if (isFinite(sv.kkt_residual)) facts.push(['KKT error', fmt(sv.kkt_residual)]);
    if (data.resimulation && isFinite(data.resimulation.max_defect)) facts.push(['resim. defect', fmt(data.resimulation.max_defect)]);
    var dl = document.getElementById('facts');
    dl.innerHTML = '';
    facts.forEach(function (f) {
      var row = document.createElement('div');
      var dt = document.createElement('dt'); dt.textContent = f[0];
      var dd = document.createElement('dd'); dd.textContent = f[1];
      row.appendChild(dt); row.appendChild(dd); dl.appendChild(row);
    });
    var note = document.getElementById('speed-note');
    note.textContent = '1× = real time for a ' + fmt(units.l, 2) + ' m leg (one time unit = ' + fmt(Math.sqrt(units.l / G), 3) + ' s)';
    document.getElementById('notes').textContent =
      'Massless legs: a swing leg (dashed) has no physical state in the model and is drawn only to show where the foot goes next. ' +
      'Force arrows show each leg’s push on the body (' + FORCE_LEN + ' leg lengths per body weight). ' +
      'P = F·l̇ with l̇ = ((x − x_c) vₓ + y v_y)/l. Plot time is stride time; click a plot to jump there.';
  }

  // ---- animation
  var svg = document.getElementById('anim');
  var layer = {
    ground: el('g', {}, svg),
    trace: el('g', {}, svg),
    legs: el('g', {}, svg),
    body: el('g', {}, svg),
    arrows: el('g', {}, svg),
    hud: el('g', {}, svg)
  };
  el('line', { x1: 0, y1: GROUND, x2: W, y2: GROUND, stroke: '#5b6270', 'stroke-width': 2 }, layer.ground);
  var hatch = el('path', { stroke: '#b3b9c4', 'stroke-width': 1, fill: 'none', 'shape-rendering': 'crispEdges' }, layer.ground);
  var prints = el('path', { fill: '#9aa3b2', stroke: 'none' }, layer.ground);
  var pathAll = el('path', { stroke: '#c9ced8', 'stroke-width': 1.5, fill: 'none', 'stroke-dasharray': '4 4' }, layer.trace);
  var pathTrail = el('path', { stroke: '#3a7d44', 'stroke-width': 2.5, fill: 'none', 'stroke-linecap': 'round' }, layer.trace);
  var legEls = [0, 1].map(function (k) {
    var g = el('g', {}, layer.legs);
    return {
      g: g,
      main: el('polyline', { id: 'leg-' + (k + 1), fill: 'none', stroke: COLORS[k], 'stroke-width': 6, 'stroke-linecap': 'round', 'stroke-linejoin': 'round' }, g),
      spring: el('polyline', { id: 'spring-' + (k + 1), fill: 'none', stroke: COLORS[k], 'stroke-width': 2.2, 'stroke-linejoin': 'round' }, g),
      knee: el('circle', { id: 'knee-' + (k + 1), r: 5, fill: '#fff', stroke: COLORS[k], 'stroke-width': 2.5 }, g),
      foot: el('circle', { id: 'foot-' + (k + 1), r: 6, fill: COLORS[k] }, g),
      tspring: el('path', { fill: 'none', stroke: COLORS[k], 'stroke-width': 2 }, g)
    };
  });
  var comEl = el('circle', { id: 'com', r: 15, fill: '#2b3240', stroke: '#fff', 'stroke-width': 2 }, layer.body);
  var arrowEls = [0, 1].map(function (k) {
    return {
      line: el('line', { stroke: COLORS[k], 'stroke-width': 3.5, 'stroke-linecap': 'round', opacity: 0.9 }, layer.arrows),
      head: el('path', { id: 'arrow-' + (k + 1), fill: COLORS[k], opacity: 0.9 }, layer.arrows),
      label: txt(layer.arrows, 0, 0, '', { 'font-size': 13, fill: COLORS[k], 'font-weight': 600 })
    };
  });
  // legend and force scale bar
  (function () {
    var g = layer.hud;
    var y = H - 18;
    el('line', { x1: 16, y1: y, x2: 16 + FORCE_LEN * PX, y2: y, stroke: '#2b3240', 'stroke-width': 3 }, g);
    el('line', { x1: 16, y1: y - 6, x2: 16, y2: y + 6, stroke: '#2b3240', 'stroke-width': 2 }, g);
    el('line', { x1: 16 + FORCE_LEN * PX, y1: y - 6, x2: 16 + FORCE_LEN * PX, y2: y + 6, stroke: '#2b3240', 'stroke-width': 2 }, g);
    layer.scaleLabel = txt(g, 24 + FORCE_LEN * PX, y + 4, '', { 'font-size': 13, fill: '#2b3240' });
    var lx = W - 190;
    [0, 1].forEach(function (k) {
      el('line', { x1: lx + k * 90, y1: y, x2: lx + k * 90 + 22, y2: y, stroke: COLORS[k], 'stroke-width': 6, 'stroke-linecap': 'round' }, g);
      txt(g, lx + k * 90 + 30, y + 4, 'leg ' + (k + 1), { 'font-size': 13, fill: '#2b3240' });
    });
  })();

  var nStrides = 3;
  var UNROLLED = [unrolled(0, nStrides), unrolled(1, nStrides)];
  var loopTime = 0;       // time since the start of the first stride, in [0, n T)
  var playing = false;
  var speed = 1;
  var lastFrame = null;

  function sx(x, cam) { return W / 2 + (x - cam) * PX; }
  function sy(y) { return GROUND - y * PX; }
  function pts(a) { return a.map(function (p) { return p[0].toFixed(2) + ',' + p[1].toFixed(2); }).join(' '); }

  /** Polyline of a leg from foot (fx, fy) to hip (hx, hy) in screen px. */
  function legPoints(fx, fy, hx, hy, alpha) {
    if (!kneed) return [[fx, fy], [hx, hy]];
    // thigh and shank, ½ leg length each: the knee sits 0.5 sin(α/2) off the
    // foot–hip line, forward (towards +x)
    var dx = hx - fx, dy = hy - fy, d = Math.hypot(dx, dy) || 1;
    var off = 0.5 * Math.sin(alpha / 2) * PX;
    var nx = -dy / d, ny = dx / d;        // normal to the leg line
    if (nx < 0) { nx = -nx; ny = -ny; }   // knee forwards
    return [[fx, fy], [(fx + hx) / 2 + nx * off, (fy + hy) / 2 + ny * off], [hx, hy]];
  }

  function zigzag(ax, ay, bx, by, coils, width) {
    var dx = bx - ax, dy = by - ay, d = Math.hypot(dx, dy) || 1, ux = dx / d, uy = dy / d, nx = -uy, ny = ux;
    var out = [[ax, ay]], m = coils * 2;
    for (var i = 1; i < m; i++) {
      var s = i / m, side = (i % 2 ? 1 : -1) * width;
      out.push([ax + dx * s + nx * side, ay + dy * s + ny * side]);
    }
    out.push([bx, by]);
    return out;
  }

  function drawLeg(k, st, stance, fx, fy, cam, strideT) {
    var e = legEls[k];
    var hx = sx(st.xw, cam), hy = sy(st.y);
    var px = sx(fx, cam), py = sy(fy);
    var dash = stance ? '' : '6 6';
    e.main.setAttribute('stroke-dasharray', dash);
    e.main.setAttribute('opacity', stance ? 1 : 0.35);
    e.main.setAttribute('stroke-width', stance ? 6 : 4);
    e.foot.setAttribute('cx', px); e.foot.setAttribute('cy', py);
    e.foot.setAttribute('opacity', stance ? 1 : 0.35);
    var alpha = 0;
    if (kneed) {
      if (stance) alpha = st.kneeAngle[k];
      else { var d = Math.min(1, Math.hypot(st.xw - fx, st.y - fy)); alpha = 2 * Math.acos(d); }
    }
    var p = legPoints(px, py, hx, hy, alpha);
    e.spring.setAttribute('points', '');
    e.tspring.setAttribute('d', '');
    if (springy && !kneed) {
      // series spring near the foot: rest length 0.34 l, compressed by F/k
      var l = Math.hypot(hx - px, hy - py) / PX || 1e-9;
      var rest = SPRING_REST, defl = stance ? Math.max(0, st.force[k]) / stiffness : 0;
      var sl = Math.max(0.04, rest - defl);
      var ux = (hx - px) / (l * PX), uy = (hy - py) / (l * PX);
      var bx = px + ux * sl * PX, by = py + uy * sl * PX;
      e.spring.setAttribute('points', pts(zigzag(px, py, bx, by, 7, 7)));
      e.spring.setAttribute('opacity', stance ? 1 : 0.35);
      e.main.setAttribute('points', pts([[bx, by], [hx, hy]]));
    } else {
      e.main.setAttribute('points', pts(p));
    }
    if (kneed) {
      e.knee.setAttribute('cx', p[1][0]); e.knee.setAttribute('cy', p[1][1]);
      e.knee.setAttribute('opacity', stance ? 1 : 0.35);
      e.knee.setAttribute('r', 5);
      if (springy && stance && modelKind === 'springy-kneed') {
        // torsion spring at the knee: a coil whose sweep is the spring's deflection M/k
        var defla = Math.abs(st.kneeMoment[k]) / stiffness, r = 11;
        var a0 = -Math.PI / 2, a1 = a0 + Math.min(2 * Math.PI - 0.01, 0.6 + defla * 4);
        var cx = p[1][0], cy = p[1][1];
        e.tspring.setAttribute('d', 'M' + (cx + r * Math.cos(a0)) + ',' + (cy + r * Math.sin(a0)) +
          ' A' + r + ',' + r + ' 0 ' + (a1 - a0 > Math.PI ? 1 : 0) + ' 1 ' + (cx + r * Math.cos(a1)) + ',' + (cy + r * Math.sin(a1)));
      }
    } else {
      e.knee.setAttribute('r', 0);
    }
    // force arrow on the body, along the leg (foot → COM)
    var a = arrowEls[k];
    var f = stance ? st.force[k] : 0;
    if (f > 1e-3) {
      var lx = st.xw - fx, ly = st.y - fy, ll = Math.hypot(lx, ly) || 1;
      var len = f * FORCE_LEN * PX, ux2 = lx / ll, uy2 = -ly / ll;
      var ex = hx + ux2 * len, ey = hy + uy2 * len;
      var hl = Math.min(12, 0.5 * len), hw = Math.min(7, 0.3 * len);
      var bx2 = ex - ux2 * hl, by2 = ey - uy2 * hl;
      a.line.setAttribute('x1', hx); a.line.setAttribute('y1', hy);
      a.line.setAttribute('x2', bx2); a.line.setAttribute('y2', by2);
      a.head.setAttribute('d', 'M' + ex + ',' + ey + ' L' + (bx2 - uy2 * hw) + ',' + (by2 + ux2 * hw) +
        ' L' + (bx2 + uy2 * hw) + ',' + (by2 - ux2 * hw) + 'Z');
      a.label.setAttribute('x', ex + (ux2 >= 0 ? 6 : -6));
      a.label.setAttribute('y', ey - 4);
      a.label.setAttribute('text-anchor', ux2 >= 0 ? 'start' : 'end');
      a.label.textContent = U().si ? fmt(f * U().force.f, 0) + ' N' : fmt(f, 2) + ' mg';
      a.line.style.display = a.head.style.display = a.label.style.display = '';
    } else {
      a.line.style.display = a.head.style.display = a.label.style.display = 'none';
    }
  }

  function footAt(k, tau) {
    var list = UNROLLED[k];
    for (var i = 0; i < list.length; i++) {
      var s = list[i];
      if (tau >= s.t0 && tau <= s.t1) return { stance: true, x: s.x, y: 0 };
      if (tau < s.t0) {
        var prev = list[i - 1];
        if (!prev) return { stance: false, x: s.x, y: 0 };
        var u = (tau - prev.t1) / Math.max(1e-12, s.t0 - prev.t1);
        var smooth = u * u * (3 - 2 * u);
        return { stance: false, x: prev.x + (s.x - prev.x) * smooth, y: 0.07 * Math.sin(Math.PI * u) };
      }
    }
    var last = list[list.length - 1];
    return { stance: false, x: last.x, y: 0 };
  }

  var trailCache = null;
  function bodyPath(n) {
    // the COM path over n strides (world x, y)
    var out = [];
    for (var s = 0; s < n; s++) for (var i = 0; i < N; i++) out.push([S.x[i] + s * D, S.y[i], S.t[i] + s * T]);
    return out;
  }

  function draw() {
    var strideIdx = Math.min(nStrides - 1, Math.floor(loopTime / T));
    var t = loopTime - strideIdx * T;
    var st = stateAt(t);
    st.xw = st.x + strideIdx * D;
    var cam = V * loopTime + CAM0;
    var lo = cam - W / 2 / PX - 0.3, hi = cam + W / 2 / PX + 0.3;
    // ground hatching (moves with the ground)
    var h = '', step = 0.2;
    for (var gx = Math.floor(lo / step) * step; gx <= hi; gx += step) {
      var X = sx(gx, cam);
      h += 'M' + X.toFixed(1) + ',' + GROUND + 'l-10,12';
    }
    hatch.setAttribute('d', h);
    // footprints of every stance in view
    var fp = '';
    for (var k = 0; k < 2; k++) {
      UNROLLED[k].forEach(function (s) {
        if (s.x < lo || s.x > hi) return;
        var X = sx(s.x, cam);
        fp += 'M' + (X - 7).toFixed(1) + ',' + (GROUND + 1) + 'h14l-7,7z';
      });
    }
    prints.setAttribute('d', fp);
    // COM path: whole loop dashed, the last stride solid
    if (!trailCache || trailCache.n !== nStrides) trailCache = { n: nStrides, p: bodyPath(nStrides) };
    var all = '', trail = '';
    var tailStart = loopTime - T;
    trailCache.p.forEach(function (p) {
      if (p[0] < lo || p[0] > hi) return;
      var X = sx(p[0], cam).toFixed(1), Y = sy(p[1]).toFixed(1);
      all += (all ? 'L' : 'M') + X + ',' + Y;
      if (p[2] >= tailStart && p[2] <= loopTime) trail += (trail ? 'L' : 'M') + X + ',' + Y;
    });
    trail += (trail ? 'L' : 'M') + sx(st.xw, cam).toFixed(1) + ',' + sy(st.y).toFixed(1);
    pathAll.setAttribute('d', all);
    pathTrail.setAttribute('d', trail);
    // legs: the stance leg in front, swing legs behind
    for (var kk = 0; kk < 2; kk++) {
      var stance = contact(st.phase, kk);
      var f = footAt(kk, loopTime);
      var fx = f.x, fy = f.y;
      if (stance) {
        // the stance foot from the samples (the phase table and the samples agree)
        var sf = FOOT[kk][st.index];
        if (isFinite(sf)) fx = sf + strideIdx * D;
        fy = 0;
      }
      drawLeg(kk, st, stance, fx, fy, cam, t);
      if (stance) layer.legs.appendChild(legEls[kk].g); else layer.legs.insertBefore(legEls[kk].g, layer.legs.firstChild);
    }
    comEl.setAttribute('cx', sx(st.xw, cam));
    comEl.setAttribute('cy', sy(st.y));
    var u = U();
    layer.scaleLabel.textContent = u.si ? '1 body weight = ' + fmt(u.force.f, 0) + ' N' : '1 body weight (m g)';
    // overlay
    var lab = document.getElementById('phase-label');
    lab.textContent = st.phase;
    lab.setAttribute('data-phase', st.phase);
    document.getElementById('phase-desc').textContent = PHASE_DESC[st.phase] || '';
    document.getElementById('clock').textContent = 't = ' + fmt(t * u.time.f, 3) + ' / ' + fmt(T * u.time.f, 3) + ' ' + u.time.u +
      '  ·  stride ' + (strideIdx + 1) + ' of ' + nStrides;
    var scrub = document.getElementById('scrub');
    scrub.max = String(nStrides * T);
    scrub.value = String(loopTime);
    plots.forEach(function (p) { p.cursor(t); });
    current = st;
  }

  var current = null;

  // ---- plots
  var plots = [];
  function niceTicks(lo, hi, n) {
    var span = hi - lo;
    if (!(span > 0)) { span = Math.abs(lo) || 1; lo -= span / 2; hi += span / 2; span = hi - lo; }
    var raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / mag;
    var step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
    var out = [];
    for (var v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return { ticks: out, step: step };
  }
  function tickLabel(v, step) {
    var d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return v.toFixed(Math.min(6, d));
  }

  function makePlot(cfg) {
    var PW = 960, PH = 180, ml = 70, mr = 14, mt = 26, mb = 38;
    var box = document.createElement('div');
    box.className = 'plot';
    box.id = 'plot-' + cfg.id;
    document.getElementById('plots').appendChild(box);
    var g = el('svg', { viewBox: '0 0 ' + PW + ' ' + PH, role: 'img', 'aria-label': cfg.title }, box);
    var obj = { cursor: function () {}, box: box };
    function build() {
      while (g.firstChild) g.removeChild(g.firstChild);
      var u = U(), tf = u.time.f, yf = cfg.dim ? u[cfg.dim].f : 1;
      var yu = cfg.dim ? u[cfg.dim].u : cfg.unit;
      var ymin = Infinity, ymax = -Infinity;
      cfg.series.forEach(function (s) { s.y.forEach(function (v) { if (isFinite(v)) { ymin = Math.min(ymin, v * yf); ymax = Math.max(ymax, v * yf); } }); });
      if (cfg.zero) { ymin = Math.min(ymin, 0); ymax = Math.max(ymax, 0); }
      var pad = 0.06 * ((ymax - ymin) || 1);
      ymin -= pad; ymax += pad;
      var yt = niceTicks(ymin, ymax, 4);
      ymin = Math.min(ymin, yt.ticks[0]); ymax = Math.max(ymax, yt.ticks[yt.ticks.length - 1]);
      var X = function (t) { return ml + (t / T) * (PW - ml - mr); };
      var Y = function (v) { return mt + (1 - (v - ymin) / (ymax - ymin)) * (PH - mt - mb); };
      // phase bands
      phases.forEach(function (p) {
        var x0 = X(p.start), x1 = X(p.start + p.duration);
        el('rect', { x: x0, y: mt, width: Math.max(0, x1 - x0), height: PH - mt - mb, fill: PHASE_FILL[p.kind] || '#eee' }, g);
        if (x1 - x0 > 16) txt(g, (x0 + x1) / 2, mt + 13, p.kind, { 'font-size': 11, fill: '#7a8190', 'text-anchor': 'middle' });
      });
      // grid, axes
      yt.ticks.forEach(function (v) {
        el('line', { x1: ml, x2: PW - mr, y1: Y(v), y2: Y(v), stroke: v === 0 ? '#9aa1ad' : '#e3e6ec', 'stroke-width': 1 }, g);
        txt(g, ml - 6, Y(v) + 4, tickLabel(v, yt.step), { 'font-size': 11, fill: '#4a5160', 'text-anchor': 'end' });
      });
      var xt = niceTicks(0, T * tf, 8);
      xt.ticks.forEach(function (v) {
        if (v < 0 || v > T * tf * (1 + 1e-9)) return;
        var xx = X(v / tf);
        el('line', { x1: xx, x2: xx, y1: PH - mb, y2: PH - mb + 5, stroke: '#4a5160' }, g);
        txt(g, xx, PH - mb + 17, tickLabel(v, xt.step), { 'font-size': 11, fill: '#4a5160', 'text-anchor': 'middle' });
      });
      el('rect', { x: ml, y: mt, width: PW - ml - mr, height: PH - mt - mb, fill: 'none', stroke: '#9aa1ad' }, g);
      txt(g, (ml + PW - mr) / 2, PH - 4, 'stride time t (' + u.time.u + ')', { 'font-size': 12, fill: '#4a5160', 'text-anchor': 'middle' });
      txt(g, 14, (mt + PH - mb) / 2, yu, { 'font-size': 12, fill: '#4a5160', 'text-anchor': 'middle',
        transform: 'rotate(-90 14 ' + (mt + PH - mb) / 2 + ')' });
      txt(g, ml, 17, cfg.title, { 'font-size': 13, 'font-weight': 600, fill: '#1d2330' });
      // legend
      var lx = PW - mr;
      cfg.series.slice().reverse().forEach(function (s) {
        txt(g, lx, 17, s.name, { 'font-size': 12, fill: '#1d2330', 'text-anchor': 'end' });
        var w = 7 * s.name.length + 8;
        el('line', { x1: lx - w - 20, x2: lx - w - 4, y1: 13, y2: 13, stroke: s.color, 'stroke-width': 3 }, g);
        lx -= w + 34;
      });
      var readoutX = lx - 6;
      // series (a break at each duplicated boundary sample keeps jumps vertical)
      cfg.series.forEach(function (s) {
        var d = '', pen = false;
        for (var i = 0; i < N; i++) {
          if (!isFinite(s.y[i])) { pen = false; continue; }
          d += (pen ? 'L' : 'M') + X(S.t[i]).toFixed(2) + ',' + Y(s.y[i] * yf).toFixed(2);
          pen = true;
        }
        el('path', { d: d, fill: 'none', stroke: s.color, 'stroke-width': 2, 'stroke-linejoin': 'round' }, g);
      });
      var cur = el('line', { y1: mt, y2: PH - mb, stroke: '#1d2330', 'stroke-width': 1.5 }, g);
      var dots = cfg.series.map(function (s) { return el('circle', { r: 4, fill: s.color, stroke: '#fff', 'stroke-width': 1.5 }, g); });
      var readout = txt(g, readoutX, 17, '', { 'font-size': 12, fill: '#4a5160', 'text-anchor': 'end' });
      obj.cursor = function (t) {
        var xx = X(t);
        cur.setAttribute('x1', xx); cur.setAttribute('x2', xx);
        var st = stateAt(t), parts = [];
        cfg.series.forEach(function (s, j) {
          var v = s.at(st);
          if (isFinite(v)) {
            dots[j].setAttribute('cx', xx); dots[j].setAttribute('cy', Y(v * yf));
            dots[j].style.display = '';
          } else {
            dots[j].style.display = 'none';
          }
          parts.push(s.short + ' ' + (isFinite(v) ? fmt(v * yf, 3) : '—'));
        });
        readout.textContent = parts.join('   ') + ' ' + yu;
      };
      g.onclick = function (ev) {
        var r = g.getBoundingClientRect();
        var px = (ev.clientX - r.left) / r.width * PW;
        var tt = Math.min(T, Math.max(0, (px - ml) / (PW - ml - mr) * T));
        var sIdx = Math.min(nStrides - 1, Math.floor(loopTime / T));
        setTime(sIdx * T + tt);
      };
    }
    obj.build = build;
    build();
    plots.push(obj);
    return obj;
  }

  function legSeries(arr, name, atKey) {
    return [0, 1].map(function (k) {
      return { name: name + ' ' + (k + 1), short: name + ' ' + (k + 1) + ':', color: COLORS[k], y: arr[k], at: function (st) { return st[atKey][k]; } };
    });
  }

  // the stance leg lengths, NaN off the ground (the plots break there)
  var STANCE_LEN = LEN.map(function (a) { return a.map(function (l) { return l > 0 ? l : NaN; }); });
  // series spring (springy legs): compression δ = F/k, muscle length
  // l_m = l + δ, so P_muscle = F (l̇ + Ḟ/k) and the spring returns
  // P_spring = −F Ḟ/k; they add up to the leg's F l̇. Ḟ by central
  // differences of the samples within a stance (a duplicated boundary
  // sample is skipped).
  function rate(a, i) {
    var lo = i > 0 && S.t[i - 1] < S.t[i] && isFinite(a[i - 1]) ? i - 1 : i;
    var hi = i + 1 < N && S.t[i + 1] > S.t[i] && isFinite(a[i + 1]) ? i + 1 : i;
    return hi > lo ? (a[hi] - a[lo]) / (S.t[hi] - S.t[lo]) : 0;
  }
  var SPRING_POWER = [[], []], MUSCLE_POWER = [[], []];
  if (springy && !kneed) {
    for (var k2 = 0; k2 < 2; k2++) {
      var fOn = FORCE[k2].map(function (f, i) { return LEN[k2][i] > 0 ? f : NaN; });
      for (var i2 = 0; i2 < N; i2++) {
        if (!(LEN[k2][i2] > 0)) { SPRING_POWER[k2].push(NaN); MUSCLE_POWER[k2].push(NaN); continue; }
        var ps = -FORCE[k2][i2] * rate(fOn, i2) / stiffness;
        SPRING_POWER[k2].push(ps);
        MUSCLE_POWER[k2].push(POWER[k2][i2] - ps);
      }
    }
  }

  function buildPlots() {
    makePlot({ id: 'force', title: 'Leg forces F', dim: 'force', zero: true, series: legSeries(FORCE, 'leg', 'force') });
    makePlot({ id: 'power', title: kneed ? 'Leg power P = F·l̇ (= knee power M·α̇: the knee does all the leg’s work)'
      : 'Leg power P = F·l̇ (positive: leg extends, does work on the body)', dim: 'power', zero: true,
      series: legSeries(POWER, 'leg', 'power') });
    makePlot({ id: 'height', title: 'Body height y', dim: 'length',
      series: [{ name: 'body', short: 'y:', color: '#1d2330', y: S.y, at: function (st) { return st.y; } }] });
    makePlot({ id: 'leg-length', title: 'Leg lengths l (stance)', dim: 'length',
      series: legSeries(STANCE_LEN, 'leg', 'length').map(function (s, k) {
        s.at = function (st) { return st.length[k] > 0 ? st.length[k] : NaN; };
        return s;
      }) });
    if (springy && !kneed) {
      var spring = [0, 1].map(function (k) {
        return { name: 'spring ' + (k + 1), short: 'spring ' + (k + 1) + ':', color: ['#e8a598', '#93b4dc'][k], y: SPRING_POWER[k],
          at: function (st) { return lerp(SPRING_POWER[k], st.index, 0); } };
      });
      var muscle = [0, 1].map(function (k) {
        return { name: 'muscle ' + (k + 1), short: 'muscle ' + (k + 1) + ':', color: COLORS[k], y: MUSCLE_POWER[k],
          at: function (st) { return lerp(MUSCLE_POWER[k], st.index, 0); } };
      });
      makePlot({ id: 'spring-power', title: 'Muscle, spring power (sum F·l̇)',
        dim: 'power', zero: true, series: [muscle[0], spring[0], muscle[1], spring[1]] });
      loopPlot();
    }
    if (kneed) {
      makePlot({ id: 'knee-moment', title: 'Knee moments M = −(F/2) sin(α/2)', dim: 'moment', zero: true,
        series: legSeries(MOMENT, 'knee', 'kneeMoment') });
      var deg = [ALPHA[0].map(function (a, i) { return LEN[0][i] > 0 ? a * 180 / Math.PI : NaN; }),
        ALPHA[1].map(function (a, i) { return LEN[1][i] > 0 ? a * 180 / Math.PI : NaN; })];
      var sr = legSeries(deg, 'knee', 'kneeAngle');
      sr.forEach(function (s, k) {
        var at = s.at;
        s.at = function (st) { return st.length[k] > 0 ? at(st) * 180 / Math.PI : NaN; };
      });
      makePlot({ id: 'knee-angle', title: 'Knee angles α (stance; l = cos(α/2))', unit: 'degrees', zero: true, series: sr });
    }
  }

  // The force–compression loop of each stance (springy legs): F against the
  // leg's compression 1 − l. A spring alone traces a line of slope k and
  // back; the area the loop encloses is the net work the muscle did.
  function loopPlot() {
    var PW = 960, PH = 300, ml = 70, mr = 14, mt = 26, mb = 40;
    var box = document.createElement('div');
    box.className = 'plot';
    box.id = 'plot-force-compression';
    document.getElementById('plots').appendChild(box);
    var g = el('svg', { viewBox: '0 0 ' + PW + ' ' + PH, role: 'img', 'aria-label': 'leg force against leg compression' }, box);
    function build() {
      while (g.firstChild) g.removeChild(g.firstChild);
      var u = U(), lf = u.length.f, ff = u.force.f;
      var xs = [], ys = [];
      for (var k = 0; k < 2; k++) for (var i = 0; i < N; i++) if (LEN[k][i] > 0) { xs.push((1 - LEN[k][i]) * lf); ys.push(FORCE[k][i] * ff); }
      if (!xs.length) return;
      var x0 = Math.min(0, Math.min.apply(null, xs)), x1 = Math.max.apply(null, xs);
      var y0 = Math.min(0, Math.min.apply(null, ys)), y1 = Math.max.apply(null, ys);
      var xt = niceTicks(x0, x1 + 1e-12, 6), yt = niceTicks(y0, y1 + 1e-12, 4);
      x0 = Math.min(x0, xt.ticks[0]); x1 = Math.max(x1, xt.ticks[xt.ticks.length - 1]);
      y0 = Math.min(y0, yt.ticks[0]); y1 = Math.max(y1, yt.ticks[yt.ticks.length - 1]);
      var X = function (v) { return ml + (v - x0) / ((x1 - x0) || 1) * (PW - ml - mr); };
      var Y = function (v) { return mt + (1 - (v - y0) / ((y1 - y0) || 1)) * (PH - mt - mb); };
      yt.ticks.forEach(function (v) {
        el('line', { x1: ml, x2: PW - mr, y1: Y(v), y2: Y(v), stroke: v === 0 ? '#9aa1ad' : '#e3e6ec' }, g);
        txt(g, ml - 6, Y(v) + 4, tickLabel(v, yt.step), { 'font-size': 11, fill: '#4a5160', 'text-anchor': 'end' });
      });
      xt.ticks.forEach(function (v) {
        el('line', { x1: X(v), x2: X(v), y1: PH - mb, y2: PH - mb + 5, stroke: '#4a5160' }, g);
        txt(g, X(v), PH - mb + 17, tickLabel(v, xt.step), { 'font-size': 11, fill: '#4a5160', 'text-anchor': 'middle' });
      });
      el('rect', { x: ml, y: mt, width: PW - ml - mr, height: PH - mt - mb, fill: 'none', stroke: '#9aa1ad' }, g);
      txt(g, (ml + PW - mr) / 2, PH - 4, 'leg compression 1 − l (' + u.length.u + ')', { 'font-size': 12, fill: '#4a5160', 'text-anchor': 'middle' });
      txt(g, 14, (mt + PH - mb) / 2, u.force.u, { 'font-size': 12, fill: '#4a5160', 'text-anchor': 'middle', transform: 'rotate(-90 14 ' + (mt + PH - mb) / 2 + ')' });
      txt(g, ml, 17, 'Force against leg compression (dashed: the spring alone, k = ' + fmt(stiffness, 3) + ' m g/l; area: muscle work)',
        { 'font-size': 13, 'font-weight': 600, fill: '#1d2330' });
      // a muscle doing no work leaves the spring alone: F = k (c − c₀) from
      // the touchdown compression c₀ (leg 1's first stance sample)
      var c0 = NaN;
      for (var i0 = 0; i0 < N && !isFinite(c0); i0++) {
        if (LEN[0][i0] > 0 && (i0 === 0 || !(LEN[0][i0 - 1] > 0))) c0 = 1 - LEN[0][i0];
      }
      if (isFinite(c0)) {
        var cEnd = Math.min(x1 / lf, c0 + y1 / ff / stiffness);
        el('line', { x1: X(c0 * lf), y1: Y(0), x2: X(cEnd * lf), y2: Y(stiffness * (cEnd - c0) * ff),
          stroke: '#9aa1ad', 'stroke-width': 3, 'stroke-dasharray': '6 5' }, g);
      }
      for (var kk = 0; kk < 2; kk++) {
        var d = '', pen = false;
        for (var j = 0; j < N; j++) {
          if (!(LEN[kk][j] > 0)) { pen = false; continue; }
          d += (pen ? 'L' : 'M') + X((1 - LEN[kk][j]) * lf).toFixed(2) + ',' + Y(FORCE[kk][j] * ff).toFixed(2);
          pen = true;
        }
        el('path', { 'class': 'loop', d: d, fill: 'none', stroke: COLORS[kk], 'stroke-width': 2 }, g);
      }
    }
    build();
    plots.push({ build: build, cursor: function () {}, box: box });
  }

  // ---- controls
  function setTime(tau) {
    var total = nStrides * T;
    loopTime = Math.min(Math.max(0, +tau || 0), total * (1 - 1e-12));
    draw();
  }
  function tick(now) {
    if (!playing) { lastFrame = null; return; }
    if (lastFrame !== null) {
      var dt = (now - lastFrame) / 1000;
      // 1× is real time for the page's leg length: one time unit is √(l/g) s
      loopTime += Math.min(dt, 0.1) * speed / Math.sqrt(units.l / G);
      var total = nStrides * T;
      if (loopTime >= total) loopTime = loopTime % total;
      draw();
    }
    lastFrame = now;
    requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    playing = true;
    document.getElementById('play').textContent = '‖ pause';
    lastFrame = null;
    requestAnimationFrame(tick);
  }
  function pause() {
    playing = false;
    document.getElementById('play').textContent = '▶ play';
  }
  function step(dir) {
    pause();
    var strideIdx = Math.min(nStrides - 1, Math.floor(loopTime / T));
    var t = loopTime - strideIdx * T, i = sampleIndex(t), target;
    if (dir > 0) {
      var j = i + 1;
      while (j < N && S.t[j] <= t + 1e-12) j++;
      target = j < N ? strideIdx * T + S.t[j] : (strideIdx + 1) * T;
    } else {
      var m = i;
      while (m > 0 && S.t[m] >= t - 1e-12) m--;
      target = S.t[m] < t - 1e-12 ? strideIdx * T + S.t[m] : (strideIdx - 1) * T + S.t[N - 2];
    }
    var total = nStrides * T;
    if (target < 0) target += total;
    else if (target >= total) target -= total;
    setTime(target);
  }
  function setSpeed(v) {
    speed = Math.min(2, Math.max(0.1, +v || 1));
    document.getElementById('speed').value = String(speed);
    document.getElementById('speed-out').textContent = speed.toFixed(1) + '×';
  }
  function setStrides(n) {
    var stride = Math.min(nStrides - 1, Math.floor(loopTime / T)), t = loopTime - stride * T;
    nStrides = Math.max(1, Math.min(5, n | 0));
    UNROLLED = [unrolled(0, nStrides), unrolled(1, nStrides)];
    document.getElementById('strides').value = String(nStrides);
    setTime(Math.min(stride, nStrides - 1) * T + t);
  }
  function setUnits(sys, legM, massKg) {
    units.sys = sys === 'si' ? 'si' : 'nd';
    if (isFinite(legM) && legM > 0) units.l = +legM;
    if (isFinite(massKg) && massKg > 0) units.m = +massKg;
    var radios = document.querySelectorAll('input[name=units]');
    for (var i = 0; i < radios.length; i++) radios[i].checked = radios[i].value === units.sys;
    document.getElementById('leg-m').value = String(units.l);
    document.getElementById('mass-kg').value = String(units.m);
    renderHeader();
    plots.forEach(function (p) { p.build(); });
    draw();
  }

  document.getElementById('play').addEventListener('click', function () { if (playing) pause(); else play(); });
  document.getElementById('step-fwd').addEventListener('click', function () { step(1); });
  document.getElementById('step-back').addEventListener('click', function () { step(-1); });
  document.getElementById('speed').addEventListener('input', function (e) { setSpeed(e.target.value); });
  document.getElementById('strides').addEventListener('change', function (e) { setStrides(+e.target.value); });
  document.getElementById('scrub').addEventListener('input', function (e) { pause(); setTime(+e.target.value); });
  Array.prototype.forEach.call(document.querySelectorAll('input[name=units]'), function (r) {
    r.addEventListener('change', function () { setUnits(r.value); });
  });
  document.getElementById('leg-m').addEventListener('change', function (e) { setUnits(units.sys, +e.target.value); });
  document.getElementById('mass-kg').addEventListener('change', function (e) { setUnits(units.sys, undefined, +e.target.value); });
  document.addEventListener('keydown', function (e) {
    if (e.target && /INPUT|SELECT|TEXTAREA/.test(e.target.tagName) && e.target.type !== 'range') return;
    if (e.key === ' ') { e.preventDefault(); if (playing) pause(); else play(); }
    else if (e.key === 'ArrowRight') { e.preventDefault(); step(1); }
    else if (e.key === 'ArrowLeft') { e.preventDefault(); step(-1); }
  });

  document.getElementById('leg-m').value = String(units.l);
  document.getElementById('mass-kg').value = String(units.m);
  Array.prototype.forEach.call(document.querySelectorAll('input[name=units]'), function (r) {
    r.checked = r.value === units.sys;
  });
  renderHeader();
  if (!embed) buildPlots();
  setSpeed(1);
  setTime(0);

  window.gaitViewer = {
    data: data,
    samples: S,
    phases: phases,
    period: T,
    derived: { footX: FOOT, legRate: LDOT, legPower: POWER, springPower: SPRING_POWER, musclePower: MUSCLE_POWER },
    geometry: { width: W, height: H, ground: GROUND, pxPerLeg: PX, forcePerBodyWeight: FORCE_LEN, springRest: SPRING_REST },
    phaseAt: phaseAt,
    stateAt: stateAt,
    setTime: setTime,
    time: function () { return loopTime; },
    strideTime: function () { return loopTime - Math.min(nStrides - 1, Math.floor(loopTime / T)) * T; },
    current: function () { return current; },
    play: play,
    pause: pause,
    isPlaying: function () { return playing; },
    step: step,
    setSpeed: setSpeed,
    setStrides: setStrides,
    setUnits: setUnits,
    units: function () { return { sys: units.sys, l: units.l, m: units.m }; }
  };
  // an embedded page (a gallery card) plays unless the reader asked for
  // reduced motion; its gallery plays and pauses it by message (file://
  // pages have opaque origins, so a message is the one way in)
  var reduced = window.matchMedia && window.matchMedia('(prefers-reduced-motion: reduce)').matches;
  if (embed) {
    window.addEventListener('message', function (e) {
      if (e.data === 'gaitopt:play' && !reduced) play();
      else if (e.data === 'gaitopt:pause') pause();
    });
  }
  if ((embed && !reduced) || /(^|[#&])play(&|$)/.test(location.hash)) play();
})();
