// The wgshade explorer page: it shows the settings, sends them to the server and shows the
// pictures it answers with. One request is in flight at a time; changes made meanwhile are
// sent together, as the newest settings, when the answer comes (they are coalesced).
"use strict";

// This page's session: its own scene and settings on the server, apart from other pages'.
const session = Array.from(crypto.getRandomValues(new Uint8Array(12)),
  (byte) => byte.toString(16).padStart(2, "0")).join("");
const api = (action) => `api/${action}${action.includes("?") ? "&" : "?"}session=${session}`;
const FRAME = "application/x-wgshade-frame";
let sequence = 0;
let inFlight = false;
let pending = false;
let state = {};
let description = null;
let changes = {};   // made here and not yet sent
let framesShown = 0;

const $ = (selector) => document.querySelector(selector);
const $$ = (selector) => Array.from(document.querySelectorAll(selector));

function hex(rgb) {
  return "#" + rgb.map((v) => Math.round(Math.min(Math.max(v, 0), 1) * 255)
    .toString(16).padStart(2, "0")).join("");
}

function rgb(hexText) {
  return [1, 3, 5].map((i) => parseInt(hexText.slice(i, i + 2), 16) / 255);
}

function change(name, value) {
  state[name] = value;
  changes[name] = value;
  request();
}

function request() {
  pending = true;
  if (!inFlight) send();
}

// The server's settings, with this page's changes not yet sent kept over them.
function take(document_) {
  description = document_;
  state = { ...document_.state, ...changes };
  showSettings();
}

// A render's answer: a 4-byte little-endian length, that much JSON (the settings and each
// pane's mode, width and height), then each pane's RGBA rows, top first.
function readFrame(buffer) {
  const length = new DataView(buffer).getUint32(0, true);
  const document_ = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
  let offset = 4 + length;
  for (const pane of document_.panes) {
    const size = pane.width * pane.height * 4;
    pane.pixels = new Uint8ClampedArray(buffer, offset, size);
    offset += size;
  }
  return document_;
}

async function send() {
  pending = false;
  inFlight = true;
  const body = JSON.stringify({ seq: ++sequence, settings: changes });
  changes = {};
  try {
    const answer = await fetch(api("render"), { method: "POST", body,
      headers: { "Content-Type": "application/json" } });
    if (answer.headers.get("Content-Type") === FRAME) {
      $("#error").textContent = "";
      show(readFrame(await answer.arrayBuffer()));
    } else {
      const document_ = await answer.json();
      if (document_.error) {
        $("#error").textContent = document_.error;
        await refresh();   // the server changed nothing: show its settings again
      }   // else a stale request's: a newer one is on its way
    }
  } catch (error) {
    $("#error").textContent = "the server does not answer: " + error;
  }
  inFlight = false;
  if (pending) send();
}

async function refresh() {
  const answer = await fetch(api("state"));
  take(await answer.json());
}

function show(document_) {
  take(document_);
  const panes = $("#panes");
  while (panes.children.length > document_.panes.length) panes.lastChild.remove();
  document_.panes.forEach((pane, index) => {
    let element = panes.children[index];
    if (!element) {
      element = document.createElement("div");
      element.className = "pane";
      element.innerHTML = '<canvas draggable="false"></canvas><span class="caption"></span>' +
        '<div class="row-marker"></div>';
      attachPointer(element);
      panes.appendChild(element);
    }
    element.querySelector(".caption").textContent = pane.mode;
    const canvas = element.querySelector("canvas");
    if (canvas.width !== pane.width || canvas.height !== pane.height) {
      canvas.width = pane.width; canvas.height = pane.height;
    }
    canvas.getContext("2d").putImageData(new ImageData(pane.pixels, pane.width, pane.height), 0, 0);
    element.pixels = pane;
  });
  framesShown += 1;
  drawProfile();
  $("#status").textContent = `${state.width}x${state.height}, request ${document_.seq}`;
}

function showSettings() {
  $("#name").textContent = description.name;
  for (const select of $$("select[data-setting]")) {
    const name = select.dataset.setting;
    if (select.options.length === 0) {
      for (const value of description.choices[name]) select.add(new Option(value, value));
    }
    select.value = state[name];
  }
  for (const input of $$("input[data-setting]")) {
    input.value = state[input.dataset.setting];
    const output = input.parentElement.querySelector("output");
    if (output) output.textContent = Number(state[input.dataset.setting]).toFixed(2);
  }
  const reach = 4 * Math.max(1, Math.hypot(...state.eye.map((v, i) => v - state.look[i])));
  for (const input of $$("input[data-vector]")) {
    const value = state[input.dataset.vector][Number(input.dataset.index)];
    if (input.type === "range") {
      input.min = -reach; input.max = reach;
      input.parentElement.querySelector("output").textContent = value.toFixed(2);
    }
    input.value = value;
  }
  for (const input of $$("input[data-colour]")) input.value = hex(state[input.dataset.colour]);
  const objects = $("#object");
  if (objects.options.length !== description.objects.length) {
    objects.innerHTML = "";
    description.objects.forEach((name, index) => objects.add(new Option(name, index)));
  }
  objects.value = state.object;
  const presets = $("#attenuation-preset");
  if (presets.options.length === 0) {
    presets.add(new Option("(c1 c2 c3)", ""));
    for (const name of Object.keys(description.attenuation_presets)) presets.add(new Option(name, name));
  }
  if ($("#presets").children.length === 0) {
    for (const name of description.choices.preset.filter((n) => n !== "none")) {
      const button = document.createElement("button");
      button.textContent = name;
      button.onclick = () => change("preset", name);
      $("#presets").appendChild(button);
    }
  }
  const row = $("#row");
  row.max = state.height - 1;
  if (Number(row.value) > state.height - 1) row.value = Math.floor(state.height / 2);
}

function drawProfile() {
  const canvas = $("#profile");
  const context = canvas.getContext("2d");
  context.clearRect(0, 0, canvas.width, canvas.height);
  const row = Number($("#row").value);
  $("#row").parentElement.querySelector("output").textContent = row;
  const colours = ["#ffd54f", "#80deea"];
  $$("#panes .pane").forEach((pane, index) => {
    const picture = pane.pixels;
    if (!picture || row >= picture.height) return;
    pane.querySelector(".row-marker").style.top = `${(row + 0.5) / picture.height * 100}%`;
    const line = picture.pixels.subarray(4 * row * picture.width, 4 * (row + 1) * picture.width);
    context.strokeStyle = colours[index % colours.length];
    context.beginPath();
    for (let x = 0; x < picture.width; x++) {
      const intensity = (line[4 * x] + line[4 * x + 1] + line[4 * x + 2]) / 3;
      const px = (x + 0.5) * canvas.width / picture.width;
      const py = canvas.height - 4 - intensity / 255 * (canvas.height - 8);
      if (x === 0) context.moveTo(px, py); else context.lineTo(px, py);
    }
    context.stroke();
    context.fillStyle = colours[index % colours.length];
    context.fillText(pane.querySelector(".caption").textContent, 6 + 70 * index, 12);
  });
}

// Dragging on a picture moves the first light across the view (or turns a light at infinity);
// with shift it orbits the eye round the look point; the wheel zooms; a click picks an object.
// The pane holds the pointer from press to release: no native drag of the picture starts
// (which would cancel the pointer), and a release, a cancel or a lost capture ends the drag.
function attachPointer(element) {
  const canvas = element.querySelector("canvas");
  let drag = null;   // the pointer held: its id, where it last was, whether it moved
  const end = () => {
    if (drag && element.hasPointerCapture(drag.id)) element.releasePointerCapture(drag.id);
    drag = null;
  };
  // CSS pixels to the picture's pixels (the pane may be shown smaller than the picture)
  const scale = () => canvas.width / canvas.getBoundingClientRect().width;
  element.addEventListener("dragstart", (event) => event.preventDefault());
  element.addEventListener("pointerdown", (event) => {
    if (event.button !== 0) return;
    event.preventDefault();
    drag = { id: event.pointerId, x: event.clientX, y: event.clientY, moved: false };
    element.setPointerCapture(event.pointerId);
  });
  element.addEventListener("pointermove", (event) => {
    if (!drag || event.pointerId !== drag.id) return;
    if ((event.buttons & 1) === 0) { end(); return; }   // released where we were not told
    const dx = event.clientX - drag.x, dy = event.clientY - drag.y;
    if (dx === 0 && dy === 0) return;
    drag.x = event.clientX; drag.y = event.clientY; drag.moved = true;
    const s = scale();
    if (event.shiftKey) orbit(dx * s, dy * s); else moveLight(dx * s, dy * s);
  });
  element.addEventListener("pointerup", (event) => {
    if (!drag || event.pointerId !== drag.id) return;
    const click = !drag.moved;
    end();
    if (click) pick(canvas, event);
  });
  element.addEventListener("pointercancel", end);
  element.addEventListener("lostpointercapture", () => { drag = null; });
  element.addEventListener("wheel", (event) => {
    event.preventDefault();
    const factor = Math.exp(event.deltaY * 0.001);
    change("eye", state.eye.map((v, i) => state.look[i] + (v - state.look[i]) * factor));
  }, { passive: false });
}

async function pick(canvas, event) {
  const box = canvas.getBoundingClientRect();
  const x = Math.floor((event.clientX - box.left) * canvas.width / box.width);
  const y = Math.floor((event.clientY - box.top) * canvas.height / box.height);
  if (x < 0 || y < 0 || x >= canvas.width || y >= canvas.height) return;
  const answer = await fetch(api("pick"), { method: "POST", body: JSON.stringify({ x, y }),
    headers: { "Content-Type": "application/json" } });
  const picked = await answer.json();
  if (picked.object !== null && picked.object !== undefined) change("object", picked.object);
}

function add(a, b, s) { return a.map((v, i) => v + s * b[i]); }

function moveLight(dx, dy) {
  const axes = description.axes;
  if (description.light_at_infinity) {
    const length = Math.hypot(...state.light);
    const turned = add(add(state.light, axes.right, dx * 0.01 * length), axes.up, -dy * 0.01 * length);
    change("light", turned);
    return;
  }
  // across the view at the light's depth, so that it is drawn where the pointer goes
  const offset = state.light.map((v, i) => v - state.eye[i]);
  const depth = offset.reduce((sum, v, i) => sum + v * axes.forward[i], 0);
  const reach = depth > 0 ? depth : Math.hypot(...offset);   // behind the eye: its distance
  const perPixel = 2 * reach * Math.tan(state.fov * Math.PI / 360) / state.width;
  change("light", add(add(state.light, axes.right, dx * perPixel), axes.up, -dy * perPixel));
}

function rotate(vector, axis, angle) {   // Rodrigues' rotation about a unit axis
  const [x, y, z] = axis, c = Math.cos(angle), s = Math.sin(angle);
  const dot = vector[0] * x + vector[1] * y + vector[2] * z;
  const cross = [y * vector[2] - z * vector[1], z * vector[0] - x * vector[2], x * vector[1] - y * vector[0]];
  return vector.map((v, i) => v * c + cross[i] * s + axis[i] * dot * (1 - c));
}

function orbit(dx, dy) {
  const axes = description.axes;
  const up = axes.world_up, length = Math.hypot(...up);
  let offset = state.eye.map((v, i) => v - state.look[i]);
  offset = rotate(offset, up.map((v) => v / length), -dx * 0.01);
  offset = rotate(offset, axes.right, -dy * 0.01);
  change("eye", offset.map((v, i) => v + state.look[i]));
}

function wire() {
  for (const select of $$("select[data-setting]")) {
    select.onchange = () => change(select.dataset.setting, select.value);
  }
  for (const input of $$("input[data-setting]")) {
    input.oninput = () => change(input.dataset.setting, Number(input.value));
  }
  for (const input of $$("input[data-vector]")) {
    input.oninput = () => {
      const value = state[input.dataset.vector].slice();
      value[Number(input.dataset.index)] = Number(input.value);
      change(input.dataset.vector, value);
    };
  }
  for (const input of $$("input[data-colour]")) {
    input.oninput = () => change(input.dataset.colour, rgb(input.value));
  }
  $("#object").onchange = () => change("object", Number($("#object").value));
  $("#attenuation-preset").onchange = () => {
    const preset = description.attenuation_presets[$("#attenuation-preset").value];
    if (preset) change("attenuation", preset);
  };
  $("#row").oninput = drawProfile;
  $("#upload").onchange = async () => {
    const file = $("#upload").files[0];
    if (!file) return;
    const answer = await fetch(api("upload?name=" + encodeURIComponent(file.name)),
      { method: "POST", body: file });
    const document_ = await answer.json();
    if (document_.error) { $("#error").textContent = document_.error; return; }
    for (const select of $$("select[data-setting]")) select.innerHTML = "";
    $("#presets").innerHTML = "";
    changes = {};   // made for the scene it replaces
    take(document_);
    request();
  };
  $("#download").href = api("scene.ray");
}

wire();
refresh().then(() => { $("#row").value = Math.floor(state.height / 2); request(); });
