// Shared by the live_view test clients: a Foxglove WebSocket client from Foxglove's own
// @foxglove/ws-protocol over the ws package, and message decoders built from the advertised
// schemas alone (@foxglove/rosmsg for ros2msg, @foxglove/ros2idl-parser for ros2idl,
// @foxglove/rosmsg2-serialization for the CDR bytes; JSON channels parsed as JSON).
import WebSocket from "ws";
import wsProtocol from "@foxglove/ws-protocol";
import { parse as parseRosmsg } from "@foxglove/rosmsg";
import { parseRos2idl } from "@foxglove/ros2idl-parser";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

export const { FoxgloveClient } = wsProtocol;

export function connect(url) {
  return new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
}

// A decoder for one advertised channel: bytes (DataView) -> object. Throws when the schema does
// not parse, or names a type it does not define.
export function decoderOf(channel) {
  if (channel.encoding === "json") {
    JSON.parse(channel.schema);  // a JSON Schema must be JSON
    const td = new TextDecoder();
    return (view) => JSON.parse(td.decode(view));
  }
  if (channel.encoding !== "cdr") throw new Error(`${channel.topic}: encoding ${channel.encoding}`);
  let defs;
  if (channel.schemaEncoding === "ros2msg") {
    defs = parseRosmsg(channel.schema, { ros2: true });
  } else if (channel.schemaEncoding === "ros2idl") {
    const all = parseRos2idl(channel.schema);
    const root = all.find((d) => d.name === channel.schemaName);
    if (!root) throw new Error(`${channel.topic}: ros2idl defines no ${channel.schemaName}`);
    defs = [root, ...all.filter((d) => d !== root)];
  } else {
    throw new Error(`${channel.topic}: schema encoding ${channel.schemaEncoding}`);
  }
  const reader = new MessageReader(defs);
  return (view) => reader.readMessage(new Uint8Array(view.buffer, view.byteOffset, view.byteLength));
}

export function fail(msg) {
  console.error("FAIL: " + msg);
  process.exit(1);
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
