// The framework's recording of a run, read by a party that is not the framework: RUN/run.mcap
// through @mcap/core (read.mjs: stream and indexed readers, CRCs, every schema parsed) against
// the run's own CSV files (docs/formats/sensor-log.md). Every message of every standard-type
// channel must decode (@foxglove/rosmsg2-serialization) to the CSV's values in ROS conventions
// (REP-103: body FLU = FRD with y and z negated, ENU = NED with north and east swapped and down
// negated; magnetic field in tesla; NavSatFix covariance ENU, row-major), and every project-type
// channel must hold as many messages as its CSV has rows.
//
//   node check_run.mjs RUN_DIR      prints what it compared; exit 1 at the first difference
import { readCsv } from "./csv.mjs";
import { readMcap } from "./read.mjs";

const run = process.argv[2];
const mcap = await readMcap(`${run}/run.mcap`, { all: true });

const csv = (name) => readCsv(`${run}/${name}`);
const channel = (topic) => {
  const c = mcap.channels.find((x) => x.topic === topic);
  if (!c) throw new Error(`run.mcap has no channel ${topic} (has ${mcap.channels.map((x) => x.topic)})`);
  return c;
};
let compared = 0;
function same(what, got, want, rel = 0) {
  const ok = rel === 0 ? got === want : Math.abs(got - want) <= rel * Math.abs(want);
  if (!ok) throw new Error(`${what}: run.mcap has ${got}, the CSV ${want}`);
  compared++;
}
const stamp = (h) => BigInt(h.stamp.sec) * 1000000000n + BigInt(h.stamp.nanosec);

function rows(topic, file, check) {
  const c = channel(topic);
  const r = csv(file);
  if (c.decoded.length !== r.length)
    throw new Error(`${topic}: ${c.decoded.length} messages, ${file} ${r.length} rows`);
  c.decoded.forEach((d, i) => {
    const where = `${topic} message ${i}`;
    if (stamp(d.message.header ?? { stamp: { sec: 0, nanosec: 0 } }) !== r[i].t_ns)
      throw new Error(`${where}: stamp ${stamp(d.message.header)} != t_ns ${r[i].t_ns}`);
    if (BigInt(d.log_time) !== r[i].t_ns) throw new Error(`${where}: log_time ${d.log_time}`);
    check(d.message, r[i], where);
  });
  console.log(`${topic}: ${r.length} messages equal ${file}`);
}

if (mcap.profile !== "ros2") throw new Error(`profile ${mcap.profile}`);
for (const c of mcap.channels) {
  if (c.message_encoding !== "cdr") throw new Error(`${c.topic}: encoding ${c.message_encoding}`);
  if (!c.metadata.offered_qos_profiles) throw new Error(`${c.topic}: no offered_qos_profiles`);
}
if (mcap.indexed_count !== mcap.channels.reduce((n, c) => n + c.count, 0))
  throw new Error(`the indexed reader found ${mcap.indexed_count} messages, the stream reader more`);

rows("/ros/demo/imu", "imu.csv", (m, r, w) => {
  same(`${w} frame`, m.header.frame_id, "imu_link");
  same(`${w} wx`, m.angular_velocity.x, r.gyro_x_radps);
  same(`${w} wy`, m.angular_velocity.y, -r.gyro_y_radps);
  same(`${w} wz`, m.angular_velocity.z, -r.gyro_z_radps);
  same(`${w} ax`, m.linear_acceleration.x, r.accel_x_mps2);
  same(`${w} ay`, m.linear_acceleration.y, -r.accel_y_mps2);
  same(`${w} az`, m.linear_acceleration.z, -r.accel_z_mps2);
  same(`${w} orientation not provided`, m.orientation_covariance[0], -1);
});
rows("/ros/demo/mag", "mag.csv", (m, r, w) => {
  same(`${w} bx`, m.magnetic_field.x, r.mag_x_uT * 1e-6, 1e-15);
  same(`${w} by`, m.magnetic_field.y, -r.mag_y_uT * 1e-6, 1e-15);
  same(`${w} bz`, m.magnetic_field.z, -r.mag_z_uT * 1e-6, 1e-15);
});
rows("/ros/demo/gnss", "gnss.csv", (m, r, w) => {
  same(`${w} lat`, m.latitude, r.lat_deg);
  same(`${w} lon`, m.longitude, r.lon_deg);
  same(`${w} alt`, m.altitude, r.alt_m);
  same(`${w} var E`, m.position_covariance[0], r.std_e_m * r.std_e_m, 1e-15);
  same(`${w} var N`, m.position_covariance[4], r.std_n_m * r.std_n_m, 1e-15);
  same(`${w} var U`, m.position_covariance[8], r.std_d_m * r.std_d_m, 1e-15);
  same(`${w} covariance type`, m.position_covariance_type, 3);
});
rows("/ros/demo/gnss/velocity", "gnss.csv", (m, r, w) => {
  same(`${w} vE`, m.twist.twist.linear.x, r.vel_e_mps);
  same(`${w} vN`, m.twist.twist.linear.y, r.vel_n_mps);
  same(`${w} vU`, m.twist.twist.linear.z, -r.vel_d_mps);
  same(`${w} var vE`, m.twist.covariance[0], r.std_ve_mps * r.std_ve_mps, 1e-15);
});
for (const est of ["master", "local_gnss", "local_mag", "centralized", "now"]) {
  rows(`/ros/demo/${est}/nav`, `nav_${est}.csv`, (m, r, w) => {
    same(`${w} lat`, m.latitude, r.lat_deg);
    same(`${w} lon`, m.longitude, r.lon_deg);
    same(`${w} alt`, m.altitude, r.alt_m);
    same(`${w} var E`, m.position_covariance[0], r.cov_1_1, 1e-15);
    same(`${w} var N`, m.position_covariance[4], r.cov_0_0, 1e-15);
    same(`${w} cov EN`, m.position_covariance[1], r.cov_0_1, 1e-12);
    same(`${w} var U`, m.position_covariance[8], r.cov_2_2, 1e-15);
  });
}
// The project's own channels: every sample the CSVs hold (the estimates' also hold the "no
// estimate" markers the CSVs leave out).
for (const [topic, file] of [["/demo/imu", "imu.csv"], ["/demo/mag", "mag.csv"], ["/demo/gnss", "gnss.csv"]]) {
  const n = csv(file).length;
  if (channel(topic).count !== n) throw new Error(`${topic}: ${channel(topic).count} messages, ${file} ${n}`);
}
const atts = mcap.attachments.map((a) => a.name);
if (!atts.includes("launch.yaml")) throw new Error(`no launch.yaml attachment (${atts})`);
console.log(`OK: ${compared} values compared, ${mcap.channels.length} channels, ` +
            `${mcap.indexed_count} messages by the index, chunks ${JSON.stringify(mcap.chunk_compressions)}`);
