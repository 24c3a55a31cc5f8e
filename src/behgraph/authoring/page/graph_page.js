// The graph page: pan and zoom the SVG, hover a node for its ports and parameters; with a
// recording embedded (data.replay), a player over its cycles. No network, no library.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("behgraph-data").textContent);
  const replay = data.replay || null;
  if (replay) {  // a port stored as an index shares that earlier port's history
    replay.values = replay.values.map(function (v) {
      return typeof v === "number" ? replay.values[v] : v;
    });
  }
  const canvas = document.getElementById("canvas");
  const panel = document.getElementById("panel");
  const svg = canvas.querySelector("svg");
  const box = svg.viewBox.baseVal;
  const home = { x: box.x, y: box.y, width: box.width, height: box.height };
  let cycle = 0;
  let shown = null;

  function toSvg(event) {
    const rect = svg.getBoundingClientRect();
    const scale = Math.max(box.width / rect.width, box.height / rect.height);
    const offsetX = (rect.width * scale - box.width) / 2;
    const offsetY = (rect.height * scale - box.height) / 2;
    return { x: box.x - offsetX + (event.clientX - rect.left) * scale,
             y: box.y - offsetY + (event.clientY - rect.top) * scale, scale: scale };
  }
  function zoomAt(point, factor) {
    box.x = point.x - (point.x - box.x) * factor;
    box.y = point.y - (point.y - box.y) * factor;
    box.width *= factor;
    box.height *= factor;
  }
  function centre() { return { x: box.x + box.width / 2, y: box.y + box.height / 2 }; }
  canvas.addEventListener("wheel", function (event) {
    event.preventDefault();
    zoomAt(toSvg(event), event.deltaY < 0 ? 1 / 1.15 : 1.15);
  }, { passive: false });

  let drag = null;
  canvas.addEventListener("pointerdown", function (event) {
    drag = { x: event.clientX, y: event.clientY, scale: toSvg(event).scale };
    canvas.classList.add("dragging");
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", function (event) {
    if (!drag) return;
    box.x -= (event.clientX - drag.x) * drag.scale;
    box.y -= (event.clientY - drag.y) * drag.scale;
    drag.x = event.clientX;
    drag.y = event.clientY;
  });
  function endDrag() { drag = null; canvas.classList.remove("dragging"); }
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  document.addEventListener("keydown", function (event) {
    if (event.target && event.target.tagName === "INPUT") return;
    if (event.key === "0") Object.assign(box, home);
    if (event.key === "+" || event.key === "=") zoomAt(centre(), 1 / 1.25);
    if (event.key === "-") zoomAt(centre(), 1.25);
    if (replay && event.key === "ArrowRight") setCycle(cycle + 1);
    if (replay && event.key === "ArrowLeft") setCycle(cycle - 1);
  });

  function element(tag, text, className) {
    const node = document.createElement(tag);
    if (text !== undefined) node.textContent = text;
    if (className) node.className = className;
    return node;
  }
  function row(table, cells, lastClass) {
    const tr = table.insertRow();
    cells.forEach(function (cell, i) {
      const td = tr.insertCell();
      td.textContent = cell;
      if (lastClass && i === cells.length - 1) td.className = lastClass;
    });
  }

  // --- the recording: values and winners as lists of changes [[cycle, value], ...]
  function find(changes, c) {  // the index of the change in force at cycle c, or -1
    if (!changes || !changes.length || changes[0][0] > c) return -1;
    let lo = 0, hi = changes.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (changes[mid][0] <= c) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function at(changes, c) {
    const i = find(changes, c);
    return i < 0 ? undefined : changes[i][1];
  }
  function portValue(index, c) { return at(replay.values[index], c); }
  function describePort(index, c) {  // this cycle's message, else the latest one before it
    const changes = replay.values[index];
    const i = find(changes, c);
    if (i < 0) return "not recorded";
    if (changes[i][1] !== null) return JSON.stringify(changes[i][1]);
    if (i === 0) return "no message yet";
    return "no message (latest " + JSON.stringify(changes[i - 1][1]) + " in cycle " +
      (changes[i][0] - 1) + ")";
  }

  function show(id) {
    shown = id;
    const info = data.nodes[id];
    panel.replaceChildren();
    panel.appendChild(element("h2", info.label));
    let what = info.kind + " · level " + info.level;
    if (info.type) what += " · " + info.type + " (" + info.impl + ")";
    if (info.divisor > 1) what += " · every " + info.divisor + " cycles";
    if (info.timeout) what += " · holds " + info.timeout;
    panel.appendChild(element("div", what, "muted"));
    const live = replay && replay.nodes[id];
    if (live) panel.appendChild(element("div", "cycle " + cycle + " (t = " +
      (cycle / replay.rate_hz).toFixed(3) + " s)", "muted"));
    if (info.ports.length) {
      const ports = element("table");
      info.ports.forEach(function (p) {
        const cells = [p.class, p.name, p.type];
        const sources = live && live.ports[p.key];
        if (sources) {  // one port: its value; an array: one line per element, by path
          cells.push(sources.length === 1 ? describePort(sources[0], cycle) :
            sources.map(function (i) {
              return replay.ports[i] + " = " + describePort(i, cycle);
            }).join("\n"));
        }
        row(ports, cells, live ? "value" : "");
      });
      panel.appendChild(ports);
    }
    if (live && live.arbiters.length) {
      const won = element("table");
      live.arbiters.forEach(function (path) {
        const w = at(replay.winners[path], cycle);
        row(won, [path, "won by", w === undefined ? "not recorded" : (w === null ? "none" : w)],
          "value");
      });
      panel.appendChild(won);
    }
    const names = Object.keys(info.params);
    if (names.length) {
      const params = element("table");
      names.forEach(function (name) { row(params, [name, "=", info.params[name]]); });
      panel.appendChild(params);
    }
    if (info.source) panel.appendChild(element("div", info.source, "muted"));
    panel.style.display = "block";
    highlight(id);
  }
  function highlight(id) {
    const near = new Set([id]);
    Object.entries(data.edges).forEach(function ([edge, ends]) {
      const touches = ends[0] === id || ends[1] === id;
      if (touches) { near.add(ends[0]); near.add(ends[1]); }
      const g = document.getElementById(edge);
      if (g) g.classList.toggle("dim", !touches);
    });
    Object.keys(data.nodes).forEach(function (node) {
      const g = document.getElementById(node);
      if (g) g.classList.toggle("dim", !near.has(node));
    });
  }
  function hide() {
    shown = null;
    panel.style.display = "none";
    svg.querySelectorAll("g.dim").forEach(function (g) { g.classList.remove("dim"); });
  }
  Object.keys(data.nodes).forEach(function (id) {
    const g = document.getElementById(id);
    if (!g) return;
    g.addEventListener("mouseenter", function () { show(id); });
    g.addEventListener("mouseleave", hide);
  });

  // --- the player
  function paintEdges(c) {
    Object.entries(replay.edges).forEach(function ([id, sources]) {
      const g = document.getElementById(id);
      if (!g) return;
      let carried = 0;
      sources.forEach(function (i) {
        const v = portValue(i, c);
        if (v !== null && v !== undefined) carried += 1;
      });
      g.classList.toggle("carried", carried > 0);
      g.dataset.carried = String(carried);
    });
  }
  // Priority modules light the slot that won. Suppressors and inhibitors (S, I circles):
  // data-winners lists each element's winner (suppressor / inhibitor, subsumed, held, none);
  // the circle is lit (class won) where the controlling input won, grey where its timeout
  // holds the subsumed input off, pale where the subsumed input passed; a badge under the
  // circle names the elements the controlling input won (or, for one element, the winner).
  function paintArbiters(c) {
    Object.entries(replay.nodes).forEach(function ([id, live]) {
      if (!live.arbiters.length) return;
      const g = document.getElementById(id);
      if (!g) return;
      const slots = Array.from(g.querySelectorAll("g.slot"));
      const wonBy = slots.map(function () { return []; });
      const names = data.nodes[id].slots;
      const winners = [], heldBy = [];
      let any = false;
      live.arbiters.forEach(function (path, element) {
        const w = at(replay.winners[path], c);
        winners.push(w === undefined ? "unrecorded" : (w === null ? "none" : w));
        if (w === "held") heldBy.push(element);
        const slot = names.indexOf(w);
        if (slot >= 0) { any = true; if (wonBy[slot]) wonBy[slot].push(element); }
      });
      slots.forEach(function (slot, k) {
        slot.classList.toggle("won", wonBy[k].length > 0);
        slot.dataset.won = wonBy[k].join(",");
      });
      g.dataset.winners = winners.join(",");
      g.dataset.held = heldBy.join(",");
      if (g.dataset.kind === "priority") {
        g.classList.toggle("arbiter-idle", !any);
        return;
      }
      const controlling = wonBy.length ? wonBy[0] : [];
      g.classList.toggle("won", controlling.length > 0);
      g.classList.toggle("held", heldBy.length > 0 && controlling.length === 0);
      g.classList.toggle("passing", any && controlling.length === 0 && heldBy.length === 0);
      g.classList.toggle("arbiter-idle", !any && heldBy.length === 0);
      badge(g, winners.length === 1 ? (winners[0] === "none" ? "" : winners[0]) :
        (controlling.length ? names[0] + " " + controlling.join(",") : "") +
        (heldBy.length ? (controlling.length ? " · " : "") + "held " + heldBy.join(",") : ""));
    });
  }
  function badge(g, text) {  // the winner's text under an S / I circle
    let label = g.querySelector("text.winner");
    if (!label) {
      const circle = g.querySelector("circle.frame");
      if (!circle) return;
      label = document.createElementNS("http://www.w3.org/2000/svg", "text");
      label.setAttribute("class", "winner");
      label.setAttribute("x", circle.getAttribute("cx"));
      label.setAttribute("y", String(Number(circle.getAttribute("cy")) +
        Number(circle.getAttribute("r")) + 11));
      label.setAttribute("text-anchor", "middle");
      g.appendChild(label);
    }
    label.textContent = text;
  }
  function setCycle(c) {
    cycle = Math.max(0, Math.min(replay.cycles - 1, c | 0));
    slider.value = String(cycle);
    clock.textContent = "cycle " + cycle + " / " + (replay.cycles - 1) + " · t = " +
      (cycle / replay.rate_hz).toFixed(3) + " s";
    svg.dataset.cycle = String(cycle);
    paintEdges(cycle);
    paintArbiters(cycle);
    if (shown) show(shown);
  }
  let slider = null, clock = null, timer = null;
  if (replay) {
    const bar = document.getElementById("player");
    bar.hidden = false;
    slider = document.getElementById("cycle");
    clock = bar.querySelector(".clock");
    const play = document.getElementById("play");
    slider.max = String(replay.cycles - 1);
    slider.addEventListener("input", function () { setCycle(Number(slider.value)); });
    play.addEventListener("click", function () {
      if (timer) { clearInterval(timer); timer = null; play.textContent = "▶ play"; return; }
      play.textContent = "❚❚ pause";
      timer = setInterval(function () {
        if (cycle >= replay.cycles - 1) { clearInterval(timer); timer = null;
          play.textContent = "▶ play"; return; }
        setCycle(cycle + 1);
      }, 1000 / replay.rate_hz);
    });
    svg.classList.add("replaying");
    setCycle(0);
  }
  window.behgraphPage = { setCycle: replay ? setCycle : null };
})();
