// A Foxglove WebSocket client this project did not write (@foxglove/ws-protocol), talking to
// operator_console: lists the channels, subscribes to robot state and goal state, decodes them
// from the advertised omgidl schemas with @foxglove/omgidl-parser + omgidl-serialization, and
// publishes a MoveBoxGoal in CDR. Prints one JSON summary line on stdout; exit 0 when every step
// worked, 1 otherwise (the reason on stderr).
//
//   node foxglove_client.mjs publish URL GOAL_ID X Y YAW [EXPECT_STATUS...]
//     EXPECT_STATUS: wait for a goal state of GOAL_ID with one of these statuses.
//   node foxglove_client.mjs bad-input URL
//     malformed JSON, unknown op, unknown channel, oversized message, unadvertised client
//     channel, bad CDR: each must be answered with an error status, and the connection must
//     still serve samples afterwards.
import wsProtocol from "@foxglove/ws-protocol";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [mode, url, ...rest] = process.argv.slice(2);
const summary = { mode, channels: [], statuses: [] };
const fail = (why) => {
  process.stderr.write(`FAIL: ${why}\n${JSON.stringify(summary, replacer)}\n`);
  process.exit(1);
};
function replacer(_k, v) { return typeof v === "bigint" ? v.toString() : v; }
const timer = setTimeout(() => fail("timed out"), 40000);

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const channels = new Map();  // topic -> channel
const waiters = [];
const wait = (pred, what) => new Promise((resolve) => waiters.push({ pred, resolve, what }));
const poke = () => {
  for (let i = waiters.length - 1; i >= 0; --i) {
    if (waiters[i].pred()) { waiters[i].resolve(); waiters.splice(i, 1); }
  }
};
const readers = new Map();  // subscription id -> { topic, reader }
const decoded = {};         // topic -> list of decoded samples
client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
client.on("close", () => {});
client.on("serverInfo", (info) => { summary.serverInfo = info; poke(); });
client.on("status", (s) => { summary.statuses.push(s); poke(); });
client.on("advertise", (list) => {
  for (const c of list) {
    channels.set(c.topic, c);
    summary.channels.push({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding });
  }
  poke();
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const r = readers.get(subscriptionId);
  if (!r) return;
  try {
    const value = r.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    (decoded[r.topic] ??= []).push({ timestamp, value });
  } catch (e) {
    fail(`${r.topic}: cannot decode: ${e.message}`);
  }
  poke();
});

function subscribe(topic) {
  const c = channels.get(topic);
  if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl") fail(`${topic}: ${c.encoding}/${c.schemaEncoding}`);
  const reader = new MessageReader(c.schemaName, parseIDL(c.schema));
  readers.set(client.subscribe(c.id), { topic, reader });
}

function pick(sample, keys) { const o = {}; for (const k of keys) o[k] = sample[k]; return o; }

// omgidl-serialization gives enums as their numeric value; names come from the schema text.
function enumNames(schema, name) {
  const m = new RegExp(`enum\\s+${name}\\s*\\{([^}]*)\\}`).exec(schema);
  return m ? m[1].split(",").map((s) => s.trim()).filter((s) => s) : [];
}
let goalStatusNames = [];
const statusName = (v) => (typeof v === "number" ? goalStatusNames[v] ?? String(v) : v);

async function publishMode() {
  const [goalId, x, y, yaw, ...expect] = rest;
  await wait(() => summary.serverInfo && ["pivot/robot/state", "pivot/api/goal_state", "pivot/api/goal"].every((t) => channels.has(t)),
    "channels");
  subscribe("pivot/robot/state");
  subscribe("pivot/api/goal_state");
  goalStatusNames = enumNames(channels.get("pivot/api/goal_state").schema, "GoalStatus");
  if (goalStatusNames.length !== 6) fail(`GoalStatus enum not found in the schema: ${goalStatusNames}`);
  // Without EXPECT_STATUS a goal state must be there already (latched) to be decoded first;
  // with it, the goal states are the answers to the goal published below.
  await wait(() => (decoded["pivot/robot/state"]?.length ?? 0) >= 5 &&
                   (expect.length > 0 || (decoded["pivot/api/goal_state"]?.length ?? 0) >= 1),
    "samples");
  const states = decoded["pivot/robot/state"];
  summary.robotState = states.slice(0, 5).map((s) => ({ step: s.value.step, stamp: s.value.stamp, q0: s.value.q[0], qLen: s.value.q.length, holding: s.value.holding }));
  // Publish a goal the way Foxglove's Publish panel does: advertise, then CDR message data.
  const goalChannel = channels.get("pivot/api/goal");
  const writer = new MessageWriter(goalChannel.schemaName, parseIDL(goalChannel.schema));
  const clientChannel = client.advertise({ topic: "pivot/api/goal", encoding: "cdr", schemaName: goalChannel.schemaName });
  const goal = { goal_id: goalId, target: { x: Number(x), y: Number(y), yaw: Number(yaw) }, position_tolerance: 0, yaw_tolerance: 0 };
  client.sendMessage(clientChannel, writer.writeMessage(goal));
  summary.published = goal;
  if (expect.length > 0) {
    await wait(() => (decoded["pivot/api/goal_state"] ?? []).some((s) => s.value.goal_id === goalId && expect.includes(statusName(s.value.status))),
      "goal state");
    summary.firstGoalState = pick(decoded["pivot/api/goal_state"][0].value, ["goal_id", "status", "reason", "box", "steps_done", "steps_planned"]);
    const got = decoded["pivot/api/goal_state"].find((s) => s.value.goal_id === goalId && expect.includes(statusName(s.value.status)));
    summary.goalState = pick(got.value, ["goal_id", "status", "reason", "box", "steps_done", "steps_planned"]);
    summary.goalState.status = statusName(summary.goalState.status);
  }
  if (!summary.firstGoalState) {
    summary.firstGoalState = pick(decoded["pivot/api/goal_state"][0].value, ["goal_id", "status", "reason", "box", "steps_done", "steps_planned"]);
  }
  // Give the server a moment to take the goal frame off the socket before closing: wait for
  // two more robot states, which the server sends after reading our message.
  const n = decoded["pivot/robot/state"].length;
  await wait(() => decoded["pivot/robot/state"].length >= n + 2, "after publish");
  const errors = summary.statuses.filter((s) => s.level === 2);
  if (errors.length) fail(`server reported errors: ${JSON.stringify(errors)}`);
}

async function badInputMode() {
  await wait(() => summary.serverInfo && channels.has("pivot/robot/state"), "channels");
  const errorsNow = () => summary.statuses.filter((s) => s.level === 2).length;
  const cases = [
    ["malformed JSON", () => ws.send("{this is not json")],
    ["unknown op", () => ws.send(JSON.stringify({ op: "launchRocket" }))],
    ["unknown channel", () => ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 900, channelId: 987654 }] }))],
    ["oversized message", () => ws.send(JSON.stringify({ op: "subscribe", pad: "x".repeat(200 * 1024), subscriptions: [] }))],
    ["unadvertised client channel", () => client.sendMessage(4242, new Uint8Array([0, 1, 0, 0]))],
    ["publish on a forbidden topic", () => ws.send(JSON.stringify({ op: "advertise", channels: [{ id: 77, topic: "pivot/robot/command", encoding: "cdr", schemaName: "pivot::robot::JointCommand" }] }))],
    ["bad CDR goal", () => {
      const ch = client.advertise({ topic: "pivot/api/goal", encoding: "cdr", schemaName: "pivot::api::MoveBoxGoal" });
      client.sendMessage(ch, new Uint8Array([0, 1, 0, 0, 0xff, 0xff, 0xff, 0x7f]));
    }],
  ];
  summary.cases = [];
  for (const [name, act] of cases) {
    const before = errorsNow();
    act();
    await wait(() => errorsNow() > before, name);
    summary.cases.push({ name, status: summary.statuses.filter((s) => s.level === 2).at(-1).message });
  }
  // Still serving: a subscription made after all that gets samples.
  subscribe("pivot/robot/state");
  await wait(() => (decoded["pivot/robot/state"]?.length ?? 0) >= 3, "samples after bad input");
  summary.samplesAfter = decoded["pivot/robot/state"].length;
}

try {
  if (mode === "publish") await publishMode();
  else if (mode === "bad-input") await badInputMode();
  else fail(`unknown mode ${mode}`);
} catch (e) {
  fail(e.stack ?? String(e));
}
clearTimeout(timer);
process.stdout.write(JSON.stringify(summary, replacer) + "\n");
client.close();
process.exit(0);
