// Bad clients against a running live_view, each refused with a reason while the server keeps
// serving: malformed JSON, unknown and unsupported ops, unknown channels, a duplicate
// subscription id, a binary (client-publish) frame, an upgrade without the subprotocol, a
// 100 MB frame, 1,000 connections opened and dropped; with a token: refused without it, served
// with it; beyond max_clients: 503. Then a new client must get serverInfo, advertise and data.
//
//   node bad.mjs URL TOKEN_URL TOKEN MAX_CLIENTS_OF_TOKEN_SERVER
import net from "node:net";
import WebSocket from "ws";
import { connect, fail, sleep } from "./lib.mjs";

const [url, tokenUrl, token, tokenMax] = process.argv.slice(2);
const P = "foxglove.websocket.v1";

function open(u, protocols = [P]) {
  return new Promise((resolve) => {
    const ws = new WebSocket(u, protocols);
    const statuses = [];
    ws.on("message", (d, binary) => {
      if (!binary) {
        const m = JSON.parse(d.toString());
        if (m.op === "status") statuses.push(m);
        if (m.op === "advertise") ws.channels = m.channels;
      }
    });
    ws.statuses = statuses;
    ws.on("open", () => resolve({ ws }));
    ws.on("unexpected-response", (req, res) => resolve({ status: res.statusCode }));
    ws.on("error", (e) => resolve({ error: e.message }));
  });
}
async function expectStatus(ws, send, pattern, what) {
  const before = ws.statuses.length;
  ws.send(send);
  for (let i = 0; i < 50 && ws.statuses.length === before; i++) await sleep(50);
  const s = ws.statuses[before];
  if (!s) fail(`${what}: no status message came back`);
  if (s.level !== 2 || !pattern.test(s.message)) fail(`${what}: got ${JSON.stringify(s)}`);
  console.log(`${what}: refused, "${s.message}"`);
}

const { ws } = await open(url);
if (!ws) fail("cannot connect");
while (!ws.channels) await sleep(50);
await expectStatus(ws, "{not json", /not JSON/, "malformed JSON");
await expectStatus(ws, '"a string"', /JSON object/, "a JSON string");
await expectStatus(ws, '{"op":"explode"}', /unknown op 'explode'/, "unknown op");
await expectStatus(ws, '{"op":"advertise","channels":[{"id":1,"topic":"/demo/imu","encoding":"cdr","schemaName":"x"}]}',
                   /read-only/, "client advertise (publish into the vehicle)");
await expectStatus(ws, '{"op":"setParameters","parameters":[]}', /read-only/, "setParameters");
await expectStatus(ws, '{"op":"subscribe","subscriptions":[{"id":1,"channelId":99999}]}',
                   /no channel 99999/, "unknown channel");
await expectStatus(ws, '{"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]}',
                   /integers/, "negative subscription id");
const dash = ws.channels.find((c) => c.topic === "/live/dashboard");
ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: dash.id }] }));
await expectStatus(ws, JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: 1 }] }),
                   /in use/, "duplicate subscription id");
await expectStatus(ws, Buffer.from([1, 1, 0, 0, 0, 9, 9]), /binary messages are refused/,
                   "binary client message");
let data = 0;
ws.on("message", (d, binary) => binary && data++);
await sleep(1500);
if (data === 0) fail("the client that sent all that gets no data any more");
console.log(`same connection still served: ${data} messages in 1.5 s`);

// No subprotocol, no token, too many clients: HTTP refusals with their status.
const noProto = await open(url, []);
if (noProto.status !== 400) fail(`upgrade without subprotocol: ${JSON.stringify(noProto)}`);
console.log("upgrade without the subprotocol: 400");
const noToken = await open(tokenUrl.replace(/\?.*$/, ""));
if (noToken.status !== 401) fail(`no token: ${JSON.stringify(noToken)}`);
const wrongToken = await open(tokenUrl.replace(/token=[^&]*/, "token=wrong" + token));
if (wrongToken.status !== 401) fail(`wrong token: ${JSON.stringify(wrongToken)}`);
const page = await fetch(tokenUrl.replace(/^ws/, "http").replace(/\?.*$/, "/"));
if (page.status !== 401) fail(`the page without token: ${page.status}`);
const pageOk = await fetch(tokenUrl.replace(/^ws/, "http").replace("?", "/?"));
if (pageOk.status !== 200) fail(`the page with its token: ${pageOk.status}`);
console.log("token: 401 without or wrong (socket and page), 200 with it");
const held = [];
for (let i = 0; i < Number(tokenMax); i++) {
  const r = await open(tokenUrl);
  if (!r.ws) fail(`client ${i + 1} of ${tokenMax} with the token: ${JSON.stringify(r)}`);
  held.push(r.ws);
}
const extra = await open(tokenUrl);
if (extra.status !== 503) fail(`client beyond max_clients: ${JSON.stringify(extra)}`);
console.log(`max_clients ${tokenMax}: the next one gets 503`);
for (const h of held) h.terminate();

// A 100 MB frame: the server closes that client with 1009 (message too big).
const big = (await open(url)).ws;
const code = await new Promise((resolve) => {
  big.on("close", (c) => resolve(c));
  big.on("error", () => {});
  big.send(Buffer.alloc(100 * 1024 * 1024, 0x61), { binary: false });
  setTimeout(() => resolve("no close in 20 s"), 20000);
});
if (code !== 1009) fail(`100 MB frame: closed with ${code}, not 1009`);
console.log("100 MB frame: closed with 1009 (message too big)");

// 1,000 connections opened and dropped: handshakes ended at once, and bare TCP connections
// that never send a request, 20 at a time.
let opened = 0, refused = 0;
for (let batch = 0; batch < 50; batch++) {
  const work = [];
  for (let i = 0; i < 10; i++)
    work.push(open(url).then((r) => {
      if (r.ws) { opened++; r.ws.terminate(); } else refused++;
    }));
  for (let i = 0; i < 10; i++)
    work.push(new Promise((resolve) => {
      const s = net.connect(new URL(url).port, "127.0.0.1", () => { s.destroy(); resolve(); });
      s.on("error", resolve);
    }));
  await Promise.all(work);
}
console.log(`1,000 connections: ${opened} WebSocket handshakes dropped at once (${refused} refused as too many), 500 bare TCP connections dropped`);
if (opened < 250) fail("most of the 500 handshakes failed");

// A client that sends requests and reads none of the replies: closed once 256 replies wait
// (its kernel buffers full first), and the server's warning reaches the dashboard as it is
// logged (the process's log, not a heartbeat).
const flood = (await open(url)).ws;
flood._socket.pause();
const floodClosed = new Promise((resolve) => flood.on("close", resolve));
for (let i = 0; i < 200000; i++) flood.send("{oops");
await Promise.race([floodClosed, sleep(20000)]);
const watch = connect(url);
let warned = null;
watch.on("advertise", (list) => watch.subscribe(list.find((c) => c.topic === "/live/dashboard").id));
watch.on("message", (m) => {
  const st = JSON.parse(new TextDecoder().decode(m.data));
  warned ??= st.warnings.find((w) => /read none of the 256 replies/.test(w.text));
});
for (let i = 0; i < 50 && !warned; i++) await sleep(100);
watch.close();
if (!warned) fail("the flooding client's close is not among the dashboard's warnings");
console.log(`a client flooding requests without reading: closed, the dashboard shows "${warned.source}: ${warned.text}"`);

// Still serving: a new client from Foxglove's own library gets data.
await sleep(500);
const fresh = connect(url);
let got = 0, info = null;
fresh.on("serverInfo", (m) => (info = m));
fresh.on("advertise", (list) => fresh.subscribe(list.find((c) => c.topic === "/demo/imu").id));
fresh.on("message", () => got++);
await sleep(3000);
if (!info || got === 0) fail(`after the bad clients a new client got ${info ? "" : "no serverInfo and "}${got} messages`);
console.log(`after the bad clients: a new client got serverInfo and ${got} IMU messages in 3 s`);
ws.close();
process.exit(0);
