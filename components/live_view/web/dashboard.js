// The fusion live view's dashboard: a Foxglove WebSocket client (foxglove.websocket.v1) of the
// live_view component's JSON channels /live/dashboard (state, ~10 Hz), /live/tracks (the paths,
// decimated by the server) and /live/client (this page's own sent/dropped figures). No library,
// no network beyond the vehicle: the page is served by the live_view itself.
"use strict";
(function () {
  const COLORS = ["#58a6ff", "#f0883e", "#a371f7", "#3fb950", "#ff7b72", "#e3b341", "#39c5cf",
                  "#db61a2"];
  const wanted = { "/live/dashboard": 1, "/live/tracks": 2, "/live/client": 3 };
  const view = { state: null, paths: {}, truth: [], client: null, colors: {} };
  const counts = { messages: 0, dashboard: 0, tracks: 0, lastMessageMs: 0 };
  let serverName = "", dirty = true, socket = null;
  const $ = (id) => document.getElementById(id);
  const statusEl = $("status");
  const textDecoder = new TextDecoder();

  function connect() {
    const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/" +
                location.search;
    socket = new WebSocket(url, ["foxglove.websocket.v1"]);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => setState("connected", "connected");
    socket.onclose = (e) => {
      setState("closed", "disconnected (" + (e.reason || e.code) + "), retrying…");
      setTimeout(connect, 2000);
    };
    socket.onerror = () => setState("error", "cannot reach the live view");
    socket.onmessage = (e) => (typeof e.data === "string" ? onText(e.data) : onBinary(e.data));
  }

  function onText(text) {
    let m;
    try { m = JSON.parse(text); } catch (err) { return; }
    if (m.op === "serverInfo") {
      serverName = m.name || "";
      if (m.metadata && m.metadata.vehicle) $("vehicle").textContent = m.metadata.vehicle;
    } else if (m.op === "advertise") {
      const subs = [];
      for (const c of m.channels) if (wanted[c.topic]) subs.push({ id: wanted[c.topic], channelId: c.id });
      socket.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
    } else if (m.op === "status") {
      addWarning({ seq: "s" + Date.now(), t_s: null, source: "server", text: m.message, level: m.level });
    }
  }

  function onBinary(buf) {
    const dv = new DataView(buf);
    if (dv.getUint8(0) !== 1) return;  // 2: time (the data time comes with the state too)
    const sub = dv.getUint32(1, true);
    let payload;
    try { payload = JSON.parse(textDecoder.decode(new Uint8Array(buf, 13))); } catch (err) { return; }
    counts.messages++;
    counts.lastMessageMs = Date.now();
    if (sub === 1) { counts.dashboard++; onState(payload); }
    else if (sub === 2) { counts.tracks++; view.paths = payload.paths || {}; view.truth = payload.truth || []; }
    else if (sub === 3) view.client = payload;
    dirty = true;
  }

  const seenWarnings = new Set();
  function addWarning(w) {
    if (seenWarnings.has(w.seq)) return;
    seenWarnings.add(w.seq);
    const li = document.createElement("li");
    li.className = w.level === 2 ? "bad" : "warn";
    li.textContent = (w.t_s != null ? "t = " + w.t_s.toFixed(1) + " s · " : "") + w.source + ": " + w.text;
    const ol = $("warnings");
    ol.insertBefore(li, ol.firstChild);
    while (ol.children.length > 200) ol.removeChild(ol.lastChild);
  }

  function onState(s) {
    view.state = s;
    for (const w of s.warnings || []) addWarning(w);
    // Between two /live/tracks messages the newest points are appended (bounded).
    for (const e of s.estimators || []) {
      if (e.e_m == null) continue;
      const p = view.paths[e.name] || (view.paths[e.name] = []);
      const last = p[p.length - 1];
      if (!last || last[0] !== e.e_m || last[1] !== e.n_m) p.push([e.e_m, e.n_m]);
      if (p.length > 20000) p.splice(0, p.length - 20000);
    }
  }

  function setState(state, text) { statusEl.dataset.state = state; statusEl.textContent = text; }

  function colorOf(name) {
    if (!view.colors[name]) view.colors[name] = COLORS[Object.keys(view.colors).length % COLORS.length];
    return view.colors[name];
  }

  function fmt(v, d) { return v == null || !isFinite(v) ? "–" : Number(v).toFixed(d); }

  function renderStatus() {
    const s = view.state, c = view.client;
    statusEl.dataset.messages = counts.messages;
    statusEl.dataset.dashboard = counts.dashboard;
    statusEl.dataset.tracks = counts.tracks;
    statusEl.dataset.dropped = c ? c.dropped : 0;
    if (!socket || socket.readyState !== 1) return;
    const silent = counts.lastMessageMs && Date.now() - counts.lastMessageMs > 3000;
    const behind = c && c.dropped > 0 && c.queued_messages > 10;
    let text = "data t = " + (s && s.data_time_s != null ? s.data_time_s.toFixed(1) + " s" : "–") +
               " · " + counts.messages + " messages";
    if (c) text += " · this page: " + c.dropped + " dropped, " + c.queued_messages + " queued";
    if (s && s.server) text += " · " + s.server.clients + " client(s)";
    if (silent) text += " · no data for " + ((Date.now() - counts.lastMessageMs) / 1000).toFixed(0) + " s";
    if (behind) text += " · BEHIND: the server is dropping messages for this page";
    setState(silent ? "stale" : behind ? "behind" : "live", text);
  }

  function renderTables() {
    const s = view.state;
    if (!s) return;
    const est = $("estimators").tBodies[0];
    est.innerHTML = "";
    for (const e of s.estimators) {
      const tr = est.insertRow();
      const cls = e.fusion === "isolated" || e.fusion === "dead" ? "bad"
                : e.fusion === "probation" || e.state !== "estimating" ? "warn" : "ok";
      tr.innerHTML = "<td><i style='color:" + colorOf(e.name) + "'>■</i> </td><td></td><td></td><td></td><td></td><td></td>";
      tr.cells[0].append(e.name);
      tr.cells[1].textContent = e.state;
      tr.cells[1].className = e.state === "estimating" ? "ok" : "warn";
      tr.cells[2].textContent = e.fusion || "";
      tr.cells[2].className = cls;
      tr.cells[2].title = e.fusion_detail || "";
      tr.cells[3].textContent = fmt(e.sigma_e_m, 2) + " / " + fmt(e.sigma_n_m, 2);
      tr.cells[4].textContent = fmt(e.lag_s, 2);
      tr.cells[5].textContent = e.resets == null ? "–" : e.resets + " / " + e.recentred +
        (e.last_reset_s != null ? " (t " + e.last_reset_s.toFixed(0) + ")" : "");
    }
    const aid = $("aiding").tBodies[0];
    aid.innerHTML = "";
    for (const a of s.aiding) {
      const tr = aid.insertRow();
      for (let i = 0; i < 6; i++) tr.insertCell();
      tr.cells[0].textContent = a.instance;
      tr.cells[1].textContent = a.source;
      tr.cells[1].title = a.detail;
      tr.cells[2].textContent = fmt(a.nis, 2);
      tr.cells[2].className = a.accepted ? "ok" : "bad";
      const gate = a.gate || 1, frac = Math.min(1, (a.nis || 0) / (2 * gate));
      tr.cells[3].innerHTML = "<div class='bar'><b" + (a.accepted ? "" : " class='over'") +
        " style='width:" + (frac * 100).toFixed(0) + "%'></b><u style='left:50%'></u></div>";
      tr.cells[4].textContent = a.gate == null ? "–" : fmt(a.gate, 1) + " (" + a.dof + ")";
      tr.cells[5].textContent = a.accepted_seen + " / " + a.rejected_seen;
    }
    const health = $("health");
    const open = new Set([...health.querySelectorAll("details[open]")].map((d) => d.dataset.name));
    health.innerHTML = "";
    for (const h of s.health) {
      const d = document.createElement("details");
      d.dataset.name = h.instance;
      d.className = h.status === 2 ? "bad" : h.status === 1 ? "warn" : "";
      if (open.has(h.instance)) d.open = true;
      const sum = document.createElement("summary");
      sum.textContent = h.instance + " (" + h.type + ")" + (h.message ? ": " + h.message : "");
      d.append(sum);
      const dl = document.createElement("dl");
      for (const [k, v] of Object.entries(h.counters)) {
        const dt = document.createElement("dt"), dd = document.createElement("dd");
        dt.textContent = k; dd.textContent = v; dl.append(dt, dd);
      }
      d.append(dl);
      health.append(d);
    }
  }

  function renderMap() {
    const canvas = $("map"), ctx = canvas.getContext("2d");
    const W = canvas.width, H = canvas.height;
    ctx.fillStyle = "#0b0e11";
    ctx.fillRect(0, 0, W, H);
    const pts = [];
    for (const p of Object.values(view.paths)) for (const q of p) pts.push(q);
    for (const q of view.truth) pts.push(q);
    if (!pts.length) {
      ctx.fillStyle = "#8a93a0";
      ctx.fillText("waiting for estimates…", 20, 30);
      return;
    }
    let minE = Infinity, maxE = -Infinity, minN = Infinity, maxN = -Infinity;
    for (const [e, n] of pts) { minE = Math.min(minE, e); maxE = Math.max(maxE, e); minN = Math.min(minN, n); maxN = Math.max(maxN, n); }
    const span = Math.max(maxE - minE, maxN - minN, 20) * 1.1;
    const scale = Math.min(W, H) / span, cE = (minE + maxE) / 2, cN = (minN + maxN) / 2;
    const X = (e) => W / 2 + (e - cE) * scale, Y = (n) => H / 2 - (n - cN) * scale;
    // Grid every 1, 2 or 5 x 10^k m.
    const raw = span / 8, pow = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * pow).find((s) => s >= raw);
    ctx.strokeStyle = "#1d232a"; ctx.fillStyle = "#5b6470"; ctx.lineWidth = 1;
    ctx.font = "11px system-ui";
    for (let e = Math.ceil((cE - W / 2 / scale) / step) * step; X(e) < W; e += step) {
      ctx.beginPath(); ctx.moveTo(X(e), 0); ctx.lineTo(X(e), H); ctx.stroke(); ctx.fillText(e.toFixed(0) + " E", X(e) + 2, H - 4);
    }
    for (let n = Math.ceil((cN - H / 2 / scale) / step) * step; Y(n) > 0; n += step) {
      ctx.beginPath(); ctx.moveTo(0, Y(n)); ctx.lineTo(W, Y(n)); ctx.stroke(); ctx.fillText(n.toFixed(0) + " N", 2, Y(n) - 2);
    }
    const line = (p, color, width, dash) => {
      if (p.length < 2) return;
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []);
      ctx.beginPath(); ctx.moveTo(X(p[0][0]), Y(p[0][1]));
      for (let i = 1; i < p.length; i++) ctx.lineTo(X(p[i][0]), Y(p[i][1]));
      ctx.stroke(); ctx.setLineDash([]);
    };
    line(view.truth, "#e6e9ee", 1, [4, 3]);
    const s = view.state;
    if (s && s.truth) {
      ctx.fillStyle = "#e6e9ee";
      ctx.fillRect(X(s.truth.e_m) - 3, Y(s.truth.n_m) - 3, 6, 6);
    }
    const legend = [["#e6e9ee", "truth"]];
    for (const [name, p] of Object.entries(view.paths)) { line(p, colorOf(name), 1.5); legend.push([colorOf(name), name]); }
    for (const e of (s && s.estimators) || []) {
      if (e.e_m == null) continue;
      const c = colorOf(e.name);
      ctx.strokeStyle = c; ctx.fillStyle = c; ctx.lineWidth = 1.5;
      if (e.ellipse && e.ellipse.major_m != null) {
        ctx.beginPath();
        ctx.ellipse(X(e.e_m), Y(e.n_m), Math.max(1, e.ellipse.major_m * scale),
                    Math.max(1, e.ellipse.minor_m * scale), -e.ellipse.angle_rad, 0, 2 * Math.PI);
        ctx.stroke();
      }
      ctx.beginPath(); ctx.arc(X(e.e_m), Y(e.n_m), 3, 0, 2 * Math.PI); ctx.fill();
    }
    $("legend").innerHTML = "";
    for (const [c, n] of legend) {
      const sp = document.createElement("span");
      sp.innerHTML = "<i style='background:" + c + "'></i>";
      sp.append(n);
      $("legend").append(sp);
    }
    $("legend").append("grid " + step + " m · ellipses " + ((s && s.estimators[0] && s.estimators[0].ellipse) ? s.estimators[0].ellipse.k_sigma : 2) + "σ");
  }

  function frame() {
    renderStatus();
    if (dirty) { dirty = false; renderMap(); renderTables(); }
  }
  setInterval(frame, 50);  // 20 Hz at most, and only when something came
  connect();
  window.fusionLiveView = { counts, view, serverName: () => serverName };
})();
