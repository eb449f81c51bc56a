(function () {
  const root = document.getElementById(ROOT_ID);
  const data = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  const plot = root.querySelector('svg.qg-plot'), tip = root.querySelector('.qg-tip');
  const hint = root.querySelector('.qg-hint');
  const frames = root.querySelector('svg.qg-keyframes'), caption = root.querySelector('.qg-caption');
  const NS = 'http://www.w3.org/2000/svg';
  // how far (CSS px) from a gait the pointer still picks it; the height given to a label in its placement
  const PICK = 24, LABEL_H = 11;
  const pts = data.points, fams = data.families, fam = {};
  const dots = plot.querySelectorAll('circle.qg-pt');  // one per gait, in the order of data.points
  const jdots = plot.querySelectorAll('.qg-junctions circle'), jlabels = plot.querySelectorAll('.qg-labels text[data-j]');
  const axes = plot.querySelector('.qg-axes');
  for (const F of fams) {
    fam[F.f] = F;
    F.shown = true;
    const g = plot.querySelector(`.qg-fam[data-f="${F.f}"]`);
    F.group = g;
    F.lines = g.querySelectorAll('polyline');
    F.bands = g.querySelectorAll('circle');
    F.label = plot.querySelector(`.qg-labels text[data-f="${F.f}"]`);
    F.key = root.querySelector(`.qg-key[data-f="${F.f}"]`);
  }
  const px = new Float64Array(pts.length), py = new Float64Array(pts.length);
  let width = 0, box = null, hot = -1, chosen = -1;
  const f = (v, n) => (v === null ? 'not computed' : v.toFixed(n));
  const num = v => String(+v.toPrecision(6));

  function describe(p) {
    const duty = p.duty.map((d, k) => `${data.legs[k]} ${d.toFixed(2)}`).join(', ');
    return `<b>${p.f}</b>, apex speed ${f(p.dx, 3)}<br>period ${f(p.T, 3)}, apex pitch rate ${p.dphi.toFixed(3)}` +
      `<br>duty factors ${duty}<br>largest multiplier |&mu;| = ${f(p.mu, 3)} (${p.st ? 'stable' : 'unstable'})`;
  }
  function el(name, attrs, parent, text) {
    const e = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    if (text !== undefined) e.textContent = text;
    parent.appendChild(e);
    return e;
  }
  function ticks(lo, hi, n) {
    let step = 10 ** Math.floor(Math.log10((hi - lo) / n));
    step *= [1, 2, 2.5, 5, 10].find(m => (hi - lo) / (m * step) <= n) || 10;
    const out = [];
    for (let k = Math.ceil(lo / step - 1e-9); k <= Math.floor(hi / step + 1e-9); k++) out.push(k * step);
    return out;
  }
  const visible = i => fam[pts[i].f].shown;
  const jshown = j => data.junctions[j].pairs.some(([a, b]) => fam[a].shown && fam[b].shown);

  // Lay the diagram out for its width on the page: one unit of the drawing is one CSS pixel, so the text
  // keeps its size (12 and 13 px) however narrow the column; a narrow diagram is made relatively taller.
  function layout() {
    const W = Math.round(plot.getBoundingClientRect().width);
    if (!W || W === width) return;
    width = W;
    const H = Math.round(W >= 600 ? W * 0.6 : Math.min(W * 0.9, 420));
    plot.setAttribute('viewBox', `0 0 ${W} ${H}`);
    const [x0, x1, xlabel] = data.axes.x, [y0, y1, ylabel] = data.axes.y;
    const top = 10, bottom = 44, right = 14;
    axes.replaceChildren();
    const frame = el('rect', {class: 'qg-frame'}, axes);
    const yt = ticks(y0, y1, Math.max(3, Math.floor((H - top - bottom) / 45)));
    const ylab = yt.map(v => el('text', {'text-anchor': 'end'}, axes, num(v)));
    const left = Math.ceil(24 + Math.max(...ylab.map(t => t.getComputedTextLength())) + 6);
    const sx = v => left + (v - x0) / (x1 - x0) * (W - left - right);
    const sy = v => H - bottom - (v - y0) / (y1 - y0) * (H - top - bottom);
    box = [left, top, W - right, H - bottom];
    for (const [k, v] of Object.entries({x: left, y: top, width: W - left - right, height: H - top - bottom})) {
      frame.setAttribute(k, v);
    }
    yt.forEach((v, k) => {
      el('line', {x1: left, x2: W - right, y1: sy(v), y2: sy(v), class: 'qg-grid'}, axes);
      ylab[k].setAttribute('x', left - 6);
      ylab[k].setAttribute('y', sy(v) + 4);
    });
    for (const v of ticks(x0, x1, Math.max(3, Math.floor((W - left - right) / 60)))) {
      el('line', {x1: sx(v), x2: sx(v), y1: top, y2: H - bottom, class: 'qg-grid'}, axes);
      el('text', {x: sx(v), y: H - bottom + 17, 'text-anchor': 'middle'}, axes, num(v));
    }
    el('text', {x: (left + W - right) / 2, y: H - 8, 'text-anchor': 'middle', class: 'qg-title'}, axes, xlabel);
    el('text', {transform: `translate(15 ${(top + H - bottom) / 2}) rotate(-90)`, 'text-anchor': 'middle',
                class: 'qg-title'}, axes, ylabel);
    pts.forEach((p, i) => {
      px[i] = sx(p.x);
      py[i] = sy(p.y);
      dots[i].setAttribute('cx', px[i].toFixed(1));
      dots[i].setAttribute('cy', py[i].toFixed(1));
    });
    for (const F of fams) {
      F.segs.forEach(([a, b], s) => {
        const xy = [];
        for (let i = F.first + a; i < F.first + b; i++) xy.push(`${px[i].toFixed(1)},${py[i].toFixed(1)}`);
        F.lines[s].setAttribute('points', xy.join(' '));
      });
      F.stable.forEach((k, s) => {
        F.bands[s].setAttribute('cx', px[F.first + k].toFixed(1));
        F.bands[s].setAttribute('cy', py[F.first + k].toFixed(1));
      });
    }
    data.junctions.forEach((j, k) => {
      j.px = sx(j.x);
      j.py = sy(j.y);
      jdots[k].setAttribute('cx', j.px.toFixed(1));
      jdots[k].setAttribute('cy', j.py.toFixed(1));
    });
    placeLabels();
    mark();
  }

  // Put every label (the junctions' letters first, then the families' names) where it overlaps no other label
  // and no junction, inside the frame, covering as few gaits of other families as it can, a family's name nearer
  // to its own curve than to any other, and away from the junctions.
  function placeLabels() {
    const taken = [], shown = [];
    for (let i = 0; i < pts.length; i++) if (visible(i)) shown.push(i);
    const js = data.junctions.map((j, k) => k).filter(jshown);
    for (const k of js) {
      const j = data.junctions[k];
      taken.push([j.px - 5, j.py - 5, j.px + 5, j.py + 5]);
    }
    const area = (a, b) => Math.max(0, Math.min(a[2], b[2]) - Math.max(a[0], b[0])) *
      Math.max(0, Math.min(a[3], b[3]) - Math.max(a[1], b[1]));
    function place(text, anchors, f) {
      const w = text.getComputedTextLength(), h = LABEL_H;
      const offsets = [[5, -5 - h], [5, 5], [-5 - w, -5 - h], [-5 - w, 5], [-w / 2, -7 - h], [-w / 2, 7]];
      let best = null, score = Infinity;
      anchors.forEach(([ax, ay, pref]) => offsets.forEach(([ox, oy], o) => {
        const r = [ax + ox, ay + oy, ax + ox + w, ay + oy + h];
        if (r[0] < box[0] + 2 || r[1] < box[1] + 2 || r[2] > box[2] - 2 || r[3] > box[3] - 2) return;
        let s = pref + o * 0.01;
        for (const t of taken) s += 1000 * area(r, t);
        const cx = (r[0] + r[2]) / 2, cy = (r[1] + r[3]) / 2;
        let closest = -1, d2 = Infinity;
        for (const i of shown) {
          if (px[i] > r[0] - 2 && px[i] < r[2] + 2 && py[i] > r[1] - 2 && py[i] < r[3] + 2) s += pts[i].f === f ? 1 : 4;
          const d = (px[i] - cx) ** 2 + (py[i] - cy) ** 2;
          if (d < d2) [d2, closest] = [d, i];
        }
        if (f !== null && closest >= 0 && pts[closest].f !== f) s += 6;  // a name is read as the nearest curve's
        if (s < score) [score, best] = [s, r];
      }));
      if (best === null) best = [box[0] + 4, box[1] + 4, box[0] + 4 + w, box[1] + 4 + h];  // no room anywhere
      text.setAttribute('x', best[0].toFixed(1));
      text.setAttribute('y', (best[3] - 1).toFixed(1));
      taken.push([best[0] - 3, best[1] - 2, best[2] + 3, best[3] + 2]);  // and a margin around it
    }
    for (const k of js) place(jlabels[k], [[data.junctions[k].px, data.junctions[k].py, 0]], null);
    for (const F of fams) {
      if (!F.shown) continue;
      const anchors = [];
      for (let i = F.first; i < F.first + F.n; i++) {
        // away from the junctions, where the families crowd together
        const near = Math.min(80, ...js.map(k => Math.hypot(px[i] - data.junctions[k].px, py[i] - data.junctions[k].py)));
        anchors.push([px[i], py[i], -near / 20]);
      }
      place(F.label, anchors, F.f);
    }
  }

  // Show and hide each family's line, gaits, label and the junctions it makes with the families shown.
  function update() {
    for (const F of fams) {
      F.group.classList.toggle('qg-off', !F.shown);
      F.label.classList.toggle('qg-off', !F.shown);
      F.key.setAttribute('aria-pressed', String(F.shown));
      for (let i = F.first; i < F.first + F.n; i++) dots[i].classList.toggle('qg-off', !F.shown);
    }
    data.junctions.forEach((j, k) => {
      jdots[k].classList.toggle('qg-off', !jshown(k));
      jlabels[k].classList.toggle('qg-off', !jshown(k));
    });
    if (hot >= 0 && !visible(hot)) show(-1);
    placeLabels();
  }

  // The gait nearest to the pointer on the screen among the families shown, or -1 if none is within PICK px.
  function nearest(e) {
    const m = plot.getScreenCTM();
    if (!m) return -1;
    const q = new DOMPoint(e.clientX, e.clientY).matrixTransform(m.inverse());
    let best = -1, d2 = Infinity;
    for (let i = 0; i < pts.length; i++) {
      if (!visible(i)) continue;
      const d = (px[i] - q.x) ** 2 + (py[i] - q.y) ** 2;
      if (d <= d2) [d2, best] = [d, i];  // of gaits at the same place, the one drawn last (on top)
    }
    return Math.sqrt(d2) * Math.hypot(m.a, m.b) <= PICK ? best : -1;
  }
  const ring = el('circle', {r: 6, class: 'qg-mark qg-off', stroke: 'black', 'stroke-width': 1.5}, plot);
  function mark() {
    ring.classList.toggle('qg-off', hot < 0);
    if (hot < 0) return;
    ring.setAttribute('cx', px[hot].toFixed(1));
    ring.setAttribute('cy', py[hot].toFixed(1));
    ring.setAttribute('fill', fam[pts[hot].f].color);
  }
  // The panel under the diagram (never over it) describes gait i; -1 empties it.
  function show(i) {
    hot = i;
    tip.hidden = i < 0;
    hint.hidden = i >= 0;
    if (i >= 0) tip.innerHTML = describe(pts[i]);
    mark();
  }

  function draw(p) {
    frames.replaceChildren();
    const n = p.k.length, w = frames.viewBox.baseVal.width, h = frames.viewBox.baseVal.height;
    const scale = Math.min(w / (n * 1.9), (h - 20) / 1.6), gap = w / n, ground = h - 16;
    const X = (k, x) => gap * (k + 0.5) + scale * x, Y = y => ground - scale * y;
    el('line', {x1: 0, x2: w, y1: ground, y2: ground, stroke: '#8b6f47', 'stroke-width': 1.5}, frames);
    p.k.forEach((q, k) => {
      const legs = [[0, 4], [1, 6], [0, 8], [1, 10]];  // LH, LF, RH, RF: joint (0 hip, 1 shoulder), foot
      for (const i of [2, 3, 0, 1]) {  // right legs behind the torso, left legs in front (transparent)
        const j = legs[i][0] * 2, ft = legs[i][1], left = i < 2 ? 0.4 : 1;
        el('line', {x1: X(k, q[j]), y1: Y(q[j + 1]), x2: X(k, q[ft]), y2: Y(q[ft + 1]), stroke: '#333',
                    'stroke-width': 2, opacity: left}, frames);
        el('circle', {cx: X(k, q[ft]), cy: Y(q[ft + 1]), r: 3.5, stroke: '#333', opacity: left,
                      fill: (q[12] >> i) & 1 ? 'black' : 'white'}, frames);
        if (i === 3) el('line', {x1: X(k, q[0]), y1: Y(q[1]), x2: X(k, q[2]), y2: Y(q[3]),
                                 stroke: '#333', 'stroke-width': 6, 'stroke-linecap': 'round'}, frames);
      }
    });
    caption.textContent = `${p.f} at apex speed ${p.dx.toFixed(3)}: the apex, then every touchdown and ` +
      'lift-off in order (stance feet black, left legs pale).';
  }

  const pointAt = e => show(nearest(e));
  plot.addEventListener('pointermove', pointAt);
  plot.addEventListener('pointerdown', pointAt);
  plot.addEventListener('pointerleave', () => show(chosen >= 0 && visible(chosen) ? chosen : -1));
  plot.addEventListener('click', e => {
    const i = nearest(e);
    if (i < 0) return;
    if (chosen >= 0) dots[chosen].classList.remove('qg-on');
    chosen = i;
    dots[i].classList.add('qg-on');
    show(i);
    draw(pts[i]);
  });
  for (const F of fams) {
    F.key.addEventListener('click', () => {
      F.shown = !F.shown;
      update();
    });
  }
  layout();
  if (window.ResizeObserver) new ResizeObserver(layout).observe(plot);
})();
