// A load for the live view's benchmark (bench_nav_now --live-clients): a client that subscribes
// to every channel and reads (read) or never reads again once subscribed (stall). Runs until the
// server closes the connection.
//
//   node load_client.mjs URL read|stall
import WebSocket from "ws";

const [url, mode] = process.argv.slice(2);
const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
let messages = 0, bytes = 0;
ws.on("message", (data, binary) => {
  messages++;
  bytes += data.length;
  if (binary) return;
  const m = JSON.parse(data.toString());
  if (m.op !== "advertise") return;
  ws.send(JSON.stringify({ op: "subscribe",
                           subscriptions: m.channels.map((c) => ({ id: c.id, channelId: c.id })) }));
  if (mode === "stall") setTimeout(() => ws._socket.pause(), 200);
});
const retry = setTimeout(() => process.exit(1), 30000);
ws.on("open", () => clearTimeout(retry));
ws.on("close", () => {
  console.log(`${mode}: ${messages} messages, ${bytes} bytes`);
  process.exit(0);
});
ws.on("error", () => process.exit(1));
