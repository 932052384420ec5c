#!/usr/bin/env python3
"""Draws the benchmarks' charts from their CSV (matplotlib, no display).

  plot.py mmbench.csv -o bench.png   time per in-between (log) against PSNR, a panel per size
  plot.py rd.csv -o rd.png           RD curves, a panel per path, BD-rate of ours in each

Which chart is told by the CSV's header (mmbench or mm_rd_bench).
"""
import argparse
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MM_STYLES = {  # (mode, threads) -> colour, filled marker
    ("nearest", "1"): ("tab:blue", True), ("bilinear", "1"): ("tab:green", True),
    ("nearest", "2"): ("tab:blue", False), ("bilinear", "2"): ("tab:green", False),
}
PEER_STYLES = {"zbuffer": ("tab:red", "s"), "opencv-warpframe": ("tab:purple", "^"),
               "minterpolate": ("tab:orange", "D")}
RD_COLOURS = {"ours": "black", "x265": "tab:blue", "x264": "tab:green", "aom": "tab:red"}


def grid(n):
    cols = min(n, 2)
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(6.5 * cols, 4.8 * ((n + cols - 1) // cols)),
                             squeeze=False)
    for ax in axes.flat[n:]:
        ax.axis("off")
    return fig, list(axes.flat[:n])


def pareto(points):
    """The points no other is both faster and better than, faster first."""
    front = []
    for t, q in sorted(points, key=lambda p: (p[0], -p[1])):
        if not front or q > front[-1][1]:
            front.append((t, q))
    return front


def time_vs_error(rows, out):
    rows = [r for r in rows if r["path"] == "all" and r["psnr_db"] and r["decode_ms"]
            and math.isfinite(float(r["psnr_db"]))]
    sizes = list(dict.fromkeys(r["size"] for r in rows))
    fig, axes = grid(len(sizes))
    for ax, size in zip(axes, sizes):
        here = [r for r in rows if r["size"] == size]
        for r in here:
            t, q = float(r["decode_ms"]), float(r["psnr_db"])
            if r["method"] == "mm":
                colour, filled = MM_STYLES[(r["mode"], r["threads"])]
                ax.plot(t, q, "o", color=colour, mfc=colour if filled else "none",
                        label=f"mm {r['mode']}, {r['threads']} thread" + ("s" if r["threads"] == "2" else ""))
                if r["threads"] == "1" and r["mode"] == "bilinear":
                    ax.annotate(f"{float(r['threshold']):g} px", (t, q), textcoords="offset points",
                                xytext=(4, 4), fontsize=7)
            else:
                colour, marker = PEER_STYLES.get(r["method"], ("grey", "x"))
                ax.plot(t, q, marker, color=colour, label=r["method"])
        front = pareto([(float(r["decode_ms"]), float(r["psnr_db"])) for r in here])
        ax.plot(*zip(*front), "-", color="black", lw=0.8, label="Pareto front")
        ax.axvline(float(here[0]["floor_ms"]), color="black", ls="--", lw=0.8, label="floor")
        ax.set(xscale="log", title=size, xlabel="ms per in-between frame (log)", ylabel="PSNR dB")
        ax.grid(True, which="both", alpha=0.3)
        handles = dict(zip(*reversed(ax.get_legend_handles_labels())))
        ax.legend(handles.values(), handles.keys(), fontsize=7, loc="best")
    fig.suptitle("In-between decode time against error, paths combined")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def rate_distortion(rows, out):
    paths = list(dict.fromkeys(r["path"] for r in rows))
    fig, axes = grid(len(paths))
    for ax, path in zip(axes, paths):
        here = [r for r in rows if r["path"] == path]
        points = [r for r in here if r["record"] == "point" and r["psnr_db"]]
        for codec in dict.fromkeys(r["codec"] for r in points):
            curve = sorted((float(r["kbps"]), float(r["psnr_db"])) for r in points if r["codec"] == codec)
            ax.plot(*zip(*curve), "o-", ms=4, color=RD_COLOURS.get(codec), label=codec)
        bd = [f"vs {r['codec'][len('ours vs '):]}: " + (f"{float(r['bd_rate_pct']):+.1f}%" if r["bd_rate_pct"]
                                                         else r["bd_failure"])
              for r in here if r["record"] == "bdrate"]
        if bd:
            ax.text(0.98, 0.03, "BD-rate of ours\n" + "\n".join(bd), transform=ax.transAxes, ha="right",
                    va="bottom", fontsize=8, bbox=dict(fc="white", ec="grey", alpha=0.8))
        first = here[0]
        ax.set(xscale="log", title=f"{path} ({first['width']}x{first['height']}, {first['frames']} frames)",
               xlabel="kbit/s (log)", ylabel="RGB PSNR dB")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle("Rate-distortion")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("csv")
    parser.add_argument("-o", "--out", required=True, help="PNG to write")
    args = parser.parse_args()
    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    (rate_distortion if rows and "record" in rows[0] else time_vs_error)(rows, args.out)


if __name__ == "__main__":
    main()
