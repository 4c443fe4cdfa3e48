#!/usr/bin/python3
"""Plots build/latency/latency.csv (launch_scripts/latency.sh) into one PNG: left, p50 and p99 of
the ping-pong cases against the payload size (afford runtime solid, plain Fast DDS dashed, ddsperf
dotted); right, the pipeline's latency from the camera stamp to each stage (p50 bars, p99 ticks).
Usage: plot_latency.py CSV PNG"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    src, dst = sys.argv[1], sys.argv[2]
    rows = list(csv.DictReader(open(src)))
    series = defaultdict(list)
    for r in rows:
        if r["case"] in ("pingpong", "ddsperf") and int(r["samples"]) > 0:
            # one-way on one host; half the round trip across hosts and for ddsperf
            if r["case"] == "pingpong" and r["transport"] != "netns" and r["metric"] != "one_way":
                continue
            series[(r["impl"], r["transport"], r["metric"])].append(
                (int(r["payload_bytes"]), float(r["p50_us"]), float(r["p99_us"])))
    stages = [r for r in rows if r["metric"] == "from_camera" and int(r["samples"]) > 0]
    fig, (ax, ax99, bx) = plt.subplots(1, 3, figsize=(20, 6.5))
    colors = {"intra": "tab:blue", "shm": "tab:green", "shm_rt": "tab:olive", "udp": "tab:orange", "netns": "tab:red"}
    styles = {"afford": "-", "raw": "--", "cyclone": ":"}
    for (impl, transport, metric), pts in sorted(series.items()):
        pts.sort()
        x = [p[0] for p in pts]
        label = f"{impl} {transport} ({metric.replace('_', ' ')})"
        for axis, column in ((ax, 1), (ax99, 2)):
            axis.plot(x, [p[column] for p in pts], styles.get(impl, "-"), color=colors.get(transport, "k"), marker="o",
                      ms=3, label=label)
    for axis, which in ((ax, "p50"), (ax99, "p99")):
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_xlabel("PointCloud2 payload [bytes]")
        axis.set_ylabel(f"{which} latency [µs]")
        axis.set_title(f"ping-pong {which}: afford (solid), plain Fast DDS (dashed), ddsperf (dotted)", fontsize=10)
        axis.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    if stages:
        names = [r["stage"] for r in stages]
        p50 = [float(r["p50_us"]) / 1e3 for r in stages]
        p99 = [float(r["p99_us"]) / 1e3 for r in stages]
        bx.barh(names, p50, color="tab:blue", label="p50")
        bx.scatter(p99, names, color="tab:red", marker="|", s=300, label="p99")
        bx.invert_yaxis()
        bx.set_xlabel("camera stamp -> arrival [ms]")
        bx.set_title("pipeline at 30 Hz, 640x480: latency from the camera")
        bx.axvline(100, color="gray", ls=":", label="100 ms")
        bx.legend()
    else:
        bx.text(0.5, 0.5, "no pipeline run", ha="center")
    fig.tight_layout()
    fig.savefig(dst, dpi=110)
    print(f"[latency] plot: {dst}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
