// myodyn report.html renderer: vanilla JS + SVG, no external library.
(function () {
  'use strict';
  // ---- error capture (read by the headless-browser test) ----
  window.__errors = [];
  var errBox = document.getElementById('report-errors');
  function recordError(msg) {
    window.__errors.push(String(msg));
    errBox.textContent = JSON.stringify(window.__errors);
    errBox.setAttribute('data-count', String(window.__errors.length));
    errBox.hidden = false;
  }
  window.addEventListener('error', function (e) {
    recordError((e.message || 'error') + ' at line ' + (e.lineno || 0));
  });
  window.addEventListener('unhandledrejection', function (e) { recordError('unhandled rejection: ' + e.reason); });
  var consoleError = console.error;
  console.error = function () {
    recordError(Array.prototype.join.call(arguments, ' '));
    consoleError.apply(console, arguments);
  };

  var D = JSON.parse(document.getElementById('report-data').textContent);
  var NS = 'http://www.w3.org/2000/svg';
  var PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f'];
  var DASH = '6 4';

  function svgEl(tag, attrs, parent) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) { if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]); }
    if (parent) parent.appendChild(e);
    return e;
  }
  function htmlEl(tag, attrs, text, parent) {
    var e = document.createElement(tag);
    for (var k in attrs) { if (Object.prototype.hasOwnProperty.call(attrs, k)) e.setAttribute(k, attrs[k]); }
    if (text !== null && text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function finite(v) { return typeof v === 'number' && isFinite(v); }

  // ---- ticks: 1-2-5 steps; labels never read "-0" ----
  function niceStep(raw) {
    var p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
  }
  function ticks(lo, hi, n) {
    var step = niceStep((hi - lo) / n);
    var out = [];
    for (var v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) out.push(v);
    return { values: out, step: step };
  }
  function fmtTick(v, step) {
    var dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    if (Math.abs(v) < step * 1e-6) v = 0;
    var s = v.toFixed(dec);
    if (/^-0(\.0*)?$/.test(s)) s = s.substring(1);
    return s;
  }
  function extent(arrays, lo, hi) {
    for (var i = 0; i < arrays.length; i++) {
      var a = arrays[i];
      if (!a) continue;
      for (var j = 0; j < a.length; j++) { if (finite(a[j])) { lo = Math.min(lo, a[j]); hi = Math.max(hi, a[j]); } }
    }
    return [lo, hi];
  }
  function padRange(r) {
    var lo = r[0], hi = r[1];
    if (!(lo <= hi)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-12) { var c = lo; lo = c - (Math.abs(c) * 0.1 || 1); hi = c + (Math.abs(c) * 0.1 || 1); }
    var pad = (hi - lo) * 0.05;
    return [lo - pad, hi + pad];
  }

  // Path of a line, broken at null/NaN (a gap is a gap, not a bridged line).
  function linePath(xs, ys, sx, sy) {
    var d = '', pen = false;
    for (var i = 0; i < ys.length; i++) {
      if (finite(xs[i]) && finite(ys[i])) {
        d += (pen ? 'L' : 'M') + sx(xs[i]).toFixed(2) + ' ' + sy(ys[i]).toFixed(2);
        pen = true;
      } else pen = false;
    }
    return d;
  }
  // Closed polygons of a band over each run where both edges are finite.
  function bandPath(xs, lo, hi, sx, sy) {
    var d = '', run = [];
    function flush() {
      if (run.length > 1) {
        var s = '';
        for (var a = 0; a < run.length; a++) s += (a ? 'L' : 'M') + sx(xs[run[a]]).toFixed(2) + ' ' + sy(hi[run[a]]).toFixed(2);
        for (var b = run.length - 1; b >= 0; b--) s += 'L' + sx(xs[run[b]]).toFixed(2) + ' ' + sy(lo[run[b]]).toFixed(2);
        d += s + 'Z';
      }
      run = [];
    }
    for (var i = 0; i < xs.length; i++) {
      if (finite(xs[i]) && finite(lo[i]) && finite(hi[i])) run.push(i); else flush();
    }
    flush();
    return d;
  }

  function swatch(parent, kind, color, dashed) {
    var s = svgEl('svg', { width: 26, height: 12, viewBox: '0 0 26 12' }, parent);
    if (kind === 'band') svgEl('rect', { x: 1, y: 1, width: 24, height: 10, fill: color, 'fill-opacity': 0.25, stroke: color, 'stroke-opacity': 0.5 }, s);
    else svgEl('line', { x1: 1, y1: 6, x2: 25, y2: 6, stroke: color, 'stroke-width': 2.2, 'stroke-dasharray': dashed ? '5 3' : 'none' }, s);
  }

  var plotCount = 0;
  // spec: {title, xlabel, ylabel, x0, x1, lines:[{label,x,y,dashed,color}], bands:[{label,x,lo,hi,color,opacity}], cursor}
  function plot(container, spec) {
    var W = 640, H = 290, L = 62, R = 14, T = 10, B = 44;
    var box = htmlEl('div', { 'class': 'plot' }, null, container);
    htmlEl('h3', {}, spec.title, box);
    var svg = svgEl('svg', { viewBox: '0 0 ' + W + ' ' + H, role: 'img', 'aria-label': spec.title }, box);
    var ys = [];
    spec.lines.forEach(function (l) { ys.push(l.y); });
    spec.bands.forEach(function (b) { ys.push(b.lo); ys.push(b.hi); });
    var yr = padRange(extent(ys, Infinity, -Infinity));
    var x0 = spec.x0, x1 = spec.x1;
    if (!(x1 > x0)) { x1 = x0 + 1; }
    function sx(x) { return L + (x - x0) / (x1 - x0) * (W - L - R); }
    function sy(y) { return H - B - (y - yr[0]) / (yr[1] - yr[0]) * (H - T - B); }
    var id = 'clip' + (plotCount++);
    var defs = svgEl('defs', {}, svg);
    var cp = svgEl('clipPath', { id: id }, defs);
    svgEl('rect', { x: L, y: T, width: W - L - R, height: H - T - B }, cp);
    var yt = ticks(yr[0], yr[1], 5), xt = ticks(x0, x1, 8);
    yt.values.forEach(function (v) {
      svgEl('line', { x1: L, x2: W - R, y1: sy(v), y2: sy(v), stroke: '#eee' }, svg);
      svgEl('text', { x: L - 6, y: sy(v) + 4, 'text-anchor': 'end', 'font-size': 11, fill: '#444' }, svg).textContent = fmtTick(v, yt.step);
    });
    xt.values.forEach(function (v) {
      svgEl('line', { x1: sx(v), x2: sx(v), y1: T, y2: H - B, stroke: '#f2f2f2' }, svg);
      svgEl('text', { x: sx(v), y: H - B + 15, 'text-anchor': 'middle', 'font-size': 11, fill: '#444' }, svg).textContent = fmtTick(v, xt.step);
    });
    if (yr[0] < 0 && yr[1] > 0) svgEl('line', { x1: L, x2: W - R, y1: sy(0), y2: sy(0), stroke: '#bbb' }, svg);
    svgEl('rect', { x: L, y: T, width: W - L - R, height: H - T - B, fill: 'none', stroke: '#999' }, svg);
    svgEl('text', { x: (L + W - R) / 2, y: H - 6, 'text-anchor': 'middle', 'font-size': 12 }, svg).textContent = spec.xlabel;
    svgEl('text', { x: 14, y: (T + H - B) / 2, 'text-anchor': 'middle', 'font-size': 12, transform: 'rotate(-90 14 ' + (T + H - B) / 2 + ')' }, svg).textContent = spec.ylabel;
    var g = svgEl('g', { 'clip-path': 'url(#' + id + ')' }, svg);
    var legend = htmlEl('div', { 'class': 'legend' }, null, box);
    spec.bands.forEach(function (b) {
      svgEl('path', { d: bandPath(b.x, b.lo, b.hi, sx, sy), fill: b.color, 'fill-opacity': b.opacity, stroke: 'none' }, g);
      var it = htmlEl('span', { 'class': 'item' }, null, legend);
      swatch(it, 'band', b.color, false);
      htmlEl('span', {}, b.label, it);
    });
    spec.lines.forEach(function (l) {
      svgEl('path', { d: linePath(l.x, l.y, sx, sy), fill: 'none', stroke: l.color, 'stroke-width': 1.8, 'stroke-dasharray': l.dashed ? DASH : 'none', 'stroke-linejoin': 'round' }, g);
      var it = htmlEl('span', { 'class': 'item' }, null, legend);
      swatch(it, 'line', l.color, l.dashed);
      htmlEl('span', {}, l.label, it);
    });
    var cursor = null;
    if (spec.cursor) cursor = svgEl('line', { x1: L, x2: L, y1: T, y2: H - B, stroke: '#333', 'stroke-width': 1, 'stroke-dasharray': '2 2', visibility: 'hidden', 'class': 'cursor' }, svg);
    return {
      setCursor: function (t) {
        if (!cursor) return;
        if (finite(t) && t >= x0 && t <= x1) {
          cursor.setAttribute('x1', sx(t).toFixed(2));
          cursor.setAttribute('x2', sx(t).toFixed(2));
          cursor.setAttribute('visibility', 'visible');
        } else cursor.setAttribute('visibility', 'hidden');
      }
    };
  }

  // ---- page ----
  document.getElementById('title').textContent = D.title;
  var wbox = document.getElementById('warnings');
  if (D.warnings && D.warnings.length) {
    htmlEl('h2', {}, 'Warnings (' + D.warnings.length + ')', wbox);
    var ul = htmlEl('ul', {}, null, wbox);
    D.warnings.forEach(function (w) { htmlEl('li', {}, w, ul); });
  } else htmlEl('p', { 'class': 'none' }, 'No warnings.', wbox);

  var sbox = document.getElementById('summary');
  if (D.summary && typeof D.summary === 'object' && !Array.isArray(D.summary)) {
    var tb = htmlEl('table', {}, null, sbox);
    Object.keys(D.summary).forEach(function (k) {
      var tr = htmlEl('tr', {}, null, tb);
      htmlEl('th', {}, k, tr);
      var v = D.summary[k], td = htmlEl('td', {}, null, tr);
      if (v !== null && typeof v === 'object') htmlEl('pre', {}, JSON.stringify(v, null, 2), td);
      else td.textContent = String(v);
    });
  } else htmlEl('pre', {}, JSON.stringify(D.summary, null, 2), sbox);

  var cursors = [];
  var sdiv = document.getElementById('series');
  if (!D.series.length) document.getElementById('series-section').hidden = true;
  D.series.forEach(function (p) {
    var xr = extent([p.x], Infinity, -Infinity);
    cursors.push(plot(sdiv, {
      title: p.title, xlabel: 'Time (s)', ylabel: p.ylabel, x0: xr[0], x1: xr[1], cursor: true, bands: [],
      lines: p.lines.map(function (l, i) { return { label: l.label, x: p.x, y: l.y, dashed: l.dashed, color: l.color || PALETTE[i % PALETTE.length] }; })
    }));
  });

  var cdiv = document.getElementById('cycles');
  if (!D.cycles.length) document.getElementById('cycles-section').hidden = true;
  var PCT = [];
  for (var q = 0; q <= 100; q++) PCT.push(q);
  D.cycles.forEach(function (p) {
    var bands = [], lines = [];
    if (p.normal) bands.push({ label: p.normal.label, x: PCT, lo: p.normal.lo, hi: p.normal.hi, color: '#888888', opacity: 0.28 });
    p.curves.forEach(function (c, i) {
      var col = c.color || PALETTE[i % PALETTE.length];
      if (c.sd) {
        var lo = c.y.map(function (m, j) { return finite(m) && finite(c.sd[j]) ? m - c.sd[j] : null; });
        var hi = c.y.map(function (m, j) { return finite(m) && finite(c.sd[j]) ? m + c.sd[j] : null; });
        bands.push({ label: c.label + ' ± 1 SD', x: PCT, lo: lo, hi: hi, color: col, opacity: 0.18 });
      }
      lines.push({ label: c.label + ' mean', x: PCT, y: c.y, dashed: c.dashed, color: col });
    });
    plot(cdiv, { title: p.title, xlabel: 'Gait cycle (%)', ylabel: p.ylabel, x0: 0, x1: 100, cursor: false, bands: bands, lines: lines });
  });

  // ---- stick figure ----
  var S = D.stick;
  var stickDiv = document.getElementById('stick');
  if (!S || !S.t.length) {
    document.getElementById('stick-section').hidden = true;
    return;
  }
  var nf = S.t.length, K = S.dims, is3 = K === 3;
  function pt(i, f) {
    var a = S.pts[i], x = a[f * K], y = a[f * K + 1], z = is3 ? a[f * K + 2] : 0;
    return finite(x) && finite(y) && finite(z) ? [x, y, z] : null;
  }
  // fixed view over the whole trial, so the figure does not jump
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity], fmax = 0;
  function grow(p) { for (var c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); } }
  for (var f = 0; f < nf; f++) {
    for (var i = 0; i < S.pts.length; i++) { var p = pt(i, f); if (p) grow(p); }
    var gl = S.grf.length ? S.grf[f] : [];
    for (var j = 0; j < gl.length; j++) {
      var v = gl[j], fx = v[K], fy = v[K + 1], fz = is3 ? v[K + 2] : 0;
      if (finite(fx) && finite(fy) && finite(fz)) fmax = Math.max(fmax, Math.sqrt(fx * fx + fy * fy + fz * fz));
    }
  }
  if (!(lo[0] <= hi[0])) { lo = [0, 0, 0]; hi = [1, 1, 1]; }
  lo[1] = Math.min(lo[1], 0); // the ground
  var height = Math.max(hi[1] - lo[1], 0.1);
  var grfScale = fmax > 0 ? 0.6 * height / fmax : 0; // m per N: the largest force is 60 % of the figure's height
  // per-frame centre along x, and the body's extent about it: on a long walkway the view follows
  // the subject (the ground grid, fixed in the lab, shows the progression)
  var cx = [], ext = 0.2;
  for (var f2 = 0; f2 < nf; f2++) {
    var sum = 0, n = 0, fl = Infinity, fh = -Infinity;
    for (var i2 = 0; i2 < S.pts.length; i2++) { var q2 = pt(i2, f2); if (q2) { sum += q2[0]; n++; fl = Math.min(fl, q2[0]); fh = Math.max(fh, q2[0]); } }
    cx.push(n ? sum / n : (lo[0] + hi[0]) / 2);
    if (n) ext = Math.max(ext, fh - fl);
  }
  for (var f3 = 1; f3 < nf; f3++) if (!finite(cx[f3])) cx[f3] = cx[f3 - 1];
  var follow = hi[0] - lo[0] > 2.5 * ext;
  var halfX = follow ? Math.max(ext, 0.6 * height) : (hi[0] - lo[0]) / 2 + 0.05;
  function centreX(f) { return follow ? cx[f] : (lo[0] + hi[0]) / 2; }
  var W = 760, H = is3 ? 520 : 400;
  var svg = svgEl('svg', { viewBox: '0 0 ' + W + ' ' + H, role: 'img', 'aria-label': 'stick figure', 'class': is3 ? 'rot' : '' }, stickDiv);
  var defs = svgEl('defs', {}, svg);
  var mk = svgEl('marker', { id: 'arrow', viewBox: '0 0 10 10', refX: 9, refY: 5, markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse' }, defs);
  svgEl('path', { d: 'M0 0L10 5L0 10Z', fill: '#c2185b' }, mk);
  var yaw = is3 ? -0.6 : 0, pitch = is3 ? 0.35 : 0;
  var cy3 = (lo[1] + hi[1]) / 2, cz3 = (lo[2] + hi[2]) / 2;
  var rad = 0.5 * Math.sqrt(4 * halfX * halfX + Math.pow(hi[1] - lo[1], 2) + Math.pow(hi[2] - lo[2], 2)) || 1;
  var scale2 = Math.min((W - 40) / (2 * halfX), (H - 40) / (height * 1.15));
  var cxNow = centreX(0);
  function proj(p) {
    if (!is3) return [W / 2 + (p[0] - cxNow) * scale2, H - 20 - (p[1] - lo[1]) * scale2];
    var x = p[0] - cxNow, y = p[1] - cy3, z = p[2] - cz3;
    var x1 = x * Math.cos(yaw) + z * Math.sin(yaw), z1 = -x * Math.sin(yaw) + z * Math.cos(yaw);
    var y2 = y * Math.cos(pitch) - z1 * Math.sin(pitch);
    var s = Math.min(W, H) / (2.1 * rad);
    return [W / 2 + x1 * s, H / 2 - y2 * s];
  }
  var ground = svgEl('g', { stroke: '#bbb', 'stroke-width': 1 }, svg);
  function drawGround() {
    while (ground.firstChild) ground.removeChild(ground.firstChild);
    var x0 = cxNow - (is3 ? 1.2 : 1.05) * halfX, x1 = cxNow + (is3 ? 1.2 : 1.05) * halfX, step = niceStep(halfX / 3);
    if (!is3) {
      var a = proj([x0, 0, 0]), b = proj([x1, 0, 0]);
      svgEl('line', { x1: a[0], y1: a[1], x2: b[0], y2: b[1] }, ground);
      for (var gx = Math.ceil(x0 / step) * step; gx <= x1; gx += step) {
        var t0 = proj([gx, 0, 0]);
        svgEl('line', { x1: t0[0], y1: t0[1], x2: t0[0] - 6, y2: t0[1] + 6 }, ground);
      }
      return;
    }
    var za = Math.min(lo[2], -0.3), zb = Math.max(hi[2], 0.3);
    for (var gx3 = Math.ceil(x0 / step) * step; gx3 <= x1; gx3 += step) {
      var p1 = proj([gx3, 0, za]), p2 = proj([gx3, 0, zb]);
      svgEl('line', { x1: p1[0], y1: p1[1], x2: p2[0], y2: p2[1] }, ground);
    }
    for (var gz = Math.ceil(za / step) * step; gz <= zb; gz += step) {
      var p3 = proj([x0, 0, gz]), p4 = proj([x1, 0, gz]);
      svgEl('line', { x1: p3[0], y1: p3[1], x2: p4[0], y2: p4[1] }, ground);
    }
    var o = proj([x0, 0, za]), ex = proj([x0 + 0.3, 0, za]), ey = proj([x0, 0.3, za]), ez = proj([x0, 0, za + 0.3]);
    [[ex, '#d62728', 'x'], [ey, '#2ca02c', 'y'], [ez, '#1f77b4', 'z']].forEach(function (a) {
      svgEl('line', { x1: o[0], y1: o[1], x2: a[0][0], y2: a[0][1], stroke: a[1], 'stroke-width': 2 }, ground);
      svgEl('text', { x: a[0][0] + 3, y: a[0][1] - 3, 'font-size': 11, fill: a[1], stroke: 'none' }, ground).textContent = a[2];
    });
  }
  var segG = svgEl('g', { stroke: '#1f4e79', 'stroke-width': 3, 'stroke-linecap': 'round' }, svg);
  var segs = S.seg.map(function () { return svgEl('line', {}, segG); });
  var ptG = svgEl('g', { fill: '#ff7f0e' }, svg);
  var dots = S.labels.map(function (l) { var c = svgEl('circle', { r: 2.6 }, ptG); svgEl('title', {}, c).textContent = l; return c; });
  var grfG = svgEl('g', { stroke: '#c2185b', 'stroke-width': 2.2 }, svg);
  var arrows = [];
  var info = svgEl('text', { x: 10, y: 18, 'font-size': 13, fill: '#333' }, svg);
  var controls = htmlEl('div', { 'class': 'controls' }, null, stickDiv);
  var btn = htmlEl('button', { type: 'button', id: 'play' }, 'Play', controls);
  var slider = htmlEl('input', { type: 'range', id: 'slider', min: 0, max: nf - 1, step: 1, value: 0, 'aria-label': 'time' }, null, controls);
  var tlabel = htmlEl('span', { id: 'tlabel' }, '', controls);
  htmlEl('div', { 'class': 'hint' }, (is3 ? 'Drag to rotate. ' : 'Sagittal view, forward to the right. ') +
    (S.grf.length ? 'Ground reaction in magenta at the centre of pressure. ' : 'No ground reaction drawn (this model gives none to the figure). ') +
    'Open with #t=1.25 for a paused frame.', stickDiv);

  var frame = 0;
  function hide(e) { e.setAttribute('visibility', 'hidden'); }
  function setFrame(f) {
    frame = Math.max(0, Math.min(nf - 1, f));
    var c0 = centreX(frame);
    if (c0 !== cxNow) { cxNow = c0; drawGround(); }
    var P = [];
    for (var i = 0; i < S.pts.length; i++) { var p = pt(i, frame); P.push(p ? proj(p) : null); }
    S.seg.forEach(function (s, k) {
      var a = P[s[0]], b = P[s[1]];
      if (a && b) { segs[k].setAttribute('x1', a[0]); segs[k].setAttribute('y1', a[1]); segs[k].setAttribute('x2', b[0]); segs[k].setAttribute('y2', b[1]); segs[k].setAttribute('visibility', 'visible'); }
      else hide(segs[k]);
    });
    dots.forEach(function (d, i) {
      if (P[i]) { d.setAttribute('cx', P[i][0]); d.setAttribute('cy', P[i][1]); d.setAttribute('visibility', 'visible'); } else hide(d);
    });
    var gl = S.grf.length ? S.grf[frame] : [];
    while (arrows.length < gl.length) arrows.push(svgEl('line', { 'marker-end': 'url(#arrow)' }, grfG));
    arrows.forEach(function (a, k) {
      var v = gl[k];
      if (!v) { hide(a); return; }
      var c = [v[0], v[1], is3 ? v[2] : 0], F = [v[K], v[K + 1], is3 ? v[K + 2] : 0];
      if (!(finite(c[0]) && finite(c[1]) && finite(c[2]) && finite(F[0]) && finite(F[1]) && finite(F[2]))) { hide(a); return; }
      var p0 = proj(c), p1 = proj([c[0] + F[0] * grfScale, c[1] + F[1] * grfScale, c[2] + F[2] * grfScale]);
      a.setAttribute('x1', p0[0]); a.setAttribute('y1', p0[1]); a.setAttribute('x2', p1[0]); a.setAttribute('y2', p1[1]);
      a.setAttribute('visibility', 'visible');
    });
    var t = S.t[frame];
    info.textContent = 't = ' + t.toFixed(3) + ' s   frame ' + (frame + 1) + ' / ' + nf;
    tlabel.textContent = t.toFixed(3) + ' s';
    slider.value = String(frame);
    stickDiv.setAttribute('data-frame', String(frame));
    cursors.forEach(function (c) { c.setCursor(t); });
  }
  function nearestFrame(t) {
    var a = 0, b = nf - 1;
    while (b - a > 1) { var m = (a + b) >> 1; if (S.t[m] <= t) a = m; else b = m; }
    return Math.abs(S.t[b] - t) < Math.abs(S.t[a] - t) ? b : a;
  }
  // playback: a fixed 40 ms tick advances the clock by 40 ms (real time; deterministic under
  // a headless browser's virtual time), looping at the end
  var TICK = 40, timer = null, clock = S.t[0];
  function tick() {
    clock += TICK / 1000;
    if (clock > S.t[nf - 1]) clock = S.t[0];
    setFrame(nearestFrame(clock));
  }
  function play() {
    if (timer !== null) return;
    clock = frame >= nf - 1 ? S.t[0] : S.t[frame];
    timer = setInterval(tick, TICK);
    btn.textContent = 'Pause';
  }
  function pause() {
    if (timer !== null) clearInterval(timer);
    timer = null;
    btn.textContent = 'Play';
  }
  btn.addEventListener('click', function () { if (timer === null) play(); else pause(); });
  slider.addEventListener('input', function () { pause(); setFrame(parseInt(slider.value, 10)); });
  function fromHash() {
    var m = /(?:^#|&)t=([-+0-9.eE]+)/.exec(location.hash || '');
    if (m && finite(parseFloat(m[1]))) { pause(); setFrame(nearestFrame(parseFloat(m[1]))); return true; }
    return false;
  }
  window.addEventListener('hashchange', fromHash);
  if (is3) {
    var drag = null;
    svg.addEventListener('pointerdown', function (e) {
      drag = [e.clientX, e.clientY, yaw, pitch];
      try { svg.setPointerCapture(e.pointerId); } catch (err) { /* no capture for this pointer: rotation still follows moves over the figure */ }
    });
    svg.addEventListener('pointermove', function (e) {
      if (!drag) return;
      yaw = drag[2] + (e.clientX - drag[0]) * 0.01;
      pitch = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01));
      drawGround();
      setFrame(frame);
    });
    svg.addEventListener('pointerup', function () { drag = null; });
    svg.addEventListener('pointercancel', function () { drag = null; });
  }
  drawGround();
  setFrame(0);
  if (!fromHash()) play();
})();
