// The values a live_view client decoded (client.mjs's output) against the run's recorded CSV
// rows (the recorder's sensor-log files, exact shortest decimals): the same numbers, each
// matched by its stamp. The ROS 2 view is checked through its conventions (FLU body: y and z
// negated; NavSatFix latitude/longitude/altitude).
//
//   node check_rows.mjs DECODED.json RUN_FOLDER
import { readFileSync } from "node:fs";
import { fail } from "./lib.mjs";

const [decodedPath, run] = process.argv.slice(2);
const { got, info } = JSON.parse(readFileSync(decodedPath, "utf8"));

function rows(file) {
  const lines = readFileSync(`${run}/${file}`, "utf8").trim().split("\n");
  const cols = lines[0].split(",");
  const byT = new Map();
  for (const l of lines.slice(1)) {
    const v = l.split(",");
    const r = {};
    cols.forEach((c, i) => (r[c] = c === "t_ns" ? v[i] : Number(v[i])));
    byT.set(r.t_ns, r);
  }
  return byT;
}
const stampOf = (h) => String(h.stamp_ns);
const rosStamp = (h) => String(BigInt(h.stamp.sec) * 1000000000n + BigInt(h.stamp.nanosec));

let checked = 0;
function same(what, t, a, b) {
  if (a !== b) fail(`${what} at t_ns ${t}: live ${a}, recorded ${b}`);
  checked++;
}
function match(topic, file, stamp, pairs, keep = () => true) {
  const table = rows(file);
  let n = 0;
  for (const { msg } of got[topic] ?? []) {
    if (!keep(msg)) continue;
    const t = stamp(msg.header);
    const r = table.get(t);
    if (!r) fail(`${topic}: no row of ${file} at t_ns ${t}`);
    for (const [col, get] of pairs) same(`${topic} ${col}`, t, get(msg), r[col]);
    n++;
  }
  if (n === 0) fail(`${topic}: nothing to compare`);
  console.log(`${topic}: ${n} messages equal to ${file}'s rows`);
}

const nav = [["lat_deg", (m) => m.lat_deg], ["lon_deg", (m) => m.lon_deg], ["alt_m", (m) => m.alt_m],
             ["vel_n_mps", (m) => m.velocity_ned_mps.x], ["qw", (m) => m.q_nb.w],
             ["cov_0_0", (m) => m.covariance[0]]];
const estimate = (m) => m.status === 0;
match("/demo/master/nav", "nav_master.csv", stampOf, nav, estimate);
match("/demo/local_gnss/nav", "nav_local_gnss.csv", stampOf, nav, estimate);
match("/demo/gnss", "gnss.csv", stampOf,
      [["lat_deg", (m) => m.lat_deg], ["lon_deg", (m) => m.lon_deg], ["alt_m", (m) => m.alt_m],
       ["vel_e_mps", (m) => m.velocity_ned_mps.y], ["num_sats", (m) => m.num_sats]]);
match("/demo/imu", "imu.csv", stampOf,
      [["gyro_x_radps", (m) => m.angular_rate_radps.x], ["accel_z_mps2", (m) => m.specific_force_mps2.z]]);
// REP-103: the body's y and z axes point the other way (FLU against FRD).
match("/ros/demo/imu", "imu.csv", rosStamp,
      [["gyro_x_radps", (m) => m.angular_velocity.x], ["gyro_y_radps", (m) => -m.angular_velocity.y],
       ["accel_z_mps2", (m) => -m.linear_acceleration.z]]);
match("/ros/demo/master/nav", "nav_master.csv", rosStamp,
      [["lat_deg", (m) => m.latitude], ["lon_deg", (m) => m.longitude], ["alt_m", (m) => m.altitude]]);
// The dashboard's estimates are the estimators' own.
const master = rows("nav_master.csv");
let dash = 0;
for (const { msg } of got["/live/dashboard"] ?? []) {
  for (const e of msg.estimators) {
    if (e.name !== "master" || e.t_s == null) continue;
    const r = [...master.values()].find((x) => Math.abs(Number(x.t_ns) * 1e-9 - e.t_s) < 1e-6);
    if (!r) fail(`/live/dashboard: master at t ${e.t_s} s is no row of nav_master.csv`);
    same("/live/dashboard master lat_deg", r.t_ns, e.lat_deg, r.lat_deg);
    dash++;
  }
}
if (dash === 0) fail("/live/dashboard: no master estimate shown");
console.log(`/live/dashboard: ${dash} master positions equal to nav_master.csv's`);
// The Odometry in the map frame (ENU at the dashboard's origin) is where the dashboard draws it.
let odo = 0;
for (const { msg } of got["/ros/demo/master/nav/odometry"] ?? []) {
  const t = Number(BigInt(msg.header.stamp.sec) * 1000000000n + BigInt(msg.header.stamp.nanosec)) * 1e-9;
  if (msg.header.frame_id !== "map" || msg.child_frame_id !== "base_link") fail("odometry frames " + msg.header.frame_id + " " + msg.child_frame_id);
  for (const { msg: d } of got["/live/dashboard"] ?? []) {
    const e = d.estimators.find((x) => x.name === "master" && x.t_s != null && Math.abs(x.t_s - t) < 1e-6);
    if (!e) continue;
    const p = msg.pose.pose.position;
    if (Math.abs(p.x - e.e_m) > 1e-6 || Math.abs(p.y - e.n_m) > 1e-6 || Math.abs(p.z - e.u_m) > 1e-6)
      fail(`odometry at ${t} s: (${p.x}, ${p.y}, ${p.z}) m, the dashboard (${e.e_m}, ${e.n_m}, ${e.u_m})`);
    odo++;
    break;
  }
}
if (odo === 0) fail("no master Odometry matched to a dashboard position");
console.log(`/ros/demo/master/nav/odometry: ${odo} poses at the dashboard's ENU positions (1 um)`);
for (const { msg } of got["/demo/imu/heartbeat"]) if (msg.instance !== "imu") fail("heartbeat of " + msg.instance);
console.log(`server: ${info.name}; ${checked} values compared, all equal`);
