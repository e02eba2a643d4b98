// softplan view: draws the scene of a robot, plan or run (written by the softplan-view crate)
// with three.js (the THREE global of the vendored bundle). All geometry comes from the scene:
// every slot's world pose per time sample, computed by the robot model in Rust; this file only
// places meshes on those poses. URL fragment (or query) options, for links and screenshots:
//   t=SECONDS  camera=AZ,EL[,DIST] (deg, deg, m)  target=X,Y,Z  fov=DEG  arm=INDEX|LABEL
//   ui=full|still|none  marker=1 (a magenta square at the shown arm's tip, drawn on top)
//   highlight=CHAMBER (that chamber of the shown arm in cyan, drawn on top)
//   play=1 (start playing)  speed=0.1|0.25|0.5|1|2
(function () {
  'use strict';

  var statusEl = document.getElementById('status');
  var errors = [];
  function fail(message) {
    errors.push(message);
    statusEl.setAttribute('data-errors', (window.softplanErrors || []).concat(errors).join(' | '));
    statusEl.setAttribute('data-state', 'failed');
    var box = document.getElementById('error');
    box.hidden = false;
    box.textContent = 'softplan view: ' + message;
  }

  // ---- inputs ---------------------------------------------------------------------------
  function options() {
    var out = {};
    var text = (location.search || '').replace(/^\?/, '') + '&' + (location.hash || '').replace(/^#/, '');
    text.split('&').forEach(function (kv) {
      if (!kv) { return; }
      var i = kv.indexOf('=');
      var k = decodeURIComponent(i < 0 ? kv : kv.slice(0, i));
      out[k] = i < 0 ? '1' : decodeURIComponent(kv.slice(i + 1));
    });
    return out;
  }
  function numbers(text, count, what) {
    var v = String(text).split(',').map(Number);
    if (v.length < count[0] || v.length > count[1] || v.some(function (x) { return !isFinite(x); })) {
      throw new Error('option ' + what + '=' + text + ': expected ' + count[0] + (count[1] > count[0] ? ' to ' + count[1] : '') + ' numbers');
    }
    return v;
  }
  // A packed array of the scene: little-endian i16 or f32, base64, times its scale.
  function unpack(p) {
    if (!p) { return null; }
    var bin = atob(p.data);
    var bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
    var view = new DataView(bytes.buffer);
    var out = new Float32Array(p.len);
    var k;
    if (p.dtype === 'i16') {
      for (k = 0; k < p.len; k++) { out[k] = view.getInt16(2 * k, true) * p.scale; }
    } else {
      for (k = 0; k < p.len; k++) { out[k] = view.getFloat32(4 * k, true) * p.scale; }
    }
    return out;
  }

  // ---- colours ----------------------------------------------------------------------------
  function srgb(rgb) { return new THREE.Color().setRGB(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255, THREE.SRGBColorSpace); }
  function mapColour(map, f) {
    if (!(f >= 0)) { f = f < 0 ? 0 : 0.5; }
    if (f > 1) { f = 1; }
    var s = f * (map.length - 1);
    var i = Math.min(Math.floor(s), map.length - 2);
    var w = s - i;
    return [0, 1, 2].map(function (c) { return Math.round(map[i][c] * (1 - w) + map[i + 1][c] * w); });
  }

  // ---- geometry helpers ---------------------------------------------------------------------
  var tmpV = new THREE.Vector3();
  var tmpQ = new THREE.Quaternion();
  var zAxis = new THREE.Vector3(0, 0, 1);
  function slotPose(track, k, slot, nSlots, p, q) {
    var i = (k * nSlots + slot);
    p.set(track.pos[3 * i], track.pos[3 * i + 1], track.pos[3 * i + 2]);
    q.set(track.rot[4 * i], track.rot[4 * i + 1], track.rot[4 * i + 2], track.rot[4 * i + 3]).normalize();
  }

  // A tube through a list of slots: a ring of `sides` vertices in each slot's xy plane around
  // the point `offset` of that plane (the spine, or a chamber at its angle and moment arm).
  function Tube(slots, radius, offset, material, sides) {
    this.slots = slots; this.radius = radius; this.offset = offset; this.sides = sides;
    var n = slots.length * sides;
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
    g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
    var idx = [];
    for (var a = 0; a + 1 < slots.length; a++) {
      for (var s = 0; s < sides; s++) {
        var i0 = a * sides + s, i1 = a * sides + (s + 1) % sides, j0 = i0 + sides, j1 = i1 + sides;
        idx.push(i0, i1, j0, i1, j1, j0);
      }
    }
    g.setIndex(idx);
    this.mesh = new THREE.Mesh(g, material);
    this.mesh.frustumCulled = false;
  }
  Tube.prototype.update = function (track, k, nSlots) {
    var pos = this.mesh.geometry.attributes.position, nor = this.mesh.geometry.attributes.normal;
    var p = new THREE.Vector3(), q = new THREE.Quaternion(), d = new THREE.Vector3(), c = new THREE.Vector3();
    for (var a = 0; a < this.slots.length; a++) {
      slotPose(track, k, this.slots[a], nSlots, p, q);
      c.set(this.offset[0], this.offset[1], 0).applyQuaternion(q).add(p);
      for (var s = 0; s < this.sides; s++) {
        var th = 2 * Math.PI * s / this.sides;
        d.set(Math.cos(th), Math.sin(th), 0).applyQuaternion(q);
        var i = a * this.sides + s;
        nor.setXYZ(i, d.x, d.y, d.z);
        pos.setXYZ(i, c.x + this.radius * d.x, c.y + this.radius * d.y, c.z + this.radius * d.z);
      }
    }
    pos.needsUpdate = true; nor.needsUpdate = true;
  };

  // A cylinder mesh of unit radius and height along z, placed between two points.
  var unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 20, 1, false).rotateX(Math.PI / 2);
  function placeBetween(mesh, a, b, radius) {
    var d = tmpV.copy(b).sub(a);
    var len = d.length();
    mesh.visible = len > 1e-9;
    if (!mesh.visible) { return; }
    mesh.position.copy(a).addScaledVector(d, 0.5);
    mesh.quaternion.setFromUnitVectors(zAxis, d.divideScalar(len));
    mesh.scale.set(radius, radius, len);
  }

  // ---- one arm ----------------------------------------------------------------------------------
  function Arm(scene, track, ghost, group) {
    var sk = scene.skeleton;
    this.track = track; this.ghost = ghost; this.sk = sk; this.parts = [];
    var self = this;
    function mat(colour, extra) {
      var m = new THREE.MeshStandardMaterial(Object.assign({ color: colour, roughness: 0.65, metalness: 0.05 }, extra || {}));
      if (ghost) { m.color = new THREE.Color(0x7f9bbf); m.transparent = true; m.opacity = 0.22; m.depthWrite = false; }
      return m;
    }
    this.spines = []; this.chambers = []; this.disks = []; this.links = []; this.joints = [];
    sk.soft.forEach(function (seg) {
      var spine = new Tube(seg.slots, seg.spine_radius_m, [0, 0], mat(0x4a4a4a), 10);
      group.add(spine.mesh); self.spines.push(spine);
      var plates = [seg.slots[0], seg.slots[seg.slots.length - 1]];
      plates.concat(seg.disks).forEach(function (slot, i) {
        var plate = i < 2;
        var m = new THREE.Mesh(unitCylinder, mat(plate ? 0x9a9a9a : 0xd8d8d8));
        m.userData = { slot: slot, radius: seg.radius_m, thick: Math.max(0.004, (plate ? 0.06 : 0.035) * seg.radius_m) };
        group.add(m); self.disks.push(m);
      });
    });
    sk.chambers.forEach(function (c) {
      var seg = sk.soft[c.segment];
      var off = [c.offset_m * Math.cos(c.angle_rad), c.offset_m * Math.sin(c.angle_rad)];
      var tube = new Tube(seg.slots, c.tube_radius_m, off, mat(0x888888, { roughness: 0.5 }), 14);
      group.add(tube.mesh); self.chambers.push(tube);
    });
    sk.links.forEach(function (l) {
      var m = new THREE.Mesh(unitCylinder, mat(0x8d939c, { metalness: 0.3 }));
      m.userData = l; group.add(m); self.links.push(m);
    });
    sk.joints.forEach(function (j) {
      var m = new THREE.Mesh(unitCylinder, mat(0x3d6fb4));
      m.userData = j; group.add(m); self.joints.push(m);
    });
    this.tool = new THREE.Mesh(unitCylinder, mat(0xd98c1f));
    this.toolTip = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), mat(0xd98c1f));
    group.add(this.tool); group.add(this.toolTip);
  }
  Arm.prototype.update = function (scene, k, highlight) {
    var sk = this.sk, n = sk.slots, tr = this.track;
    this.spines.forEach(function (t) { t.update(tr, k, n); });
    var p = new THREE.Vector3(), q = new THREE.Quaternion(), a = new THREE.Vector3(), b = new THREE.Vector3();
    this.disks.forEach(function (m) {
      slotPose(tr, k, m.userData.slot, n, p, q);
      m.position.copy(p); m.quaternion.copy(q);
      m.scale.set(m.userData.radius, m.userData.radius, m.userData.thick);
    });
    var pk = tr.pressures, nc = sk.chambers.length;
    var ghost = this.ghost;
    this.chambers.forEach(function (t, c) {
      t.update(tr, k, n);
      if (!ghost && pk && !t.highlighted) {
        var range = scene.pressure_range_kpa;
        var f = (pk[k * nc + c] - range[0]) / (range[1] - range[0]);
        t.mesh.material.color.copy(srgb(mapColour(scene.colormap, f)));
      }
      if (highlight === c && !ghost) {
        if (!t.highlighted) {
          t.mesh.material = new THREE.MeshBasicMaterial({ color: 0x00ffff, depthTest: false });
          t.mesh.renderOrder = 999; t.highlighted = true;
        }
      }
    });
    this.links.forEach(function (m) {
      slotPose(tr, k, m.userData.from, n, a, q);
      slotPose(tr, k, m.userData.to, n, b, q);
      placeBetween(m, a, b, m.userData.radius_m);
    });
    this.joints.forEach(function (m) {
      slotPose(tr, k, m.userData.slot, n, p, q);
      var ax = new THREE.Vector3().fromArray(m.userData.axis).applyQuaternion(q);
      var r = 1.6 * sk.link_radius_m;
      a.copy(p).addScaledVector(ax, -r); b.copy(p).addScaledVector(ax, r);
      placeBetween(m, a, b, r);
    });
    slotPose(tr, k, sk.tool[0], n, a, q);
    slotPose(tr, k, sk.tool[1], n, b, q);
    placeBetween(this.tool, a, b, 0.5 * sk.link_radius_m);
    this.toolTip.position.copy(b);
    this.toolTip.scale.setScalar(0.9 * sk.link_radius_m);
    this.tip = b.clone();
  };

  // ---- the page ---------------------------------------------------------------------------------
  function main() {
    var scene = JSON.parse(document.getElementById('scene-data').textContent);
    var opt = options();
    document.body.classList.add('ui-' + (opt.ui || 'full'));
    var sk = scene.skeleton;
    scene.tracks.forEach(function (t) {
      t.pos = unpack(t.positions); t.rot = unpack(t.rotations);
      t.pressures = unpack(t.pressures_kpa); t.errors = unpack(t.tip_error_mm);
    });
    var ghostIndex = scene.tracks.findIndex(function (t) { return t.role === 'ghost'; });
    var arms = [];
    scene.tracks.forEach(function (t, i) { if (t.role === 'arm') { arms.push(i); } });

    var canvas = document.getElementById('view');
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      throw new Error('WebGL is not available in this browser (' + e.message + ')');
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight, false);
    var world = new THREE.Scene();
    world.background = new THREE.Color(0xf6f6f3);
    world.add(new THREE.HemisphereLight(0xffffff, 0x707070, 2.2));

    // Camera: the scene's default, overridden by the options.
    var cam = scene.camera;
    var target = cam.target.slice(), az = cam.azimuth_deg, el = cam.elevation_deg, dist = cam.distance_m, fov = cam.fov_deg;
    if (opt.camera) { var c = numbers(opt.camera, [2, 3], 'camera'); az = c[0]; el = c[1]; if (c.length > 2) { dist = c[2]; } }
    if (opt.target) { target = numbers(opt.target, [3, 3], 'target'); }
    if (opt.fov) { fov = numbers(opt.fov, [1, 1], 'fov')[0]; }
    var camera = new THREE.PerspectiveCamera(fov, window.innerWidth / window.innerHeight, dist / 200, dist * 50);
    camera.up.set(0, 0, 1);
    var ra = az * Math.PI / 180, re = el * Math.PI / 180;
    camera.position.set(target[0] + dist * Math.cos(re) * Math.cos(ra), target[1] + dist * Math.cos(re) * Math.sin(ra), target[2] + dist * Math.sin(re));
    camera.lookAt(target[0], target[1], target[2]);
    var light = new THREE.DirectionalLight(0xffffff, 1.6);
    world.add(light);
    var controls = new THREE.OrbitControls(camera, canvas);
    controls.target.set(target[0], target[1], target[2]);
    controls.update();

    // Ground grid, world axes.
    var gr = scene.grid;
    var grid = new THREE.GridHelper(gr.cells * gr.spacing_m, gr.cells, 0x9a9a9a, 0xcfcfcf);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(gr.centre_m[0], gr.centre_m[1], gr.z_m);
    world.add(grid);
    var axes = new THREE.AxesHelper(2 * gr.spacing_m);
    axes.setColors(new THREE.Color(0xd62728), new THREE.Color(0x2ca02c), new THREE.Color(0x1f77b4));
    world.add(axes);

    // Arms: the ghost and the shown arm.
    var armIndex = 0;
    if (opt.arm !== undefined) {
      var byLabel = arms.findIndex(function (i) { return scene.tracks[i].label === opt.arm; });
      armIndex = byLabel >= 0 ? byLabel : Number(opt.arm);
      if (!(armIndex >= 0 && armIndex < arms.length)) { throw new Error('option arm=' + opt.arm + ': no such arm (' + arms.length + ' arms)'); }
    }
    var ghostGroup = new THREE.Group(), armGroup = new THREE.Group();
    world.add(ghostGroup); world.add(armGroup);
    var ghost = ghostIndex >= 0 ? new Arm(scene, scene.tracks[ghostIndex], true, ghostGroup) : null;
    var arm = null;
    function makeArm() {
      armGroup.clear();
      arm = new Arm(scene, scene.tracks[arms[armIndex]], false, armGroup);
    }
    makeArm();
    var highlight = opt.highlight !== undefined ? Number(opt.highlight) : -1;
    if (opt.highlight !== undefined && !(highlight >= 0 && highlight < sk.chambers.length)) {
      throw new Error('option highlight=' + opt.highlight + ': no such chamber (' + sk.chambers.length + ' chambers)');
    }

    // Tip paths and targets.
    var paths = new THREE.Group();
    world.add(paths);
    var tip = sk.tool[1], nSlots = sk.slots;
    var pathLines = [];
    scene.tracks.forEach(function (t, i) {
      var pts = new Float32Array(3 * scene.samples);
      for (var k = 0; k < scene.samples; k++) {
        var j = 3 * (k * nSlots + tip);
        pts[3 * k] = t.pos[j]; pts[3 * k + 1] = t.pos[j + 1]; pts[3 * k + 2] = t.pos[j + 2];
      }
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pts, 3));
      var m = t.role === 'ghost'
        ? new THREE.LineDashedMaterial({ color: new THREE.Color(t.colour), dashSize: gr.spacing_m * 0.15, gapSize: gr.spacing_m * 0.1 })
        : new THREE.LineBasicMaterial({ color: new THREE.Color(t.colour), transparent: true, opacity: 1 });
      var line = new THREE.Line(g, m);
      if (t.role === 'ghost') { line.computeLineDistances(); }
      line.userData = { track: i };
      paths.add(line); pathLines.push(line);
    });
    var targetMat = new THREE.MeshStandardMaterial({ color: 0xd62728 });
    var targetGeom = new THREE.SphereGeometry(Math.max(0.006, 0.12 * gr.spacing_m), 16, 12);
    scene.targets.forEach(function (p) {
      var m = new THREE.Mesh(targetGeom, targetMat);
      m.position.fromArray(p); paths.add(m);
    });

    // The test marker: a square of fixed pixel size at the shown arm's tip, on top.
    var marker = null;
    if (opt.marker === '1') {
      var mg = new THREE.BufferGeometry();
      mg.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
      marker = new THREE.Points(mg, new THREE.PointsMaterial({ color: 0xff00ff, size: 10, sizeAttenuation: false, depthTest: false }));
      marker.renderOrder = 1000; marker.frustumCulled = false;
      world.add(marker);
    }

    // ---- user interface -------------------------------------------------------------------------
    var slider = document.getElementById('slider'), playBtn = document.getElementById('play');
    var speedSel = document.getElementById('speed'), armSel = document.getElementById('arm');
    var info = document.getElementById('info');
    slider.max = String(scene.samples - 1);
    if (arms.length > 1) {
      arms.forEach(function (i, a) { var o = document.createElement('option'); o.value = String(a); o.textContent = scene.tracks[i].label; armSel.appendChild(o); });
      armSel.value = String(armIndex);
    } else {
      document.getElementById('arm-choice').style.display = 'none';
    }
    if (!ghost) { document.getElementById('show-ghost').parentNode.style.display = 'none'; }
    if (scene.samples < 2) { ['play', 'slider', 'speed'].forEach(function (id) { document.getElementById(id).disabled = true; }); }
    document.getElementById('notes').textContent = scene.notes.join(' ');
    drawColourBar(scene);
    drawLegend(scene, arms, ghostIndex);

    var k = 0;
    if (opt.t !== undefined) {
      var t0 = numbers(opt.t, [1, 1], 't')[0];
      k = Math.min(scene.samples - 1, Math.round(Math.min(Math.max(t0, 0), scene.duration_s) * scene.rate_hz));
    }
    function time(kk) { return Math.min(kk / scene.rate_hz, scene.duration_s); }
    function fmt(x, d) { return x.toFixed(d); }
    function text() {
      var tr = scene.tracks[arms[armIndex]];
      var lines = ['<div class="title"></div>', '<div class="source"></div>'];
      lines.push('<div class="value">t = ' + fmt(time(k), 2) + ' s of ' + fmt(scene.duration_s, 2) + ' s</div>');
      if (tr.errors) {
        var e = tr.errors[k], mx = 0;
        for (var i = 0; i < tr.errors.length; i++) { mx = Math.max(mx, tr.errors[i]); }
        lines.push('<div class="value">tip error to the ' + scene.tracks[ghostIndex].label + ': ' + fmt(e, 1) + ' mm (largest ' + fmt(mx, 1) + ' mm)</div>');
      }
      if (tr.pressures) {
        var nc = sk.chambers.length, lo = Infinity, hi = -Infinity;
        for (var c = 0; c < nc; c++) { lo = Math.min(lo, tr.pressures[k * nc + c]); hi = Math.max(hi, tr.pressures[k * nc + c]); }
        lines.push('<div class="value">pressures ' + fmt(lo, 0) + ' to ' + fmt(hi, 0) + ' kPa (limits ' + fmt(scene.pressure_range_kpa[0], 0) + ' to ' + fmt(scene.pressure_range_kpa[1], 0) + ' kPa)</div>');
      }
      info.innerHTML = lines.join('');
      info.querySelector('.title').textContent = scene.title + ': ' + tr.label;
      info.querySelector('.source').textContent = scene.source;
    }
    function render() {
      if (ghost) { ghost.update(scene, k, -1); }
      arm.update(scene, k, highlight);
      ghostGroup.visible = document.getElementById('show-ghost').checked;
      paths.visible = document.getElementById('show-paths').checked;
      pathLines.forEach(function (l) {
        var own = l.userData.track === arms[armIndex] || l.userData.track === ghostIndex;
        if (l.material.opacity !== undefined && scene.tracks[l.userData.track].role === 'arm') { l.material.opacity = own ? 1 : 0.3; }
      });
      if (marker) {
        marker.geometry.attributes.position.setXYZ(0, arm.tip.x, arm.tip.y, arm.tip.z);
        marker.geometry.attributes.position.needsUpdate = true;
      }
      light.position.copy(camera.position).add(new THREE.Vector3(0, 0, dist));
      slider.value = String(k);
      text();
      renderer.render(world, camera);
      statusEl.setAttribute('data-sample', String(k));
      statusEl.setAttribute('data-time', String(time(k)));
    }

    var playing = false, last = null, clock = 0;
    function frame(now) {
      if (!playing) { return; }
      if (last !== null) {
        clock += (now - last) / 1000 * Number(speedSel.value);
        k = Math.min(scene.samples - 1, Math.round(clock * scene.rate_hz));
        if (k >= scene.samples - 1) { playing = false; playBtn.innerHTML = '&#9654;'; }
      }
      last = now;
      render();
      if (playing) { requestAnimationFrame(frame); }
    }
    function setPlaying(on) {
      playing = on;
      playBtn.innerHTML = on ? '&#10074;&#10074;' : '&#9654;';
      if (on) {
        if (k >= scene.samples - 1) { k = 0; }
        clock = time(k); last = null;
        requestAnimationFrame(frame);
      }
    }
    playBtn.addEventListener('click', function () { setPlaying(!playing); });
    window.addEventListener('keydown', function (e) { if (e.code === 'Space' && e.target.tagName !== 'SELECT') { e.preventDefault(); setPlaying(!playing); } });
    slider.addEventListener('input', function () { setPlaying(false); k = Number(slider.value); render(); });
    armSel.addEventListener('change', function () { armIndex = Number(armSel.value); makeArm(); render(); });
    ['show-ghost', 'show-paths'].forEach(function (id) { document.getElementById(id).addEventListener('change', render); });
    controls.addEventListener('change', function () { if (!playing) { render(); } });
    window.addEventListener('resize', function () {
      renderer.setSize(window.innerWidth, window.innerHeight, false);
      camera.aspect = window.innerWidth / window.innerHeight;
      camera.updateProjectionMatrix();
      render();
    });

    if (opt.speed !== undefined) {
      if (!Array.prototype.some.call(speedSel.options, function (o) { return o.value === opt.speed; })) {
        throw new Error('option speed=' + opt.speed + ': one of 0.1, 0.25, 0.5, 1, 2');
      }
      speedSel.value = opt.speed;
    }
    render();
    statusEl.setAttribute('data-state', errors.length || (window.softplanErrors || []).length ? 'failed' : 'rendered');
    if (opt.play === '1' && scene.samples > 1) { setPlaying(true); }
  }

  function drawColourBar(scene) {
    var side = document.getElementById('side');
    if (!scene.pressure_range_kpa) { document.getElementById('colourbar').style.display = 'none'; return; }
    var c = document.getElementById('colourbar'), g = c.getContext('2d');
    for (var y = 0; y < c.height; y++) {
      var rgb = mapColour(scene.colormap, 1 - y / (c.height - 1));
      g.fillStyle = 'rgb(' + rgb.join(',') + ')';
      g.fillRect(0, y, c.width, 1);
    }
    var r = scene.pressure_range_kpa, labels = document.getElementById('bar-labels');
    [0, 0.25, 0.5, 0.75, 1].forEach(function (f) {
      var s = document.createElement('span');
      s.style.top = (1 + (1 - f) * (c.height - 1)) + 'px';
      s.textContent = (r[0] + f * (r[1] - r[0])).toFixed(0) + (f === 1 ? ' kPa' : '');
      labels.appendChild(s);
    });
    side.title = 'chamber pressure (gauge)';
  }

  function drawLegend(scene, arms, ghostIndex) {
    var el = document.getElementById('legend');
    function row(colour, label, dashed) {
      var d = document.createElement('div'), i = document.createElement('i');
      i.style.background = dashed ? 'repeating-linear-gradient(90deg,' + colour + ' 0 5px,transparent 5px 8px)' : colour;
      d.appendChild(i); d.appendChild(document.createTextNode(label)); el.appendChild(d);
    }
    if (ghostIndex >= 0) { row(scene.tracks[ghostIndex].colour, scene.tracks[ghostIndex].label + ' (ghost)', true); }
    if (scene.samples > 1) { arms.forEach(function (i) { row(scene.tracks[i].colour, scene.tracks[i].label); }); }
    if (scene.targets.length) { row('#d62728', 'targets'); }
    var g = document.createElement('div');
    g.textContent = 'grid ' + (scene.grid.spacing_m * 100).toFixed(scene.grid.spacing_m < 0.1 ? 1 : 0) + ' cm; axes x y z = red green blue';
    el.appendChild(g);
  }

  try {
    main();
  } catch (e) {
    fail(e && e.message ? e.message : String(e));
  }
})();
