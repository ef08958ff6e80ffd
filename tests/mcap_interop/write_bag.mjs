// An MCAP as `ros2 bag record` makes it on a robot, written by Foxglove's @mcap/core (not the
// framework): a sensor-log folder's imu.csv, mag.csv and gnss.csv (docs/formats/sensor-log.md)
// become sensor_msgs/msg/Imu on /imu/data, sensor_msgs/msg/MagneticField on /imu/mag,
// sensor_msgs/msg/NavSatFix on /fix and geometry_msgs/msg/TwistWithCovarianceStamped on
// /fix_velocity, serialized by @foxglove/rosmsg2-serialization with the ROS 2 Humble definitions
// of @foxglove/rosmsg-msgs-common, in ROS conventions (REP-103/105): body FLU (the log's FRD with
// y and z negated), ENU (north and east swapped, down negated), tesla, covariances row-major
// (Imu: unknown, zeros, as many drivers write; NavSatFix: DIAGONAL_KNOWN from the log's standard
// deviations), the ros2 profile with ros2msg schemas and offered_qos_profiles, log_time the
// stamp. Messages go in time order across topics, as a recorder receives them.
//
//   node write_bag.mjs RUN_DIR OUT.mcap [--compression zstd|lz4|none] [--no-chunks]
//                      [--no-index] [--chunk-size BYTES]
import { openSync, writeSync, closeSync } from "node:fs";
import { readCsv } from "./csv.mjs";
import { McapWriter } from "@mcap/core";
import { MessageWriter } from "@foxglove/rosmsg2-serialization";
import rosmsgs from "@foxglove/rosmsg-msgs-common";
import zstd from "@foxglove/wasm-zstd";

const args = process.argv.slice(2);
const [run, out] = args;
const opt = (name, def) => (args.includes(name) ? args[args.indexOf(name) + 1] : def);
const compression = opt("--compression", "zstd");
const chunks = !args.includes("--no-chunks");
const index = !args.includes("--no-index");
const chunkSize = Number(opt("--chunk-size", 1024 * 1024));
await zstd.isLoaded;

const { ros2humble } = rosmsgs;
function definitions(root) {
  const out = [];
  const seen = new Set();
  const visit = (name) => {
    if (seen.has(name)) return;
    seen.add(name);
    out.push(ros2humble[name]);
    for (const f of ros2humble[name].definitions) if (f.isComplex) visit(f.type);
  };
  visit(root);
  return out;
}
// The .msg fields of the public ROS 2 definitions (as rosbag2 stores them, comments left out).
const MSG = {
  "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
  "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
  "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
  "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
  "geometry_msgs/Twist": "Vector3 linear\nVector3 angular\n",
  "geometry_msgs/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
  "geometry_msgs/TwistWithCovarianceStamped": "std_msgs/Header header\nTwistWithCovariance twist\n",
  "sensor_msgs/Imu":
    "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n" +
    "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n" +
    "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
  "sensor_msgs/MagneticField":
    "std_msgs/Header header\ngeometry_msgs/Vector3 magnetic_field\nfloat64[9] magnetic_field_covariance\n",
  "sensor_msgs/NavSatStatus":
    "int8 STATUS_NO_FIX = -1\nint8 STATUS_FIX = 0\nint8 STATUS_SBAS_FIX = 1\nint8 STATUS_GBAS_FIX = 2\n" +
    "int8 status\nuint16 SERVICE_GPS = 1\nuint16 SERVICE_GLONASS = 2\nuint16 SERVICE_COMPASS = 4\n" +
    "uint16 SERVICE_GALILEO = 8\nuint16 service\n",
  "sensor_msgs/NavSatFix":
    "std_msgs/Header header\nNavSatStatus status\nfloat64 latitude\nfloat64 longitude\nfloat64 altitude\n" +
    "float64[9] position_covariance\nuint8 COVARIANCE_TYPE_UNKNOWN = 0\n" +
    "uint8 COVARIANCE_TYPE_APPROXIMATED = 1\nuint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2\n" +
    "uint8 COVARIANCE_TYPE_KNOWN = 3\nuint8 position_covariance_type\n",
};
function schemaText(root) {
  let text = MSG[root];
  for (const d of definitions(root).slice(1))
    text += "\n" + "=".repeat(80) + "\nMSG: " + d.name + "\n" + MSG[d.name];
  return text;
}
const qos =
  "- history: 3\n  depth: 0\n  reliability: 2\n  durability: 2\n  deadline:\n    sec: 2147483647\n" +
  "    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n" +
  "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n" +
  "  avoid_ros_namespace_conventions: false";

const csv = (name) => readCsv(`${run}/${name}`);
const header = (t, frame) => ({
  stamp: { sec: Number(t / 1000000000n), nanosec: Number(t % 1000000000n) },
  frame_id: frame,
});
const zeros = (n) => new Array(n).fill(0);

// A seekable file writer for @mcap/core.
const fd = openSync(out, "w");
let position = 0n;
const writable = {
  position: () => position,
  write: async (buffer) => {
    writeSync(fd, buffer);
    position += BigInt(buffer.byteLength);
  },
};
const writer = new McapWriter({
  writable,
  useChunks: chunks,
  useMessageIndex: index,
  useChunkIndex: index,
  useStatistics: index,
  useSummaryOffsets: index,
  chunkSize,
  compressChunk:
    compression === "zstd"
      ? (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) })
      : undefined,
});
await writer.start({ profile: "ros2", library: "ros2 bag record (as written by @mcap/core)" });

const topics = {};
async function channel(topic, type) {
  const schemaId = await writer.registerSchema({
    name: type.replace("/", "/msg/"),
    encoding: "ros2msg",
    data: new TextEncoder().encode(schemaText(type)),
  });
  const id = await writer.registerChannel({
    topic,
    schemaId,
    messageEncoding: "cdr",
    metadata: new Map([["offered_qos_profiles", qos]]),
  });
  topics[topic] = { id, writer: new MessageWriter(definitions(type)), seq: 0 };
}
await channel("/imu/data", "sensor_msgs/Imu");
await channel("/imu/mag", "sensor_msgs/MagneticField");
await channel("/fix", "sensor_msgs/NavSatFix");
await channel("/fix_velocity", "geometry_msgs/TwistWithCovarianceStamped");

const events = [];
for (const r of csv("imu.csv"))
  events.push([r.t_ns, "/imu/data", {
    header: header(r.t_ns, "imu_link"),
    orientation: { x: 0, y: 0, z: 0, w: 1 },
    orientation_covariance: [-1, 0, 0, 0, 0, 0, 0, 0, 0],
    angular_velocity: { x: r.gyro_x_radps, y: -r.gyro_y_radps, z: -r.gyro_z_radps },
    angular_velocity_covariance: zeros(9),
    linear_acceleration: { x: r.accel_x_mps2, y: -r.accel_y_mps2, z: -r.accel_z_mps2 },
    linear_acceleration_covariance: zeros(9),
  }]);
for (const r of csv("mag.csv"))
  events.push([r.t_ns, "/imu/mag", {
    header: header(r.t_ns, "imu_link"),
    magnetic_field: { x: r.mag_x_uT * 1e-6, y: -r.mag_y_uT * 1e-6, z: -r.mag_z_uT * 1e-6 },
    magnetic_field_covariance: zeros(9),
  }]);
for (const r of csv("gnss.csv")) {
  const sq = (x) => x * x;
  events.push([r.t_ns, "/fix", {
    header: header(r.t_ns, "gps"),
    status: { status: r.fix_type >= 3 ? 2 : 0, service: 1 },
    latitude: r.lat_deg,
    longitude: r.lon_deg,
    altitude: r.alt_m,
    position_covariance: [sq(r.std_e_m), 0, 0, 0, sq(r.std_n_m), 0, 0, 0, sq(r.std_d_m)],
    position_covariance_type: 2,
  }]);
  if (Number.isFinite(r.vel_n_mps)) {
    const c = zeros(36);
    c[0] = sq(r.std_ve_mps);
    c[7] = sq(r.std_vn_mps);
    c[14] = sq(r.std_vd_mps);
    c[21] = c[28] = c[35] = -1;
    events.push([r.t_ns, "/fix_velocity", {
      header: header(r.t_ns, "gps"),
      twist: { twist: { linear: { x: r.vel_e_mps, y: r.vel_n_mps, z: -r.vel_d_mps },
                        angular: { x: 0, y: 0, z: 0 } }, covariance: c },
    }]);
  }
}
events.sort((a, b) => (a[0] < b[0] ? -1 : a[0] > b[0] ? 1 : 0));  // stable: file order per topic
for (const [t, topic, msg] of events) {
  const c = topics[topic];
  await writer.addMessage({
    channelId: c.id,
    sequence: c.seq++,
    logTime: t,
    publishTime: t,
    data: c.writer.writeMessage(msg),
  });
}
await writer.end();
closeSync(fd);
console.log(`wrote ${out}: ${events.length} messages (${compression}, chunks ${chunks}, index ${index})`);
