/* beaconswarm replay viewer: decodes the embedded compact replay and plays it on a canvas.
 * No external libraries, no network. Test hook: window.beaconswarmViewer (read-only + seek). */
(function () {
  "use strict";

  var STATE_NAMES = ["waiting", "explorer", "beacon", "redeploying", "failed"];
  var FAILED = 4; /* a failed robot, lying on the floor where it fell */
  var DIRS = [[0, -1], [1, 0], [0, 1], [-1, 0]]; /* N E S W; y grows southwards */

  function directionVectors(k) {
    /* the unit vectors of k directions clockwise from North (the scanner's K; 4: N E S W) */
    if (k === 4) return DIRS;
    var out = [];
    for (var d = 0; d < k; d++) {
      var a = 2 * Math.PI * d / k;
      out.push([Math.sin(a), -Math.cos(a)]);
    }
    return out;
  }

  function compassName(d, k) {
    /* a direction's name: N E S W, or its bearing in degrees for k other than 4 */
    if (k === 4) return "NESW".charAt(d);
    return (360 * d / k).toFixed(d * 360 % k === 0 ? 0 : 1) + "\u00b0";
  }
  var COLORS = {
    background: "#e3e7ed",
    floor: "#f8f6f1",
    wall: "#2b303b",
    grid: "rgba(43, 48, 59, 0.07)",
    baseCell: "#ece8fb",
    coverage: [32, 170, 160, 80],
    camera: "rgba(124, 58, 237, 0.05)",
    cameraEdge: "rgba(124, 58, 237, 0.18)",
    waiting: "#8a929e",
    explorer: "#1c7ed6",
    beacon: "#7c3aed",
    redeploying: "#f08c00",
    failed: "#3d4148",
    failedCross: "#e03131",
    baseRing: "#1f2430",
    arrow: "rgba(31, 36, 48, 0.85)",
    label: "#1f2430",
    curveCoverage: "#20aaa0",
    curveEnergy: "#e8590c",
    launch: "rgba(240, 140, 0, 0.9)"
  };
  var STATE_COLORS = [COLORS.waiting, COLORS.explorer, COLORS.beacon, COLORS.redeploying,
                      COLORS.failed];
  var TRAIL_S = 5, TRAIL_BUCKETS = 8; /* an explorer's trail: its last 5 s, fading in 8 steps */
  var VIEW3D = { azimuth: 25 * Math.PI / 180, elevation: 42 * Math.PI / 180 };
  var COLORS3D = { wallTop: "#6b7280", wallSide: "rgba(43, 48, 59, 0.28)",
                   wallEdge: "rgba(20, 24, 32, 0.55)", drop: "rgba(31, 36, 48, 0.45)",
                   shadow: "rgba(31, 36, 48, 0.22)" };

  /* ---------- decoding ---------- */

  function undelta(values, scale) {
    var out = new Float64Array(values.length);
    var acc = 0;
    for (var k = 0; k < values.length; k++) {
      acc += values[k];
      out[k] = acc / scale;
    }
    return out;
  }

  function decodeRobots(c) {
    var n = c.n, R = c.robots;
    var X = new Int32Array(n * R), Y = new Int32Array(n * R), Z = new Int32Array(n * R);
    var S = new Int8Array(n * R), D = new Int8Array(n * R);
    var F = new Int16Array(n * R), V = new Int16Array(n * R);
    var x = new Int32Array(R), y = new Int32Array(R), z = new Int32Array(R);
    var s = new Int8Array(R), d = new Int8Array(R), f = new Int16Array(R), v = new Int16Array(R);
    for (var k = 0; k < n; k++) {
      var p = c.pos[k], q = c.st[k], j, i;
      for (j = 0; j < p.length; j += 4) {
        i = p[j]; x[i] += p[j + 1]; y[i] += p[j + 2]; z[i] += p[j + 3];
      }
      for (j = 0; j < q.length; j += 5) {
        i = q[j]; s[i] = q[j + 1]; d[i] = q[j + 2]; f[i] = q[j + 3]; v[i] = q[j + 4];
      }
      var o = k * R;
      X.set(x, o); Y.set(y, o); Z.set(z, o); S.set(s, o); D.set(d, o); F.set(f, o); V.set(v, o);
    }
    return { X: X, Y: Y, Z: Z, S: S, D: D, F: F, V: V };
  }

  function decodeCoverage(c) {
    var cells = c.grid.cols * c.grid.rows;
    var seenAt = new Int32Array(cells).fill(-1);
    var perFrame = [];
    for (var k = 0; k < c.n; k++) {
      var list = undelta(c.cov[k], 1), fresh = [];
      for (var j = 0; j < list.length; j++) {
        var cell = list[j];
        if (seenAt[cell] < 0) { seenAt[cell] = k; fresh.push(cell); }
      }
      perFrame.push(fresh);
    }
    return { seenAt: seenAt, perFrame: perFrame };
  }

  /* ---------- a floor plan's raster (run lengths, walls first) ---------- */

  var PLAN_MAX_SIDE = 2048; /* a plan is drawn from at most this many pixels a side */

  function decodePlan(p, cell) {
    /* the raster shrunk by a whole factor to PLAN_MAX_SIDE (a block with a wall pixel is wall),
       and the floor's bounding box in metres */
    var f = Math.max(1, Math.ceil(Math.max(p.width, p.height) / PLAN_MAX_SIDE));
    var w = Math.ceil(p.width / f), h = Math.ceil(p.height / f);
    var wall = new Uint8Array(w * h), at = 0, box = [Infinity, Infinity, -Infinity, -Infinity];
    for (var k = 0; k < p.runs.length; k++) {
      var len = p.runs[k], end = at + len;
      if (len > 0 && k % 2 === 1) {
        var r0 = Math.floor(at / p.width), r1 = Math.floor((end - 1) / p.width);
        box = [Math.min(box[0], r0 === r1 ? at % p.width : 0), Math.min(box[1], r0),
               Math.max(box[2], r0 === r1 ? (end - 1) % p.width + 1 : p.width), Math.max(box[3], r1 + 1)];
      } else if (len > 0) {
        for (var i = at; i < end;) {
          var row = Math.floor(i / p.width), stop = Math.min(end, (row + 1) * p.width);
          var c0 = Math.floor((i % p.width) / f), c1 = Math.floor(((stop - 1) % p.width) / f);
          var o = Math.floor(row / f) * w;
          for (var c = c0; c <= c1; c++) wall[o + c] = 1;
          i = stop;
        }
      }
      at = end;
    }
    if (!(box[2] > box[0])) box = [0, 0, p.width, p.height];
    var res = p.resolution_m;
    return {
      res: res, width: p.width, height: p.height, widthM: p.width * res, heightM: p.height * res,
      floorBox: [box[0] * res / cell, box[1] * res / cell, box[2] * res / cell, box[3] * res / cell],
      floor: planCanvas(wall, w, h, function (v) { return v ? null : COLORS.floor; }),
      walls: planCanvas(wall, w, h, function (v) { return v ? COLORS.wall : null; }),
      tops: planCanvas(wall, w, h, function (v, o) { return v && bordersPlanFloor(wall, w, h, o) ? COLORS3D.wallTop : null; })
    };
  }

  function bordersPlanFloor(wall, w, h, o) {
    var x = o % w, y = (o - x) / w;
    for (var dy = -1; dy <= 1; dy++) {
      for (var dx = -1; dx <= 1; dx++) {
        var u = x + dx, v = y + dy;
        if (u >= 0 && v >= 0 && u < w && v < h && !wall[v * w + u]) return true;
      }
    }
    return false;
  }

  function planCanvas(wall, w, h, colour) {
    /* one canvas pixel per (shrunk) raster pixel: the colour a pixel gets, or transparent */
    var c = document.createElement("canvas");
    c.width = w; c.height = h;
    var g = c.getContext("2d"), img = g.createImageData(w, h), d = img.data, cache = {};
    for (var o = 0; o < w * h; o++) {
      var col = colour(wall[o], o);
      if (col === null) continue;
      var rgb = cache[col] || (cache[col] = rgbOf(col));
      d[4 * o] = rgb[0]; d[4 * o + 1] = rgb[1]; d[4 * o + 2] = rgb[2]; d[4 * o + 3] = 255;
    }
    g.putImageData(img, 0, 0);
    return c;
  }

  function rgbOf(hex) {
    var v = parseInt(hex.slice(1), 16);
    return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
  }

  function drawPlan(c, g, layer, z) {
    /* a plan's layer over its extent: pixels crisp when they are bigger than the screen's */
    var P = R.plan, smooth = P.res * g.scale * g.dpr * P.width / layer.width < 1.5;
    c.imageSmoothingEnabled = smooth;
    if (st.view === "3d") {
      floorTransform(c, g, z);
      c.drawImage(layer, 0, 0, P.widthM, P.heightM);
      c.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
    } else {
      c.drawImage(layer, g.ox, g.oy, P.widthM * g.scale, P.heightM * g.scale);
    }
    c.imageSmoothingEnabled = true;
  }

  function decode(c) {
    var width = 0;
    for (var r = 0; r < c.map.length; r++) width = Math.max(width, c.map[r].length);
    var plan = c.raster ? decodePlan(c.raster, c.cell_m) : null;
    return {
      n: c.n, R: c.robots, hz: c.hz, cell: c.cell_m, cameraM: c.camera_m || 3.5, dirsK: c.directions || 4, map: c.map, grid: c.grid,
      plan: plan,
      widthCells: plan ? Math.ceil(plan.widthM / c.cell_m) : width,
      heightCells: plan ? Math.ceil(plan.heightM / c.cell_m) : c.map.length,
      times: undelta(c.t, 1000),
      coverage: undelta(c.coverage, 1e5),
      collisions: undelta(c.collisions, 1),
      energy: undelta(c.energy, 10),
      flying: undelta(c.flying, 1),
      robots: decodeRobots(c),
      cov: decodeCoverage(c)
    };
  }

  /* ---------- formatting ---------- */

  function fmtTime(t) { return t.toFixed(1) + " s"; }
  function fmtPct(x) { return (100 * x).toFixed(1) + " %"; }
  function fmtEnergy(j) {
    if (Math.abs(j) >= 1e6) return (j / 1e6).toFixed(2) + " MJ";
    if (Math.abs(j) >= 1e3) return (j / 1e3).toFixed(1) + " kJ";
    return j.toFixed(0) + " J";
  }

  /* ---------- setup ---------- */

  var payload = JSON.parse(document.getElementById("bs-data").textContent);
  var R = decode(payload.replay);
  var el = function (id) { return document.getElementById(id); };
  var view = el("view"), ctx = view.getContext("2d");
  var ui = {
    play: el("play"), speed: el("speed"), slider: el("slider"), clock: el("clock"),
    time: el("p-time"), coverage: el("p-coverage"), collisions: el("p-collisions"),
    flying: el("p-flying"), failed: el("p-failed"), energy: el("p-energy"),
    showCoverage: el("show-coverage"), showCameras: el("show-cameras"), showArrows: el("show-arrows"),
    showTrails: el("show-trails"), savePng: el("save-png")
  };
  var tStart = R.times[0], tEnd = R.times[R.n - 1];
  var st = {
    t: tStart, playing: false, speed: 8, hops: "none", view: "top", lastTs: null,
    geom: null, drawn: [], panel: {}, covFrame: -1, covCount: 0, trailSegments: 0
  };
  var CEILING_M = ceilingHeight();
  var layers = { floor: null, walls: null };
  var covCanvas = document.createElement("canvas");
  covCanvas.width = R.grid.cols; covCanvas.height = R.grid.rows;
  var covCtx = covCanvas.getContext("2d");
  var covImg = covCtx.createImageData(R.grid.cols, R.grid.rows);

  function frameAt(t) {
    var lo = 0, hi = R.n - 1;
    if (t <= R.times[0]) return 0;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (R.times[mid] <= t + 1e-9) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  /* ---------- geometry & static layers ---------- */

  function computeGeometry() {
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(view.clientWidth, 50), h = Math.max(view.clientHeight, 50);
    view.width = Math.round(w * dpr); view.height = Math.round(h * dpr);
    if (st.view === "3d") {
      st.geom = geometry3d(dpr, w, h);
      layers.floor = buildLayer(drawFloor3d);
      layers.walls = buildLayer(drawWalls3d);
      return;
    }
    var box = viewBox(), pad = 12;
    var wm = (box[2] - box[0]) * R.cell, hm = (box[3] - box[1]) * R.cell;
    var scale = Math.min((w - 2 * pad) / wm, (h - 2 * pad) / hm);
    var g = {
      dpr: dpr, w: w, h: h, scale: scale, zScale: 1,
      ox: (w - wm * scale) / 2 - box[0] * R.cell * scale,
      oy: (h - hm * scale) / 2 - box[1] * R.cell * scale,
      dirs: directionVectors(R.dirsK).map(function (v) { return [v[0], v[1], 1]; })
    };
    g.project = function (x, y) { return [g.ox + x * g.scale, g.oy + y * g.scale]; };
    st.geom = g;
    layers.floor = buildLayer(drawFloor);
    layers.walls = buildLayer(drawWalls);
  }

  /* ---------- the 3-D view: an oblique projection, north-west corner away from the viewer ---------- */

  function ceilingHeight() {
    /* the model's default ceiling (3 m), higher if some robot flies higher (the replay has no ceiling) */
    var Z = R.robots.Z, top = 0;
    for (var j = 0; j < Z.length; j++) if (Z[j] > top) top = Z[j];
    return Math.max(3, Math.ceil((top / 100 + 0.25) * 2) / 2);
  }

  function rawProject(x, y, z) {
    /* metres to unscaled screen units: turn by the azimuth, tilt by the elevation */
    var a = VIEW3D.azimuth, e = VIEW3D.elevation;
    var u = x * Math.cos(a) - y * Math.sin(a), v = x * Math.sin(a) + y * Math.cos(a);
    return [u, v * Math.sin(e) - z * Math.cos(e)];
  }

  function geometry3d(dpr, w, h) {
    var box = viewBox(), pad = 16, c = R.cell;
    var span = Math.max(box[2] - box[0], box[3] - box[1]) * c;
    var zScale = Math.max(1, Math.round(0.12 * span / CEILING_M)); /* heights exaggerated on big maps */
    var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    [box[0], box[2]].forEach(function (cx) {
      [box[1], box[3]].forEach(function (cy) {
        [0, CEILING_M * zScale].forEach(function (z) {
          var p = rawProject(cx * c, cy * c, z);
          lo = [Math.min(lo[0], p[0]), Math.min(lo[1], p[1])];
          hi = [Math.max(hi[0], p[0]), Math.max(hi[1], p[1])];
        });
      });
    });
    var scale = Math.min((w - 2 * pad) / (hi[0] - lo[0]), (h - 2 * pad - 14) / (hi[1] - lo[1]));
    var g = { dpr: dpr, w: w, h: h, scale: scale, zScale: zScale,
              ox: (w - (hi[0] - lo[0]) * scale) / 2 - lo[0] * scale,
              oy: (h + 14 - (hi[1] - lo[1]) * scale) / 2 - lo[1] * scale };
    g.project = function (x, y, z) {
      var p = rawProject(x, y, (z || 0) * zScale);
      return [g.ox + p[0] * scale, g.oy + p[1] * scale];
    };
    g.dirs = directionVectors(R.dirsK).map(function (v) {
      var p0 = g.project(0, 0, 0), p1 = g.project(v[0], v[1], 0);
      var dx = p1[0] - p0[0], dy = p1[1] - p0[1], n = Math.hypot(dx, dy);
      return [dx / n, dy / n, n / scale];
    });
    return g;
  }

  function floorTransform(c, g, z) {
    /* draw in metres on the horizontal plane at height z */
    var a = VIEW3D.azimuth, e = VIEW3D.elevation, s = g.scale, d = g.dpr;
    var lift = g.oy - (z || 0) * g.zScale * Math.cos(e) * s;
    c.setTransform(d * s * Math.cos(a), d * s * Math.sin(e) * Math.sin(a),
                   -d * s * Math.sin(a), d * s * Math.sin(e) * Math.cos(a), d * g.ox, d * lift);
  }

  function drawFloor3d(c, g) {
    if (R.plan) { drawPlan(c, g, R.plan.floor, 0); return; }
    floorTransform(c, g, 0);
    eachCell(function (ch, col, row) {
      if (ch === "#") return; /* walls stand on it: drawWalls3d */
      c.fillStyle = ch === "B" ? COLORS.baseCell : COLORS.floor;
      c.fillRect(col * R.cell, row * R.cell, R.cell + 0.02, R.cell + 0.02);
    });
    c.strokeStyle = COLORS.grid; c.lineWidth = 1 / g.scale;
    eachCell(function (ch, col, row) {
      if (ch !== "#") c.strokeRect(col * R.cell, row * R.cell, R.cell, R.cell);
    });
  }

  function isWall(col, row) {
    /* outside the map counts as wall */
    var line = R.map[row];
    return line === undefined || col < 0 || col >= line.length || line.charAt(col) === "#";
  }

  function bordersFloor(col, row) {
    /* a wall cell next to open floor (the 3-D view leaves out solid rock) */
    for (var dr = -1; dr <= 1; dr++) {
      for (var dc = -1; dc <= 1; dc++) if (!isWall(col + dc, row + dr)) return true;
    }
    return false;
  }

  function wallFaces(col, row) {
    /* the faces of a wall cell that face the viewer and border open floor: [x0, y0, x1, y1] in cells */
    var faces = [], sides = [[0, 1, [col, row + 1, col + 1, row + 1]], [1, 0, [col + 1, row, col + 1, row + 1]],
                             [-1, 0, [col, row, col, row + 1]], [0, -1, [col, row, col + 1, row]]];
    sides.forEach(function (sd) {
      var toward = rawProject(sd[0], sd[1], 0)[1] - rawProject(0, 0, 0)[1];
      if (toward > 0 && !isWall(col + sd[0], row + sd[1])) faces.push(sd[2]);
    });
    return faces;
  }

  function drawWalls3d(c, g) {
    /* wall blocks up to the ceiling, far ones first: translucent sides, dark tops
       (a plan: the tops of its walls next to the floor) */
    var cells = [], d = g.dpr;
    if (R.plan) {
      drawPlan(c, g, R.plan.tops, CEILING_M);
      cells = null;
    }
    if (cells !== null) eachCell(function (ch, col, row) {
      if (ch === "#" && bordersFloor(col, row)) cells.push([rawProject((col + 0.5) * R.cell, (row + 0.5) * R.cell, 0)[1], col, row]);
    });
    (cells || []).sort(function (p, q) { return p[0] - q[0]; });
    (cells || []).forEach(function (cell) {
      var col = cell[1], row = cell[2];
      c.setTransform(d, 0, 0, d, 0, 0);
      wallFaces(col, row).forEach(function (f) {
        var a = g.project(f[0] * R.cell, f[1] * R.cell, 0), b = g.project(f[2] * R.cell, f[3] * R.cell, 0);
        var b2 = g.project(f[2] * R.cell, f[3] * R.cell, CEILING_M), a2 = g.project(f[0] * R.cell, f[1] * R.cell, CEILING_M);
        c.beginPath(); c.moveTo(a[0], a[1]); c.lineTo(b[0], b[1]); c.lineTo(b2[0], b2[1]); c.lineTo(a2[0], a2[1]);
        c.closePath(); c.fillStyle = COLORS3D.wallSide; c.fill();
        c.lineWidth = 0.6; c.strokeStyle = COLORS3D.wallEdge; c.stroke();
      });
      floorTransform(c, g, CEILING_M);
      c.fillStyle = COLORS3D.wallTop;
      c.fillRect(col * R.cell, row * R.cell, R.cell + 0.02, R.cell + 0.02);
    });
    c.setTransform(d, 0, 0, d, 0, 0);
    c.fillStyle = COLORS.label; c.font = "11px system-ui, sans-serif"; c.textBaseline = "top";
    c.fillText("3-D view: ceiling " + CEILING_M + " m" + (g.zScale > 1 ? ", heights \u00d7" + g.zScale : ""), 8, 6);
  }

  function viewBox() {
    /* the cells to show: every non-wall cell and one cell of wall around them
       (a plan: its floor's bounding box and a third of a cell around it) */
    if (R.plan) {
      var b = R.plan.floorBox, m = 1 / 3;
      return [b[0] - m, b[1] - m, b[2] + m, b[3] + m];
    }
    var box = [R.widthCells, R.heightCells, 0, 0];
    eachCell(function (ch, col, row) {
      if (ch === "#") return;
      box = [Math.min(box[0], col), Math.min(box[1], row),
             Math.max(box[2], col + 1), Math.max(box[3], row + 1)];
    });
    if (box[2] <= box[0]) return [0, 0, Math.max(R.widthCells, 1), Math.max(R.heightCells, 1)];
    return [Math.max(0, box[0] - 1), Math.max(0, box[1] - 1),
            Math.min(R.widthCells, box[2] + 1), Math.min(R.heightCells, box[3] + 1)];
  }

  function buildLayer(paint) {
    var g = st.geom, c = document.createElement("canvas");
    c.width = view.width; c.height = view.height;
    var lc = c.getContext("2d");
    lc.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
    paint(lc, g);
    return c;
  }

  function cellRect(g, col, row) {
    /* snapped to whole device pixels so neighbouring cells leave no seams */
    var s = R.cell * g.scale, d = g.dpr;
    var x0 = Math.floor((g.ox + col * s) * d) / d, y0 = Math.floor((g.oy + row * s) * d) / d;
    var x1 = Math.floor((g.ox + (col + 1) * s) * d) / d, y1 = Math.floor((g.oy + (row + 1) * s) * d) / d;
    return [x0, y0, x1 - x0, y1 - y0];
  }

  function eachCell(fn) {
    for (var row = 0; row < R.map.length; row++) {
      var line = R.map[row];
      for (var col = 0; col < line.length; col++) fn(line.charAt(col), col, row);
    }
  }

  function drawFloor(c, g) {
    if (R.plan) { drawPlan(c, g, R.plan.floor, 0); return; }
    eachCell(function (ch, col, row) {
      if (ch === "#") return;
      var r = cellRect(g, col, row);
      c.fillStyle = ch === "B" ? COLORS.baseCell : COLORS.floor;
      c.fillRect(r[0], r[1], r[2], r[3]);
    });
  }

  function drawWalls(c, g) {
    if (R.plan) { drawPlan(c, g, R.plan.walls, 0); return; }
    c.strokeStyle = COLORS.grid; c.lineWidth = 1;
    eachCell(function (ch, col, row) {
      var r = cellRect(g, col, row);
      if (ch === "#") {
        c.fillStyle = COLORS.wall;
        c.fillRect(r[0], r[1], r[2], r[3]);
      } else {
        c.strokeRect(r[0] + 0.5, r[1] + 0.5, r[2] - 1, r[3] - 1);
      }
    });
  }

  /* ---------- coverage overlay ---------- */

  function setCell(cell, on) {
    var o = cell * 4, col = COLORS.coverage;
    covImg.data[o] = col[0]; covImg.data[o + 1] = col[1]; covImg.data[o + 2] = col[2];
    covImg.data[o + 3] = on ? col[3] : 0;
  }

  function rebuildCoverage(k) {
    var seen = R.cov.seenAt, count = 0;
    for (var cell = 0; cell < seen.length; cell++) {
      var on = seen[cell] >= 0 && seen[cell] <= k;
      setCell(cell, on);
      if (on) count++;
    }
    st.covCount = count;
  }

  function updateCoverage(k) {
    if (k === st.covFrame) return;
    if (k > st.covFrame && k - st.covFrame < 400) {
      for (var f = st.covFrame + 1; f <= k; f++) {
        var cells = R.cov.perFrame[f];
        for (var j = 0; j < cells.length; j++) setCell(cells[j], true);
        st.covCount += cells.length;
      }
    } else {
      rebuildCoverage(k);
    }
    st.covFrame = k;
    covCtx.putImageData(covImg, 0, 0);
  }

  function drawCoverage(g) {
    var res = R.grid.res_m * g.scale;
    ctx.imageSmoothingEnabled = false;
    if (st.view === "3d") {
      floorTransform(ctx, g, 0);
      ctx.drawImage(covCanvas, 0, 0, R.grid.cols * R.grid.res_m, R.grid.rows * R.grid.res_m);
      ctx.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
    } else {
      ctx.drawImage(covCanvas, g.ox, g.oy, R.grid.cols * res, R.grid.rows * res);
    }
    ctx.imageSmoothingEnabled = true;
  }

  /* ---------- robots ---------- */

  function robotsAt(t, k) {
    var n = R.n, N = R.R, rb = R.robots, o = k * N, out = [];
    var a = 0, o2 = o;
    if (k < n - 1 && t > R.times[k]) {
      a = (t - R.times[k]) / (R.times[k + 1] - R.times[k]);
      o2 = o + N;
    }
    for (var i = 0; i < N; i++) {
      out.push({
        i: i,
        x: lerpCm(rb.X[o + i], rb.X[o2 + i], a),
        y: lerpCm(rb.Y[o + i], rb.Y[o2 + i], a),
        z: lerpCm(rb.Z[o + i], rb.Z[o2 + i], a),
        state: rb.S[o + i], name: STATE_NAMES[rb.S[o + i]] || "unknown",
        dir: rb.D[o + i], fwd: rb.F[o + i], rev: rb.V[o + i]
      });
    }
    return out;
  }

  function lerpCm(a, b, w) { return (a + (b - a) * w) / 100; }

  function isCeiling(r) { return r.state === 2 || r.state === 3; }

  function radiusPx(r, g) {
    /* exaggerated (an eye-bot's body radius is 0.25 m) so the swarm reads at any zoom */
    var cell = R.cell * g.scale;
    if (isCeiling(r)) return Math.max(0.2 * cell, 6);
    if (r.state === 1) return Math.max(0.12 * cell, 4);
    if (r.state === FAILED) return Math.max(0.12 * cell, 5);
    return Math.max(0.08 * cell, 3);
  }

  function place(robots, g) {
    for (var j = 0; j < robots.length; j++) {
      var r = robots[j], p = g.project(r.x, r.y, r.z);
      r.px = p[0]; r.py = p[1];
      if (st.view === "3d") { var q = g.project(r.x, r.y, 0); r.gx = q[0]; r.gy = q[1]; }
      r.r = radiusPx(r, g);
      r.label = r.state === FAILED ? 0 : st.hops === "fwd" ? r.fwd : st.hops === "rev" ? r.rev : 0;
    }
  }

  function drawCameras(robots, g) {
    var flat = st.view === "3d"; /* in 3-D the discs lie on the floor */
    if (flat) floorTransform(ctx, g, 0);
    ctx.fillStyle = COLORS.camera; ctx.strokeStyle = COLORS.cameraEdge;
    ctx.lineWidth = flat ? 1 / g.scale : 1;
    robots.forEach(function (r) {
      if (!isCeiling(r)) return;
      ctx.beginPath();
      if (flat) ctx.arc(r.x, r.y, R.cameraM, 0, 2 * Math.PI);
      else ctx.arc(r.px, r.py, R.cameraM * g.scale, 0, 2 * Math.PI);
      ctx.fill(); ctx.stroke();
    });
    if (flat) ctx.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
  }

  function drawHeights(robots) {
    /* 3-D: each airborne robot's shadow on the floor and a line down to it */
    robots.forEach(function (r) {
      if (r.z < 0.3) return;
      ctx.beginPath(); ctx.ellipse(r.gx, r.gy, r.r * 0.8, r.r * 0.45, 0, 0, 2 * Math.PI);
      ctx.fillStyle = COLORS3D.shadow; ctx.fill();
      ctx.beginPath(); ctx.moveTo(r.gx, r.gy); ctx.lineTo(r.px, r.py);
      ctx.lineWidth = 1; ctx.strokeStyle = COLORS3D.drop; ctx.stroke();
    });
  }

  function drawTrails(robots, g, k) {
    /* each explorer's last TRAIL_S seconds, one stroke per age bucket, older ones fainter */
    var rb = R.robots, N = R.R, k0 = frameAt(st.t - TRAIL_S), paths = [], count = 0;
    for (var b = 0; b < TRAIL_BUCKETS; b++) paths.push(new Path2D());
    robots.forEach(function (r) {
      if (r.state !== 1) return;
      var prev = null;
      for (var f = k0; f <= k + 1; f++) {
        var now = f > k, age = now ? 0 : Math.max(0, st.t - R.times[f]); /* frame k may be 1e-9 s ahead */
        var p = now ? [r.px, r.py] : g.project(rb.X[f * N + r.i] / 100, rb.Y[f * N + r.i] / 100, rb.Z[f * N + r.i] / 100);
        if (prev !== null && age < TRAIL_S) {
          var bucket = Math.min(TRAIL_BUCKETS - 1, Math.floor(age / TRAIL_S * TRAIL_BUCKETS));
          paths[bucket].moveTo(prev[0], prev[1]); paths[bucket].lineTo(p[0], p[1]);
          count++;
        }
        prev = p;
      }
    });
    ctx.lineWidth = 2; ctx.lineCap = "round"; ctx.strokeStyle = COLORS.explorer;
    paths.forEach(function (path, bucket) {
      ctx.globalAlpha = 0.85 * (1 - (bucket + 0.5) / TRAIL_BUCKETS);
      ctx.stroke(path);
    });
    ctx.globalAlpha = 1; ctx.lineCap = "butt";
    st.trailSegments = count;
  }

  function disc(r, fill, edge, width) {
    ctx.beginPath(); ctx.arc(r.px, r.py, r.r, 0, 2 * Math.PI);
    ctx.fillStyle = fill; ctx.fill();
    ctx.lineWidth = width; ctx.strokeStyle = edge; ctx.stroke();
  }

  function cross(x, y, half, color, width) {
    ctx.beginPath();
    ctx.moveTo(x - half, y - half); ctx.lineTo(x + half, y + half);
    ctx.moveTo(x + half, y - half); ctx.lineTo(x - half, y + half);
    ctx.lineWidth = width; ctx.strokeStyle = color; ctx.lineCap = "round"; ctx.stroke();
    ctx.lineCap = "butt";
  }

  function drawFailed(robots) {
    /* a dark grey disc with a red cross: a robot that stopped sensing, sending and acting */
    robots.forEach(function (r) {
      if (r.state !== FAILED) return;
      disc(r, COLORS.failed, "#ffffff", 1.25);
      cross(r.px, r.py, 0.55 * r.r, COLORS.failedCross, Math.max(2, 0.3 * r.r));
    });
  }

  function drawRobots(robots, states) {
    states.forEach(function (state) {
      robots.forEach(function (r) {
        if (r.state !== state) return;
        var base = r.i === 0 && isCeiling(r);
        disc(r, STATE_COLORS[state], base ? COLORS.baseRing : "#ffffff", base ? 2.5 : 1.25);
      });
    });
  }

  function drawArrow(r, g) {
    var v = g.dirs[r.dir];
    var len = Math.max(0.42 * R.cell * g.scale * v[2], r.r + 8);
    var x0 = r.px + v[0] * r.r, y0 = r.py + v[1] * r.r;
    var x1 = r.px + v[0] * len, y1 = r.py + v[1] * len, hd = Math.max(4, 0.12 * len);
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x1 + v[0] * hd, y1 + v[1] * hd);
    ctx.lineTo(x1 - v[1] * hd * 0.7, y1 + v[0] * hd * 0.7);
    ctx.lineTo(x1 + v[1] * hd * 0.7, y1 - v[0] * hd * 0.7);
    ctx.closePath(); ctx.fill();
  }

  function drawArrows(robots, g) {
    ctx.strokeStyle = COLORS.arrow; ctx.fillStyle = COLORS.arrow; ctx.lineWidth = 1.6;
    robots.forEach(function (r) { if (r.dir >= 0 && r.dir < R.dirsK) drawArrow(r, g); });
  }

  function drawLabels(robots) {
    ctx.font = "600 11px system-ui, sans-serif";
    ctx.textBaseline = "bottom"; ctx.lineJoin = "round";
    robots.forEach(function (r) {
      if (!(r.label > 0)) return;
      var x = r.px + r.r * 0.7 + 1, y = r.py - r.r * 0.7 - 1, text = String(r.label);
      ctx.lineWidth = 3; ctx.strokeStyle = "rgba(255,255,255,0.9)"; ctx.strokeText(text, x, y);
      ctx.fillStyle = COLORS.label; ctx.fillText(text, x, y);
    });
  }

  /* ---------- panel & curves ---------- */

  var curves = {
    coverage: makeCurve(el("curve-coverage"), R.coverage, 1, COLORS.curveCoverage, fmtPct),
    energy: makeCurve(el("curve-energy"), R.energy, null, COLORS.curveEnergy, fmtEnergy)
  };

  function makeCurve(canvas, values, vmax, color, fmt) {
    var dpr = window.devicePixelRatio || 1, w = canvas.width, h = canvas.height;
    canvas.width = w * dpr; canvas.height = h * dpr;
    var top = vmax;
    if (top === null) { top = 0; for (var k = 0; k < values.length; k++) top = Math.max(top, values[k]); }
    top = top > 0 ? top : 1;
    var curve = { canvas: canvas, w: w, h: h, dpr: dpr, values: values, top: top,
                  color: color, fmt: fmt, pad: { l: 4, r: 4, t: 14, b: 4 } };
    curve.base = buildCurve(curve);
    return curve;
  }

  function curveXY(c, t, v) {
    var span = Math.max(tEnd - tStart, 1e-9);
    var x = c.pad.l + (t - tStart) / span * (c.w - c.pad.l - c.pad.r);
    var y = c.h - c.pad.b - v / c.top * (c.h - c.pad.t - c.pad.b);
    return [x, y];
  }

  function buildCurve(c) {
    var b = document.createElement("canvas");
    b.width = c.canvas.width; b.height = c.canvas.height;
    var g = b.getContext("2d");
    g.setTransform(c.dpr, 0, 0, c.dpr, 0, 0);
    g.fillStyle = "#f6f7f9"; g.fillRect(0, 0, c.w, c.h);
    g.strokeStyle = "#e1e5ea"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(c.pad.l, c.h - c.pad.b + 0.5); g.lineTo(c.w - c.pad.r, c.h - c.pad.b + 0.5); g.stroke();
    var step = Math.max(1, Math.floor(c.values.length / (2 * c.w)));
    g.beginPath();
    for (var k = 0; k < c.values.length; k += step) {
      var p = curveXY(c, R.times[k], c.values[k]);
      if (k === 0) g.moveTo(p[0], p[1]); else g.lineTo(p[0], p[1]);
    }
    var last = curveXY(c, R.times[c.values.length - 1], c.values[c.values.length - 1]);
    g.lineTo(last[0], last[1]);
    g.strokeStyle = c.color; g.lineWidth = 1.6; g.stroke();
    g.fillStyle = "#6b7280"; g.font = "10px system-ui, sans-serif"; g.textBaseline = "top";
    g.textAlign = "right"; g.fillText("max " + c.fmt(c.top), c.w - c.pad.r, 1);
    return b;
  }

  function drawCurve(c, k) {
    var g = c.canvas.getContext("2d");
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, c.canvas.width, c.canvas.height);
    g.drawImage(c.base, 0, 0);
    g.setTransform(c.dpr, 0, 0, c.dpr, 0, 0);
    var p = curveXY(c, R.times[k], c.values[k]);
    g.strokeStyle = "rgba(31,36,48,0.35)"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(p[0] + 0.5, c.pad.t - 4); g.lineTo(p[0] + 0.5, c.h - c.pad.b); g.stroke();
    g.fillStyle = c.color; g.beginPath(); g.arc(p[0], p[1], 3, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#1f2430"; g.font = "600 10px system-ui, sans-serif";
    g.textBaseline = "top"; g.textAlign = "left"; g.fillText(c.fmt(c.values[k]), c.pad.l, 1);
  }

  function failedAt(k) {
    var S = R.robots.S, o = k * R.R, n = 0;
    for (var i = 0; i < R.R; i++) if (S[o + i] === FAILED) n++;
    return n;
  }

  function setText(node, key, text) {
    if (st.panel[key] !== text) { node.textContent = text; st.panel[key] = text; }
  }

  function updatePanel(k) {
    setText(ui.time, "time", fmtTime(st.t));
    setText(ui.coverage, "coverage", fmtPct(R.coverage[k]));
    setText(ui.collisions, "collisions", String(Math.round(R.collisions[k])));
    setText(ui.flying, "flying", String(Math.round(R.flying[k])));
    setText(ui.failed, "failed", String(failedAt(k)));
    setText(ui.energy, "energy", fmtEnergy(R.energy[k]));
    setText(ui.clock, "clock", fmtTime(st.t) + " / " + fmtTime(tEnd));
    if (String(k) !== ui.slider.value) ui.slider.value = String(k);
    drawCurve(curves.coverage, k);
    drawCurve(curves.energy, k);
    updateLaunches();
  }

  /* ---------- launches: when each robot took off, and why ---------- */

  var LAUNCHES = (payload.replay.launches || []).slice().sort(function (a, b) { return a.t_s - b.t_s; });
  var LAUNCH_RING_S = 3; /* a robot that took off is ringed for its first 3 s */
  var LINKS = { N: "north", E: "east", S: "south", W: "west" };

  function plural(n, word) { return n + " " + word + (n === 1 ? "" : "s"); }

  function launchReason(l) {
    /* why the robot took off, in the words of its launch policy (docs/model.md) */
    var heard = "the base heard " + plural(l.heard, "explorer");
    var from = l.request_from === "base" ? "the base itself asked for a beacon beside it"
      : "a frontier's request reached the base through its " + (LINKS[l.request_from] || "?") + " link";
    switch (l.policy) {
      case "staggered": return "its turn: robot " + l.robot + " \u00d7 the inter-launch period";
      case "all_at_once": return "every robot takes off at once";
      case "one_at_a_time": return "the robot before it had attached or landed";
      case "density": return heard + ", fewer than k = " + l.k + ", and the take-off spot was clear";
      case "demand": return from + " (no beacon on the way heard " + l.k + " explorers); " + heard;
      case "gated": return from + ", and " + heard + ", fewer than k = " + l.k;
      default: return l.policy;
    }
  }

  function buildLaunches() {
    var list = el("launches");
    if (!LAUNCHES.length) return;
    el("launch-card").hidden = false;
    el("launch-count").textContent = "(" + LAUNCHES.length + ", " + LAUNCHES[0].policy.replace(/_/g, " ") + ")";
    LAUNCHES.forEach(function (l) {
      var li = document.createElement("li");
      li.textContent = fmtTime(l.t_s) + " \u00b7 robot " + l.robot + ": " + launchReason(l);
      li.title = "go to " + fmtTime(l.t_s);
      li.addEventListener("click", function () { seek(l.t_s); });
      list.appendChild(li);
    });
  }

  function launchedBy(t) {
    var n = 0;
    while (n < LAUNCHES.length && LAUNCHES[n].t_s <= t + 1e-6) n++;
    return n;
  }

  function updateLaunches() {
    var n = launchedBy(st.t);
    if (st.panel.launched === n) return;
    st.panel.launched = n;
    var items = el("launches").children;
    for (var j = 0; j < items.length; j++) {
      items[j].className = j < n ? (j === n - 1 ? "past latest" : "past") : "";
    }
    if (n > 0) keepInView(el("launches"), items[n - 1]);
  }

  function keepInView(list, item) {
    /* scroll the list alone (scrollIntoView would scroll the side panel too) */
    var top = item.offsetTop, bottom = top + item.offsetHeight;
    if (top < list.scrollTop) list.scrollTop = top;
    else if (bottom > list.scrollTop + list.clientHeight) list.scrollTop = bottom - list.clientHeight;
  }

  function drawLaunchRings(robots) {
    /* a ring round each robot in its first seconds after take-off */
    var byId = {};
    robots.forEach(function (r) { byId[r.i] = r; });
    ctx.lineWidth = 2; ctx.strokeStyle = COLORS.launch;
    LAUNCHES.forEach(function (l) {
      var age = st.t - l.t_s, r = byId[l.robot];
      if (age < 0 || age > LAUNCH_RING_S || !r) return;
      ctx.beginPath(); ctx.arc(r.px, r.py, r.r + 3 + 6 * age / LAUNCH_RING_S, 0, 2 * Math.PI);
      ctx.stroke();
    });
  }

  /* ---------- render loop ---------- */

  function render() {
    var g = st.geom, k = frameAt(st.t);
    var robots = robotsAt(st.t, k);
    place(robots, g);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = COLORS.background; ctx.fillRect(0, 0, view.width, view.height);
    ctx.drawImage(layers.floor, 0, 0);
    ctx.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
    updateCoverage(k);
    if (ui.showCoverage.checked) drawCoverage(g);
    if (ui.showCameras.checked) drawCameras(robots, g);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(layers.walls, 0, 0);
    ctx.setTransform(g.dpr, 0, 0, g.dpr, 0, 0);
    st.trailSegments = 0;
    if (ui.showTrails.checked) drawTrails(robots, g, k);
    if (st.view === "3d") {
      drawHeights(robots);
      drawRobots3d(robots, g);
    } else {
      /* ceiling beacons with their arrows and labels first; robots on the ground and flyers on top */
      drawRobots(robots, [2, 3]);
      if (ui.showArrows.checked) drawArrows(robots, g);
      drawLabels(robots);
      drawFailed(robots);
      drawRobots(robots, [0, 1]);
    }
    drawLaunchRings(robots);
    st.drawn = robots; st.frame = k;
    updatePanel(k);
  }

  function drawRobots3d(robots, g) {
    /* far robots first (the painter's order), each with its arrow and label */
    var order = robots.slice().sort(function (p, q) { return p.gy - q.gy || p.z - q.z; });
    order.forEach(function (r) {
      if (r.state === FAILED) { drawFailed([r]); return; }
      drawRobots([r], [r.state]);
      if (ui.showArrows.checked && r.dir >= 0 && r.dir < R.dirsK) drawArrows([r], g);
    });
    drawLabels(robots);
  }

  function setPlaying(on) {
    if (on && st.t >= tEnd) st.t = tStart;
    st.playing = on; st.lastTs = null;
    ui.play.innerHTML = on ? "&#10074;&#10074;" : "&#9654;";
    ui.play.setAttribute("aria-pressed", on ? "true" : "false");
    if (on) requestAnimationFrame(tick);
  }

  function tick(ts) {
    if (!st.playing) return;
    if (st.lastTs !== null) st.t = Math.min(tEnd, st.t + (ts - st.lastTs) / 1000 * st.speed);
    st.lastTs = ts;
    if (st.t >= tEnd) setPlaying(false);
    render();
    if (st.playing) requestAnimationFrame(tick);
  }

  function seek(t) {
    st.t = Math.max(tStart, Math.min(tEnd, Number(t)));
    st.lastTs = null;
    render();
    return snapshot();
  }

  function stepFrames(delta) {
    var k = Math.max(0, Math.min(R.n - 1, frameAt(st.t) + delta));
    seek(R.times[k]);
  }

  /* ---------- controls ---------- */

  function defaultSpeed() {
    var opts = Array.prototype.map.call(ui.speed.options, function (o) { return Number(o.value); });
    for (var j = 0; j < opts.length; j++) {
      if (opts[j] >= 1 && (tEnd - tStart) / opts[j] <= 90) return opts[j];
    }
    return opts[opts.length - 1];
  }

  function onKey(e) {
    var tag = e.target && e.target.tagName;
    if (e.code === "Space" || e.key === " ") {
      e.preventDefault();
      if (e.type === "keydown" && !e.repeat) setPlaying(!st.playing);
      return;
    }
    if (e.type !== "keydown" || tag === "INPUT" || tag === "SELECT") return;
    if (e.key === "ArrowRight") stepFrames(e.shiftKey ? 10 : 1);
    else if (e.key === "ArrowLeft") stepFrames(e.shiftKey ? -10 : -1);
    else if (e.key === "Home") seek(tStart);
    else if (e.key === "End") seek(tEnd);
  }

  function robotUnder(x, y) {
    var best = null, bestD = Infinity;
    st.drawn.forEach(function (r) {
      var d = Math.hypot(r.px - x, r.py - y);
      if (d <= r.r + 3 && d < bestD) { best = r; bestD = d; }
    });
    return best;
  }

  function describeRobot(r) {
    var text = "robot " + r.i + (r.i === 0 ? " (base)" : "") + " \u00b7 " + r.name +
      " \u00b7 (" + r.x.toFixed(1) + ", " + r.y.toFixed(1) + ", " + r.z.toFixed(1) + ") m";
    if (isCeiling(r)) text += " \u00b7 fwd " + r.fwd + " rev " + r.rev;
    if (r.dir >= 0 && r.dir < R.dirsK) text += " \u00b7 " + compassName(r.dir, R.dirsK);
    return text;
  }

  function onHover(e) {
    var rect = view.getBoundingClientRect(), tip = el("tip");
    var x = e.clientX - rect.left, y = e.clientY - rect.top, r = robotUnder(x, y);
    if (!r) { tip.hidden = true; return; }
    tip.textContent = describeRobot(r);
    tip.style.left = (view.offsetLeft + x + 14) + "px";
    tip.style.top = (view.offsetTop + y + 10) + "px";
    tip.hidden = false;
  }

  function setView(name) {
    st.view = name === "3d" ? "3d" : "top";
    document.querySelector("input[name=view][value='" + st.view + "']").checked = true;
    computeGeometry();
    render();
    return snapshot();
  }

  function savePng() {
    /* the view as drawn, as a download named after the time */
    view.toBlob(function (blob) {
      var a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = "beaconswarm-t" + st.t.toFixed(1) + "s-" + st.view + ".png";
      document.body.appendChild(a); a.click(); a.remove();
      setTimeout(function () { URL.revokeObjectURL(a.href); }, 1000);
    }, "image/png");
  }

  function bindControls() {
    view.addEventListener("mousemove", onHover);
    view.addEventListener("mouseleave", function () { el("tip").hidden = true; });
    ui.slider.max = String(R.n - 1);
    ui.play.addEventListener("click", function () { setPlaying(!st.playing); });
    ui.slider.addEventListener("input", function () { seek(R.times[Number(ui.slider.value)]); });
    ui.speed.value = String(defaultSpeed());
    st.speed = Number(ui.speed.value);
    ui.speed.addEventListener("change", function () { st.speed = Number(ui.speed.value); });
    [ui.showCoverage, ui.showCameras, ui.showArrows, ui.showTrails].forEach(function (box) {
      box.addEventListener("change", render);
    });
    Array.prototype.forEach.call(document.querySelectorAll("input[name=view]"), function (radio) {
      radio.addEventListener("change", function () { setView(radio.value); });
    });
    ui.savePng.addEventListener("click", savePng);
    Array.prototype.forEach.call(document.querySelectorAll("input[name=hops]"), function (radio) {
      radio.addEventListener("change", function () { st.hops = radio.value; render(); });
    });
    document.addEventListener("keydown", onKey);
    document.addEventListener("keyup", onKey);
    new ResizeObserver(function () { computeGeometry(); render(); }).observe(el("view-wrap"));
  }

  /* ---------- header & legend ---------- */

  function describe(s) {
    var parts = [];
    if (s.robots !== undefined) parts.push(s.robots + " robots");
    if (s.ilp_s !== undefined) parts.push("ILP " + s.ilp_s + " s");
    if (LAUNCHES.length && LAUNCHES[0].policy !== "staggered") parts.push("launch: " + LAUNCHES[0].policy.replace(/_/g, " "));
    if (s.seed !== undefined) parts.push("seed " + s.seed);
    if (s.end_reason !== undefined) {
      var at = s.coverage_time_s !== undefined ? " at " + fmtTime(s.coverage_time_s) : "";
      parts.push("ended: " + s.end_reason + at);
    }
    if (s.coverage !== undefined) parts.push("coverage " + fmtPct(s.coverage));
    if (s.energy_j && s.energy_j.total !== undefined) parts.push("energy " + fmtEnergy(s.energy_j.total));
    if (s.collisions !== undefined) parts.push(s.collisions + " collisions");
    if (s.redeployments !== undefined) parts.push(s.redeployments + " redeployments");
    if (s.faults) {
      var lost = s.faults.beacon_failures + s.faults.explorer_failures;
      if (lost > 0) parts.push(lost + " failed, " + s.faults.repairs + " repaired");
    }
    if (s.beacon_mode !== undefined && s.beacon_mode !== "ceiling") parts.push(s.beacon_mode + " beacons");
    if (payload.replay.step > 1) parts.push("replay thinned: 1 frame in " + payload.replay.step);
    return parts.join(" \u00b7 ");
  }

  function legendItem(g, x, y, text, paint) {
    paint(g, x + 9, y);
    g.fillStyle = "#1f2430"; g.font = "12px system-ui, sans-serif"; g.textBaseline = "middle";
    g.fillText(text, x + 24, y);
  }

  function legendDisc(rad, fill, edge, width) {
    return function (g, x, y) {
      g.beginPath(); g.arc(x, y, rad, 0, 2 * Math.PI); g.fillStyle = fill; g.fill();
      g.lineWidth = width; g.strokeStyle = edge; g.stroke();
    };
  }

  function legendSquare(fill) {
    return function (g, x, y) { g.fillStyle = fill; g.fillRect(x - 7, y - 7, 14, 14); };
  }

  function legendFailed(g, x, y) {
    legendDisc(6, COLORS.failed, "#fff", 1.25)(g, x, y);
    g.beginPath(); g.moveTo(x - 3.3, y - 3.3); g.lineTo(x + 3.3, y + 3.3);
    g.moveTo(x + 3.3, y - 3.3); g.lineTo(x - 3.3, y + 3.3);
    g.lineWidth = 1.6; g.strokeStyle = COLORS.failedCross; g.stroke();
  }

  function legendArrow(g, x, y) {
    g.strokeStyle = COLORS.arrow; g.fillStyle = COLORS.arrow; g.lineWidth = 1.6;
    g.beginPath(); g.moveTo(x - 8, y); g.lineTo(x + 4, y); g.stroke();
    g.beginPath(); g.moveTo(x + 9, y); g.lineTo(x + 3, y - 4); g.lineTo(x + 3, y + 4); g.fill();
  }

  function drawLegend() {
    var c = el("legend"), dpr = window.devicePixelRatio || 1, w = c.width, h = c.height;
    c.width = w * dpr; c.height = h * dpr;
    var g = c.getContext("2d"), cov = COLORS.coverage;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    var rows = [
      ["beacon (ceiling)", legendDisc(6, COLORS.beacon, "#fff", 1.25)],
      ["redeploying", legendDisc(6, COLORS.redeploying, "#fff", 1.25)],
      ["explorer (flying)", legendDisc(4, COLORS.explorer, "#fff", 1.25)],
      ["waiting (ground)", legendDisc(3, COLORS.waiting, "#fff", 1.25)],
      ["failed (floor)", legendFailed],
      ["base beacon", legendDisc(6, COLORS.beacon, COLORS.baseRing, 2.5)]
    ];
    var rows2 = [
      ["camera " + R.cameraM + " m", legendDisc(7, COLORS.camera, COLORS.cameraEdge, 1)],
      ["desired dir.", legendArrow],
      ["coverage", legendSquare("rgba(" + cov[0] + "," + cov[1] + "," + cov[2] + "," + cov[3] / 255 + ")")],
      ["wall", legendSquare(COLORS.wall)]
    ];
    rows.forEach(function (r, j) { legendItem(g, 0, 12 + j * 28, r[0], r[1]); });
    rows2.forEach(function (r, j) { legendItem(g, 148, 12 + j * 28, r[0], r[1]); });
  }

  /* ---------- test hook ---------- */

  function snapshot() {
    var k = frameAt(st.t);
    return {
      t: st.t, frame: k, frameTime: R.times[k], playing: st.playing, speed: st.speed,
      hops: st.hops, duration: tEnd - tStart, frames: R.n,
      coverage: R.coverage[k], collisions: R.collisions[k], energy_j: R.energy[k],
      flying: R.flying[k], failed: failedAt(k), coverageCellsDrawn: st.covCount,
      show: { coverage: ui.showCoverage.checked, cameras: ui.showCameras.checked,
              arrows: ui.showArrows.checked, trails: ui.showTrails.checked },
      view: st.view, ceiling: CEILING_M, zScale: st.geom.zScale, trailSegments: st.trailSegments,
      panel: JSON.parse(JSON.stringify(st.panel)),
      launches: { total: LAUNCHES.length, past: launchedBy(st.t),
                  reasons: LAUNCHES.map(launchReason) },
      directions: R.dirsK,
      robots: st.drawn.map(function (r) { return Object.assign({}, r); }),
      plan: R.plan ? { width: R.plan.width, height: R.plan.height, drawnWidth: R.plan.walls.width,
                       drawnHeight: R.plan.walls.height } : null
    };
  }

  function coverageLayerCells() {
    var data = covCtx.getImageData(0, 0, R.grid.cols, R.grid.rows).data, count = 0;
    for (var o = 3; o < data.length; o += 4) if (data[o] > 0) count++;
    return count;
  }

  function init() {
    el("summary").textContent = describe(payload.summary || {});
    buildLaunches();
    drawLegend();
    bindControls();
    computeGeometry();
    render();
    window.beaconswarmViewer = Object.freeze({
      version: 1,
      state: snapshot,
      seek: seek,
      play: function () { setPlaying(true); return snapshot(); },
      pause: function () { setPlaying(false); return snapshot(); },
      times: function () { return Array.prototype.slice.call(R.times); },
      coverageLayerCells: coverageLayerCells,
      setView: setView,
      project: function (x, y, z) { return st.geom.project(x, y, z); },
      arrow: function (d) { var v = st.geom.dirs[d]; return v ? [v[0], v[1]] : null; },
      colors: Object.freeze({ states: STATE_COLORS.slice(), names: STATE_NAMES.slice(),
                              failedCross: COLORS.failedCross })
    });
  }

  init();
})();
