/* usvplan run viewer: draws the document of usvplan.view.document with Leaflet.
 * Positions are [north, east]: [lat, lon] in degrees on a geo map, [y, x] in metres
 * otherwise (L.CRS.Simple). Shapes (hulls, ship domains) are built in metres around
 * a position (a local tangent plane on a geo map: hull-sized shapes, error < 0.5 %). */
(function () {
  "use strict";
  var doc = JSON.parse(document.getElementById("usv-data").textContent);
  var geo = doc.mode === "geo";
  var M_PER_DEG = 111320.0;
  var opts = {preferCanvas: true, zoomSnap: 0.25, zoomDelta: 0.5};
  if (!geo) { opts.crs = L.CRS.Simple; opts.minZoom = -24; opts.maxZoom = 24; }
  var map = L.map("map", opts);
  var renderer = L.canvas({padding: 0.3});

  function offset(p, east, north) {
    if (!geo) { return [p[0] + north, p[1] + east]; }
    return [p[0] + north / M_PER_DEG,
            p[1] + east / (M_PER_DEG * Math.cos(p[0] * Math.PI / 180.0))];
  }
  function body(p, psi, fwd, left) {  // a point of the body frame (forward, to port) [m]
    var c = Math.cos(psi), s = Math.sin(psi);
    return offset(p, c * fwd - s * left, s * fwd + c * left);
  }
  function hullShape(p, psi, length, beam) {  // a pointed hull outline
    var h = length / 2, b = beam / 2;
    return [body(p, psi, h, 0), body(p, psi, h / 2, b), body(p, psi, -h, b),
            body(p, psi, -h, -b), body(p, psi, h / 2, -b)];
  }
  function domainShape(p, psi, ax) {  // four quarter-ellipses: fore, aft, starboard, port
    var out = [];
    for (var i = 0; i < 48; i++) {
      var a = 2 * Math.PI * i / 48, c = Math.cos(a), s = Math.sin(a);
      out.push(body(p, psi, (c >= 0 ? ax[0] : ax[1]) * c, (s >= 0 ? ax[3] : ax[2]) * s));
    }
    return out;
  }
  function fmt(v) {
    if (typeof v === "number") {
      if (Number.isInteger(v)) { return String(v); }
      return Math.abs(v) >= 100 ? v.toFixed(0) : v.toFixed(3);
    }
    if (v === null || v === undefined) { return "-"; }
    return String(v);
  }
  function esc(text) {
    return String(text).replace(/[&<>"]/g, function (c) {
      return {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;"}[c];
    });
  }

  // ---- static layers -------------------------------------------------------------
  var groups = {map: L.layerGroup(), paths: L.layerGroup(), track: L.layerGroup(),
                obstacles: L.layerGroup(), domains: L.layerGroup(),
                events: L.layerGroup(), cpa: L.layerGroup(), own: L.layerGroup()};
  if (doc.map) {
    L.imageOverlay(doc.map.image, doc.map.bounds, {opacity: 0.85, className: "usv-map"})
      .addTo(groups.map);
    L.rectangle(doc.map.bounds, {color: "#666", weight: 1, fill: false, renderer: renderer})
      .addTo(groups.map);  // the map's edge: the water inside is as clear as outside
  }
  if (doc.tiles) {
    L.tileLayer(doc.tiles, {attribution: doc.tiles_attribution || "", maxZoom: 19})
      .addTo(map).bringToBack();
  }
  var track = L.polyline(doc.track, {color: "#d62728", weight: 2, opacity: 0.35,
                                     renderer: renderer}).addTo(groups.track);
  doc.paths.forEach(function (p, i) {
    L.polyline(p.points, {color: i === 0 ? "#1f77b4" : "#6baed6", weight: i === 0 ? 2.5 : 1.5,
                          dashArray: i === 0 ? "8 6" : "2 4", renderer: renderer})
      .bindTooltip(p.label).addTo(groups.paths);
  });
  var trail = L.polyline([], {color: "#d62728", weight: 3, renderer: renderer})
    .addTo(groups.track);
  L.circleMarker(doc.start, {radius: 6, color: "#2ca02c", fillOpacity: 0.9, renderer: renderer})
    .bindTooltip("start").addTo(groups.paths);
  L.circleMarker(doc.goal, {radius: 7, color: "#000", fillColor: "#ffd700", fillOpacity: 1,
                            weight: 2, renderer: renderer})
    .bindTooltip("goal", {permanent: true, direction: "right"}).addTo(groups.paths);
  if (doc.goal_tolerance > 0) {
    L.circle(doc.goal, {radius: doc.goal_tolerance, color: "#b8860b", weight: 1,
                        fill: false, renderer: renderer}).addTo(groups.paths);
  }
  var EVENT_COLOURS = {replanned: "#9467bd", replan_failed: "#8c564b",
                       margin_relaxed: "#e377c2", evading: "#ff7f0e", braking: "#bcbd22",
                       backing_off: "#17becf", stuck: "#7f7f7f", collision: "#000"};
  doc.events.forEach(function (e) {
    L.circleMarker(e.pos, {radius: 5, color: EVENT_COLOURS[e.kind] || "#444", weight: 2,
                           fillOpacity: 0.6, renderer: renderer})
      .bindTooltip("t = " + fmt(e.t) + " s: " + esc(e.kind) + "<br>" + esc(e.detail || ""))
      .addTo(groups.events);
  });
  // the five closest approaches (a busy AIS run has one per vessel, most of them far)
  doc.cpa.slice().sort(function (a, b) { return a.gap - b.gap; }).slice(0, 5).forEach(function (c) {
    var name = doc.obstacles[c.obstacle].name;
    L.polyline([c.own, c.other], {color: "#000", weight: 1.5, dashArray: "3 3",
                                  renderer: renderer})
      .bindTooltip("closest approach to " + esc(name) + ": " + fmt(c.gap) + " m at t = " +
                   fmt(c.t) + " s").addTo(groups.cpa);
    L.circleMarker(c.other, {radius: 3, color: "#000", fillOpacity: 1, renderer: renderer})
      .addTo(groups.cpa);
  });

  // ---- moving layers -------------------------------------------------------------
  var own = doc.own;
  var ownDot = L.circleMarker(own.pos[0] || doc.start, {radius: 6, color: "#fff", weight: 2,
    fillColor: "#d62728", fillOpacity: 1, renderer: renderer}).bindTooltip("own vessel");
  var ownDisc = L.circle(own.pos[0] || doc.start, {radius: own.radius || 0, color: "#d62728",
    weight: 1, fillOpacity: 0.4, renderer: renderer});
  var ownLen = own.length > 0 ? own.length : 4 * (own.radius || 1);
  var ownBeam = own.beam > 0 ? own.beam : 2 * (own.radius || 0.5);
  var ownHull = L.polygon([], {color: "#a50f15", weight: 1, fillColor: "#d62728",
                               fillOpacity: 0.8, renderer: renderer});
  [ownDisc, ownHull, ownDot].forEach(function (l) { l.addTo(groups.own); });
  var movers = doc.obstacles.map(function (o) {
    var p0 = o.pos[0];
    var m = {o: o, label: o.name};
    m.disc = L.circle(p0, {radius: o.radius, color: "#ff7f0e", weight: 1, fillOpacity: 0.45,
                           renderer: renderer}).addTo(groups.obstacles);
    m.dot = L.circleMarker(p0, {radius: 4, color: "#a63603", weight: 1, fillColor: "#ff7f0e",
                                fillOpacity: 1, renderer: renderer})
      .bindTooltip(esc(o.name), {permanent: true, direction: "top", className: "usv-label"})
      .addTo(groups.obstacles);
    m.trail = L.polyline([], {color: "#ff7f0e", weight: 1.5, opacity: 0.7, renderer: renderer})
      .addTo(groups.obstacles);
    if (o.vessel && o.length > 0) {
      m.hull = L.polygon([], {color: "#a63603", weight: 1, fillColor: "#fd8d3c",
                              fillOpacity: 0.9, renderer: renderer}).addTo(groups.obstacles);
    }
    if (o.domain) {
      m.domain = L.polygon([], {color: "#6a51a3", weight: 1, dashArray: "4 3",
                                fillOpacity: 0.06, renderer: renderer}).addTo(groups.domains);
    }
    return m;
  });
  var encounters = doc.encounters.map(function (e) {
    return {vessel: e.vessel, t0: e.t_start, t1: e.t_end === null ? Infinity : e.t_end,
            text: e.type + ", " + e.role.replace(/_/g, "-")};
  });

  // ---- time ----------------------------------------------------------------------
  var times = doc.times, n = times.length, current = -1;
  var slider = document.getElementById("slider");
  var clock = document.getElementById("clock");
  var where = document.getElementById("where");
  slider.max = Math.max(0, n - 1);
  var TRAIL = Math.max(2, Math.round(n / 40));  // obstacle trails: 1/40 of the run

  function trackUntil(t) {  // the driven track up to time t (binary search)
    var lo = 0, hi = doc.track_times.length;
    while (lo < hi) { var mid = (lo + hi) >> 1; if (doc.track_times[mid] <= t) { lo = mid + 1; } else { hi = mid; } }
    return doc.track.slice(0, lo);
  }
  function show(i) {
    if (n === 0) { return; }
    i = Math.max(0, Math.min(n - 1, i | 0));
    current = i;
    var t = times[i], p = own.pos[i], psi = own.heading[i];
    ownDot.setLatLng(p);
    ownDisc.setLatLng(p);
    ownHull.setLatLngs(hullShape(p, psi, ownLen, ownBeam));
    var past = trackUntil(t);
    past.push(p);
    trail.setLatLngs(past);
    movers.forEach(function (m, j) {
      var q = m.o.pos[i], h = m.o.heading[i];
      m.disc.setLatLng(q);
      m.dot.setLatLng(q);
      m.trail.setLatLngs(m.o.pos.slice(Math.max(0, i - TRAIL), i + 1));
      if (m.hull) { m.hull.setLatLngs(hullShape(q, h, m.o.length, m.o.beam)); }
      if (m.domain) { m.domain.setLatLngs(domainShape(q, h, m.o.domain[i])); }
      var label = esc(m.o.name);
      encounters.forEach(function (e) {
        if (e.vessel === j && t >= e.t0 && t <= e.t1) { label += "<br><b>" + esc(e.text) + "</b>"; }
      });
      if (label !== m.label) { m.dot.setTooltipContent(label); m.label = label; }
    });
    slider.value = i;
    clock.textContent = "t = " + t.toFixed(1) + " s / " + times[n - 1].toFixed(1) + " s";
    where.textContent = (geo ? "lat " + p[0].toFixed(6) + ", lon " + p[1].toFixed(6)
                             : "x " + p[1].toFixed(3) + " m, y " + p[0].toFixed(3) + " m") +
      ", heading " + (90 - psi * 180 / Math.PI + 3600).toFixed(0) % 360 + "\u00b0 (compass)" +
      ", surge " + own.speed[i].toFixed(2) + " m/s";
  }
  slider.addEventListener("input", function () { stop(); show(+slider.value); });

  // play at a rate that shows the whole run in about 40 s (the rate box changes it)
  var rateBox = document.getElementById("rate");
  var base = n > 1 ? Math.max((times[n - 1] - times[0]) / 40.0, 1e-3) : 1;
  [0.25, 0.5, 1, 2, 4].forEach(function (f) {
    var opt = document.createElement("option");
    opt.value = f; opt.textContent = "\u00d7" + (base * f).toPrecision(2);
    if (f === 1) { opt.selected = true; }
    rateBox.appendChild(opt);
  });
  var playing = false, simT = 0, lastWall = 0;
  var button = document.getElementById("play");
  function stop() { playing = false; button.textContent = "\u25b6 play"; }
  function tick(now) {
    if (!playing) { return; }
    simT += (now - lastWall) / 1000 * base * (+rateBox.value);
    lastWall = now;
    var i = current;
    while (i < n - 1 && times[i + 1] <= simT) { i++; }
    if (i !== current) { show(i); }
    if (i >= n - 1) { stop(); return; }
    requestAnimationFrame(tick);
  }
  button.addEventListener("click", function () {
    if (playing) { stop(); return; }
    if (current >= n - 1) { show(0); }
    playing = true; button.textContent = "\u275a\u275a pause";
    simT = times[current]; lastWall = performance.now();
    requestAnimationFrame(tick);
  });

  // ---- panel ---------------------------------------------------------------------
  var rows = [];
  Object.keys(doc.summary).forEach(function (k) {
    var v = doc.summary[k];
    if (v !== null && typeof v === "object") { return; }
    rows.push("<tr><th>" + esc(k.replace(/_/g, " ")) + "</th><td>" + esc(fmt(v)) + "</td></tr>");
  });
  document.getElementById("summary").innerHTML = rows.join("");
  document.getElementById("title").textContent = doc.title;
  var outcome = document.getElementById("outcome");
  outcome.textContent = doc.summary.outcome || "";
  outcome.className = "outcome " + (doc.summary.outcome === "reached" ? "good" : "bad");
  var list = document.getElementById("events");
  doc.events.concat(doc.encounters.map(function (e) {
    var vessel = doc.obstacles[e.vessel];  // absent from a folder without run.npz
    return {t: e.t_start, kind: "encounter", detail: (vessel ? vessel.name : "vessel " +
            e.vessel) + ": " + e.type + ", " + e.role};
  })).sort(function (a, b) { return a.t - b.t; }).forEach(function (e) {
    var li = document.createElement("li");
    li.innerHTML = "<b>" + fmt(e.t) + " s</b> " + esc(e.kind) + ": " + esc(e.detail || "");
    li.addEventListener("click", function () {
      stop();
      var i = 0;
      while (i < n - 1 && times[i + 1] <= e.t) { i++; }
      show(i);
    });
    list.appendChild(li);
  });
  var LAYER_NAMES = {map: "map", paths: "paths, start, goal", track: "driven track",
                     own: "own vessel",
                     obstacles: "obstacles and vessels", domains: "ship domains",
                     events: "events", cpa: "closest approaches"};
  var toggles = document.getElementById("layers");
  Object.keys(groups).forEach(function (k) {
    if (k === "domains" && !doc.colregs) { return; }
    groups[k].addTo(map);
    var label = document.createElement("label");
    var box = document.createElement("input");
    box.type = "checkbox"; box.checked = true; box.dataset.layer = k;
    box.addEventListener("change", function () {
      if (box.checked) { groups[k].addTo(map); } else { map.removeLayer(groups[k]); }
    });
    label.appendChild(box);
    label.appendChild(document.createTextNode(" " + LAYER_NAMES[k]));
    toggles.appendChild(label);
  });
  if (doc.missing.length) {
    document.getElementById("note").textContent = "not in this folder: " + doc.missing.join(", ") +
      " (run `usvplan simulate` again for the map, obstacles and replans)";
  }
  var cursor = document.getElementById("cursor");
  map.on("mousemove", function (e) {
    cursor.textContent = geo ? e.latlng.lat.toFixed(5) + "\u00b0, " + e.latlng.lng.toFixed(5) + "\u00b0"
                             : "x " + e.latlng.lng.toFixed(2) + " m, y " + e.latlng.lat.toFixed(2) + " m";
  });
  if (geo) { L.control.scale({imperial: false}).addTo(map); }

  // fit the run: track, paths, start and goal (the map may be much larger)
  var pts = doc.track.concat([doc.start, doc.goal]);
  doc.paths.forEach(function (p) { pts = pts.concat(p.points); });
  var bounds = L.latLngBounds(pts);
  if (!bounds.isValid() && doc.map) { bounds = L.latLngBounds(doc.map.bounds); }
  map.fitBounds(bounds.pad(0.08));
  show(0);
  window.usvView = {
    doc: doc, show: show, nFrames: n,
    state: function () {
      var ll = ownDot.getLatLng();
      return {frame: current, t: n ? times[current] : null, own: [ll.lat, ll.lng],
              obstacles: movers.map(function (m) { var q = m.disc.getLatLng(); return [q.lat, q.lng]; })};
    }
  };
  window.usvView.readyMs = performance.now();  // since navigation start (the benchmark reads it)
  document.body.dataset.ready = "1";
})();
