// cablespace 3-D viewer: draws the workspace models (.glb) of a run in a
// WebGL canvas. Self-contained (no library, no network) so that a report
// page can inline it.
//
//   CablespaceViewer.mount(container, [{ name: "dynamic", glb: "<base64>" }, ...])
//
// Drag to orbit, wheel to zoom, one button per model. It parses the GLB
// itself (header, JSON and BIN chunks, accessors of POSITION, NORMAL and
// the indices, the node hierarchy's transforms, base colour factors). It
// never throws and never logs: without WebGL, or on a file it cannot read,
// it says so in the container.
(function () {
  "use strict";

  var GL_FLOAT = 5126;
  var COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };
  var ARRAYS = {
    5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array,
    5125: Uint32Array, 5126: Float32Array
  };

  function base64Bytes(text) {
    var binary = atob(text);
    var bytes = new Uint8Array(binary.length);
    for (var i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    return bytes;
  }

  function utf8(bytes) {
    if (typeof TextDecoder !== "undefined") return new TextDecoder("utf-8").decode(bytes);
    var s = "";
    for (var i = 0; i < bytes.length; i++) s += String.fromCharCode(bytes[i]);
    return decodeURIComponent(escape(s));
  }

  // --- 4×4 matrices, column-major as glTF and WebGL store them ---------
  function identity() { return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]; }

  function multiply(a, b) {
    var out = new Array(16);
    for (var c = 0; c < 4; c++) {
      for (var r = 0; r < 4; r++) {
        var s = 0;
        for (var k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        out[c * 4 + r] = s;
      }
    }
    return out;
  }

  function compose(t, q, s) {
    var x = q[0], y = q[1], z = q[2], w = q[3];
    return [
      (1 - 2 * (y * y + z * z)) * s[0], 2 * (x * y + z * w) * s[0], 2 * (x * z - y * w) * s[0], 0,
      2 * (x * y - z * w) * s[1], (1 - 2 * (x * x + z * z)) * s[1], 2 * (y * z + x * w) * s[1], 0,
      2 * (x * z + y * w) * s[2], 2 * (y * z - x * w) * s[2], (1 - 2 * (x * x + y * y)) * s[2], 0,
      t[0], t[1], t[2], 1
    ];
  }

  function transformPoint(m, p) {
    return [
      m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
      m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
      m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]
    ];
  }

  // The inverse transpose of the upper 3×3, for normals.
  function normalMatrix(m) {
    var a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
    var A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    var det = a * A + b * B + c * C;
    if (Math.abs(det) < 1e-30) return [1, 0, 0, 0, 1, 0, 0, 0, 1];
    var inv = 1 / det;
    // Rows of the inverse are the cofactor columns; its transpose is the
    // cofactor matrix / det, stored column-major.
    return [
      A * inv, -(b * i - c * h) * inv, (b * f - c * e) * inv,
      B * inv, (a * i - c * g) * inv, -(a * f - c * d) * inv,
      C * inv, -(a * h - b * g) * inv, (a * e - b * d) * inv
    ];
  }

  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  }

  function lookAt(eye, target, up) {
    var z = norm(sub(eye, target)), x = norm(cross(up, z)), y = cross(z, x);
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1];
  }

  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var l = Math.sqrt(dot(a, a)) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }

  // --- GLB --------------------------------------------------------------
  // Returns { meshes: [{ name, positions, normals, indices, colour, matrix }],
  // min, max } (bounds after the node transforms), or throws an Error
  // that mount() turns into a message.
  function parseGlb(bytes) {
    var view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    if (bytes.byteLength < 20 || view.getUint32(0, true) !== 0x46546c67) throw new Error("not a glTF binary file");
    if (view.getUint32(4, true) !== 2) throw new Error("glTF version " + view.getUint32(4, true) + ", not 2");
    var length = Math.min(view.getUint32(8, true), bytes.byteLength);
    var json = null, bin = null, offset = 12;
    while (offset + 8 <= length) {
      var chunkLength = view.getUint32(offset, true), type = view.getUint32(offset + 4, true);
      var start = offset + 8;
      if (start + chunkLength > length) throw new Error("a chunk runs past the end of the file");
      if (type === 0x4e4f534a) json = JSON.parse(utf8(bytes.subarray(start, start + chunkLength)));
      else if (type === 0x004e4942) bin = bytes.subarray(start, start + chunkLength);
      offset = start + chunkLength;
    }
    if (!json) throw new Error("no JSON chunk");

    function accessor(index) {
      var a = json.accessors[index];
      var bv = json.bufferViews[a.bufferView];
      if (!bin || (bv.buffer || 0) !== 0) throw new Error("an accessor outside the BIN chunk");
      var Type = ARRAYS[a.componentType], n = COMPONENTS[a.type];
      if (!Type || !n) throw new Error("an accessor of an unknown type");
      var size = Type.BYTES_PER_ELEMENT;
      var base = bin.byteOffset + (bv.byteOffset || 0) + (a.byteOffset || 0);
      var stride = bv.byteStride || size * n;
      var out = new Type(a.count * n);
      if (stride === size * n && base % size === 0) {
        out.set(new Type(bin.buffer, base, a.count * n));
      } else {
        var dv = new DataView(bin.buffer);
        for (var i = 0; i < a.count; i++) {
          for (var k = 0; k < n; k++) {
            var at = base + i * stride + k * size;
            out[i * n + k] = size === 4 ? (Type === Float32Array ? dv.getFloat32(at, true) : dv.getUint32(at, true))
              : size === 2 ? dv.getUint16(at, true) : dv.getUint8(at);
          }
        }
      }
      return out;
    }

    var meshes = [], min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
    function visit(index, parent, depth) {
      if (depth > 64) return;
      var node = json.nodes[index];
      var local = node.matrix ? node.matrix.slice() :
        compose(node.translation || [0, 0, 0], node.rotation || [0, 0, 0, 1], node.scale || [1, 1, 1]);
      var world = multiply(parent, local);
      if (node.mesh !== undefined) {
        var mesh = json.meshes[node.mesh];
        mesh.primitives.forEach(function (p) {
          if ((p.mode === undefined ? 4 : p.mode) !== 4 || p.attributes.POSITION === undefined) return;
          var positions = accessor(p.attributes.POSITION);
          if (json.accessors[p.attributes.POSITION].componentType !== GL_FLOAT) return;
          var normals = p.attributes.NORMAL !== undefined ? accessor(p.attributes.NORMAL) : null;
          var indices = p.indices !== undefined ? accessor(p.indices) : null;
          var material = p.material !== undefined ? json.materials[p.material] : {};
          var pbr = material.pbrMetallicRoughness || {};
          for (var i = 0; i < positions.length; i += 3) {
            var q = transformPoint(world, [positions[i], positions[i + 1], positions[i + 2]]);
            for (var d = 0; d < 3; d++) { min[d] = Math.min(min[d], q[d]); max[d] = Math.max(max[d], q[d]); }
          }
          meshes.push({
            name: mesh.name || node.name || "mesh",
            positions: positions,
            normals: normals,
            indices: indices,
            colour: pbr.baseColorFactor || [0.8, 0.8, 0.8, 1],
            matrix: world
          });
        });
      }
      (node.children || []).forEach(function (c) { visit(c, world, depth + 1); });
    }
    var scene = json.scenes ? json.scenes[json.scene || 0] : { nodes: (json.nodes || []).map(function (_, i) { return i; }) };
    (scene.nodes || []).forEach(function (n) { visit(n, identity(), 0); });
    if (!meshes.length) throw new Error("no triangle meshes");
    return { meshes: meshes, min: min, max: max };
  }

  // Normals from the triangles where a mesh has none.
  function faceNormals(positions, indices) {
    var n = new Float32Array(positions.length);
    var count = indices ? indices.length : positions.length / 3;
    for (var t = 0; t + 2 < count; t += 3) {
      var i = indices ? [indices[t], indices[t + 1], indices[t + 2]] : [t, t + 1, t + 2];
      var p = i.map(function (v) { return [positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]]; });
      var c = cross(sub(p[1], p[0]), sub(p[2], p[0]));
      i.forEach(function (v) { n[3 * v] += c[0]; n[3 * v + 1] += c[1]; n[3 * v + 2] += c[2]; });
    }
    for (var k = 0; k < n.length; k += 3) {
      var u = norm([n[k], n[k + 1], n[k + 2]]);
      n[k] = u[0]; n[k + 1] = u[1]; n[k + 2] = u[2];
    }
    return n;
  }

  // --- WebGL ------------------------------------------------------------
  var VERTEX = [
    "attribute vec3 position;", "attribute vec3 normal;",
    "uniform mat4 model;", "uniform mat4 viewProjection;", "uniform mat3 normalMatrix;",
    "varying vec3 vNormal;", "varying vec3 vWorld;",
    "void main() {",
    "  vec4 world = model * vec4(position, 1.0);",
    "  vWorld = world.xyz;",
    "  vNormal = normalMatrix * normal;",
    "  gl_Position = viewProjection * world;",
    "}"
  ].join("\n");
  // Lambert from a light at the eye plus a fixed one from above, both
  // sides lit (the ground is seen from below when orbiting).
  var FRAGMENT = [
    "precision mediump float;",
    "uniform vec4 colour;", "uniform vec3 eye;",
    "varying vec3 vNormal;", "varying vec3 vWorld;",
    "void main() {",
    "  vec3 n = normalize(vNormal);",
    "  vec3 toEye = normalize(eye - vWorld);",
    "  if (dot(n, toEye) < 0.0) n = -n;",
    "  float head = max(dot(n, toEye), 0.0);",
    "  float sky = max(dot(n, normalize(vec3(0.3, 1.0, 0.2))), 0.0);",
    "  vec3 c = colour.rgb * (0.25 + 0.5 * head + 0.35 * sky);",
    "  gl_FragColor = vec4(pow(c, vec3(1.0 / 2.2)), colour.a);",
    "}"
  ].join("\n");

  function compile(gl, type, source) {
    var s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("a shader did not compile");
    return s;
  }

  function program(gl) {
    var p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error("the shaders did not link");
    return p;
  }

  function say(box, text) {
    box.textContent = "";
    var p = document.createElement("p");
    p.className = "cablespace-viewer-message";
    p.style.cssText = "margin:0;padding:1em;font:14px sans-serif;color:#444;background:#f3f3f3;border:1px solid #ddd";
    p.textContent = text;
    box.appendChild(p);
  }

  function fallbackName(models) {
    for (var i = 0; i < models.length; i++) if (models[i] && models[i].name === "dynamic") return "dynamic";
    return models.length && models[0] && models[0].name ? models[0].name : "dynamic";
  }

  function mount(container, models) {
    try {
      return mountInner(container, models || []);
    } catch (e) {
      try { say(container, "3-D view unavailable (" + (e && e.message ? e.message : "error") + "); open " + fallbackName(models || []) + ".glb in any glTF viewer"); } catch (ignored) { /* nothing left to tell */ }
      return null;
    }
  }

  function mountInner(container, models) {
    var noGl = "3-D view needs WebGL; open " + fallbackName(models) + ".glb in any glTF viewer";
    container.textContent = "";
    var bar = document.createElement("div");
    bar.className = "cablespace-viewer-buttons";
    bar.style.cssText = "margin:0 0 6px 0";
    var canvas = document.createElement("canvas");
    canvas.className = "cablespace-viewer-canvas";
    canvas.style.cssText = "display:block;width:100%;height:480px;background:#fff;touch-action:none;cursor:grab;border:1px solid #ddd";
    var note = document.createElement("div");
    note.style.cssText = "font:12px sans-serif;color:#666;margin-top:4px";
    note.textContent = "drag to orbit, wheel to zoom";
    container.appendChild(bar);
    container.appendChild(canvas);
    container.appendChild(note);

    var gl = null, webgl2 = false;
    try {
      var options = { antialias: true, preserveDrawingBuffer: true };
      gl = canvas.getContext("webgl2", options);
      webgl2 = !!gl;
      if (!gl) gl = canvas.getContext("webgl", options) || canvas.getContext("experimental-webgl", options);
    } catch (e) { gl = null; }
    if (!gl) { say(container, noGl); return null; }
    var uint32 = webgl2 || !!gl.getExtension("OES_element_index_uint");
    var shader = program(gl);
    var loc = {
      position: gl.getAttribLocation(shader, "position"),
      normal: gl.getAttribLocation(shader, "normal"),
      model: gl.getUniformLocation(shader, "model"),
      viewProjection: gl.getUniformLocation(shader, "viewProjection"),
      normalMatrix: gl.getUniformLocation(shader, "normalMatrix"),
      colour: gl.getUniformLocation(shader, "colour"),
      eye: gl.getUniformLocation(shader, "eye")
    };

    var scenes = {}, current = null, buttons = [], lost = false;
    var camera = { yaw: 0.6, pitch: 0.45, distance: 1, target: [0, 0, 0], radius: 1 };

    function upload(model) {
      var parsed = parseGlb(base64Bytes(model.glb));
      var draws = parsed.meshes.map(function (m) {
        if (m.indices instanceof Uint32Array && !uint32) throw new Error("32-bit indices are not supported here");
        var normals = m.normals || faceNormals(m.positions, m.indices);
        var pb = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, pb);
        gl.bufferData(gl.ARRAY_BUFFER, m.positions, gl.STATIC_DRAW);
        var nb = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, nb);
        gl.bufferData(gl.ARRAY_BUFFER, normals, gl.STATIC_DRAW);
        var ib = null, type = 0, count = m.positions.length / 3;
        if (m.indices) {
          ib = gl.createBuffer();
          gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ib);
          var indices = m.indices instanceof Int8Array || m.indices instanceof Int16Array ? new Uint16Array(m.indices) : m.indices;
          gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
          type = indices instanceof Uint32Array ? gl.UNSIGNED_INT : indices instanceof Uint16Array ? gl.UNSIGNED_SHORT : gl.UNSIGNED_BYTE;
          count = indices.length;
        }
        return { positions: pb, normals: nb, indices: ib, type: type, count: count, colour: m.colour, matrix: m.matrix, normalMatrix: normalMatrix(m.matrix) };
      });
      var centre = [0, 1, 2].map(function (d) { return (parsed.min[d] + parsed.max[d]) / 2; });
      var radius = Math.sqrt(dot(sub(parsed.max, parsed.min), sub(parsed.max, parsed.min))) / 2 || 1;
      return { draws: draws, centre: centre, radius: radius };
    }

    function draw() {
      if (lost || !current) return;
      var width = Math.max(1, Math.round(canvas.clientWidth * (window.devicePixelRatio || 1)));
      var height = Math.max(1, Math.round(canvas.clientHeight * (window.devicePixelRatio || 1)));
      if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
      gl.viewport(0, 0, width, height);
      gl.clearColor(1, 1, 1, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.enable(gl.DEPTH_TEST);
      gl.disable(gl.CULL_FACE);
      gl.useProgram(shader);
      var c = Math.cos(camera.pitch);
      var offset = [Math.sin(camera.yaw) * c, Math.sin(camera.pitch), Math.cos(camera.yaw) * c];
      var eye = [0, 1, 2].map(function (d) { return camera.target[d] + offset[d] * camera.distance; });
      var near = Math.max(camera.distance - 2 * camera.radius, camera.radius * 0.01);
      var projection = perspective(Math.PI / 4, width / height, near, camera.distance + 2 * camera.radius);
      gl.uniformMatrix4fv(loc.viewProjection, false, new Float32Array(multiply(projection, lookAt(eye, camera.target, [0, 1, 0]))));
      gl.uniform3fv(loc.eye, new Float32Array(eye));
      current.draws.forEach(function (d) {
        gl.uniformMatrix4fv(loc.model, false, new Float32Array(d.matrix));
        gl.uniformMatrix3fv(loc.normalMatrix, false, new Float32Array(d.normalMatrix));
        gl.uniform4fv(loc.colour, new Float32Array(d.colour));
        gl.bindBuffer(gl.ARRAY_BUFFER, d.positions);
        gl.enableVertexAttribArray(loc.position);
        gl.vertexAttribPointer(loc.position, 3, gl.FLOAT, false, 0, 0);
        gl.bindBuffer(gl.ARRAY_BUFFER, d.normals);
        gl.enableVertexAttribArray(loc.normal);
        gl.vertexAttribPointer(loc.normal, 3, gl.FLOAT, false, 0, 0);
        if (d.indices) {
          gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, d.indices);
          gl.drawElements(gl.TRIANGLES, d.count, d.type, 0);
        } else {
          gl.drawArrays(gl.TRIANGLES, 0, d.count);
        }
      });
    }

    var pending = false;
    function redraw() {
      if (pending) return;
      pending = true;
      var run = function () { pending = false; try { draw(); } catch (e) { lost = true; say(container, noGl); } };
      if (window.requestAnimationFrame) window.requestAnimationFrame(run); else setTimeout(run, 16);
    }

    function show(index) {
      var model = models[index];
      if (!model) return;
      try {
        if (!scenes[model.name]) scenes[model.name] = upload(model);
      } catch (e) {
        say(container, "cannot show " + model.name + ".glb (" + (e && e.message ? e.message : "error") + "); open it in any glTF viewer");
        lost = true;
        return;
      }
      var keep = current !== null;
      current = scenes[model.name];
      if (!keep) {
        camera.target = current.centre.slice();
        camera.radius = current.radius;
        camera.distance = current.radius * 2.4;
      }
      buttons.forEach(function (b, i) {
        b.setAttribute("aria-pressed", i === index ? "true" : "false");
        b.style.fontWeight = i === index ? "bold" : "normal";
      });
      redraw();
    }

    models.forEach(function (model, index) {
      var b = document.createElement("button");
      b.type = "button";
      b.textContent = model.name;
      b.style.cssText = "margin-right:6px;padding:3px 10px;font:13px sans-serif";
      b.addEventListener("click", function () { show(index); });
      bar.appendChild(b);
      buttons.push(b);
    });

    var drag = null;
    function down(x, y) { drag = { x: x, y: y }; canvas.style.cursor = "grabbing"; }
    function move(x, y) {
      if (!drag) return;
      camera.yaw -= (x - drag.x) * 0.01;
      camera.pitch = Math.max(-1.5, Math.min(1.5, camera.pitch + (y - drag.y) * 0.01));
      drag = { x: x, y: y };
      redraw();
    }
    function up() { drag = null; canvas.style.cursor = "grab"; }
    if (window.PointerEvent) {
      canvas.addEventListener("pointerdown", function (e) {
        down(e.clientX, e.clientY);
        try { canvas.setPointerCapture(e.pointerId); } catch (ignored) { /* capture is optional */ }
      });
      canvas.addEventListener("pointermove", function (e) { move(e.clientX, e.clientY); });
      canvas.addEventListener("pointerup", up);
      canvas.addEventListener("pointercancel", up);
    } else {
      canvas.addEventListener("mousedown", function (e) { down(e.clientX, e.clientY); });
      window.addEventListener("mousemove", function (e) { move(e.clientX, e.clientY); });
      window.addEventListener("mouseup", up);
    }
    canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      var factor = Math.exp((e.deltaY > 0 ? 1 : -1) * 0.1);
      camera.distance = Math.max(camera.radius * 0.05, Math.min(camera.radius * 20, camera.distance * factor));
      redraw();
    }, { passive: false });
    canvas.addEventListener("webglcontextlost", function (e) { e.preventDefault(); lost = true; say(container, noGl); });
    if (window.ResizeObserver) new window.ResizeObserver(redraw).observe(canvas);
    else window.addEventListener("resize", redraw);

    if (!models.length) { say(container, "no 3-D models to show"); return null; }
    var first = 0;
    models.forEach(function (m, i) { if (m.name === "dynamic") first = i; });
    show(first);
    return { show: function (name) { models.forEach(function (m, i) { if (m.name === name) show(i); }); } };
  }

  var api = { mount: mount, parseGlb: parseGlb };
  if (typeof window !== "undefined") window.CablespaceViewer = api;
  if (typeof module !== "undefined" && module.exports) module.exports = api;
})();
