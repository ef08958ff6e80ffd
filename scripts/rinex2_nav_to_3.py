#!/usr/bin/env python3
"""Rewrites a RINEX 2.10/2.11 GPS navigation file in the RINEX 3.03 layout (header labels
IONOSPHERIC CORR / LEAP SECONDS, records "Gnn yyyy mm dd hh mm ss", 4-column continuation
indent). The numbers are copied character for character; only their places change. Used to make
tests/data/rtklib_geonet_0759_3040/0759_rinex303.nav (see its SOURCES.md).

usage: rinex2_nav_to_3.py IN.n OUT.nav
"""
import sys


def main(src, dst):
    lines = open(src).read().splitlines()
    out = []
    out.append("%9.2f%11s%-20s%-20s%-20s" % (3.03, "", "N: GNSS NAV DATA", "G: GPS", "RINEX VERSION / TYPE"))
    i = 1
    while i < len(lines):
        l = lines[i].ljust(80)
        label = l[60:].strip()
        i += 1
        if label == "END OF HEADER":
            out.append("%-60s%-20s" % ("", "END OF HEADER"))
            break
        if label in ("ION ALPHA", "ION BETA"):
            tag = "GPSA" if label == "ION ALPHA" else "GPSB"
            out.append("%-4s %s%-7s%-20s" % (tag, l[2:50], "", "IONOSPHERIC CORR"))
        elif label == "LEAP SECONDS":
            out.append("%-60s%-20s" % (l[0:6], "LEAP SECONDS"))
        elif label == "COMMENT":
            out.append(l[:60] + "COMMENT".ljust(20))
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        rec = [lines[i + k].ljust(80) for k in range(8)]
        i += 8
        first = rec[0]
        prn = int(first[0:2])
        yy, mo, dd, hh, mi = (int(first[c:c + 2]) for c in (3, 6, 9, 12, 15))
        sec = float(first[17:22])
        year = 2000 + yy if yy < 80 else 1900 + yy
        out.append("G%02d %04d %02d %02d %02d %02d %02d%s" % (prn, year, mo, dd, hh, mi, int(round(sec)), first[22:79].rstrip()))
        for r in rec[1:]:
            out.append("    " + r[3:79].rstrip())
    open(dst, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
