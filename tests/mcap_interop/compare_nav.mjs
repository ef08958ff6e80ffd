// Two estimate files (nav_<estimator>.csv) agree: the same rows at the same times, and every
// value within REL of its column's range (the largest magnitude in the reference file). A
// magnetometer in tesla (sensor_msgs/MagneticField) is the log's microtesla times 1e-6, and back,
// which need not give the same double (1 ulp): an estimator that fuses it agrees to ~1e-9 of
// its ranges, not bit for bit; everything else is compared with cmp.
//
//   node compare_nav.mjs REFERENCE.csv OTHER.csv REL     exit 1, naming the worst value, if not
import { readFileSync } from "node:fs";

const [refFile, otherFile, relText] = process.argv.slice(2);
const rel = Number(relText);
const read = (f) => readFileSync(f, "utf8").trim().split("\n").map((l) => l.split(","));
const a = read(refFile), b = read(otherFile);
if (a[0].join() !== b[0].join()) throw new Error(`${otherFile}: other columns`);
if (a.length !== b.length) throw new Error(`${otherFile}: ${b.length - 1} rows, the reference ${a.length - 1}`);
const range = a[0].map((_, j) => Math.max(...a.slice(1).map((r) => Math.abs(Number(r[j])))));
let worst = { ratio: 0 };
for (let i = 1; i < a.length; i++) {
  if (a[i][0] !== b[i][0]) throw new Error(`${otherFile} row ${i}: t_ns ${b[i][0]}, the reference ${a[i][0]}`);
  for (let j = 1; j < a[i].length; j++) {
    const d = Math.abs(Number(a[i][j]) - Number(b[i][j]));
    const ratio = range[j] > 0 ? d / range[j] : d;
    if (ratio > worst.ratio) worst = { ratio, row: i, col: a[0][j], ref: a[i][j], other: b[i][j] };
  }
}
if (worst.ratio > rel)
  throw new Error(`${otherFile}: ${worst.col} at row ${worst.row} is ${worst.other}, the reference ` +
                  `${worst.ref}: ${worst.ratio.toExponential(2)} of the column's range > ${rel}`);
console.log(`${otherFile}: ${a.length - 1} rows within ${worst.ratio.toExponential(2)} of each column's range`);
