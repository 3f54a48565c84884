// legforce view: renders the scene of legforce/view/scene.py (format legforce-scene/1) with
// three.js (window.LEGFORCE_THREE, bundled by tools/three_bundle). World frame, z up, metres and
// newtons. The first frame is drawn synchronously when the page loads (a headless screenshot
// sees it); later frames are drawn on demand (the time slider, the orbit controls).
(function () {
  "use strict";
  var lib = window.LEGFORCE_THREE;
  var THREE = lib.THREE;
  var scene = JSON.parse(document.getElementById("legforce-scene").textContent);
  var span = scene.span_m;
  var COLORS = {
    background: 0xf3f5f8,
    body: 0x2f6db5,
    leg: 0x5a7fa8,
    joint: 0x26456b,
    sole: 0x1b1b1b,
    force: 0xd62020,
    cone: 0x2ca02c,
    polygon: 0x1f3fbf,
    com: 0x111111,
    inside: 0x1a9a3a,
    outside: 0xe07b00,
    terrainLow: [0.80, 0.74, 0.62],
    terrainHigh: [0.60, 0.50, 0.38],
  };

  // -- renderer, camera, lights ---------------------------------------------------------------
  var container = document.getElementById("legforce-view");
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  container.appendChild(renderer.domElement);
  var world = new THREE.Scene();
  world.background = new THREE.Color(COLORS.background);
  var cam = scene.camera;
  var camera = new THREE.PerspectiveCamera(
    cam.fov_deg, window.innerWidth / window.innerHeight, span / 200, span * 200
  );
  camera.up.set(cam.up[0], cam.up[1], cam.up[2]);
  camera.position.set(cam.position[0], cam.position[1], cam.position[2]);
  camera.lookAt(cam.target[0], cam.target[1], cam.target[2]);
  var controls = new lib.OrbitControls(camera, renderer.domElement);
  controls.target.set(cam.target[0], cam.target[1], cam.target[2]);
  controls.update();
  world.add(new THREE.HemisphereLight(0xffffff, 0x8a7f70, 1.6));
  var sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(cam.position[0] + span, cam.position[1] - span, cam.position[2] + 3 * span);
  world.add(sun);

  function v3(p) {
    return new THREE.Vector3(p[0], p[1], p[2]);
  }

  function indexedGeometry(vertices, triangles) {
    // a triangle mesh from the scene's lists: vertices [[x, y, z], ...], triangles [[i, j, k], ...]
    var flat = new Float32Array(vertices.length * 3);
    vertices.forEach(function (p, i) { flat.set(p, 3 * i); });
    var index = [];
    triangles.forEach(function (t) { index.push(t[0], t[1], t[2]); });
    var geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(flat, 3));
    geometry.setIndex(index);
    geometry.computeVertexNormals();
    return geometry;
  }

  // -- terrain (once) ---------------------------------------------------------------------------
  function terrainMesh(patch) {
    var positions = patch.positions;
    if (!positions.length) return null;
    var colors = new Float32Array(positions.length * 3);
    var zmin = Infinity, zmax = -Infinity;
    positions.forEach(function (p) { zmin = Math.min(zmin, p[2]); zmax = Math.max(zmax, p[2]); });
    var range = Math.max(zmax - zmin, 1e-9);
    positions.forEach(function (p, i) {  // shaded by height, light low to dark high
      var t = (p[2] - zmin) / range;
      for (var k = 0; k < 3; k++) {
        colors[3 * i + k] = COLORS.terrainLow[k] + t * (COLORS.terrainHigh[k] - COLORS.terrainLow[k]);
      }
    });
    var geometry = indexedGeometry(positions, patch.triangles);
    geometry.setAttribute("color", new THREE.BufferAttribute(colors, 3));
    var material = new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    return new THREE.Mesh(geometry, material);
  }
  var terrain = terrainMesh(scene.terrain);
  if (terrain) world.add(terrain);

  // -- solids -------------------------------------------------------------------------------------
  var UP = new THREE.Vector3(0, 1, 0);
  var materials = {
    body: new THREE.MeshLambertMaterial({ color: COLORS.body }),
    leg: new THREE.MeshLambertMaterial({ color: COLORS.leg }),
    joint: new THREE.MeshLambertMaterial({ color: COLORS.joint }),
    sole: new THREE.MeshLambertMaterial({ color: COLORS.sole }),
    force: new THREE.MeshBasicMaterial({ color: COLORS.force }),
    // the hidden part of an arrow (inside a wheel, behind a leg) shows faintly through
    forceGhost: new THREE.MeshBasicMaterial({
      color: COLORS.force, transparent: true, opacity: 0.35, depthTest: false, depthWrite: false,
    }),
    cone: new THREE.MeshBasicMaterial({
      color: COLORS.cone, transparent: true, opacity: 0.22, side: THREE.DoubleSide,
      depthWrite: false,
    }),
    // the support polygon is drawn over the terrain (on wavy ground its plane would sink in)
    polygonFill: new THREE.MeshBasicMaterial({
      color: COLORS.polygon, transparent: true, opacity: 0.14, side: THREE.DoubleSide,
      depthWrite: false, depthTest: false,
    }),
    polygonEdge: new THREE.LineBasicMaterial({ color: COLORS.polygon, depthTest: false }),
    // drawn over everything: the centre of mass usually lies inside the body (in the
    // transparent pass, so after the support polygon drawn over the terrain)
    com: new THREE.MeshBasicMaterial({ color: COLORS.com, depthTest: false, transparent: true }),
    inside: new THREE.MeshBasicMaterial({ color: COLORS.inside }),
    outside: new THREE.MeshBasicMaterial({ color: COLORS.outside }),
  };

  function along(mesh, a, b) {
    // place a +y-aligned mesh between points a and b
    var dir = new THREE.Vector3().subVectors(b, a);
    var length = dir.length();
    mesh.position.copy(a).addScaledVector(dir, 0.5);
    if (length > 0) mesh.quaternion.setFromUnitVectors(UP, dir.clone().divideScalar(length));
    return mesh;
  }

  function capsule(c) {
    var a = v3(c.a), b = v3(c.b);
    var length = a.distanceTo(b);
    var geometry = new THREE.CapsuleGeometry(c.radius, length, 4, 12);
    return along(new THREE.Mesh(geometry, materials.leg), a, b);
  }

  function sphere(center, radius, material) {
    var mesh = new THREE.Mesh(new THREE.SphereGeometry(radius, 18, 12), material);
    mesh.position.copy(v3(center));
    return mesh;
  }

  function body(solid) {
    if (!solid.vertices.length) return null;
    return new THREE.Mesh(indexedGeometry(solid.vertices, solid.triangles), materials.body);
  }

  function arrow(from, vector, material) {
    // shaft and head along vector (its length in metres), from the point `from`
    var group = new THREE.Group();
    var length = vector.length();
    if (length <= 0) return group;
    var dir = vector.clone().divideScalar(length);
    var head = Math.min(0.4 * length, 0.06 * span);
    var shaftRadius = 0.008 * span, headRadius = 0.02 * span;
    var tail = v3([from.x, from.y, from.z]);
    var neck = tail.clone().addScaledVector(dir, length - head);
    var tip = tail.clone().addScaledVector(dir, length);
    var shaft = new THREE.CylinderGeometry(shaftRadius, shaftRadius, length - head, 12);
    group.add(along(new THREE.Mesh(shaft, material), tail, neck));
    var cone = new THREE.ConeGeometry(headRadius, head, 16);
    group.add(along(new THREE.Mesh(cone, material), neck, tip));
    return group;
  }

  function frictionCone(contact) {
    var h = scene.scale.cone_height_m;
    var n = v3(contact.normal);
    var apex = v3(contact.point);
    var geometry = new THREE.ConeGeometry(contact.mu * h, h, 32, 1, true);
    var mesh = new THREE.Mesh(geometry, materials.cone);
    // ConeGeometry's apex is at +y: turn +y to -n so the cone opens along n from the contact
    mesh.quaternion.setFromUnitVectors(UP, n.clone().negate());
    mesh.position.copy(apex).addScaledVector(n, 0.5 * h);
    return mesh;
  }

  function contactFrame(contact) {
    var L = scene.scale.axis_length_m;
    var p = contact.point;
    var axes = [contact.t1, contact.t2, contact.normal];
    var tints = [[0.85, 0.1, 0.1], [0.1, 0.6, 0.1], [0.1, 0.2, 0.9]];
    var positions = [], colors = [];
    axes.forEach(function (axis, k) {
      positions.push(p[0], p[1], p[2], p[0] + L * axis[0], p[1] + L * axis[1], p[2] + L * axis[2]);
      colors.push.apply(colors, tints[k].concat(tints[k]));
    });
    var geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
    geometry.setAttribute("color", new THREE.Float32BufferAttribute(colors, 3));
    return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  }

  function supportPolygon(points) {
    var group = new THREE.Group();
    if (points.length < 3) return group;
    var lift = 0.004 * span;
    var ring = points.map(function (p) { return new THREE.Vector3(p[0], p[1], p[2] + lift); });
    var line = new THREE.BufferGeometry().setFromPoints(ring);
    var edge = new THREE.LineLoop(line, materials.polygonEdge);
    edge.renderOrder = 6;
    group.add(edge);
    var flat = [];
    for (var i = 1; i + 1 < ring.length; i++) {
      [ring[0], ring[i], ring[i + 1]].forEach(function (q) { flat.push(q.x, q.y, q.z); });
    }
    var fill = new THREE.BufferGeometry();
    fill.setAttribute("position", new THREE.Float32BufferAttribute(flat, 3));
    var area = new THREE.Mesh(fill, materials.polygonFill);
    area.renderOrder = 6;
    group.add(area);
    return group;
  }

  function centreOfMass(frame) {
    var group = new THREE.Group();
    var com = v3(frame.com), projection = v3(frame.com_projection);
    var ball = sphere(frame.com, 0.018 * span, materials.com);
    ball.renderOrder = 10;
    group.add(ball);
    var drop = new THREE.BufferGeometry().setFromPoints([com, projection]);
    var dashed = new THREE.Line(
      drop, new THREE.LineDashedMaterial({
        color: COLORS.com, dashSize: 0.02 * span, gapSize: 0.015 * span, depthTest: false,
      })
    );
    dashed.renderOrder = 10;
    dashed.computeLineDistances();
    group.add(dashed);
    var inside = frame.ssm_m !== null && frame.ssm_m > 0;
    var disc = new THREE.Mesh(
      new THREE.CylinderGeometry(0.02 * span, 0.02 * span, 0.004 * span, 24),
      inside ? materials.inside : materials.outside
    );
    disc.quaternion.setFromUnitVectors(UP, new THREE.Vector3(0, 0, 1));
    disc.position.copy(projection).add(new THREE.Vector3(0, 0, 0.004 * span));
    group.add(disc);
    return group;
  }

  // -- the URDF's visual meshes (built once; each frame moves them) -------------------------------
  var visuals = (scene.meshes || []).map(function (m) {
    var geometry = indexedGeometry(m.vertices, m.triangles);
    var color = new THREE.Color(m.color[0], m.color[1], m.color[2]);
    var material = new THREE.MeshLambertMaterial({
      color: color, flatShading: true, side: THREE.DoubleSide,
      transparent: m.color[3] < 1, opacity: m.color[3],
    });
    var mesh = new THREE.Mesh(geometry, material);
    mesh.visible = false;
    world.add(mesh);
    return mesh;
  });

  function poseVisuals(poses) {
    visuals.forEach(function (mesh, k) {
      var p = poses ? poses[k] : null;
      mesh.visible = !!p;
      if (p) {
        mesh.position.set(p[0], p[1], p[2]);
        mesh.quaternion.set(p[3], p[4], p[5], p[6]);
      }
    });
  }

  // -- the force scale bar: on the screen, at the orbit centre's depth, redrawn at every view --
  // (a round force, 1, 2 or 5 times a power of ten, whose arrow at the orbit centre is 56 to
  // 140 pixels long: it reads at any zoom, unlike an arrow standing in the scene)
  var SCALE_BAR_MAX_PX = 140;
  var scaleBar = el("div", "", [el("div", "bar"), el("span", "text")]);
  scaleBar.id = "scalebar";
  container.appendChild(scaleBar);
  function roundForce(limitN) {
    // the largest 1, 2 or 5 x 10^k not above limitN
    var power = Math.pow(10, Math.floor(Math.log10(limitN)));
    var mantissa = limitN / power;
    return (mantissa >= 5 ? 5 : mantissa >= 2 ? 2 : 1) * power;
  }
  function placeScaleBar() {
    var mPerN = scene.scale.m_per_N;
    scaleBar.style.display = mPerN > 0 ? "" : "none";
    if (!(mPerN > 0)) return;
    var distance = camera.position.distanceTo(controls.target);
    var pxPerM = window.innerHeight / (2 * distance * Math.tan(camera.fov * Math.PI / 360));
    var force = roundForce(SCALE_BAR_MAX_PX / (pxPerM * mPerN));
    var text = force >= 1 ? String(Math.round(force)) : force.toPrecision(1);
    scaleBar.firstChild.style.width = (force * mPerN * pxPerM).toFixed(1) + "px";
    scaleBar.lastChild.textContent = text + " N";
    scaleBar.setAttribute("data-force-n", text);
  }

  // -- labels (HTML, placed by projection) --------------------------------------------------------
  var labels = [];
  function label(text, point, cls) {
    var div = document.createElement("div");
    div.className = "label " + (cls || "");
    div.textContent = text;
    container.appendChild(div);
    labels.push({ div: div, point: point });
  }
  function clearLabels() {
    labels.forEach(function (l) { l.div.remove(); });
    labels = [];
  }
  function placeLabels() {
    var w = window.innerWidth, h = window.innerHeight;
    labels.forEach(function (l) {
      var p = l.point.clone().project(camera);
      var visible = p.z < 1 && Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1;
      l.div.style.display = visible ? "block" : "none";
      l.div.style.left = ((p.x + 1) / 2 * w).toFixed(1) + "px";
      l.div.style.top = ((1 - p.y) / 2 * h).toFixed(1) + "px";
    });
  }

  // -- one frame ----------------------------------------------------------------------------------
  var current = new THREE.Group();
  world.add(current);
  var frameIndex = 0;

  function disposeGroup(group) {
    group.traverse(function (o) { if (o.geometry) o.geometry.dispose(); });
    group.clear();
  }

  function fmt(x, digits) {
    return x === null || x === undefined ? "-" : Number(x).toFixed(digits);
  }

  // -- the side panel: built as DOM nodes, every text of the scene as a text node -------------
  // (names come from the user's robot and terrain files: text, never markup)
  function el(tag, className, children) {
    var node = document.createElement(tag);
    if (className) node.className = className;
    (children || []).forEach(function (child) {
      node.appendChild(typeof child === "string" ? document.createTextNode(child) : child);
    });
    return node;
  }

  function contactRow(c) {
    var f = c.force_N;
    var n = f ? f[0] * c.normal[0] + f[1] * c.normal[1] + f[2] * c.normal[2] : null;
    var t = f ? Math.sqrt(Math.max(f[0] * f[0] + f[1] * f[1] + f[2] * f[2] - n * n, 0)) : null;
    var use = f && n > 0 ? t / (c.mu * n) : null;
    var cells = [String(c.foot), fmt(n, 2), fmt(t, 2), fmt(use, 3), String(c.state || "")];
    return el("tr", "", cells.map(function (text) { return el("td", "", [text]); }));
  }

  function forceTable(frame) {
    var heads = ["foot", "N [N]", "T [N]", "T/(\u03bcN)", "state"];
    var rows = [el("tr", "", heads.map(function (text) { return el("th", "", [text]); }))];
    return el("table", "", rows.concat((frame.contacts || []).map(contactRow)));
  }

  function key() {
    return el("div", "key", [
      el("span", "swatch force"), "foot force on the foot (scale bar, lower right)", el("br"),
      el("span", "swatch cone"), "friction cone (\u03bc) ", el("span", "swatch polygon"),
      "support polygon", el("br"),
      el("span", "swatch com"), "centre of mass and its projection (green: inside)", el("br"),
      "contact frames: t1 red, t2 green, n blue",
    ]);
  }

  function panel(frame) {
    var residual = frame.residual === null ? "-" : Number(frame.residual).toExponential(2);
    var ssm = frame.ssm_m === null || frame.ssm_m === undefined ? "-" : (1000 * frame.ssm_m).toFixed(1) + " mm";
    var parts = [
      el("h1", "", [String(scene.title)]),
      el("div", "frame", [String(frame.label || "")]),
    ];
    if (frame.failure) {
      parts.push(el("div", "failure", ["not analysed: " + String(frame.failure)]));
    } else {
      parts.push(el("div", "", [
        "equilibrium residual " + residual + " of the weight; stability margin " + ssm,
      ]));
      parts.push(forceTable(frame));
      (frame.notes || []).forEach(function (note) { parts.push(el("div", "note", [String(note)])); });
    }
    parts.push(key());
    var box = document.getElementById("panel");
    box.replaceChildren.apply(box, parts);
  }

  function showFrame(i) {
    frameIndex = Math.max(0, Math.min(scene.frames.length - 1, i));
    var frame = scene.frames[frameIndex];
    disposeGroup(current);
    clearLabels();
    panel(frame);
    poseVisuals(frame.robot ? frame.robot.mesh_poses : null);
    if (frame.robot) {
      var robot = frame.robot;
      if (!robot.mesh_poses) {  // no URDF meshes: the robot as solids along its joints
        var plate = body(robot.body);
        if (plate) current.add(plate);
        robot.capsules.forEach(function (c) { current.add(capsule(c)); });
        robot.joints.forEach(function (j) { current.add(sphere(j.center, j.radius, materials.joint)); });
        robot.soles.forEach(function (s) { current.add(sphere(s.center, s.radius, materials.sole)); });
      }
      frame.contacts.forEach(function (c) {
        current.add(contactFrame(c));
        current.add(frictionCone(c));
        if (c.force_N) {
          var f = v3(c.force_N).multiplyScalar(scene.scale.m_per_N);
          current.add(arrow(v3(c.point), f, materials.force));
          var ghost = arrow(v3(c.point), f, materials.forceGhost);
          ghost.traverse(function (o) { o.renderOrder = 5; });
          current.add(ghost);
        }
        label(c.foot, v3(c.point), "foot");
      });
      current.add(supportPolygon(frame.polygon));
      current.add(centreOfMass(frame));
    }
    var slider = document.getElementById("time");
    if (slider) slider.value = String(frameIndex);
    var stamp = document.getElementById("stamp");
    if (stamp) stamp.textContent = frame.time_s === null ? "" : "t = " + frame.time_s.toFixed(3) + " s";
    render();
  }

  function render() {
    renderer.render(world, camera);
    placeLabels();
    placeScaleBar();
  }

  // -- the gait player ----------------------------------------------------------------------------
  var timer = null;
  function player() {
    if (scene.frames.length < 2) return;
    var box = document.getElementById("player");
    var play = el("button", "", ["play"]);
    play.id = "play";
    play.type = "button";
    var time = el("input");
    time.id = "time";
    time.type = "range";
    time.min = "0";
    time.max = String(scene.frames.length - 1);
    time.step = "1";
    time.value = "0";
    var stamp = el("span");
    stamp.id = "stamp";
    box.replaceChildren(play, time, stamp);
    document.getElementById("time").addEventListener("input", function (e) {
      showFrame(parseInt(e.target.value, 10));
    });
    document.getElementById("play").addEventListener("click", function (e) {
      if (timer) {
        clearInterval(timer);
        timer = null;
        e.target.textContent = "play";
        return;
      }
      e.target.textContent = "pause";
      var period = scene.frames.length > 1 && scene.frames[1].time_s !== null
        ? Math.max(1000 * (scene.frames[1].time_s - scene.frames[0].time_s), 30) : 100;
      timer = setInterval(function () { showFrame((frameIndex + 1) % scene.frames.length); }, period);
    });
  }

  controls.addEventListener("change", render);
  window.addEventListener("resize", function () {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });

  // "#clean" hides the panel, the player, the labels and the scale bar (a bare render, for pixel
  // tests); "#zoom=K" opens the view K times farther from the orbit centre (K < 1: nearer)
  if (/clean/.test(window.location.hash)) document.body.classList.add("clean");
  var zoom = /zoom=([0-9]*\.?[0-9]+)/.exec(window.location.hash);
  if (zoom && parseFloat(zoom[1]) > 0) {
    camera.position.sub(controls.target).multiplyScalar(parseFloat(zoom[1])).add(controls.target);
    controls.update();
  }
  player();
  var start = /frame=(\d+)/.exec(window.location.hash);
  showFrame(start ? parseInt(start[1], 10) : 0);
  document.body.setAttribute("data-rendered", String(scene.frames.length));
  window.legforceView = { scene: scene, camera: camera, showFrame: showFrame, render: render };
})();
