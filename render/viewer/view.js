// herd view: the animated run page (docs/viewer.md). Reads the JSON of <script id="herd-data">, draws the map,
// route, corridor, trails, herd, herders and offset point at time t on a canvas, the time series under it, and
// exposes window.herdView (state, seek, play) for tests and users. No network: everything is in the file.
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("herd-data").textContent);
  const C = D.colors;
  const $ = (id) => document.getElementById(id);
  const errors = [];
  window.addEventListener("error", (e) => { errors.push(String(e.message)); $("herd-errors").textContent = errors.join("\n"); });

  // ---- time and interpolation -------------------------------------------------------------------------------
  const T = D.t, N = T.length;
  const t0 = N ? T[0] : 0, t1 = N ? T[N - 1] : 0;
  //! Index k and weight w with t between T[k] and T[k+1].
  function bracket(t) {
    if (N < 2 || t <= t0) return [0, 0];
    if (t >= t1) return [N - 1, 0];
    let lo = 0, hi = N - 1;
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (T[m] <= t) lo = m; else hi = m; }
    return [lo, (t - T[lo]) / (T[lo + 1] - T[lo])];
  }
  //! Points of a per-frame flat array (dim numbers each) at time t, linearly interpolated.
  function pointsAt(frames, t) {
    if (!frames || !frames.length) return [];
    const [k, w] = bracket(t), a = frames[k], b = frames[Math.min(k + 1, N - 1)], d = D.dim, out = [];
    for (let i = 0; i + d <= a.length; i += d) {
      const p = [];
      for (let c = 0; c < d; ++c) p.push(a[i + c] + w * (b[i + c] - a[i + c]));
      out.push(p);
    }
    return out;
  }
  function valuesAt(frames, t) {
    if (!frames || !frames.length) return [];
    const [k, w] = bracket(t), a = frames[k], b = frames[Math.min(k + 1, N - 1)];
    return a.map((v, i) => (v === null || b[i] === null ? v : v + w * (b[i] - v)));
  }
  function seriesAt(s, t) { const [k, w] = bracket(t), a = s.v[k], b = s.v[Math.min(k + 1, N - 1)]; return a + w * (b - a); }

  // ---- projections -------------------------------------------------------------------------------------------
  const canvas = $("herd-map"), ctx = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height;
  const ext = D.extent;  // {lo: [x, y, z], hi: [x, y, z]}
  let mode = D.dim === 3 ? "3d" : "map";
  let yaw = -0.6, pitch = 0.5;
  const images = {};
  for (const v of D.views) images[v.name] = $("herd-img-" + v.name);  // <img> in the page: they delay "load"

  //! The world-to-canvas transform of the current mode: p -> [x, y, depth].
  function projector() {
    if (mode === "3d") {
      const c = [0, 1, 2].map((k) => 0.5 * (ext.lo[k] + ext.hi[k]));
      const r = 0.5 * Math.hypot(ext.hi[0] - ext.lo[0], ext.hi[1] - ext.lo[1], ext.hi[2] - ext.lo[2]) || 1;
      const s = 0.95 * Math.min(W, H) / (2 * r), cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
      const f = (p) => {
        const dx = p[0] - c[0], dy = p[1] - c[1], dz = (p[2] || 0) - c[2];
        const x = cy * dx - sy * dy, d = sy * dx + cy * dy;
        return [W / 2 + s * x, H / 2 - s * (cp * dz - sp * d), sp * dz + cp * d];
      };
      f.scale = s;
      return f;
    }
    const v = D.views.find((q) => q.name === mode) || { axes: [0, 1] };
    const [au, av] = v.axes;
    const s = Math.min(W / (ext.hi[au] - ext.lo[au]), H / (ext.hi[av] - ext.lo[av]));
    const ox = (W - s * (ext.hi[au] - ext.lo[au])) / 2, oy = (H - s * (ext.hi[av] - ext.lo[av])) / 2;
    const f = (p) => [ox + s * ((p[au] || 0) - ext.lo[au]), oy + s * (ext.hi[av] - (p[av] || 0)), 0];
    f.scale = s;
    f.view = v;
    return f;
  }

  // ---- drawing -----------------------------------------------------------------------------------------------
  function polyline(P, pts, color, width, alpha) {
    if (pts.length < 2) return;
    ctx.save();
    ctx.globalAlpha = alpha;
    ctx.strokeStyle = color;
    ctx.lineWidth = width;
    ctx.lineJoin = ctx.lineCap = "round";
    ctx.beginPath();
    pts.forEach((p, i) => { const q = P(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
    ctx.stroke();
    ctx.restore();
  }
  function disc(q, r, fill, stroke) {
    ctx.beginPath();
    ctx.arc(q[0], q[1], r, 0, 2 * Math.PI);
    ctx.fillStyle = fill;
    ctx.fill();
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1; ctx.stroke(); }
  }
  function diamond(q, r, color) {
    ctx.beginPath();
    ctx.moveTo(q[0], q[1] - r); ctx.lineTo(q[0] + r, q[1]); ctx.lineTo(q[0], q[1] + r); ctx.lineTo(q[0] - r, q[1]);
    ctx.closePath();
    ctx.strokeStyle = color; ctx.lineWidth = 2; ctx.stroke();
  }
  function cross(q, r, color) {
    ctx.beginPath();
    ctx.moveTo(q[0] - r, q[1] - r); ctx.lineTo(q[0] + r, q[1] + r); ctx.moveTo(q[0] + r, q[1] - r); ctx.lineTo(q[0] - r, q[1] + r);
    ctx.strokeStyle = color; ctx.lineWidth = 2.5; ctx.stroke();
  }
  function drawMap(P) {
    ctx.fillStyle = C.outside;
    ctx.fillRect(0, 0, W, H);
    if (mode === "3d") { drawVoxels(P); return; }
    const v = P.view, im = v && images[v.name];
    if (!v || !im || !im.complete || !im.naturalWidth) return;
    const a = P([v.u0, v.v0 + v.nv * v.res].reduce((o, x, i) => { o[v.axes[i]] = x; return o; }, [0, 0, 0]));
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(im, a[0], a[1], v.nu * v.res * P.scale, v.nv * v.res * P.scale);
  }
  let voxelOrder = null, voxelKey = "";
  function drawVoxels(P) {
    ctx.fillStyle = C.background;
    ctx.fillRect(0, 0, W, H);
    const V = D.voxels;
    if (!V || !V.ijk.length) return;
    const n = V.ijk.length / 3, key = yaw + "," + pitch;
    const centre = (i) => [0, 1, 2].map((c) => V.origin[c] + (V.ijk[3 * i + c] + 0.5) * V.res);
    if (voxelKey !== key) {  // back to front, sorted again only when the view turns
      const depth = new Float64Array(n);
      for (let i = 0; i < n; ++i) depth[i] = P(centre(i))[2];
      voxelOrder = Array.from({ length: n }, (_, i) => i).sort((a, b) => depth[a] - depth[b]);
      voxelKey = key;
    }
    const side = Math.max(1.5, V.res * P.scale * V.stride), zr = (ext.hi[2] - ext.lo[2]) || 1;
    for (const i of voxelOrder) {
      const p = centre(i), q = P(p), h = Math.min(1, Math.max(0, (p[2] - ext.lo[2]) / zr));
      const g = Math.round(70 + 110 * h);
      ctx.fillStyle = "rgba(" + g + "," + g + "," + (g + 20) + ",0.55)";
      ctx.fillRect(q[0] - side / 2, q[1] - side / 2, side, side);
    }
  }
  function drawRoute(P) {
    if (D.route.length && D.corridor > 0) {
      const w = Math.max(1, 2 * D.corridor * P.scale);
      polyline(P, D.route, C.corridor, w, 0.35);
    }
    polyline(P, D.route, C.route, 2, 1);
    if (D.final_route.length) polyline(P, D.final_route, C.route, 1.5, 0.6);
    const g = P(D.goal);
    ctx.beginPath();
    ctx.arc(g[0], g[1], Math.max(3, D.tolerance * P.scale), 0, 2 * Math.PI);
    ctx.strokeStyle = C.goal; ctx.lineWidth = 2; ctx.stroke();
  }
  function trailOf(frames, t, j) {
    const [k] = bracket(t), d = D.dim, out = [];
    for (let i = 0; i <= k; ++i) out.push(frames[i].slice(j * d, j * d + d));
    return out;
  }
  function drawFrame(t) {
    const P = projector();
    drawMap(P);
    drawRoute(P);
    for (const e of D.replans) if (e.t <= t) diamond(P(e.p), 6, C.route);
    const herd = pointsAt(D.herd, t), herders = pointsAt(D.herders, t), off = pointsAt(D.offset, t);
    if (D.herd.length) polyline(P, D.herd.map((f) => centroidOf(f)).slice(0, bracket(t)[0] + 1), C.sheepPath, 1.5, 1);
    herders.forEach((_, j) => polyline(P, trailOf(D.herders, t, j), C.herders, 1, 0.45));
    const rh = Math.max(3, D.body.herd * P.scale), rd = Math.max(3.5, D.body.herders * P.scale);
    herders.forEach((p) => disc(P(p), rd, C.herders));
    herd.forEach((p) => disc(P(p), rh, C.herd));
    off.forEach((p) => { const q = P(p); cross(q, 4, C.offset); });
    if (D.moving) pointsAt(D.moving, t).forEach((p, i) => {  // moving obstacles: translucent discs of their radius
      ctx.save(); ctx.globalAlpha = 0.5;
      disc(P(p), Math.max(2, D.body.moving[i] * P.scale), C.moving, C.ink);
      ctx.restore();
    });
    for (const e of D.collisions) if (e.t <= t) cross(P(e.p), 7, C.route);
    return P;
  }
  function centroidOf(f) {
    const d = D.dim, n = f.length / d, c = new Array(d).fill(0);
    for (let i = 0; i < f.length; ++i) c[i % d] += f[i] / n;
    return c;
  }

  // ---- time series -------------------------------------------------------------------------------------------
  const chart = $("herd-chart"), cc = chart.getContext("2d");
  function drawChart(t) {
    const S = D.series, w = chart.width, h = chart.height, left = 150, right = 12;
    cc.fillStyle = C.background; cc.fillRect(0, 0, w, h);
    if (!S.length || N < 2) return;
    const rowH = h / S.length, X = (x) => left + (w - left - right) * (x - t0) / (t1 - t0 || 1);
    S.forEach((s, r) => {
      const vals = s.v.filter((v) => v !== null && isFinite(v));
      const lo = Math.min(0, ...vals), hi = Math.max(...vals, lo + 1e-9), y0 = r * rowH + 6, y1 = (r + 1) * rowH - 6;
      const Y = (v) => y1 - (y1 - y0) * (v - lo) / (hi - lo);
      cc.strokeStyle = C.grid; cc.lineWidth = 1; cc.strokeRect(left, y0, w - left - right, y1 - y0);
      cc.fillStyle = C.ink; cc.font = "11px sans-serif";
      cc.fillText(s.name + " [m]", 4, y0 + 12);
      cc.fillText("max " + hi.toFixed(3) + "  now " + seriesAt(s, t).toFixed(3), 4, y0 + 26);
      cc.beginPath(); cc.strokeStyle = s.color; cc.lineWidth = 1.5;
      s.v.forEach((v, i) => { if (i) cc.lineTo(X(T[i]), Y(v)); else cc.moveTo(X(T[i]), Y(v)); });
      cc.stroke();
    });
    cc.strokeStyle = C.ink; cc.lineWidth = 1;
    cc.beginPath(); cc.moveTo(X(t) + 0.5, 0); cc.lineTo(X(t) + 0.5, h); cc.stroke();
    chart.onclick = (e) => { const r = chart.getBoundingClientRect(); seek(t0 + (t1 - t0) * (e.clientX - r.left - left) / (w - left - right)); };
  }

  // ---- state, controls, hover --------------------------------------------------------------------------------
  let now = t0, playing = false, lastTick = 0, lastP = null;
  function state(t) {
    if (t === undefined) t = now;
    const P = lastP || projector(), r = canvas.getBoundingClientRect();
    const page = (p) => { const q = P(p); return [r.left + window.scrollX + q[0], r.top + window.scrollY + q[1]]; };
    const herd = pointsAt(D.herd, t), herders = pointsAt(D.herders, t), offset = pointsAt(D.offset, t);
    return { t, mode, herd, herders, offset, px: { herd: herd.map(page), herders: herders.map(page), offset: offset.map(page) } };
  }
  function show(t) {
    now = Math.min(t1, Math.max(t0, t));
    lastP = drawFrame(now);
    drawChart(now);
    $("herd-time").textContent = "t = " + now.toFixed(2) + " s / " + t1.toFixed(2) + " s";
    $("herd-slider").value = String(now);
    $("herd-state").textContent = JSON.stringify(state(now));
  }
  function seek(t) { playing = false; $("herd-play").textContent = "play"; show(t); }
  function frameStep(dir) { const [k, w] = bracket(now); seek(T[Math.max(0, Math.min(N - 1, dir > 0 ? k + 1 : (w > 0 ? k : k - 1)))]); }
  function tick(ms) {
    if (!playing) return;
    const dt = lastTick ? (ms - lastTick) / 1000 : 0;
    lastTick = ms;
    show(now + dt * Number($("herd-speed").value));
    if (now >= t1) { playing = false; $("herd-play").textContent = "play"; return; }
    requestAnimationFrame(tick);
  }
  function play() {
    if (playing) { seek(now); return; }
    if (now >= t1) now = t0;
    playing = true; lastTick = 0; $("herd-play").textContent = "pause";
    requestAnimationFrame(tick);
  }
  function fromHash() {
    const m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(location.hash);
    if (m && isFinite(Number(m[1]))) seek(Number(m[1]));
  }
  function hover(e) {
    const r = canvas.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top, P = lastP;
    let best = null;
    const look = (pts, who, clr) => pts.forEach((p, j) => {
      const q = P(p), d = Math.hypot(q[0] - x, q[1] - y);
      if (d < 10 && (!best || d < best.d)) best = { d, who, j, p, c: clr.length ? clr[j] : null };
    });
    look(pointsAt(D.herd, now), "sheep", valuesAt(D.clearance.herd, now));
    look(pointsAt(D.herders, now), "herder", valuesAt(D.clearance.herders, now));
    const tip = $("herd-tip");
    if (!best) { tip.style.display = "none"; return; }
    tip.textContent = best.who + " " + best.j + " at (" + best.p.map((v) => v.toFixed(2)).join(", ") + ")" +
      (best.c === null || best.c === undefined ? "" : ", clearance " + best.c.toFixed(2) + " m");
    tip.style.display = "block";
    tip.style.left = (e.pageX + 12) + "px";
    tip.style.top = (e.pageY + 12) + "px";
  }
  function setupRotation() {
    let drag = null;
    canvas.addEventListener("mousedown", (e) => { if (mode === "3d") drag = [e.clientX, e.clientY, yaw, pitch]; });
    window.addEventListener("mouseup", () => { drag = null; });
    window.addEventListener("mousemove", (e) => {
      if (!drag) return;
      yaw = drag[2] + (e.clientX - drag[0]) * 0.01;
      pitch = Math.max(-1.5, Math.min(1.5, drag[3] + (e.clientY - drag[1]) * 0.01));
      show(now);
    });
  }
  function setup() {
    const s = $("herd-slider");
    s.min = String(t0); s.max = String(t1); s.step = "any";
    s.addEventListener("input", () => seek(Number(s.value)));
    $("herd-play").onclick = play;
    $("herd-back").onclick = () => frameStep(-1);
    $("herd-fwd").onclick = () => frameStep(1);
    $("herd-link").onclick = () => { location.hash = "t=" + now.toFixed(2); };
    $("herd-mode").onchange = (e) => { mode = e.target.value; show(now); };
    const modes = $("herd-mode");
    (D.dim === 3 ? ["3d"] : []).concat(D.views.map((v) => v.name)).forEach((m) => {
      const o = document.createElement("option"); o.value = m; o.textContent = m === "3d" ? "3-D (drag to turn)" : m + " view"; modes.appendChild(o);
    });
    modes.value = mode;
    canvas.addEventListener("mousemove", hover);
    canvas.addEventListener("mouseleave", () => { $("herd-tip").style.display = "none"; });
    window.addEventListener("keydown", (e) => {
      if (e.target.tagName === "SELECT") return;
      if (e.key === " ") { e.preventDefault(); play(); } else if (e.key === "ArrowRight") frameStep(1); else if (e.key === "ArrowLeft") frameStep(-1);
    });
    window.addEventListener("hashchange", fromHash);
    setupRotation();
    window.addEventListener("load", () => show(now));
  }

  window.herdView = { state, seek, play, times: T, errors };
  setup();
  show(t0);
  fromHash();
})();
