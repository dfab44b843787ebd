// The sdslam report viewer (docs/report.md): reads the data `sdslam report` embedded in the
// page and draws it. A run: a 3D view (three.js), the frame with its tracked points, the
// frame's figures and per-frame plots linked to one slider. A sweep: its tables and figures.
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('sdslam-data').textContent);

  // ---- decoding -----------------------------------------------------------------------------
  function bytes(b64) {
    var s = atob(b64 || ''), out = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out;
  }
  function floats(b64) { var b = bytes(b64); return new Float32Array(b.buffer, 0, b.length / 4); }
  function uints(b64) { var b = bytes(b64); return new Uint32Array(b.buffer, 0, b.length / 4); }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function fmt(v, digits) {
    return v === null || v === undefined || (typeof v === 'number' && !isFinite(v)) ? 'n/a'
        : (typeof v === 'number' ? v.toFixed(digits) : String(v));
  }

  var main = document.getElementById('main');
  if (String(D.format).indexOf('sdslam sweep report') === 0) { sweepPage(); return; }

  // ---- a run --------------------------------------------------------------------------------
  var F = D.frames, n = D.n;
  document.getElementById('title').textContent = 'sdslam report: ' + D.run;
  document.getElementById('subtitle').textContent =
      (D.method || '') + (D.sequence ? '  |  sequence ' + D.sequence : '  |  no ground truth') +
      (D.command ? '  |  ' + D.command : '');
  if (D.metrics) {
    var m = D.metrics;
    document.getElementById('metrics').textContent =
        'rmse ' + fmt(m.rmse_mm, 2) + ' mm, mean error ' + fmt(m.mean_error_mm, 2) +
        ' mm, nr-slam ' + fmt(m.nr_slam_rmse_mm, 2) + ' mm, scale drift ' + fmt(m.scale_drift, 3) +
        ', tracked ' + fmt(100 * m.tracked_fraction, 1) + ' %, ATE ' + fmt(m.ate_rmse_mm, 2) +
        ' mm (' + m.frames_evaluated + ' of ' + n + ' frames evaluated)';
  }
  document.getElementById('notes').textContent = (D.notes || []).join('; ');

  var row1 = el('div', {class: 'row'});
  var view = el('canvas', {id: 'view3d', width: 640, height: 480});
  var side = el('div', {class: 'side'});
  var tw = 320, th = D.width ? Math.round(320 * D.height / D.width) : 240;
  var thumb = el('canvas', {id: 'thumb', width: tw, height: th});
  side.appendChild(thumb);
  side.appendChild(el('div', {class: 'legend small'}));
  side.lastChild.innerHTML =
      '<span><i class="sw" style="background:#00e676"></i>step 1 inlier</span>' +
      '<span><i class="sw" style="background:#40c4ff"></i>step 2 re-found</span>' +
      '<span><i class="sw" style="background:#ff1744"></i>rejected</span>';
  var info = el('table', {class: 'info', id: 'info'});
  side.appendChild(info);
  row1.appendChild(view);
  row1.appendChild(side);
  main.appendChild(row1);

  var controls = el('div', {class: 'controls'});
  var play = el('button', {id: 'play'}, 'play');
  var prev = el('button', {id: 'prev'}, '<');
  var next = el('button', {id: 'next'}, '>');
  var slider = el('input', {id: 'slider', type: 'range', min: 0, max: Math.max(0, n - 1), value: 0, step: 1});
  var reset = el('button', {id: 'reset'}, 'reset view');
  [prev, play, next, slider, reset].forEach(function (c) { controls.appendChild(c); });
  var toggles = {};
  ['surface', 'points', 'truth', 'trajectories'].forEach(function (name) {
    var label = el('label', {}), box = el('input', {type: 'checkbox', id: 'show-' + name});
    box.checked = true;
    label.appendChild(box);
    label.appendChild(document.createTextNode(' ' + name));
    controls.appendChild(label);
    toggles[name] = box;
  });
  main.appendChild(controls);
  var legend3d = el('div', {class: 'legend small', id: 'legend3d'});
  main.appendChild(legend3d);
  var plotsDiv = el('div', {});
  main.appendChild(plotsDiv);

  // Info panel rows.
  var infoRows = {};
  function infoRow(key, label) {
    var tr = el('tr'), a = el('td', {}, label), b = el('td', {id: 'frame-' + key});
    tr.appendChild(a); tr.appendChild(b); info.appendChild(tr); infoRows[key] = b;
  }
  infoRow('number', 'frame');
  infoRow('state', 'state');
  infoRow('keyframe', 'keyframe / new template');
  infoRow('tracked', 'tracked / inliers');
  infoRow('error', 'error (rmse protocol), mm');
  infoRow('error-other', 'sd-defslam / nr-slam, mm');
  infoRow('scale', 'scale (rmse protocol)');
  infoRow('fractions', 'matched / inlier fraction');
  infoRow('ms', 'ms (total)');
  infoRow('reason', 'why');

  // ---- 3D -------------------------------------------------------------------------------------
  var renderer = new THREE.WebGLRenderer({canvas: view, antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setSize(640, 480, false);
  renderer.setClearColor(0x101418);
  var scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  var sun = new THREE.DirectionalLight(0xffffff, 0.6);
  scene.add(sun);
  var camera3 = new THREE.PerspectiveCamera(45, 640 / 480, 1e-4, 1e3);
  var orbit = new THREE.OrbitControls(camera3, view);
  orbit.screenSpacePanning = true;

  var surfXYZ = floats(D.surface.xyz), faces = {};
  for (var k in D.surface.faces) faces[k] = uints(D.surface.faces[k]);
  var ptsXYZ = floats(D.points.xyz), ptsErr = floats(D.points.error_mm);
  var trueC = floats(D.trajectory['true']), estC = floats(D.trajectory.estimated);
  var trueCam = floats(D.trajectory.true_camera), estCam = floats(D.trajectory.estimated_camera);
  var truth = D.truth_mesh ? {nv: D.truth_mesh.vertices, edges: uints(D.truth_mesh.edges),
                              xyz: floats(D.truth_mesh.xyz)} : null;
  var assocUV = floats(D.associations.uv), assocKind = bytes(D.associations.kind);

  // Scene extent: the truth of the first frame, the trajectories, the estimated surfaces.
  var box = new THREE.Box3();
  function grow(arr, stride, limit) {
    var v = new THREE.Vector3();
    var step = Math.max(1, Math.floor(arr.length / stride / (limit || 20000)));
    for (var i = 0; i + 2 < arr.length; i += stride * step) {
      if (isFinite(arr[i]) && isFinite(arr[i + 1]) && isFinite(arr[i + 2])) box.expandByPoint(v.set(arr[i], arr[i + 1], arr[i + 2]));
    }
  }
  if (truth) grow(truth.xyz.subarray(0, truth.nv * 3), 3);
  grow(trueC, 3); grow(estC, 3); grow(surfXYZ, 3);
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
  var centre = box.getCenter(new THREE.Vector3()), extent = box.getSize(new THREE.Vector3()).length() || 1;
  var frustumSize = 0.06 * extent;

  // The first camera we have (true, else estimated) gives the initial view direction.
  function firstCam(arr) {
    for (var i = 0; i < n; ++i) if (isFinite(arr[12 * i])) return arr.subarray(12 * i, 12 * i + 12);
    return null;
  }
  function resetView() {
    var c = firstCam(trueCam) || firstCam(estCam);
    var dir = new THREE.Vector3(0, 0, 1), up = new THREE.Vector3(0, -1, 0);
    if (c) { dir.set(c[2], c[5], c[8]); up.set(-c[1], -c[4], -c[7]); }
    // From behind and above the first camera, looking at the scene's centre.
    var pos = centre.clone().addScaledVector(dir, -0.9 * extent).addScaledVector(up, 0.35 * extent);
    camera3.position.copy(pos);
    camera3.up.copy(up);
    camera3.near = extent * 1e-3; camera3.far = extent * 100;
    camera3.updateProjectionMatrix();
    orbit.target.copy(centre);
    orbit.update();
    sun.position.copy(pos);
  }

  var surfMat = new THREE.MeshLambertMaterial({color: 0x5c9bd6, side: THREE.DoubleSide, transparent: true, opacity: 0.75});
  var surfWireMat = new THREE.LineBasicMaterial({color: 0x9ecbff, transparent: true, opacity: 0.35});
  var surfMesh = null, surfWire = null, surfTemplate = null;
  var ptsGeom = new THREE.BufferGeometry();
  var ptsMat = new THREE.PointsMaterial({size: 4, sizeAttenuation: false, vertexColors: THREE.VertexColors});
  var ptsObj = new THREE.Points(ptsGeom, ptsMat);
  scene.add(ptsObj);
  var truthObj = null;
  if (truth) {
    var tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(truth.nv * 3), 3));
    tg.setIndex(new THREE.BufferAttribute(truth.edges, 1));
    truthObj = new THREE.LineSegments(tg, new THREE.LineBasicMaterial({color: 0xd0d0d0, transparent: true, opacity: 0.6}));
    truthObj.frustumCulled = false;
    scene.add(truthObj);
  }
  function pathLine(arr, color) {
    var pts = [];
    for (var i = 0; i < n; ++i) if (isFinite(arr[3 * i])) pts.push(arr[3 * i], arr[3 * i + 1], arr[3 * i + 2]);
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(pts), 3));
    var l = new THREE.Line(g, new THREE.LineBasicMaterial({color: color}));
    l.frustumCulled = false;
    scene.add(l);
    return l;
  }
  var trajObjs = [pathLine(trueC, 0x66bb6a), pathLine(estC, 0xffa726)];
  function frustum(color) {
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(16 * 3), 3));
    var l = new THREE.LineSegments(g, new THREE.LineBasicMaterial({color: color}));
    l.frustumCulled = false;
    scene.add(l);
    return l;
  }
  var camObjs = [frustum(0x66bb6a), frustum(0xffa726)];
  function setFrustum(obj, arr, i) {
    var c = arr.subarray(12 * i, 12 * i + 12);
    obj.visible = isFinite(c[0]) && toggles.trajectories.checked;
    if (!obj.visible) return;
    var a = D.width ? 0.5 * D.width / D.height : 0.66, s = frustumSize;
    var corners = [[-a, -0.5], [a, -0.5], [a, 0.5], [-a, 0.5]].map(function (q) {
      var x = q[0] * s, y = q[1] * s, z = s;  // camera frame, then world: R * p + t
      return [c[0] * x + c[1] * y + c[2] * z + c[9], c[3] * x + c[4] * y + c[5] * z + c[10],
              c[6] * x + c[7] * y + c[8] * z + c[11]];
    });
    var o = [c[9], c[10], c[11]], p = obj.geometry.attributes.position.array, j = 0;
    function seg(u, v) { p.set(u, j); p.set(v, j + 3); j += 6; }
    for (var q = 0; q < 4; ++q) { seg(o, corners[q]); seg(corners[q], corners[(q + 1) % 4]); }
    obj.geometry.attributes.position.needsUpdate = true;
  }

  // Point errors: green (0) to red (errHi), grey when unknown.
  var finiteErr = Array.prototype.filter.call(ptsErr, isFinite).sort(function (a, b) { return a - b; });
  var errHi = finiteErr.length ? Math.max(0.5, 3 * finiteErr[Math.floor(finiteErr.length / 2)]) : 1;
  function errColor(e, out, j) {
    if (!isFinite(e)) { out[j] = out[j + 1] = out[j + 2] = 0.6; return; }
    var t = Math.min(1, e / errHi);
    out[j] = Math.min(1, 2 * t); out[j + 1] = Math.min(1, 2 * (1 - t)); out[j + 2] = 0.15;
  }
  legend3d.innerHTML =
      '<span><i class="sw" style="background:#5c9bd6"></i>estimated surface (template)</span>' +
      (truth ? '<span><i class="sw" style="background:#d0d0d0"></i>true surface (wireframe)</span>' : '') +
      '<span><i class="sw" style="background:linear-gradient(90deg,#00ff26,#ffff26,#ff0026)"></i>' +
      'points: error 0 .. ' + errHi.toFixed(1) + ' mm</span>' +
      (truth ? '<span><i class="sw" style="background:#66bb6a"></i>true camera</span>' : '') +
      '<span><i class="sw" style="background:#ffa726"></i>estimated camera' +
      (truth ? ' (Sim(3)-aligned)' : '') + '</span>' +
      (truth ? '<br>Each frame\'s estimate is shown at its true camera after that frame\'s scale ' +
               '(the rmse protocol\'s, the frame in which its error is measured); frames without ' +
               'one by the trajectory\'s Sim(3) alignment.' : '');

  function setSurface(i) {
    var t = D.surface.template[i], off = D.surface.offset[i];
    var show = t >= 0 && toggles.surface.checked;
    if (surfMesh) surfMesh.visible = surfWire.visible = show;
    if (t < 0) return;
    var F = faces[String(t)], nv = 0;
    for (var q = 0; q < F.length; ++q) nv = Math.max(nv, F[q] + 1);
    if (surfTemplate !== t) {
      if (surfMesh) { scene.remove(surfMesh); scene.remove(surfWire); surfMesh.geometry.dispose(); surfWire.geometry.dispose(); }
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(nv * 3), 3));
      g.setIndex(new THREE.BufferAttribute(F, 1));
      surfMesh = new THREE.Mesh(g, surfMat);
      surfMesh.frustumCulled = false;
      var edges = [];
      for (var f = 0; f + 2 < F.length; f += 3) edges.push(F[f], F[f + 1], F[f + 1], F[f + 2], F[f + 2], F[f]);
      var wg = new THREE.BufferGeometry();
      wg.setAttribute('position', g.attributes.position);
      wg.setIndex(edges);
      surfWire = new THREE.LineSegments(wg, surfWireMat);
      surfWire.frustumCulled = false;
      scene.add(surfMesh); scene.add(surfWire);
      surfTemplate = t;
      surfMesh.visible = surfWire.visible = show;
    }
    var pos = surfMesh.geometry.attributes.position;
    pos.array.set(surfXYZ.subarray(3 * off, 3 * (off + nv)));
    pos.needsUpdate = true;
    surfMesh.geometry.computeVertexNormals();
  }
  function setPoints(i) {
    var a = D.points.offset[i], b = D.points.offset[i + 1];
    var xyz = ptsXYZ.slice(3 * a, 3 * b), col = new Float32Array(3 * (b - a));
    for (var j = 0; j < b - a; ++j) errColor(ptsErr[a + j], col, 3 * j);
    ptsGeom.setAttribute('position', new THREE.BufferAttribute(xyz, 3));
    ptsGeom.setAttribute('color', new THREE.BufferAttribute(col, 3));
    ptsGeom.computeBoundingSphere();
    ptsObj.visible = toggles.points.checked;
  }
  function setTruth(i) {
    if (!truthObj) return;
    var pos = truthObj.geometry.attributes.position;
    pos.array.set(truth.xyz.subarray(3 * truth.nv * i, 3 * truth.nv * (i + 1)));
    pos.needsUpdate = true;
    truthObj.visible = toggles.truth.checked;
  }

  // ---- the frame -----------------------------------------------------------------------------
  var thumbCtx = thumb.getContext('2d'), images = {};
  function drawThumb(i) {
    var b64 = D.thumbnails[i];
    thumbCtx.fillStyle = '#000';
    thumbCtx.fillRect(0, 0, tw, th);
    function dots() {
      if (!D.width) return;
      var sx = tw / D.width, sy = th / D.height;
      var colors = ['#00e676', '#40c4ff', '#ff1744'];
      thumbCtx.strokeStyle = 'rgba(0,0,0,0.7)';
      for (var j = D.associations.offset[i]; j < D.associations.offset[i + 1]; ++j) {
        thumbCtx.fillStyle = colors[assocKind[j]];
        thumbCtx.fillRect(assocUV[2 * j] * sx - 2, assocUV[2 * j + 1] * sy - 2, 4, 4);
        thumbCtx.strokeRect(assocUV[2 * j] * sx - 2.5, assocUV[2 * j + 1] * sy - 2.5, 5, 5);
      }
    }
    if (!b64) {
      thumbCtx.fillStyle = '#888';
      thumbCtx.fillText('no image', 10, 20);
      dots();
      return;
    }
    var img = images[i];
    if (!img) {
      img = images[i] = new Image();
      img.onload = function () { if (current === i) { thumbCtx.drawImage(img, 0, 0, tw, th); dots(); } };
      img.src = 'data:image/jpeg;base64,' + b64;
    } else if (img.complete) {
      thumbCtx.drawImage(img, 0, 0, tw, th);
    }
    dots();
  }
  function fillInfo(i) {
    var e = D.error_mm;
    infoRows.number.textContent = String(F.frame[i]);
    infoRows.state.textContent = F.state[i];
    infoRows.keyframe.textContent = (F.keyframe[i] ? 'keyframe' : '-') + ' / ' + (F.new_template[i] ? 'new template' : '-');
    infoRows.tracked.textContent = F.n_tracked[i] + ' / ' + F.n_inliers[i];
    infoRows.error.textContent = fmt(e.rmse[i], 3);
    infoRows['error-other'].textContent = fmt(e.sd_defslam[i], 3) + ' / ' + fmt(e.nr_slam[i], 3);
    infoRows.scale.textContent = fmt(D.scale[i], 4);
    infoRows.fractions.textContent = fmt(F.matched_fraction[i], 3) + ' / ' + fmt(F.inlier_fraction[i], 3);
    infoRows.ms.textContent = fmt(F.total_ms[i], 1);
    infoRows.reason.textContent = F.reason[i] || '';
  }

  var current = -1;
  function setFrame(i) {
    i = Math.max(0, Math.min(n - 1, i | 0));
    current = i;
    slider.value = String(i);
    setSurface(i); setPoints(i); setTruth(i);
    setFrustum(camObjs[0], trueCam, i); setFrustum(camObjs[1], estCam, i);
    trajObjs.forEach(function (o) { o.visible = toggles.trajectories.checked; });
    fillInfo(i);
    drawThumb(i);
    plots.forEach(function (p) { p.draw(i); });
    render();
  }
  function render() { renderer.render(scene, camera3); }
  orbit.addEventListener('change', render);

  // ---- plots ---------------------------------------------------------------------------------
  function series(values, color, label) { return {values: values, color: color, label: label}; }
  function Plot(title, list, opts) {
    opts = opts || {};
    var c = el('canvas', {class: 'plot', width: 980, height: opts.height || 130});
    plotsDiv.appendChild(c);
    var ctx = c.getContext('2d'), W = c.width, H = c.height, L = 52, R = 10, T = 18, B = 18;
    var lo = Infinity, hi = -Infinity;
    var stacked = opts.stacked;
    var sums = stacked ? new Array(n).fill(0) : null;
    if (stacked) list.forEach(function (s) { for (var i = 0; i < n; ++i) sums[i] += s.values[i] || 0; });
    (stacked ? [{values: sums}] : list).forEach(function (s) {
      for (var i = 0; i < n; ++i) { var v = s.values[i]; if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
    });
    if (opts.zero || stacked) lo = Math.min(lo, 0);
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { hi = lo + 1; }
    function x(i) { return L + (W - L - R) * (n > 1 ? i / (n - 1) : 0.5); }
    function y(v) { return H - B - (H - T - B) * (v - lo) / (hi - lo); }
    function draw(cur) {
      ctx.clearRect(0, 0, W, H);
      ctx.font = '11px system-ui, sans-serif';
      ctx.fillStyle = '#333';
      ctx.fillText(title, L, 12);
      // Legend.
      var lx = L + ctx.measureText(title).width + 16;
      list.forEach(function (s) {
        ctx.fillStyle = s.color; ctx.fillRect(lx, 4, 10, 8);
        ctx.fillStyle = '#333'; ctx.fillText(s.label, lx + 13, 12);
        lx += ctx.measureText(s.label).width + 28;
      });
      // Axes and ticks.
      ctx.strokeStyle = '#bbb'; ctx.beginPath(); ctx.moveTo(L, T); ctx.lineTo(L, H - B); ctx.lineTo(W - R, H - B); ctx.stroke();
      ctx.fillStyle = '#666';
      var digits = Math.max(0, Math.min(6, Math.ceil(-Math.log10(hi - lo)) + 2));
      for (var k = 0; k <= 3; ++k) {
        var v = lo + (hi - lo) * k / 3;
        ctx.fillText(v.toFixed(digits), 2, y(v) + 4);
        ctx.strokeStyle = '#eee'; ctx.beginPath(); ctx.moveTo(L, y(v)); ctx.lineTo(W - R, y(v)); ctx.stroke();
      }
      var step = Math.max(1, Math.pow(10, Math.floor(Math.log10(Math.max(1, n / 5)))));
      for (var f = 0; f < n; f += step) ctx.fillText(String(F.frame[f]), x(f) - 6, H - 4);
      // Template changes (dashed) and keyframes (ticks).
      ctx.strokeStyle = '#b39ddb'; ctx.setLineDash([3, 3]);
      for (var i = 0; i < n; ++i) if (F.new_template[i]) { ctx.beginPath(); ctx.moveTo(x(i), T); ctx.lineTo(x(i), H - B); ctx.stroke(); }
      ctx.setLineDash([]);
      ctx.strokeStyle = '#90a4ae';
      for (i = 0; i < n; ++i) if (F.keyframe[i]) { ctx.beginPath(); ctx.moveTo(x(i), H - B); ctx.lineTo(x(i), H - B - 5); ctx.stroke(); }
      // Series.
      if (stacked) {
        var base = new Array(n).fill(0);
        list.forEach(function (s) {
          ctx.fillStyle = s.color;
          ctx.beginPath(); ctx.moveTo(x(0), y(base[0]));
          for (var i = 0; i < n; ++i) ctx.lineTo(x(i), y(base[i] + (s.values[i] || 0)));
          for (i = n - 1; i >= 0; --i) ctx.lineTo(x(i), y(base[i]));
          ctx.closePath(); ctx.fill();
          for (i = 0; i < n; ++i) base[i] += s.values[i] || 0;
        });
      } else {
        list.forEach(function (s) {
          ctx.strokeStyle = s.color; ctx.lineWidth = 1.3; ctx.beginPath();
          var pen = false;
          for (var i = 0; i < n; ++i) {
            var v = s.values[i];
            if (v === null || !isFinite(v)) { pen = false; continue; }
            if (pen) ctx.lineTo(x(i), y(v)); else ctx.moveTo(x(i), y(v));
            pen = true;
          }
          ctx.stroke(); ctx.lineWidth = 1;
        });
      }
      // The current frame.
      if (cur >= 0) { ctx.strokeStyle = '#e53935'; ctx.beginPath(); ctx.moveTo(x(cur), T); ctx.lineTo(x(cur), H - B); ctx.stroke(); }
    }
    c.addEventListener('click', function (ev) {
      var r = c.getBoundingClientRect(), px = (ev.clientX - r.left) * W / r.width;
      setFrame(Math.round((px - L) / (W - L - R) * (n - 1)));
    });
    return {draw: draw};
  }
  var plots = [];
  if (D.has_truth) {
    plots.push(Plot('error per frame, mm', [series(D.error_mm.rmse, '#e53935', 'rmse'),
        series(D.error_mm.sd_defslam, '#1e88e5', 'sd-defslam (mean)'),
        series(D.error_mm.nr_slam, '#43a047', 'nr-slam')], {zero: true}));
    plots.push(Plot('scale (rmse protocol)', [series(D.scale, '#6d4c41', 'scale')]));
  }
  if (D.has_timing) {
    plots.push(Plot('local map: matched and inlier fractions (the paper\'s Figs. 5/6)',
        [series(F.matched_fraction, '#fb8c00', 'matched'), series(F.inlier_fraction, '#3949ab', 'inliers')], {zero: true}));
    var sm = F.stage_ms, palette = ['#90a4ae', '#26a69a', '#42a5f5', '#ab47bc', '#ec407a', '#ffca28'];
    plots.push(Plot('ms per frame by stage', ['pyramid', 'lk', 'opt1', 'search', 'opt2', 'keyframe'].map(function (s, q) {
      return series(sm[s], palette[q], s);
    }), {stacked: true}));
  }
  plots.push(Plot('points tracked / inliers', [series(F.n_tracked, '#8d6e63', 'tracked'),
      series(F.n_inliers, '#00897b', 'inliers')], {zero: true, height: 100}));
  plotsDiv.appendChild(el('div', {class: 'small'},
      'Dashed lines: a new template swapped in; ticks: keyframes. Click a plot to go to that frame.'));

  // ---- controls ------------------------------------------------------------------------------
  slider.addEventListener('input', function () { setFrame(parseInt(slider.value, 10)); });
  prev.addEventListener('click', function () { setFrame(current - 1); });
  next.addEventListener('click', function () { setFrame(current + 1); });
  reset.addEventListener('click', function () { resetView(); render(); });
  for (var t in toggles) toggles[t].addEventListener('change', function () { setFrame(current); });
  var timer = null;
  play.addEventListener('click', function () {
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'play'; return; }
    play.textContent = 'pause';
    timer = setInterval(function () { setFrame(current + 1 >= n ? 0 : current + 1); }, 66);
  });
  document.addEventListener('keydown', function (ev) {
    if (ev.key === 'ArrowRight') setFrame(current + 1);
    if (ev.key === 'ArrowLeft') setFrame(current - 1);
  });

  resetView();
  setFrame(0);
  window.sdslamReport = {setFrame: setFrame, frame: function () { return current; }, ready: true};

  // ---- a sweep -------------------------------------------------------------------------------
  function sweepPage() {
    document.getElementById('title').textContent = 'sdslam sweep: ' + D.dir;
    document.getElementById('subtitle').textContent = D.rows.length + ' cells';
    var div = el('div', {class: 'sweep'});
    main.appendChild(div);
    // summary.md: headings, tables and paragraphs.
    var lines = (D.summary_md || '').split('\n'), table = null;
    lines.forEach(function (line) {
      if (/^\s*\|/.test(line)) {
        var cells = line.trim().replace(/^\||\|$/g, '').split('|').map(function (s) { return s.trim(); });
        if (cells.every(function (s) { return /^:?-+:?$/.test(s); })) return;
        if (!table) { table = el('table'); div.appendChild(table); var tr = el('tr'); cells.forEach(function (s, q) { tr.appendChild(el('th', {class: q ? '' : 't'}, s)); }); table.appendChild(tr); return; }
        var r = el('tr'); cells.forEach(function (s, q) { r.appendChild(el('td', {class: q ? '' : 't'}, s.replace(/\*\*/g, ''))); }); table.appendChild(r);
        return;
      }
      table = null;
      var h = /^(#+)\s*(.*)$/.exec(line);
      if (h) div.appendChild(el('h' + Math.min(4, h[1].length + 1), {}, h[2]));
      else if (line.trim()) div.appendChild(el('p', {}, line.replace(/`/g, '')));
    });
    div.appendChild(el('h2', {}, 'Cells'));
    var keep = ['name', 'scene', 'level', 'seed', 'variant', 'mode', 'status', 'rmse_mm', 'scale_drift',
                'tracked_fraction', 'ate_rmse_mm', 'ms_per_frame_median', 'error'];
    var idx = keep.map(function (k) { return D.columns.indexOf(k); });
    var t = el('table', {id: 'cells'}), head = el('tr');
    keep.forEach(function (k, q) { if (idx[q] >= 0) head.appendChild(el('th', {class: 't'}, k)); });
    head.appendChild(el('th', {class: 't'}, 'report'));
    t.appendChild(head);
    D.rows.forEach(function (row) {
      var tr = el('tr');
      keep.forEach(function (k, q) {
        if (idx[q] < 0) return;
        var v = row[idx[q]], num = parseFloat(v);
        tr.appendChild(el('td', {class: isFinite(num) && String(num) !== '' && k !== 'name' ? '' : 't'},
                          isFinite(num) && /\./.test(v) ? num.toPrecision(4) : v));
      });
      var cell = D.cells[row[D.columns.indexOf('name')]] || {}, td = el('td', {class: 't'});
      if (cell.report) {
        var a = el('a', {href: cell.report}, cell.has_truth ? 'report' : 'report (no truth)');
        td.appendChild(a);
      } else {
        td.textContent = cell.error ? 'failed: ' + cell.error : '-';
      }
      tr.appendChild(td);
      t.appendChild(tr);
    });
    div.appendChild(t);
    if (D.figures.length) {
      div.appendChild(el('h2', {}, 'Figures'));
      D.figures.forEach(function (f) {
        var img = el('img', {src: 'data:image/png;base64,' + f.png, alt: f.name, title: f.name});
        div.appendChild(img);
      });
    }
    window.sdslamReport = {ready: true};
  }
})();
