(function () {
  const root = document.getElementById(ROOT_ID);
  const data = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  const plot = root.querySelector('svg.qg-plot'), tip = root.querySelector('.qg-tip');
  const frames = root.querySelector('svg.qg-keyframes'), caption = root.querySelector('.qg-caption');
  const NS = 'http://www.w3.org/2000/svg';
  const f = (v, n) => (v === null ? 'not computed' : v.toFixed(n));
  function describe(p) {
    const duty = p.duty.map((d, k) => `${data.legs[k]} ${d.toFixed(2)}`).join(', ');
    return `<b>${p.f}</b>, apex speed ${f(p.dx, 3)}<br>period ${f(p.T, 3)}, apex pitch rate ${p.dphi.toFixed(3)}` +
      `<br>duty factors ${duty}<br>largest multiplier |&mu;| = ${f(p.mu, 3)} (${p.st ? 'stable' : 'unstable'})`;
  }
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    parent.appendChild(e);
    return e;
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
  plot.addEventListener('mouseover', e => {
    const i = e.target.dataset && e.target.dataset.i;
    if (i === undefined) return;
    const r = e.target.getBoundingClientRect(), box = root.getBoundingClientRect();
    tip.innerHTML = describe(data.points[+i]);
    tip.hidden = false;
    const left = r.left - box.left + 12;
    tip.style.left = Math.max(0, Math.min(left, box.width - tip.offsetWidth)) + 'px';
    tip.style.top = (r.top - box.top + 12) + 'px';
  });
  plot.addEventListener('mouseout', e => {
    if (e.target.dataset && e.target.dataset.i !== undefined) tip.hidden = true;
  });
  plot.addEventListener('click', e => {
    const i = e.target.dataset && e.target.dataset.i;
    if (i === undefined) return;
    root.querySelectorAll('.qg-on').forEach(c => c.classList.remove('qg-on'));
    e.target.classList.add('qg-on');
    draw(data.points[+i]);
  });
})();
