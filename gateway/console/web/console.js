// pivot operator console page. Speaks the Foxglove WebSocket protocol (foxglove.websocket.v1)
// to operator_console on the port it was served from, asking for JSON-encoded channels
// (?encoding=json) so no CDR decoder is needed here. Plain browser JavaScript, no libraries.
"use strict";

(() => {
  const SUBPROTOCOL = "foxglove.websocket.v1";
  const WANTED = [
    "pivot/sim/ground_truth", "pivot/control/status", "pivot/control/plan",
    "pivot/control/plan_result", "pivot/api/goal_state", "pivot/estimator/object",
    "pivot/console/robot_view",
  ];
  const PUBLISH = {
    goal: "pivot/api/goal", cancel: "pivot/api/cancel", estop: "pivot/safety/estop",
  };
  // Box edge lengths until a plan says otherwise (the demo scene's box).
  const DEFAULT_BOX_SIZE = [0.2, 0.35, 1.2];

  const $ = (id) => document.getElementById(id);
  const state = {
    ws: null, channelsByTopic: {}, topicBySub: {}, nextSub: 1, clientChannels: {},
    truth: null, status: null, view: null, plan: null, planResult: null, goal: null, estimate: null,
    trail: [], lastGoalId: null, targetDraft: null, stamp: 0,
  };
  window.pivotConsole = state;  // for tests and the curious

  function log(text) {
    const li = document.createElement("li");
    li.textContent = new Date().toISOString().substring(11, 19) + " " + text;
    const list = $("log");
    list.insertBefore(li, list.firstChild);
    while (list.childNodes.length > 50) list.removeChild(list.lastChild);
  }

  // ---- geometry ----
  const yawOf = (q) => Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  function rotate(q, v) {  // quaternion {w,x,y,z} applied to [x,y,z]
    const [x, y, z] = v;
    const { w, x: qx, y: qy, z: qz } = q;
    const tx = 2 * (qy * z - qz * y), ty = 2 * (qz * x - qx * z), tz = 2 * (qx * y - qy * x);
    return [x + w * tx + (qy * tz - qz * ty), y + w * ty + (qz * tx - qx * tz), z + w * tz + (qx * ty - qy * tx)];
  }
  const arr = (a) => Array.isArray(a) ? a : [a.x, a.y, a.z];
  const quat = (a) => Array.isArray(a) ? { w: a[0], x: a[1], y: a[2], z: a[3] } : a;

  function boxSize() { return state.plan ? state.plan.box_size : DEFAULT_BOX_SIZE; }
  // The box frame (centre of its bottom face) as position + quaternion, best source first.
  function boxPose() {
    const s = state.status;
    if (s && s.box_estimate_valid) {
      return { p: s.box_position, q: quat(s.box_orientation), source: "controller estimate" };
    }
    if (state.truth) {
      return { p: arr(state.truth.box.position), q: state.truth.box.orientation, source: "simulator (ground truth)" };
    }
    if (state.goal) {
      const b = state.goal.box;
      return { p: [b.x, b.y, 0], q: { w: Math.cos(b.yaw / 2), x: 0, y: 0, z: Math.sin(b.yaw / 2) }, source: "goal state" };
    }
    return null;
  }
  function boxCorners(pose) {
    const [dx, dy, dz] = boxSize();
    const out = [];
    for (const z of [0, dz]) {
      for (const [sx, sy] of [[1, 1], [-1, 1], [-1, -1], [1, -1]]) {
        const r = rotate(pose.q, [sx * dx / 2, sy * dy / 2, z]);
        out.push([pose.p[0] + r[0], pose.p[1] + r[1], pose.p[2] + r[2]]);
      }
    }
    return out;
  }

  // ---- drawing ----
  const top = { canvas: $("top-view"), scale: 190, cx: 0.45, cy: 0.0 };  // px per m, view centre (world)
  top.toPx = (x, y) => [top.canvas.width / 2 - (y - top.cy) * top.scale, top.canvas.height / 2 - (x - top.cx) * top.scale];
  top.toWorld = (u, v) => [top.cx + (top.canvas.height / 2 - v) / top.scale, top.cy + (top.canvas.width / 2 - u) / top.scale];
  const side = { canvas: $("side-view"), scale: 150 };
  side.toPx = (x, z) => [side.canvas.width / 2 + (x - 0.3) * side.scale, side.canvas.height - 15 - z * side.scale];

  function poly(ctx, pts, close) {
    ctx.beginPath();
    pts.forEach((p, i) => (i ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
    if (close) ctx.closePath();
  }
  function footprint(ctx, x, y, yaw, size, style, dashed) {
    const c = Math.cos(yaw), s = Math.sin(yaw), hx = size[0] / 2, hy = size[1] / 2;
    const pts = [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]].map(([a, b]) => top.toPx(x + c * a - s * b, y + s * a + c * b));
    ctx.save();
    ctx.strokeStyle = style; ctx.lineWidth = 2;
    if (dashed) ctx.setLineDash([6, 4]);
    poly(ctx, pts, true); ctx.stroke();
    const tip = top.toPx(x + c * hx * 1.4, y + s * hx * 1.4), mid = top.toPx(x, y);
    poly(ctx, [mid, tip]); ctx.stroke();
    ctx.restore();
  }
  function dot(ctx, p, r, style) {
    ctx.beginPath(); ctx.arc(p[0], p[1], r, 0, 2 * Math.PI); ctx.fillStyle = style; ctx.fill();
  }

  function drawTop() {
    const ctx = top.canvas.getContext("2d");
    const W = top.canvas.width, H = top.canvas.height;
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = "#e3e3dc"; ctx.lineWidth = 1;
    for (let g = -3; g <= 4; g += 0.25) {
      poly(ctx, [top.toPx(g, -3), top.toPx(g, 3)]); ctx.stroke();
      poly(ctx, [top.toPx(-3, g), top.toPx(4, g)]); ctx.stroke();
    }
    ctx.fillStyle = "#889"; ctx.font = "11px monospace";
    const o = top.toPx(0, 0);
    ctx.fillText("origin", o[0] + 4, o[1] + 12);
    const s = state.status;
    // Robot from above: links and soles by forward kinematics (server side, robot_view).
    const v = state.view;
    if (v) {
      ctx.save();
      ctx.fillStyle = "rgba(122,127,140,0.25)"; ctx.strokeStyle = "#7a7f8c"; ctx.lineWidth = 1.5;
      for (const foot of v.feet) {
        poly(ctx, foot.map(([x, y]) => top.toPx(x, y)), true); ctx.fill(); ctx.stroke();
      }
      ctx.strokeStyle = "rgba(74,80,96,0.6)"; ctx.lineWidth = 2;
      for (const l of v.links) { poly(ctx, [top.toPx(l[0], l[1]), top.toPx(l[3], l[4])]); ctx.stroke(); }
      ctx.restore();
    }
    if (s) {
      dot(ctx, top.toPx(s.p_s_desired[0], s.p_s_desired[1]), 3, "#7a7f8c");
      dot(ctx, top.toPx(s.com[0], s.com[1]), 4, "#d08000");
      dot(ctx, top.toPx(s.p_s[0], s.p_s[1]), 3, "#8a2be2");
      for (const h of [s.hand_target_right, s.hand_target_left]) dot(ctx, top.toPx(h[0], h[1]), 3, "#2b6cb0");
    }
    // Trail of the box centre.
    if (state.trail.length > 1) {
      ctx.strokeStyle = "#9bb"; ctx.lineWidth = 1.5;
      poly(ctx, state.trail.map(([x, y]) => top.toPx(x, y))); ctx.stroke();
    }
    const size = boxSize();
    // Planned final pose (the planner's geometric prediction) and the goal.
    if (state.planResult && state.planResult.accepted) {
      const f = state.planResult.predicted_final;
      footprint(ctx, f[0], f[1], f[2], size, "#8a2be2", true);
    }
    const tgt = state.targetDraft || state.goalTarget;
    if (tgt) footprint(ctx, tgt.x, tgt.y, tgt.yaw, size, "#2e9d58", true);
    const pose = boxPose();
    if (pose) {
      const c = pose.p;
      footprint(ctx, c[0], c[1], yawOf(pose.q), size, "#b33", false);
      // The resting vertices the plan pivots on, numbered in plan order.
      if (state.plan) {
        const verts = { near_right: [-1, -1], near_left: [-1, 1], far_right: [1, -1], far_left: [1, 1] };
        const yaw = yawOf(pose.q);
        state.plan.items.forEach((it, i) => {
          const v = verts[it.vertex];
          if (!v) return;
          const a = v[0] * size[0] / 2, b = v[1] * size[1] / 2;
          const p = top.toPx(c[0] + Math.cos(yaw) * a - Math.sin(yaw) * b, c[1] + Math.sin(yaw) * a + Math.cos(yaw) * b);
          ctx.fillStyle = "#8a2be2"; ctx.fillText(String(i + 1), p[0] + 3 + 7 * (i % 3), p[1] - 3);
        });
      }
    }
  }

  function drawSide() {
    const ctx = side.canvas.getContext("2d");
    const W = side.canvas.width, H = side.canvas.height;
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = "#889"; ctx.lineWidth = 1;
    poly(ctx, [[0, side.toPx(0, 0)[1]], [W, side.toPx(0, 0)[1]]]); ctx.stroke();
    const s = state.status;
    const v = state.view;
    if (v) {
      // Robot links (joint origin to joint origin) and soles, from forward kinematics.
      ctx.save();
      ctx.strokeStyle = "#4a5060"; ctx.lineWidth = 4; ctx.lineCap = "round";
      for (const l of v.links) { poly(ctx, [side.toPx(l[0], l[2]), side.toPx(l[3], l[5])]); ctx.stroke(); }
      ctx.lineWidth = 3;
      for (const foot of v.feet) { poly(ctx, [side.toPx(foot[0][0], foot[0][2]), side.toPx(foot[1][0], foot[1][2])]); ctx.stroke(); }
      ctx.restore();
      dot(ctx, side.toPx(v.com[0], v.com[2]), 4, "#d08000");
    } else if (s) {
      dot(ctx, side.toPx(s.base_position[0], s.base_position[2]), 5, "#4a5060");
    }
    if (s) {
      for (const h of [s.hand_target_right, s.hand_target_left]) dot(ctx, side.toPx(h[0], h[2]), 3, "#2b6cb0");
    }
    const pose = boxPose();
    if (pose) {
      const c = boxCorners(pose).map(([x, , z]) => side.toPx(x, z));
      ctx.strokeStyle = "#b33"; ctx.lineWidth = 2;
      for (const [a, b] of [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]) {
        poly(ctx, [c[a], c[b]]); ctx.stroke();
      }
    }
  }

  function render() {
    const pose = boxPose();
    if (pose) {
      const yaw = yawOf(pose.q) * 180 / Math.PI;
      $("box-pose").textContent = `x=${pose.p[0].toFixed(3)} m  y=${pose.p[1].toFixed(3)} m  yaw=${yaw.toFixed(1)}°`;
      $("box-source").textContent = "from " + pose.source + (state.plan ? "" : "; size assumed until a plan arrives");
    }
    if (state.status) {
      const s = state.status;
      $("control-phase").textContent = `${s.phase.replace("PHASE_", "")}  ${s.message || ""}`;
    }
    $("sim-time").textContent = state.stamp ? `sim t = ${state.stamp.toFixed(2)} s` : "";
    const g = state.goal;
    if (g) {
      $("goal-id").textContent = g.goal_id;
      const st = $("goal-status");
      st.textContent = g.status.replace("GOAL_", "");
      st.className = "pill " + g.status;
      $("goal-reason").textContent = g.reason;
      $("progress").max = Math.max(1, g.steps_planned);
      $("progress").value = g.status === "GOAL_SUCCEEDED" ? $("progress").max : g.steps_done;
      $("progress-text").textContent = `${g.steps_done} / ${g.steps_planned} steps`;
    }
    drawTop();
    drawSide();
  }
  let renderQueued = false;
  function scheduleRender() {
    if (renderQueued) return;
    renderQueued = true;
    requestAnimationFrame(() => { renderQueued = false; render(); });
  }

  // ---- messages ----
  function onSample(topic, msg) {
    switch (topic) {
      case "pivot/sim/ground_truth": {
        state.truth = msg;
        state.stamp = msg.stamp;
        const p = msg.box.position;
        const last = state.trail[state.trail.length - 1];
        if (!last || Math.hypot(p.x - last[0], p.y - last[1]) > 0.002) {
          state.trail.push([p.x, p.y]);
          if (state.trail.length > 2000) state.trail.shift();
        }
        break;
      }
      case "pivot/control/status": state.status = msg; if (!state.truth) state.stamp = msg.stamp; break;
      case "pivot/control/plan": state.plan = msg; showPlan(msg); break;
      case "pivot/control/plan_result": state.planResult = msg; break;
      case "pivot/estimator/object": state.estimate = msg; break;
      case "pivot/console/robot_view": state.view = msg; break;
      case "pivot/api/goal_state":
        if (!state.goal || state.goal.goal_id !== msg.goal_id || state.goal.status !== msg.status) {
          log(`goal ${msg.goal_id}: ${msg.status}${msg.reason ? " — " + msg.reason : ""}`);
        }
        state.goal = msg;
        break;
      default: break;
    }
    scheduleRender();
  }

  function showPlan(plan) {
    const list = $("plan-items");
    list.innerHTML = "";
    for (const it of plan.items) {
      const li = document.createElement("li");
      const deg = (it.angle_rad * 180 / Math.PI).toFixed(1);
      li.textContent = it.type === "ITEM_STEP"
        ? `step ${it.distance_m.toFixed(3)} m, ${it.lateral_m.toFixed(3)} m, ${(it.turn_rad * 180 / Math.PI).toFixed(1)}°`
        : `${it.type.replace("ITEM_", "").toLowerCase()} ${deg}° on ${it.vertex}`;
      list.appendChild(li);
    }
  }

  function send(obj) { if (state.ws && state.ws.readyState === WebSocket.OPEN) state.ws.send(JSON.stringify(obj)); }

  function publish(kind, sample) {
    const ch = state.clientChannels[kind];
    if (ch === undefined || !state.ws || state.ws.readyState !== WebSocket.OPEN) {
      log("not connected: " + kind + " not sent");
      return false;
    }
    const body = new TextEncoder().encode(JSON.stringify(sample));
    const frame = new Uint8Array(5 + body.length);
    frame[0] = 0x01;
    new DataView(frame.buffer).setUint32(1, ch, true);
    frame.set(body, 5);
    state.ws.send(frame);
    return true;
  }

  function onMessageData(buf) {
    const view = new DataView(buf);
    if (view.getUint8(0) !== 0x01) return;
    const sub = view.getUint32(1, true);
    const topic = state.topicBySub[sub];
    if (!topic) return;
    try {
      onSample(topic, JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 13))));
    } catch (e) {
      log(`${topic}: ${e}`);
    }
  }

  function onText(text) {
    const m = JSON.parse(text);
    if (m.op === "serverInfo") {
      log(`connected to ${m.name}`);
      // Client channels for the commands this page sends.
      let id = 1;
      const chans = [];
      for (const [kind, topic] of Object.entries(PUBLISH)) {
        state.clientChannels[kind] = id;
        chans.push({ id: id++, topic, encoding: "json", schemaName: "" });
      }
      send({ op: "advertise", channels: chans });
    } else if (m.op === "advertise") {
      const subs = [];
      for (const c of m.channels) {
        state.channelsByTopic[c.topic] = c;
        if (WANTED.includes(c.topic)) {
          const sub = state.nextSub++;
          state.topicBySub[sub] = c.topic;
          subs.push({ id: sub, channelId: c.id });
        }
      }
      if (subs.length) send({ op: "subscribe", subscriptions: subs });
    } else if (m.op === "status") {
      log(`server ${["info", "warning", "error"][m.level] || m.level}: ${m.message}`);
    }
  }

  function connect() {
    const url = `ws://${location.host}/?encoding=json`;
    const ws = new WebSocket(url, [SUBPROTOCOL]);
    ws.binaryType = "arraybuffer";
    state.ws = ws;
    ws.onopen = () => { $("conn-status").textContent = "connected"; $("conn-status").className = "pill on"; };
    ws.onclose = () => {
      $("conn-status").textContent = "disconnected — retrying";
      $("conn-status").className = "pill off";
      state.topicBySub = {}; state.nextSub = 1; state.clientChannels = {};
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => (typeof ev.data === "string" ? onText(ev.data) : onMessageData(ev.data));
  }

  // ---- controls ----
  function readTarget() {
    return {
      x: parseFloat($("goal-x").value), y: parseFloat($("goal-y").value),
      yaw: parseFloat($("goal-yaw").value) * Math.PI / 180,
    };
  }
  $("goal-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const t = readTarget();
    const id = "console-" + Date.now().toString(36);
    const sample = {
      goal_id: id, target: t,
      position_tolerance: parseFloat($("goal-ptol").value) || 0,
      yaw_tolerance: (parseFloat($("goal-ytol").value) || 0) * Math.PI / 180,
    };
    if (publish("goal", sample)) {
      state.lastGoalId = id;
      state.goalTarget = t;
      state.targetDraft = null;
      log(`sent goal ${id} (${t.x.toFixed(3)}, ${t.y.toFixed(3)}, ${(t.yaw * 180 / Math.PI).toFixed(1)}°)`);
    }
  });
  $("cancel-goal").addEventListener("click", () => {
    const id = (state.goal && state.goal.goal_id) || state.lastGoalId;
    if (!id) { log("no goal to cancel"); return; }
    if (publish("cancel", { goal_id: id })) log(`sent cancel ${id}`);
  });
  $("estop").addEventListener("click", () => {
    if (publish("estop", { source: "operator_console", engaged: true, reason: "E-stop button on the console page" })) {
      log("E-STOP engaged");
    }
  });
  $("estop-release").addEventListener("click", () => {
    if (publish("estop", { source: "operator_console", engaged: false, reason: "" })) log("E-stop released");
  });
  top.canvas.addEventListener("click", (ev) => {
    const r = top.canvas.getBoundingClientRect();
    const [x, y] = top.toWorld((ev.clientX - r.left) * top.canvas.width / r.width,
      (ev.clientY - r.top) * top.canvas.height / r.height);
    $("goal-x").value = x.toFixed(2);
    $("goal-y").value = y.toFixed(2);
    state.targetDraft = readTarget();
    scheduleRender();
  });
  for (const id of ["goal-x", "goal-y", "goal-yaw"]) {
    $(id).addEventListener("input", () => { state.targetDraft = readTarget(); scheduleRender(); });
  }

  connect();
  render();
})();
