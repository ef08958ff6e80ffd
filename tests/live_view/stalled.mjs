// A stalled client: connects, subscribes to every channel, then never reads again (its socket
// paused: the kernel's buffers fill and the server's writes stop). For SECONDS it watches, through
// a second, healthy client on /live/dashboard, the server's figures (frames dropped, the largest
// queue one client held) and the vehicle process's resident memory. Exit 1 unless frames were
// dropped and counted, the queue stayed within its limit and the memory bounded.
//
//   node stalled.mjs URL SECONDS PID QUEUE_LIMIT_BYTES OUT.json
import { readFileSync, writeFileSync } from "node:fs";
import WebSocket from "ws";
import { connect, fail, sleep } from "./lib.mjs";

const [url, seconds, pid, limit, out] = process.argv.slice(2);
const rssKiB = () => Number(/VmRSS:\s+(\d+)/.exec(readFileSync(`/proc/${pid}/status`, "utf8"))[1]);

// The stalled one, in the protocol by hand: it must not read once subscribed.
const stalled = new WebSocket(url, ["foxglove.websocket.v1"]);
let subscribed = 0;
stalled.on("message", (data, binary) => {
  if (binary) return;
  const m = JSON.parse(data.toString());
  if (m.op !== "advertise") return;
  stalled.send(JSON.stringify({ op: "subscribe",
                                subscriptions: m.channels.map((c) => ({ id: c.id, channelId: c.id })) }));
  subscribed = m.channels.length;
  setTimeout(() => stalled._socket.pause(), 200);  // from now on nothing is read
});
stalled.on("error", (e) => fail("stalled client: " + e.message));

// The watcher: the server's own figures, as the dashboard shows them.
const watcher = connect(url);
let server = null, dash = 0;
watcher.on("advertise", (list) => {
  const c = list.find((x) => x.topic === "/live/dashboard");
  watcher.subscribe(c.id);
});
watcher.on("message", (m) => {
  dash++;
  server = JSON.parse(new TextDecoder().decode(m.data)).server;
});

while (!subscribed || !server) await sleep(100);
await sleep(1000);
const samples = [];
const start = Date.now();
while (Date.now() - start < Number(seconds) * 1000) {
  samples.push({ t_s: (Date.now() - start) / 1000, rss_kib: rssKiB(), dropped: server.dropped,
                 queued_bytes: server.queued_bytes, peak: server.peak_client_queue_bytes,
                 clients: server.clients });
  await sleep(1000);
}
const first = samples[0], last = samples[samples.length - 1];
const tenth = samples[Math.min(samples.length - 1, 10)];
const result = { subscribed_channels: subscribed, dashboard_messages: dash, first, last,
                 rss_growth_after_10s_kib: last.rss_kib - tenth.rss_kib,
                 peak_client_queue_bytes: Math.max(...samples.map((s) => s.peak)), samples };
writeFileSync(out, JSON.stringify(result, null, 1));
console.log(`stalled ${seconds} s on ${subscribed} channels: ${last.dropped} frames dropped, ` +
            `peak queue ${result.peak_client_queue_bytes} B (limit ${limit}), vehicle RSS ` +
            `${first.rss_kib} -> ${last.rss_kib} KiB (+${result.rss_growth_after_10s_kib} KiB after 10 s), ` +
            `watcher got ${dash} dashboard messages`);
if (!(last.dropped > 0)) fail("the stalled client lost nothing: it was not stalled, or drops are not counted");
if (result.peak_client_queue_bytes > Number(limit)) fail("a client's queue went past its limit");
if (result.rss_growth_after_10s_kib > 64 * 1024) fail("the vehicle's memory grew by more than 64 MiB while stalled");
if (dash < Number(seconds) * 5) fail("the healthy client was starved while the other stalled");
stalled.terminate();
process.exit(0);
