// A sensor-log CSV file (docs/formats/sensor-log.md) as rows of {column: value}: t_ns a BigInt
// (exact nanoseconds), the rest numbers.
import { readFileSync } from "node:fs";

export function readCsv(path) {
  const lines = readFileSync(path, "utf8").trim().split("\n");
  const cols = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const v = l.split(",");
    const row = {};
    cols.forEach((c, i) => (row[c] = c === "t_ns" ? BigInt(v[i]) : Number(v[i])));
    return row;
  });
}
