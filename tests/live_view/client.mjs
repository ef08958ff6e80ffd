// The protocol test: connects to a running vehicle's live_view, checks serverInfo and that every
// expected topic is advertised with a schema that parses, subscribes, decodes what arrives with
// decoders made from the advertised schemas only, unsubscribes and checks that nothing more
// comes. Writes what it decoded (JSON) for check_rows.mjs to compare with the run's CSV rows.
//
//   node client.mjs URL OUT.json SECONDS TOPIC...   (the topics to expect; the first few are
//                                                    subscribed, see `subscribe` below)
import { writeFileSync } from "node:fs";
import { connect, decoderOf, fail, sleep } from "./lib.mjs";

const [url, out, seconds, ...expected] = process.argv.slice(2);
const subscribe = ["/demo/master/nav", "/demo/local_gnss/nav", "/demo/gnss", "/demo/imu",
                   "/ros/demo/imu", "/ros/demo/master/nav", "/ros/demo/master/nav/odometry",
                   "/demo/imu/heartbeat", "/live/dashboard"];
const client = connect(url);
let info = null, channels = null, times = 0, lastTime = -1n, afterUnsub = 0, unsubscribed = false;
const decoders = new Map(), topicOf = new Map(), got = {};
client.on("error", (e) => fail("socket error: " + e.message));
client.on("serverInfo", (m) => (info = m));
client.on("time", (t) => {
  if (t.timestamp < lastTime) fail(`server time went back: ${t.timestamp} after ${lastTime}`);
  lastTime = t.timestamp;
  times++;
});
client.on("status", (s) => console.log("status:", s.level, s.message));
client.on("advertise", (list) => {
  channels = list;
  for (const c of list) decoders.set(c.id, decoderOf(c));  // every schema must parse
  for (const topic of expected)
    if (!list.some((c) => c.topic === topic)) fail(`topic ${topic} not advertised`);
  for (const topic of subscribe) {
    const c = list.find((x) => x.topic === topic);
    if (!c) fail(`cannot subscribe to ${topic}: not advertised`);
    topicOf.set(client.subscribe(c.id), { topic, decode: decoders.get(c.id) });
  }
});
client.on("message", (m) => {
  if (unsubscribed) {
    afterUnsub++;
    return;
  }
  const s = topicOf.get(m.subscriptionId);
  if (!s) fail(`message for unknown subscription ${m.subscriptionId}`);
  const msg = s.decode(m.data);
  (got[s.topic] ??= []).push({ receive_ns: String(m.timestamp), msg });
});

const deadline = Date.now() + 60000;
// The master fuses once its locals aligned (50 s of data): wait for three of its estimates.
const estimates = () => (got["/demo/master/nav"] ?? []).filter((x) => x.msg.status === 0).length;
while (estimates() < 3 && Date.now() < deadline) await sleep(100);
if (estimates() < 3) fail("fewer than 3 master estimates in 60 s");
if (!info) fail("no serverInfo");
if (!info.capabilities.includes("time")) fail("serverInfo without the time capability");
if (!channels) fail("no advertise");
await sleep(Number(seconds) * 1000);
for (const id of topicOf.keys()) client.unsubscribe(id);
await sleep(500);  // what was in flight when the request left
unsubscribed = true;
await sleep(3000);
const counts = Object.fromEntries(Object.entries(got).map(([t, v]) => [t, v.length]));
console.log("received:", JSON.stringify(counts), "time frames:", times, "after unsubscribe:", afterUnsub);
for (const t of subscribe) if (!counts[t]) fail(`nothing received on ${t}`);
if (afterUnsub > 0) fail(`${afterUnsub} message(s) arrived after unsubscribing`);
if (times === 0) fail("no time frames");
writeFileSync(out, JSON.stringify({ info, channels: channels.map((c) => c.topic), got },
                                  (k, v) => (typeof v === "bigint" ? String(v) : v)));
process.exit(0);
