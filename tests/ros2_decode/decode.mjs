// An independent decoder for the framework's ROS 2 output: Foxglove's ROS 2 CDR reader
// (@foxglove/rosmsg2-serialization) with the standard message definitions of ROS 2 Humble
// (@foxglove/rosmsg-msgs-common) decodes each payload the ROS 2 probe captured off the wire
// (<dir>/<name>.cdr) and compares every field with what the probe decoded from the same bytes
// (<dir>/<name>.json). Neither side uses the project's code.
//
// usage: node decode.mjs DIR      exit 0 when every payload decodes to the probe's fields
import { readFileSync } from "node:fs";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import rosmsgs from "@foxglove/rosmsg-msgs-common";

const { ros2humble } = rosmsgs;
const captures = {
  odometry: "nav_msgs/Odometry",
  navsatfix: "sensor_msgs/NavSatFix",
  tf: "tf2_msgs/TFMessage",
  diagnostics: "diagnostic_msgs/DiagnosticArray",
};

// The root definition first, then every type it uses.
function definitions(root) {
  const out = [];
  const seen = new Set();
  const visit = (name) => {
    if (seen.has(name)) return;
    seen.add(name);
    const d = ros2humble[name];
    if (!d) throw new Error(`no definition of ${name}`);
    out.push(d);
    for (const f of d.definitions) if (f.isComplex) visit(f.type);
  };
  visit(root);
  return out;
}

// Every field of `expected` (the probe's JSON) in `got` (the decoded message), numbers exactly.
function compare(expected, got, path, problems) {
  if (Array.isArray(expected)) {
    const g = got == null ? [] : Array.from(got);
    if (g.length !== expected.length) {
      problems.push(`${path}: ${g.length} elements, the probe has ${expected.length}`);
      return 0;
    }
    return expected.reduce((n, e, i) => n + compare(e, g[i], `${path}[${i}]`, problems), 0);
  }
  if (expected !== null && typeof expected === "object") {
    let n = 0;
    for (const [k, v] of Object.entries(expected)) n += compare(v, got?.[k], `${path}.${k}`, problems);
    return n;
  }
  if (got !== expected) problems.push(`${path}: ${got} (the probe: ${expected})`);
  return 1;
}

const dir = process.argv[2];
let failed = false;
for (const [name, type] of Object.entries(captures)) {
  const bytes = readFileSync(`${dir}/${name}.cdr`);
  const expected = JSON.parse(readFileSync(`${dir}/${name}.json`, "utf8"));
  const problems = [];
  let fields = 0;
  try {
    if (bytes[0] !== 0x00 || bytes[1] !== 0x01 || bytes[2] !== 0 || bytes[3] !== 0)
      problems.push("encapsulation is not plain little-endian CDR (00 01 00 00)");
    const reader = new MessageReader(definitions(type));
    const msg = reader.readMessage(bytes);
    // Fast DDS pads a payload to a multiple of 4 bytes (as rmw_fastrtps's do); more is a mismatch.
    const rest = bytes.length - reader.lastReadByteLength();
    if (rest >= 4 || bytes.length % 4 !== 0)
      problems.push(`${rest} bytes after the message (${bytes.length} in all)`);
    fields = compare(expected, msg, type, problems);
  } catch (e) {
    problems.push(`does not decode: ${e.message}`);
  }
  if (problems.length) failed = true;
  console.log(`${problems.length ? "FAIL" : "OK  "} ${type}: ${bytes.length} bytes, ${fields} fields` +
              (problems.length ? `\n  ${problems.slice(0, 10).join("\n  ")}` : " equal to the probe's"));
}
process.exit(failed ? 1 : 0);
