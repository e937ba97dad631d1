// The page script of `probgrasp report` (lib/report): renders PG.report (data/report.js)
// into sections with sortable tables, SVG plots and one three.js viewer. Binary buffers
// arrive as base64 strings in data/b*.js (no fetch(): file:// forbids it).
// Test hooks: location.hash "#slider=F" (F in [0,1] of the sigma range) and
// "#colour=sigma|error|height|rgb"; #status, #visible-count, #load-ms report the state.
(function () {
  'use strict';
  var R = PG.report;
  var main = document.getElementById('main');
  var SVGNS = 'http://www.w3.org/2000/svg';

  // ---------- small DOM helpers ----------
  function el(tag, attrs, children) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) {
      if (k === 'text') e.textContent = attrs[k];
      else if (k === 'className') e.className = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    (children || []).forEach(function (c) { if (c) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c); });
    return e;
  }
  function svg(tag, attrs, text) {
    var e = document.createElementNS(SVGNS, tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function isNum(v) { return typeof v === 'number' && isFinite(v); }
  function fmt(v) {
    if (v === null || v === undefined) return 'n/a';
    if (typeof v === 'boolean') return v ? 'yes' : 'no';
    if (Array.isArray(v)) return v.map(fmt).join(', ');
    if (typeof v === 'object') return JSON.stringify(v);
    if (typeof v !== 'number') return String(v);
    if (Number.isInteger(v)) return String(v);
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(3);
    return String(Number(v.toPrecision(5)));
  }

  // ---------- colour maps ----------
  function lerpStops(stops, t) {
    t = Math.min(1, Math.max(0, isNum(t) ? t : 0));
    var x = t * (stops.length - 1), i = Math.min(stops.length - 2, Math.floor(x)), f = x - i;
    return [0, 1, 2].map(function (c) { return stops[i][c] + f * (stops[i + 1][c] - stops[i][c]); });
  }
  var MAPS = {
    jet: [[0, 0, 0.5], [0, 0, 1], [0, 1, 1], [1, 1, 0], [1, 0, 0], [0.5, 0, 0]],
    pfc: [[0.65, 0, 0.15], [0.96, 0.43, 0.26], [1, 1, 0.75], [0.4, 0.74, 0.39], [0, 0.41, 0.22]],
    viridis: [[0.267, 0.005, 0.329], [0.231, 0.322, 0.545], [0.129, 0.569, 0.549], [0.369, 0.788, 0.384], [0.993, 0.906, 0.144]]
  };
  function cmap(name, t) { return lerpStops(MAPS[name] || MAPS.jet, t); }
  function css(rgb) { return 'rgb(' + rgb.map(function (c) { return Math.round(255 * c); }).join(',') + ')'; }

  // ---------- sortable tables ----------
  // rows: arrays of JSON values; every cell keeps its raw value in data-value.
  function table(columns, rows, caption) {
    var thead = el('thead', {}, [el('tr', {}, columns.map(function (c, i) {
      return el('th', {text: c, title: 'click to sort', 'data-col': i});
    }))]);
    var tbody = el('tbody');
    rows.forEach(function (r) {
      tbody.appendChild(el('tr', {}, r.map(function (v) {
        var td = el('td', {text: fmt(v)});
        td.dataset.value = v === null || v === undefined ? '' : (typeof v === 'object' ? JSON.stringify(v) : String(v));
        if (typeof v === 'number' || (typeof v === 'string' && v !== '' && isFinite(Number(v)))) td.className = 'num';
        return td;
      })));
    });
    var t = el('table', {className: 'sortable'}, [caption ? el('caption', {text: caption}) : null, thead, tbody]);
    if (rows.length > 30) {  // long tables fold; the table node stays the one returned (tests read it)
      var d = el('details', {}, [el('summary', {text: rows.length + ' rows (click to show)'})]);
      d.appendChild(t);
      t.wrapper = d;
    }
    thead.addEventListener('click', function (ev) {
      var th = ev.target.closest('th');
      if (!th) return;
      var col = Number(th.dataset.col), dir = th.dataset.dir === 'asc' ? -1 : 1;
      thead.querySelectorAll('th').forEach(function (h) { delete h.dataset.dir; });
      th.dataset.dir = dir === 1 ? 'asc' : 'desc';
      var trs = Array.prototype.slice.call(tbody.rows);
      trs.sort(function (a, b) {
        var x = a.cells[col].dataset.value, y = b.cells[col].dataset.value;
        var nx = x === '' ? NaN : Number(x), ny = y === '' ? NaN : Number(y);
        if (isFinite(nx) && isFinite(ny)) return dir * (nx - ny);
        if (isFinite(nx) !== isFinite(ny)) return isFinite(nx) ? -1 : 1;  // n/a last
        return dir * x.localeCompare(y);
      });
      trs.forEach(function (tr) { tbody.appendChild(tr); });
    });
    return t;
  }
  function append(parent, t) { parent.appendChild(t.wrapper || t); return t; }
  function factsTable(obj) {
    var rows = Object.keys(obj || {}).map(function (k) { return [k, obj[k]]; });
    return rows.length ? table(['key', 'value'], rows) : el('span');
  }

  // ---------- SVG plots ----------
  function niceTicks(lo, hi, n) {
    if (!(hi > lo)) { hi = lo + 1; }
    var step = Math.pow(10, Math.floor(Math.log10((hi - lo) / n))), err = (hi - lo) / n / step;
    if (err >= 7.5) step *= 10; else if (err >= 3.5) step *= 5; else if (err >= 1.5) step *= 2;
    var t = [], v = Math.ceil(lo / step) * step;
    for (; v <= hi + 1e-9 * step; v += step) t.push(Math.abs(v) < 1e-12 * step ? 0 : v);
    return t;
  }
  function extent(arrs) {
    var lo = Infinity, hi = -Infinity;
    arrs.forEach(function (a) { (a || []).forEach(function (v) { if (isNum(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }); });
    if (!(hi >= lo)) return [0, 1];
    if (hi === lo) return [lo - 0.5 * (Math.abs(lo) || 1), hi + 0.5 * (Math.abs(hi) || 1)];
    return [lo, hi];
  }
  // o: {title, xlabel, ylabel, series: [{x, y, color, label, step, band: {lo, hi}, marker}], logx,
  //     xlim, ylim, hlines: [{y, color, label}], vlines: [{x, color, label}], width, height}
  // The horizontal grid with its tick labels, and the x / y labels and title, of a plot
  // area [x0, x1] x [y0, y1] (shared by plot and boxplot).
  function yGrid(g, yr, sy, x0, x1, y0, y1) {
    niceTicks(yr[0], yr[1], 5).forEach(function (v) {
      var y = sy(v);
      if (!(y >= y0 - 0.5 && y <= y1 + 0.5)) return;
      g.appendChild(svg('line', {x1: x0, x2: x1, y1: y, y2: y, stroke: '#eee'}));
      g.appendChild(svg('text', {x: x0 - 4, y: y + 4, 'text-anchor': 'end', 'class': 'tick'}, fmt(v)));
    });
  }
  function axisLabels(g, o, x0, x1, y0, y1, H) {
    g.appendChild(svg('text', {x: (x0 + x1) / 2, y: H - 8, 'text-anchor': 'middle', 'class': 'label'}, o.xlabel || ''));
    g.appendChild(svg('text', {x: 14, y: (y0 + y1) / 2, 'text-anchor': 'middle', 'class': 'label',
                               transform: 'rotate(-90 14 ' + (y0 + y1) / 2 + ')'}, o.ylabel || ''));
    g.appendChild(svg('text', {x: x0, y: 16, 'class': 'title'}, o.title || ''));
  }
  function plot(o) {
    var W = o.width || 560, H = o.height || 300, L = 62, Rm = 14, T = 26, B = 44;
    var xs = [], ys = [];
    o.series.forEach(function (s) { xs.push(s.x); ys.push(s.y); if (s.band) { ys.push(s.band.lo); ys.push(s.band.hi); } });
    (o.hlines || []).forEach(function (h) { ys.push([h.y]); });
    var tx = o.logx ? function (v) { return v > 0 ? Math.log10(v) : NaN; } : function (v) { return v; };
    var xr = o.xlim || extent(xs.map(function (a) { return a.map(tx); })), yr = o.ylim || extent(ys);
    if (!o.ylim && yr[0] > 0 && yr[0] < 0.3 * yr[1]) yr[0] = 0;
    var sx = function (v) { return L + (tx(v) - xr[0]) / (xr[1] - xr[0]) * (W - L - Rm); };
    var sy = function (v) { return H - B - (v - yr[0]) / (yr[1] - yr[0]) * (H - T - B); };
    var g = svg('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, 'class': 'plot'});
    g.appendChild(svg('rect', {x: L, y: T, width: W - L - Rm, height: H - T - B, fill: '#fff', stroke: '#888'}));
    var xt = o.logx ? niceTicks(Math.floor(xr[0]), Math.ceil(xr[1]), 6).filter(Number.isInteger).map(function (e) { return Math.pow(10, e); })
                    : niceTicks(xr[0], xr[1], 6);
    xt.forEach(function (v) {
      var x = sx(v);
      if (!(x >= L - 0.5 && x <= W - Rm + 0.5)) return;
      g.appendChild(svg('line', {x1: x, x2: x, y1: T, y2: H - B, stroke: '#eee'}));
      g.appendChild(svg('text', {x: x, y: H - B + 14, 'text-anchor': 'middle', 'class': 'tick'}, fmt(v)));
    });
    yGrid(g, yr, sy, L, W - Rm, T, H - B);
    function path(x, y, step) {
      var d = '', pen = false;
      for (var i = 0; i < x.length; ++i) {
        if (!isNum(y[i]) || !isNum(tx(x[i]))) { pen = false; continue; }
        if (pen && step) d += 'L' + sx(x[i]) + ' ' + sy(y[i - 1]);
        d += (pen ? 'L' : 'M') + sx(x[i]) + ' ' + sy(y[i]);
        pen = true;
      }
      return d;
    }
    o.series.forEach(function (s) {
      if (s.band) {
        var d = '', pts = [];
        for (var i = 0; i < s.x.length; ++i) if (isNum(s.band.lo[i]) && isNum(s.band.hi[i])) pts.push(i);
        pts.forEach(function (i, k) { d += (k ? 'L' : 'M') + sx(s.x[i]) + ' ' + sy(s.band.hi[i]); });
        pts.slice().reverse().forEach(function (i) { d += 'L' + sx(s.x[i]) + ' ' + sy(s.band.lo[i]); });
        if (pts.length) g.appendChild(svg('path', {d: d + 'Z', fill: s.bandColor || s.color, opacity: s.bandOpacity || 0.25, stroke: 'none'}));
      }
      if (!s.bandOnly) {
        g.appendChild(svg('path', {d: path(s.x, s.y, s.step), fill: 'none', stroke: s.color, 'stroke-width': s.width || 1.6,
                                   'stroke-dasharray': s.dash || ''}));
      }
      if (s.marker) s.x.forEach(function (x, i) {
        if (isNum(s.y[i])) g.appendChild(svg('circle', {cx: sx(x), cy: sy(s.y[i]), r: 2.5, fill: s.color}));
      });
    });
    (o.hlines || []).forEach(function (h) {
      g.appendChild(svg('line', {x1: L, x2: W - Rm, y1: sy(h.y), y2: sy(h.y), stroke: h.color, 'stroke-dasharray': '5 3'}));
    });
    (o.vlines || []).forEach(function (v) {
      g.appendChild(svg('line', {x1: sx(v.x), x2: sx(v.x), y1: T, y2: H - B, stroke: v.color, 'stroke-dasharray': '5 3'}));
    });
    axisLabels(g, o, L, W - Rm, T, H - B, H);
    var legend = o.series.filter(function (s) { return s.label; }).concat((o.hlines || []).concat(o.vlines || []).filter(function (s) { return s.label; }));
    legend.forEach(function (s, i) {
      var y = T + 12 + 13 * i;
      g.appendChild(svg('rect', {x: W - Rm - 150, y: y - 8, width: 10, height: 10, fill: s.color}));
      g.appendChild(svg('text', {x: W - Rm - 136, y: y + 1, 'class': 'tick'}, s.label));
    });
    return g;
  }
  // Boxplots (Fig 50): o.groups = [{label, boxes: [{min, q1, median, q3, max, color}]}], one
  // slot per box, groups side by side; whiskers at min / max.
  function boxplot(o) {
    var W = o.width || 560, H = o.height || 300, L = 62, Rm = 14, T = 26, B = 44;
    var all = [];
    o.groups.forEach(function (gr) { gr.boxes.forEach(function (b) { all.push(b.min, b.max); }); });
    var yr = extent([all]);
    if (yr[0] > 0) yr[0] = 0;
    var n = 0;
    o.groups.forEach(function (gr) { n += gr.boxes.length + 1; });
    var slot = (W - L - Rm) / Math.max(1, n);
    var sy = function (v) { return H - B - (v - yr[0]) / (yr[1] - yr[0]) * (H - T - B); };
    var g = svg('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, 'class': 'plot'});
    g.appendChild(svg('rect', {x: L, y: T, width: W - L - Rm, height: H - T - B, fill: '#fff', stroke: '#888'}));
    yGrid(g, yr, sy, L, W - Rm, T, H - B);
    var k = 0.5;
    o.groups.forEach(function (gr) {
      var x0 = L + k * slot;
      gr.boxes.forEach(function (b) {
        var x = L + (k + 0.5) * slot, w = 0.35 * slot;
        var bg = svg('g', {'class': 'box', 'data-label': gr.label + ' ' + b.label});
        bg.appendChild(svg('line', {x1: x, x2: x, y1: sy(b.min), y2: sy(b.max), stroke: '#333'}));
        bg.appendChild(svg('rect', {x: x - w, y: sy(b.q3), width: 2 * w, height: Math.max(0.5, sy(b.q1) - sy(b.q3)), fill: b.color, stroke: '#333'}));
        bg.appendChild(svg('line', {x1: x - w, x2: x + w, y1: sy(b.median), y2: sy(b.median), stroke: '#000', 'stroke-width': 2}));
        bg.appendChild(svg('title', {}, gr.label + ' ' + b.label + ': median ' + fmt(b.median) + ', n ' + b.n));
        g.appendChild(bg);
        ++k;
      });
      g.appendChild(svg('text', {x: (x0 + L + (k + 0.5) * slot) / 2, y: H - B + 14, 'text-anchor': 'middle', 'class': 'tick'}, gr.label));
      ++k;
    });
    axisLabels(g, o, L, W - Rm, T, H - B, H);
    (o.legend || []).forEach(function (s, i) {
      var y = T + 12 + 13 * i;
      g.appendChild(svg('rect', {x: W - Rm - 110, y: y - 8, width: 10, height: 10, fill: s.color}));
      g.appendChild(svg('text', {x: W - Rm - 96, y: y + 1, 'class': 'tick'}, s.label));
    });
    return g;
  }
  // A heat map of grid[m][l] (rows m bottom to top), jet, values printed, one cell marked.
  function heatmap(o) {
    var rows = o.grid.length, cols = o.grid[0].length, cw = Math.max(26, Math.min(56, 420 / cols)), ch = Math.max(18, Math.min(40, 300 / rows));
    var L = 56, T = 26, W = L + cols * cw + 70, H = T + rows * ch + 44;
    var flat = [].concat.apply([], o.grid), r = extent([flat]);
    var g = svg('svg', {width: W, height: H, viewBox: '0 0 ' + W + ' ' + H, 'class': 'plot heatmap'});
    for (var m = 0; m < rows; ++m) for (var l = 0; l < cols; ++l) {
      var v = o.grid[m][l], x = L + l * cw, y = T + (rows - 1 - m) * ch;
      var c = isNum(v) ? cmap('jet', (v - r[0]) / (r[1] - r[0])) : [0.8, 0.8, 0.8];
      var rect = svg('rect', {x: x, y: y, width: cw, height: ch, fill: css(c)});
      rect.appendChild(svg('title', {}, 'l=' + l + ' m=' + m + ': ' + fmt(v)));
      g.appendChild(rect);
      var light = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2] > 0.55;  // dark text on light cells
      g.appendChild(svg('text', {x: x + cw / 2, y: y + ch / 2 + 3, 'text-anchor': 'middle', 'class': 'cell', fill: light ? '#000' : '#fff'},
                        isNum(v) ? Number(v.toPrecision(3)).toString() : ''));
    }
    if (o.mark) g.appendChild(svg('rect', {x: L + o.mark.l * cw + 1, y: T + (rows - 1 - o.mark.m) * ch + 1, width: cw - 2, height: ch - 2,
                                           fill: 'none', stroke: '#fff', 'stroke-width': 3}));
    for (l = 0; l < cols; ++l) g.appendChild(svg('text', {x: L + (l + 0.5) * cw, y: T + rows * ch + 13, 'text-anchor': 'middle', 'class': 'tick'}, String(l)));
    for (m = 0; m < rows; ++m) g.appendChild(svg('text', {x: L - 4, y: T + (rows - 1 - m + 0.5) * ch + 4, 'text-anchor': 'end', 'class': 'tick'}, String(m)));
    g.appendChild(svg('text', {x: L + cols * cw / 2, y: H - 8, 'text-anchor': 'middle', 'class': 'label'}, o.xlabel || ''));
    g.appendChild(svg('text', {x: 14, y: T + rows * ch / 2, 'text-anchor': 'middle', 'class': 'label', transform: 'rotate(-90 14 ' + (T + rows * ch / 2) + ')'}, o.ylabel || ''));
    g.appendChild(svg('text', {x: L, y: 16, 'class': 'title'}, o.title || ''));
    var bx = L + cols * cw + 14;
    for (var i = 0; i < 40; ++i) g.appendChild(svg('rect', {x: bx, y: T + rows * ch * (1 - (i + 1) / 40), width: 12, height: rows * ch / 40 + 0.5, fill: css(cmap('jet', (i + 0.5) / 40))}));
    g.appendChild(svg('text', {x: bx + 15, y: T + 8, 'class': 'tick'}, fmt(r[1])));
    g.appendChild(svg('text', {x: bx + 15, y: T + rows * ch, 'class': 'tick'}, fmt(r[0])));
    return g;
  }

  // ---------- sections ----------
  function commandsBlock(cmds) {
    if (!cmds || !cmds.length) return null;
    return el('div', {className: 'commands'}, [el('div', {text: 'Regenerate with:'}), el('pre', {text: cmds.join('\n')})]);
  }
  function figure(node, caption) { return el('figure', {}, [node, caption ? el('figcaption', {text: caption}) : null]); }

  var SECTIONS = {
    eval: function (s, body) {
      var t4 = s.table4, t5 = s.table5;
      body.appendChild(el('h3', {text: 'Table 4 analogue: reconstruction (pooled over scenes)'}));
      append(body, table(t4.columns, t4.rows)).id = s.id + '-table4';
      body.appendChild(el('h3', {text: 'Table 5 analogue: uncertainty (ME, WE, WE/ME)'}));
      append(body, table(t5.columns, t5.rows)).id = s.id + '-table5';
      body.appendChild(el('h3', {text: 'Per scene and variant (the JSON values)'}));
      append(body, table(s.results.columns, s.results.rows)).id = s.id + '-results';
      if (s.fig28.length) {
        body.appendChild(el('h3', {text: 'Fig 28: error versus estimated inverse standard deviation 1/sigma_p'}));
        var variants = [], scenes = [];
        s.fig28.forEach(function (f) { if (variants.indexOf(f.variant) < 0) variants.push(f.variant); if (scenes.indexOf(f.scene) < 0) scenes.push(f.scene); });
        var wrap = el('div', {className: 'plots'});
        variants.forEach(function (v) {
          var series = [];
          s.fig28.filter(function (f) { return f.variant === v; }).forEach(function (f) {
            var c = cmap('viridis', scenes.length > 1 ? scenes.indexOf(f.scene) / (scenes.length - 1) : 0.1);
            var b = f.bins.filter(function (x) { return isNum(x.median_mm); });
            var x = b.map(function (q) { return 0.5 * (q.inv_sigma_lo + q.inv_sigma_hi); });
            series.push({x: x, y: b.map(function (q) { return q.q25_mm; }), band: {lo: b.map(function (q) { return q.q25_mm; }), hi: b.map(function (q) { return q.q75_mm; })}, color: '#1f77b4', bandOnly: true});
            series.push({x: x, y: b.map(function (q) { return q.q375_mm; }), band: {lo: b.map(function (q) { return q.q375_mm; }), hi: b.map(function (q) { return q.q625_mm; })}, color: '#8b4513', bandOnly: true, bandOpacity: 0.4});
            series.push({x: x, y: b.map(function (q) { return q.median_mm; }), color: scenes.length > 1 ? css(c) : '#d62728', marker: true, label: scenes.length > 1 ? f.scene : 'median'});
          });
          wrap.appendChild(plot({title: v, xlabel: '1/sigma_p = sqrt(min(W1, W2))', ylabel: 'error [mm]', series: series, width: 420, height: 280}));
        });
        body.appendChild(figure(wrap, 'Blue: inner 50 % (q25-q75), brown: inner 25 % (q37.5-q62.5), line: median, per bin of 1/sigma_p.'));
      }
    },
    montecarlo: function (s, body) {
      var p = s.parameters || {}, nl = 0, nm = 0;
      s.cells.forEach(function (c) { nl = Math.max(nl, c.l + 1); nm = Math.max(nm, c.m + 1); });
      function grid(f) {
        var g = [];
        for (var m = 0; m < nm; ++m) { g.push([]); for (var l = 0; l < nl; ++l) g[m].push(null); }
        s.cells.forEach(function (c) { g[c.m][c.l] = f(c); });
        return g;
      }
      var am = (s.argmin || {}).me, aw = (s.argmin || {}).we;
      var xl = 'l (tau0^2 index' + (p.tau0_sq_max_m2 ? ', max ' + fmt(p.tau0_sq_max_m2) + ' m^2' : '') + ')';
      var yl = 'm (v0 index' + (p.v0_max_m4 ? ', max ' + fmt(p.v0_max_m4) + ' m^4' : '') + ')';
      var wrap = el('div', {className: 'plots'});
      wrap.appendChild(heatmap({grid: grid(function (c) { return isNum(c.me) ? c.me * 1e3 : null; }), title: 'ME [mm] (Fig 29)', xlabel: xl, ylabel: yl, mark: am}));
      wrap.appendChild(heatmap({grid: grid(function (c) { return isNum(c.we) ? c.we * 1e3 : null; }), title: 'WE [mm] (Fig 30)', xlabel: xl, ylabel: yl, mark: aw}));
      wrap.appendChild(heatmap({grid: grid(function (c) { return isNum(c.we) && isNum(c.me) && c.me ? c.we / c.me : null; }), title: 'WE / ME', xlabel: xl, ylabel: yl}));
      body.appendChild(el('h3', {text: 'Table 6 heat maps (argmin cell outlined in white)'}));
      body.appendChild(figure(wrap, 'N = ' + fmt(p.trials) + ' trials per cell, draw ' + fmt(p.draw) + ', sensor ' + fmt(p.sensor) + '.'));
      append(body, table(['l', 'm', 'tau0_sq', 'v0', 'me [m]', 'we [m]'], s.cells.map(function (c) { return [c.l, c.m, c.tau0_sq, c.v0, c.me, c.we]; })));
      (s.traces || []).slice(0, 1).forEach(function (tr) {
        body.appendChild(el('h3', {text: 'Fig 31: estimator traces of cell (' + tr.l + ',' + tr.m + ')'}));
        var w2 = el('div', {className: 'plots'});
        (tr.scenarios || []).forEach(function (sc) {
          var n = (sc.mu_median || []).length, x = [];
          for (var i = 1; i <= n; ++i) x.push(i);
          var k = function (a, f) { return (a || []).map(function (v) { return v * f; }); };
          w2.appendChild(plot({title: 'tau^2 = ' + fmt(sc.tau_sq * 1e4) + ' cm^2: mu_hat [mm]', xlabel: 'measurement', ylabel: 'mu_hat [mm]', width: 380, height: 220, series: [
            {x: x, y: k(sc.optimal_mu_median, 1e3), band: {lo: k(sc.optimal_mu_q25, 1e3), hi: k(sc.optimal_mu_q75, 1e3)}, color: 'green', label: 'optimal'},
            {x: x, y: k(sc.mu_median, 1e3), band: {lo: k(sc.mu_q25, 1e3), hi: k(sc.mu_q75, 1e3)}, color: 'red', label: 'proposed'}]}));
          w2.appendChild(plot({title: 'tau_hat^2 [cm^2]', xlabel: 'measurement', ylabel: 'tau_hat^2 [cm^2]', width: 380, height: 220,
            series: [{x: x, y: k(sc.tau_sq_median, 1e4), band: {lo: k(sc.tau_sq_q25, 1e4), hi: k(sc.tau_sq_q75, 1e4)}, color: 'red'}],
            hlines: [{y: sc.tau_sq * 1e4, color: 'green', label: 'true tau^2'}]}));
        });
        body.appendChild(figure(w2, 'Median and IQR per step.'));
      });
    },
    fig41: function (s, body) {
      var runs = s.runs;
      append(body, table(['law', 'alpha', 'outcome', 'steps', 'min_distance_rad', 'final_goal_error_m', 'median_step_cpu_ms'],
        runs.map(function (r) { return [r.law, r.alpha, r.outcome, r.steps, r.min_distance_rad, r.final_goal_error_m, r.median_step_cpu_ms]; })));
      var alphas = runs.map(function (r) { return r.alpha; }).filter(function (a, i, arr) { return arr.indexOf(a) === i; }).sort(function (a, b) { return a - b; });
      var wrap = el('div', {className: 'plots'});
      ['potential_field', 'proposed'].forEach(function (law) {
        var rs = runs.filter(function (r) { return r.law === law && r.trajectory; });
        if (!rs.length) return;
        [['x', 'y'], ['x', 'z']].forEach(function (ax) {
          var series = rs.map(function (r) {
            return {x: r.trajectory[ax[0]], y: r.trajectory[ax[1]], color: css(cmap('jet', alphas.length > 1 ? alphas.indexOf(r.alpha) / (alphas.length - 1) : 0)),
                    label: 'a=' + fmt(r.alpha) + ' ' + r.outcome, width: 1.2};
          });
          wrap.appendChild(plot({title: (law === 'proposed' ? 'proposed (eq 89)' : 'potential field (eq 90)') + ': camera ' + ax[0] + '-' + ax[1],
                                 xlabel: ax[0] + ' [m]', ylabel: ax[1] + ' [m]', series: series, width: 460, height: 360}));
        });
      });
      if (wrap.childNodes.length) body.appendChild(figure(wrap, 'Camera trajectories per alpha (blue: smallest alpha).'));
    },
    'collision-bench': function (s, body) {
      var rows = s.rows.slice().sort(function (a, b) { return a.leaf_size - b.leaf_size; });
      var x = rows.map(function (r) { return r.leaf_size; }), pick = function (k) { return rows.map(function (r) { return r[k]; }); };
      var wrap = el('div', {className: 'plots'});
      wrap.appendChild(plot({title: 'k = ' + fmt(s.k) + ' query time', xlabel: 'KD-tree leaf size', ylabel: 'query time [ms]', logx: true, series: [
        {x: x, y: pick('median_ms'), color: '#1f77b4', marker: true, label: 'median'},
        {x: x, y: pick('mean_ms'), color: '#1f77b4', dash: '5 3', label: 'mean'},
        {x: x, y: pick('median_cpu_ms'), color: 'green', marker: true, label: 'median (thread CPU)'}]}));
      wrap.appendChild(plot({title: 'index memory', xlabel: 'KD-tree leaf size', ylabel: 'memory [MB]', logx: true,
        series: [{x: x, y: rows.map(function (r) { return r.index_bytes / 1e6; }), color: '#d62728', marker: true}]}));
      body.appendChild(figure(wrap, fmt(s.cells) + ' surface cells.'));
      append(body, table(Object.keys(rows[0]), rows.map(function (r) { return Object.keys(rows[0]).map(function (k) { return r[k]; }); })));
    },
    grasp: function (s, body) {
      body.appendChild(factsTable(s.facts));
      body.appendChild(factsTable(s.stats));
      var rows = s.grasps.rows;
      if (rows.length) {
        var g = svg('svg', {width: 560, height: 60 + 18 * rows.length, 'class': 'plot'});
        g.appendChild(svg('text', {x: 70, y: 16, 'class': 'title'}, 'P_fc by rank (colour as in the viewer)'));
        rows.forEach(function (r, i) {
          var p = isNum(r[1]) ? r[1] : 0, y = 28 + 18 * i;
          g.appendChild(svg('text', {x: 64, y: y + 12, 'text-anchor': 'end', 'class': 'tick'}, '#' + r[0]));
          g.appendChild(svg('rect', {x: 70, y: y, width: 400 * p, height: 14, fill: css(cmap('pfc', p))}));
          g.appendChild(svg('text', {x: 74 + 400 * p, y: y + 12, 'class': 'tick'}, fmt(p) + (r[7] ? '' : ' (not feasible)')));
        });
        body.appendChild(figure(g, 'Grasps in the planner\'s order (rank 1 first).'));
      }
      append(body, table(s.grasps.columns, rows)).id = s.id + '-grasps';
    },
    replay: function (s, body) {
      var t = s.timeline, sm = s.summary || {};
      var vl = isNum(sm.first_grasp_time_s) ? [{x: sm.first_grasp_time_s, color: 'green', label: 'first grasp available'}] : [];
      var wrap = el('div', {className: 'plots'});
      wrap.appendChild(plot({title: 'best P_fc of the planned grasps', xlabel: 'sequence time [s]', ylabel: 'best P_fc', ylim: [0, 1.02],
        series: [{x: t.time_s, y: t.best_p_fc, color: '#d62728', step: true, label: 'best P_fc'}],
        hlines: isNum(s.p_threshold) ? [{y: s.p_threshold, color: '#555', label: 'P_thr'}] : [], vlines: vl}));
      wrap.appendChild(plot({title: 'frames fused', xlabel: 'sequence time [s]', ylabel: 'frames', series: [{x: t.time_s, y: t.frames_fused, color: '#1f77b4', step: true}], vlines: vl}));
      body.appendChild(figure(wrap, 'One point per policy tick.'));
      body.appendChild(factsTable(Object.assign({}, s.facts, sm)));
    },
    nbv: function (s, body) { append(body, table(s.candidates.columns, s.candidates.rows)).id = s.id + '-candidates'; },
    sim: function (s, body) {
      append(body, table(s.table10.columns, s.table10.rows)).id = s.id + '-table10';
      if (!s.fig50 || !s.fig50.length) return;
      // Fig 50: one group per stage, one box per policy, coloured by policy.
      var policies = [], stages = [];
      s.fig50.forEach(function (b) { if (policies.indexOf(b.policy) < 0) policies.push(b.policy); if (stages.indexOf(b.stage) < 0) stages.push(b.stage); });
      var colour = function (p) { return css(cmap('viridis', policies.length > 1 ? policies.indexOf(p) / (policies.length - 1) : 0.3)); };
      var groups = stages.map(function (st) {
        return {label: st, boxes: s.fig50.filter(function (b) { return b.stage === st; }).map(function (b) {
          return {label: b.policy, n: b.n, min: b.min_ms, q1: b.q25_ms, median: b.median_ms, q3: b.q75_ms, max: b.max_ms, color: colour(b.policy)}; })};
      });
      var g = boxplot({title: 'per-stage wall time per trial (Fig 50)', xlabel: 'stage', ylabel: 'total per trial [ms]', groups: groups,
                       width: Math.max(560, 90 + 40 * s.fig50.length + 30 * stages.length),
                       legend: policies.map(function (p) { return {label: p, color: colour(p)}; })});
      g.id = s.id + '-fig50';
      body.appendChild(figure(g, 'Boxes: quartiles and median of the trials\' wall.stage_total_ms; whiskers: min and max.'));
    },
    facts: function (s, body) { body.appendChild(factsTable(s.facts)); if (s.timing) body.appendChild(factsTable(s.timing)); },
    cloud: function (s, body) { body.appendChild(factsTable({points: s.points, properties: (s.properties || []).join(' '), 'shown in': '3D viewer, layer ' + s.layer})); },
    mesh: function (s, body) { body.appendChild(factsTable({vertices: s.vertices, triangles: s.triangles})); },
    volume: function (s, body) { body.appendChild(factsTable(s.facts)); },
    dataset: function (s, body) { body.appendChild(factsTable(s.facts)); }
  };

  function renderSection(s) {
    var body = el('div', {className: 'body'});
    var sec = el('section', {id: s.id, 'data-type': s.type}, [el('h2', {text: s.title.split('/').pop(), title: s.title}), el('div', {className: 'source', text: s.source})]);
    if (s.notes && s.notes.length) sec.appendChild(el('ul', {className: 'notes'}, s.notes.map(function (n) { return el('li', {text: n}); })));
    sec.appendChild(body);
    var f = SECTIONS[s.type];
    if (!f) body.appendChild(el('p', {className: 'missing', text: 'This report version cannot draw sections of type "' + s.type + '".'}));
    else f(s, body);
    var c = commandsBlock(s.commands);
    if (c) sec.appendChild(c);
    return sec;
  }

  // ---------- the 3D viewer ----------
  var decodeMs = 0;
  function decode(id) {
    var t = performance.now();
    try { return decodeBuffer(id); } finally { decodeMs += performance.now() - t; }
  }
  function decodeBuffer(id) {
    var b = PG.buffers[id];
    if (!b) throw new Error('buffer ' + id + ' missing (data/' + id + '.js not loaded)');
    var s = atob(b.b64), n = s.length, u = new Uint8Array(n);
    for (var i = 0; i < n; ++i) u[i] = s.charCodeAt(i);
    if (n !== b.bytes) throw new Error('buffer ' + id + ': ' + n + ' bytes, expected ' + b.bytes);
    if (b.dtype === 'f32') return new Float32Array(u.buffer);
    if (b.dtype === 'u32') return new Uint32Array(u.buffer);
    return u;
  }

  var POINT_VS = [
    'attribute float sigma; attribute float err; attribute vec3 rgb;',
    'uniform float thr; uniform int mode; uniform vec2 range; uniform float size;',
    'varying vec3 vColor;',
    'vec3 jet(float t) { t = clamp(t, 0.0, 1.0);',
    '  return clamp(vec3(1.5 - abs(4.0 * t - 3.0), 1.5 - abs(4.0 * t - 2.0), 1.5 - abs(4.0 * t - 1.0)), 0.0, 1.0); }',
    'void main() {',
    '  if (sigma > thr) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); gl_PointSize = 0.0; return; }',
    '  float v = mode == 0 ? sigma : (mode == 1 ? err : position.z);',
    '  float t = (v - range.x) / max(range.y - range.x, 1e-12);',
    '  vColor = mode == 3 ? rgb : jet(t);',
    '  if (mode == 1 && v >= range.y) vColor = vec3(0.5, 0.0, 0.0);',  // Fig 27: beyond the threshold, dark red
    '  gl_PointSize = size;',
    '  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);',
    '}'].join('\n');
  var POINT_FS = 'varying vec3 vColor; void main() { gl_FragColor = vec4(vColor, 1.0); }';
  var MODES = {sigma: 0, error: 1, height: 2, rgb: 3};

  function colourBar(name, lo, hi, label) {
    var c = el('canvas', {width: 16, height: 160, className: 'colourbar'});
    var g = c.getContext('2d');
    for (var i = 0; i < 160; ++i) { g.fillStyle = css(cmap(name, 1 - i / 159)); g.fillRect(0, i, 16, 1); }
    return el('div', {className: 'cbar'}, [el('div', {text: label}), el('div', {className: 'cbar-row'}, [c, el('div', {className: 'cbar-labels'}, [el('span', {text: fmt(hi)}), el('span', {text: fmt(lo)})])])]);
  }

  function buildViewer(layers) {
    var t0 = performance.now();
    var sec = el('section', {id: 'viewer-section'}, [el('h2', {text: '3D viewer'})]);
    var canvas = el('canvas', {id: 'viewer-canvas', width: 900, height: 560});
    var panel = el('div', {className: 'panel'});
    sec.appendChild(el('div', {className: 'viewer'}, [canvas, panel]));
    main.insertBefore(sec, main.firstChild);

    var renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
    renderer.setClearColor(0xf4f4f4);
    var scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.6));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(1, -1, 2);
    scene.add(sun);
    var camera = new THREE.PerspectiveCamera(45, canvas.width / canvas.height, 1e-3, 100);
    camera.up.set(0, 0, 1);  // the toolkit's world is z-up

    var pointLayers = [], objects = [], bbox = new THREE.Box3(), gtObjects = [], lineObjects = [];
    var sigmaLo = Infinity, sigmaHi = -Infinity, sigmaStart = -Infinity, errHi = 2, hasError = false, hasRgb = false, hasSigma = false;
    var totalPoints = 0;
    layers.forEach(function (L) {
      if (L.kind === 'labels') return;  // sprites, below
      var obj = null, geo = new THREE.BufferGeometry();
      var pos = decode(L.position);
      geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      if (L.kind === 'points') {
        var n = L.count, sigma = L.sigma ? decode(L.sigma) : new Float32Array(n);
        geo.setAttribute('sigma', new THREE.BufferAttribute(sigma, 1));
        geo.setAttribute('err', new THREE.BufferAttribute(L.error_mm ? decode(L.error_mm) : new Float32Array(n), 1));
        var rgb = new Float32Array(3 * n);
        if (L.rgb) { var u = decode(L.rgb); for (var i = 0; i < 3 * n; ++i) rgb[i] = u[i] / 255; hasRgb = true; }
        geo.setAttribute('rgb', new THREE.BufferAttribute(rgb, 3));
        var mat = new THREE.ShaderMaterial({vertexShader: POINT_VS, fragmentShader: POINT_FS,
          uniforms: {thr: {value: 1e30}, mode: {value: 0}, range: {value: new THREE.Vector2(0, 1)}, size: {value: 2.0}}});
        obj = new THREE.Points(geo, mat);
        var entry = {layer: L, obj: obj, sigma: L.sigma ? sigma : null, mat: mat};
        pointLayers.push(entry);
        totalPoints += n;
        if (L.sigma) {
          hasSigma = true;
          sigmaLo = Math.min(sigmaLo, L.sigma_range[0]);
          // The 99th percentile, not the maximum: a few isolated voxels have huge sigma.
          sigmaHi = Math.max(sigmaHi, L.sigma_range[1]);
          if (isNum(L.sigma_threshold)) sigmaStart = Math.max(sigmaStart, L.sigma_threshold);
        }
        if (L.error_mm) { hasError = true; errHi = Math.max(errHi, 2); }
      } else if (L.kind === 'mesh') {
        geo.setIndex(new THREE.BufferAttribute(decode(L.index), 1));
        geo.computeVertexNormals();
        obj = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({color: 0x9aa7b8, transparent: true, opacity: 0.75, side: THREE.DoubleSide}));
      } else if (L.kind === 'lines') {
        var vals = decode(L.value), cols = new Float32Array(3 * L.count), r = L.range || [0, 1];
        var name = L.value_name === 'P_fc' || L.value_name === 'utility' ? 'pfc' : 'jet';
        for (var k = 0; k < L.count; ++k) {
          var c = L.value_name ? cmap(name, (vals[k] - r[0]) / ((r[1] - r[0]) || 1)) : [0.35, 0.35, 0.35];
          cols[3 * k] = c[0]; cols[3 * k + 1] = c[1]; cols[3 * k + 2] = c[2];
        }
        geo.setAttribute('color', new THREE.BufferAttribute(cols, 3));
        obj = new THREE.LineSegments(geo, new THREE.LineBasicMaterial({vertexColors: THREE.VertexColors}));
      }
      if (!obj) return;
      obj.visible = L.visible !== false;
      // The view frames the clouds and meshes (frusta and boxes may reach far beyond them).
      if (L.role === 'gt') gtObjects.push(obj);
      else if (L.kind !== 'lines') { geo.computeBoundingBox(); bbox.union(geo.boundingBox); }
      else lineObjects.push(obj);
      objects.push({layer: L, obj: obj});
      scene.add(obj);
    });
    layers.filter(function (L) { return L.kind === 'labels'; }).forEach(function (L) {
      var group = new THREE.Group();
      L.labels.forEach(function (lb) {
        var cv = document.createElement('canvas'); cv.width = 256; cv.height = 64;
        var g = cv.getContext('2d');
        g.fillStyle = 'rgba(255,255,255,0.85)'; g.fillRect(0, 0, 256, 64);
        g.strokeStyle = css(cmap('pfc', lb.value)); g.lineWidth = 8; g.strokeRect(4, 4, 248, 56);
        g.fillStyle = '#000'; g.font = 'bold 34px sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
        g.fillText(lb.text, 128, 33);
        var sp = new THREE.Sprite(new THREE.SpriteMaterial({map: new THREE.CanvasTexture(cv), depthTest: false}));
        sp.position.set(lb.position[0], lb.position[1], lb.position[2]);
        group.add(sp);
      });
      group.visible = L.visible !== false;
      objects.push({layer: L, obj: group, labels: true});
      scene.add(group);
    });
    if (bbox.isEmpty()) lineObjects.forEach(function (o) { o.geometry.computeBoundingBox(); bbox.union(o.geometry.boundingBox); });
    if (bbox.isEmpty()) gtObjects.forEach(function (o) { o.geometry.computeBoundingBox(); bbox.union(o.geometry.boundingBox); });
    var size = bbox.getSize(new THREE.Vector3()), centre = bbox.getCenter(new THREE.Vector3());
    var radius = Math.max(1e-3, 0.5 * size.length());
    // Ground truth beside the reconstruction (Fig 27): shifted along +x by the scene's width.
    gtObjects.forEach(function (o) { o.position.x = 1.15 * Math.max(size.x, 1e-3); });
    objects.forEach(function (o) { if (o.labels) o.obj.children.forEach(function (sp) { sp.scale.set(0.3 * radius, 0.075 * radius, 1); }); });
    camera.position.set(centre.x + 1.2 * radius, centre.y - 2.0 * radius, centre.z + 1.3 * radius);
    camera.near = radius / 100; camera.far = radius * 100; camera.updateProjectionMatrix();
    var controls = THREE.OrbitControls ? new THREE.OrbitControls(camera, canvas) : null;
    if (controls) { controls.target.copy(centre); controls.update(); }
    else camera.lookAt(centre);

    // Controls: layers, colour mode, sigma slider, point size, colour bars.
    var state = {mode: hasSigma ? 'sigma' : 'height', thr: Infinity};
    var visibleOut = el('span', {id: 'visible-count', text: '0'});
    var thrOut = el('span', {id: 'sigma-thr', text: 'inf'});
    var cbars = el('div', {className: 'cbars'});
    var layerBox = el('fieldset', {}, [el('legend', {text: 'layers'})]);
    objects.forEach(function (o, i) {
      var cb = el('input', {type: 'checkbox', id: 'layer-' + i});
      cb.checked = o.obj.visible;
      cb.addEventListener('change', function () { o.obj.visible = cb.checked; update(); });
      var short = o.layer.name.split('/').pop();
      layerBox.appendChild(el('label', {title: o.layer.name}, [cb, ' ' + (o.layer.kind === 'points' ? o.layer.count + ' pts: ' : '') + short]));
    });
    panel.appendChild(layerBox);
    var modeSel = el('select', {id: 'colour-mode'});
    [['sigma', hasSigma], ['error', hasError], ['height', true], ['rgb', hasRgb]].forEach(function (m) {
      if (m[1]) modeSel.appendChild(el('option', {value: m[0], text: m[0] === 'error' ? 'error (Fig 27)' : m[0]}));
    });
    modeSel.value = state.mode;
    modeSel.addEventListener('change', function () { state.mode = modeSel.value; update(); });
    panel.appendChild(el('label', {}, ['colour points by ', modeSel]));
    var slider = el('input', {type: 'range', id: 'sigma-slider', min: 0, max: 1000, step: 1, value: 1000});
    if (hasSigma) {
      if (sigmaStart > sigmaLo) slider.value = Math.round(1000 * Math.min(1, (sigmaStart - sigmaLo) / (sigmaHi - sigmaLo || 1)));
      slider.addEventListener('input', update);
      panel.appendChild(el('div', {className: 'slider'}, [el('div', {}, ['sigma_thr = ', thrOut, ' (points above are hidden, as extraction drops them; right end: all shown; scale up to the 99th percentile)']), slider]));
    }
    panel.appendChild(el('div', {}, ['visible points: ', visibleOut, ' of ' + totalPoints]));
    var sizeIn = el('input', {type: 'range', min: 1, max: 8, step: 0.5, value: 2});
    sizeIn.addEventListener('input', update);
    panel.appendChild(el('label', {}, ['point size ', sizeIn]));
    panel.appendChild(cbars);
    panel.appendChild(el('p', {className: 'hint', text: 'Drag: rotate; right-drag: pan; wheel: zoom. Grasp wireframes and labels: colour = P_fc, #rank as planned.'}));

    function sliderToSigma(v) { return sigmaLo + (sigmaHi - sigmaLo) * v / 1000; }
    function update() {
      state.thr = hasSigma && Number(slider.value) < 1000 ? sliderToSigma(Number(slider.value)) : Infinity;
      var visible = 0, range = [0, 1];
      if (state.mode === 'sigma') range = [sigmaLo, sigmaHi];
      if (state.mode === 'error') range = [0, errHi];
      if (state.mode === 'height') range = [bbox.min.z, bbox.max.z];
      pointLayers.forEach(function (p) {
        p.mat.uniforms.thr.value = isFinite(state.thr) ? state.thr : 1e30;
        p.mat.uniforms.mode.value = MODES[state.mode];
        p.mat.uniforms.range.value.set(range[0], range[1]);
        p.mat.uniforms.size.value = Number(sizeIn.value);
        if (!p.obj.visible) return;
        if (!p.sigma || !isFinite(state.thr)) { visible += p.layer.count; return; }
        for (var i = 0, s = p.sigma, n = s.length, t = state.thr; i < n; ++i) if (!(s[i] > t)) ++visible;
      });
      visibleOut.textContent = String(visible);
      thrOut.textContent = isFinite(state.thr) ? fmt(state.thr) : 'inf (all shown)';
      cbars.innerHTML = '';
      if (pointLayers.length && state.mode !== 'rgb')
        cbars.appendChild(colourBar('jet', range[0], range[1], state.mode === 'sigma' ? 'sigma (variant units)' : state.mode === 'error' ? 'error [mm] (dark red: >= ' + fmt(errHi) + ')' : 'height z [m]'));
      if (layers.some(function (L) { return L.value_name === 'P_fc'; })) cbars.appendChild(colourBar('pfc', 0, 1, 'P_fc'));
      var u = layers.filter(function (L) { return L.value_name === 'utility'; })[0];
      if (u) cbars.appendChild(colourBar('pfc', u.range[0], u.range[1], 'utility'));
      var f = layers.filter(function (L) { return L.value_name && L.value_name.indexOf('frame') === 0; })[0];
      if (f) cbars.appendChild(colourBar('jet', 0, 1, 'camera frame order'));
      render();
    }
    var renderMs = 0;
    function render() { var t = performance.now(); renderer.render(scene, camera); renderMs = performance.now() - t; }
    if (controls) controls.addEventListener('change', render);

    // Test hooks: #slider=F, #colour=MODE.
    var hash = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) { var p = kv.split('='); if (p[0]) hash[p[0]] = decodeURIComponent(p[1] || ''); });
    if (hash.colour && MODES[hash.colour] !== undefined) { state.mode = hash.colour; modeSel.value = hash.colour; }
    if (hash.slider !== undefined && hasSigma) slider.value = Math.round(1000 * Math.min(1, Math.max(0, Number(hash.slider))));
    update();
    var rect = canvas.getBoundingClientRect();  // for the browser test's screenshot statistics
    sec.appendChild(el('div', {id: 'viewer-rect', className: 'hidden', text: [rect.left + scrollX, rect.top + scrollY, rect.width, rect.height].map(Math.round).join(',')}));
    document.getElementById('load-ms').textContent = (performance.now() - t0).toFixed(1);
    document.getElementById('decode-ms').textContent = decodeMs.toFixed(1);
    document.getElementById('render-ms').textContent = renderMs.toFixed(1);
  }

  // ---------- page ----------
  try {
  var toc = document.getElementById('toc');
  toc.appendChild(el('div', {text: 'Inputs: ' + R.inputs.join(', ')}));
  var ul = el('ul');
  var layers = R.layers.filter(function (L) { return L.kind !== 'labels' || L.labels.length; });
  if (layers.length) ul.appendChild(el('li', {}, [el('a', {href: '#viewer-section', text: '3D viewer'})]));
  R.sections.forEach(function (s) {
    ul.appendChild(el('li', {title: s.source}, [el('a', {href: '#' + s.id, text: s.title.split('/').pop()})]));
    main.appendChild(renderSection(s));
  });
  toc.appendChild(ul);
  document.body.appendChild(el('div', {id: 'timing'}, ['3D scene built in ', el('span', {id: 'load-ms', text: 'n/a'}),
    ' ms (buffers decoded in ', el('span', {id: 'decode-ms', text: 'n/a'}), ' ms, last frame drawn in ',
    el('span', {id: 'render-ms', text: 'n/a'}), ' ms)']));
  if (layers.length) {
    if (typeof THREE === 'undefined') PG.fail('three.js did not load (assets/three.min.js)');
    else buildViewer(layers);
  }
  if (!PG.errors.length) {
    var st = document.getElementById('status');
    st.className = 'ok';
    st.textContent = 'ok: ' + R.sections.length + ' sections, ' + layers.length + ' 3D layers';
  }
  } catch (e) {
    PG.fail(e && e.stack ? e.stack : e);
  }
})();
