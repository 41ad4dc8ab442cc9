// eomgen trajectory viewer: plain WebGL 1, no libraries, no network.
// Data (id "trajectory"): times, per body coloured meshes (parts) in its mechanical frame and
// keyframes of that frame in the inertial frame (translation, quaternion
// [x, y, z, w]), the system CoM per keyframe, and the model size.
// URL hash: #t=5 shows t = 5 s paused; also speed=2, frames=0|1, trail=0|1, xray=0|1.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("trajectory").textContent);
  const times = data.times, nFrames = times.length;
  const t0 = times[0], t1 = times[nFrames - 1];
  const $ = (id) => document.getElementById(id);
  const canvas = $("view");
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    $("message").textContent = "WebGL is not available in this browser.";
    return;
  }

  // ---- small matrix helpers (column-major 4x4) ----
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
  }
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const normalize = (a) => { const n = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / n, a[1] / n, a[2] / n]; };
  function lookAt(eye, target, up) {
    const z = normalize(sub(eye, target)), x = normalize(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  function multiply(a, b) {
    const out = new Float32Array(16);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
    return out;
  }
  // Pose matrix [R(q) p; 0 1], R(q) of a scalar-last Hamilton quaternion.
  function poseMatrix(q, p) {
    const [x, y, z, w] = q;
    return new Float32Array([
      1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
      2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
      2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
      p[0], p[1], p[2], 1]);
  }
  function slerp(a, b, s) {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0) { b = b.map((v) => -v); d = -d; }
    let wa = 1 - s, wb = s;
    if (d < 0.9995) {
      const th = Math.acos(d), sn = Math.sin(th);
      wa = Math.sin((1 - s) * th) / sn; wb = Math.sin(s * th) / sn;
    }
    const q = [0, 1, 2, 3].map((k) => wa * a[k] + wb * b[k]);
    const n = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    return q.map((v) => v / n);
  }

  // ---- shaders ----
  function program(vs, fs) {
    const p = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(p, s);
    }
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    const loc = {};
    for (const n of ["aPos", "aNormal", "aColor"]) loc[n] = gl.getAttribLocation(p, n);
    for (const n of ["uModel", "uViewProj", "uColor", "uLight", "uEye", "uAlpha"]) loc[n] = gl.getUniformLocation(p, n);
    return { p, loc };
  }
  const shaded = program(
    `attribute vec3 aPos; attribute vec3 aNormal; uniform mat4 uModel, uViewProj;
     varying vec3 vNormal, vWorld;
     void main() { vec4 w = uModel * vec4(aPos, 1.0); vWorld = w.xyz;
       vNormal = (uModel * vec4(aNormal, 0.0)).xyz; gl_Position = uViewProj * w; }`,
    `precision mediump float; uniform vec3 uColor, uLight, uEye; uniform float uAlpha;
     varying vec3 vNormal, vWorld;
     void main() { vec3 n = normalize(vNormal); vec3 v = normalize(uEye - vWorld);
       if (dot(n, v) < 0.0) n = -n;
       float diffuse = max(dot(n, uLight), 0.0), head = max(dot(n, v), 0.0);
       gl_FragColor = vec4(uColor * (0.22 + 0.55 * diffuse + 0.3 * head), uAlpha); }`);
  const flat = program(
    `attribute vec3 aPos; attribute vec3 aColor; uniform mat4 uModel, uViewProj; varying vec3 vColor;
     void main() { vColor = aColor; gl_Position = uViewProj * uModel * vec4(aPos, 1.0); }`,
    `precision mediump float; varying vec3 vColor; void main() { gl_FragColor = vec4(vColor, 1.0); }`);

  function buffer(array, target) {
    const b = gl.createBuffer();
    gl.bindBuffer(target || gl.ARRAY_BUFFER, b);
    gl.bufferData(target || gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
    return b;
  }
  function attribute(loc, buf, size) {
    if (loc < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.enableVertexAttribArray(loc);
    gl.vertexAttribPointer(loc, size, gl.FLOAT, false, 0, 0);
  }

  // ---- scene ----
  const bodies = data.bodies.map((b) => ({
    parts: b.parts.map((p) => ({
      color: p.color,
      position: buffer(new Float32Array(p.positions)),
      normal: buffer(new Float32Array(p.normals)),
      index: buffer(new Uint16Array(p.indices), gl.ELEMENT_ARRAY_BUFFER),
      count: p.indices.length,
    })),
    axes: axesTriad(b.axis_length),
    translation: b.translation,
    rotation: b.rotation,
  }));
  function axesTriad(len) {
    const p = [0, 0, 0, len, 0, 0, 0, 0, 0, 0, len, 0, 0, 0, 0, 0, 0, len];
    const c = [1, .25, .25, 1, .25, .25, .3, 1, .3, .3, 1, .3, .35, .55, 1, .35, .55, 1];
    return { position: buffer(new Float32Array(p)), color: buffer(new Float32Array(c)), count: 6 };
  }
  const worldAxes = axesTriad(0.5 * data.size);
  const trail = { position: buffer(new Float32Array(data.com)), color: buffer(new Float32Array(
    Array.from({ length: nFrames }, () => [1, 0.85, 0.2]).flat())) };
  const identity = poseMatrix([0, 0, 0, 1], [0, 0, 0]);

  // ---- state ----
  const state = { t: t0, playing: true, speed: 1, frames: true, trail: true, xray: false,
                  azimuth: -0.9, elevation: 0.45, distance: 4.5 * data.size };
  function frameAt(t) { // last keyframe at or before t, and the fraction to the next
    let lo = 0, hi = nFrames - 1;
    if (t <= times[0]) return [0, 0];
    if (t >= times[hi]) return [hi, 0];
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (times[mid] <= t) lo = mid; else hi = mid; }
    return [lo, (t - times[lo]) / (times[lo + 1] - times[lo])];
  }
  const vec = (flatArray, k, n) => Array.from(flatArray.slice(k * n, k * n + n));
  function lerp3(flatArray, k, s) {
    const a = vec(flatArray, k, 3);
    if (s === 0) return a;
    const b = vec(flatArray, k + 1, 3);
    return a.map((v, i) => v + s * (b[i] - v));
  }
  function rotationAt(flatArray, k, s) {
    const a = vec(flatArray, k, 4);
    return s === 0 ? a : slerp(a, vec(flatArray, k + 1, 4), s);
  }

  // ---- drawing ----
  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.118, 0.129, 0.157, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);

    const [k, s] = frameAt(state.t);
    const target = lerp3(data.com, k, s);
    const ce = Math.cos(state.elevation);
    const eye = [0, 1, 2].map((i) => target[i] + state.distance *
      [ce * Math.cos(state.azimuth), ce * Math.sin(state.azimuth), Math.sin(state.elevation)][i]);
    const viewProj = multiply(perspective(0.8, w / h, state.distance / 200, state.distance * 50),
      lookAt(eye, target, [0, 0, 1]));
    const light = normalize([0.4, -0.5, 0.9]);

    gl.useProgram(shaded.p);
    gl.uniformMatrix4fv(shaded.loc.uViewProj, false, viewProj);
    gl.uniform3fv(shaded.loc.uLight, light);
    gl.uniform3fv(shaded.loc.uEye, eye);
    // X-ray: translucent bodies (no depth writes) show what is inside the bus.
    gl.uniform1f(shaded.loc.uAlpha, state.xray ? 0.35 : 1.0);
    if (state.xray) { gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); gl.depthMask(false); }
    const poses = bodies.map((b) => poseMatrix(rotationAt(b.rotation, k, s), lerp3(b.translation, k, s)));
    bodies.forEach((b, i) => {
      gl.uniformMatrix4fv(shaded.loc.uModel, false, poses[i]);
      for (const p of b.parts) {
        gl.uniform3fv(shaded.loc.uColor, p.color);
        attribute(shaded.loc.aPos, p.position, 3);
        attribute(shaded.loc.aNormal, p.normal, 3);
        gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, p.index);
        gl.drawElements(gl.TRIANGLES, p.count, gl.UNSIGNED_SHORT, 0);
      }
    });
    if (shaded.loc.aNormal >= 0) gl.disableVertexAttribArray(shaded.loc.aNormal);
    gl.disable(gl.BLEND);
    gl.depthMask(true);

    gl.useProgram(flat.p);
    gl.uniformMatrix4fv(flat.loc.uViewProj, false, viewProj);
    const lines = (model, item, mode, count) => {
      gl.uniformMatrix4fv(flat.loc.uModel, false, model);
      attribute(flat.loc.aPos, item.position, 3);
      attribute(flat.loc.aColor, item.color, 3);
      gl.drawArrays(mode, 0, count);
    };
    lines(identity, worldAxes, gl.LINES, worldAxes.count);
    gl.disable(gl.DEPTH_TEST); // frames and trail stay visible inside the bodies
    if (state.frames) bodies.forEach((b, i) => lines(poses[i], b.axes, gl.LINES, b.axes.count));
    if (state.trail && k > 0) lines(identity, trail, gl.LINE_STRIP, k + 1);
    if (flat.loc.aColor >= 0) gl.disableVertexAttribArray(flat.loc.aColor);

    $("time").textContent = "t = " + state.t.toFixed(3) + " s";
    $("slider").value = String(state.t);
  }

  // ---- controls ----
  const slider = $("slider");
  slider.min = String(t0); slider.max = String(t1);
  function setPlaying(p) { state.playing = p; $("play").textContent = p ? "Pause" : "Play"; }
  $("play").onclick = () => { if (!state.playing && state.t >= t1) state.t = t0; setPlaying(!state.playing); };
  slider.oninput = () => { state.t = Number(slider.value); setPlaying(false); draw(); };
  $("speed").onchange = (e) => { state.speed = Number(e.target.value); };
  $("frames").onchange = (e) => { state.frames = e.target.checked; draw(); };
  $("trail").onchange = (e) => { state.trail = e.target.checked; draw(); };
  $("xray").onchange = (e) => { state.xray = e.target.checked; draw(); };
  window.addEventListener("keydown", (e) => { if (e.code === "Space") { e.preventDefault(); $("play").click(); } });
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    state.azimuth -= 0.01 * (e.clientX - drag[0]);
    state.elevation = Math.max(-1.5, Math.min(1.5, state.elevation + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    state.distance *= Math.exp(0.001 * e.deltaY);
    draw();
  }, { passive: false });
  window.addEventListener("resize", draw);

  function readHash() {
    const params = new URLSearchParams(location.hash.slice(1));
    if (params.has("t")) { state.t = Math.min(t1, Math.max(t0, Number(params.get("t")) || 0)); setPlaying(false); }
    if (params.has("speed")) { state.speed = Number(params.get("speed")) || 1; $("speed").value = String(state.speed); }
    for (const key of ["frames", "trail", "xray"]) {
      if (params.has(key)) { state[key] = params.get(key) !== "0"; $(key).checked = state[key]; }
    }
    draw();
  }
  window.addEventListener("hashchange", readHash);

  let last = null;
  function tick(now) {
    if (state.playing && last !== null) {
      state.t += state.speed * (now - last) / 1000;
      if (state.t > t1) state.t = t0 + (state.t - t1) % Math.max(t1 - t0, 1e-9);
      draw();
    }
    last = now;
    requestAnimationFrame(tick);
  }
  readHash(); // draws the first frame synchronously
  requestAnimationFrame(tick);
})();
