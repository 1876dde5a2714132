#!/usr/bin/env python3
"""plot_accuracy.py CSV PNG: the accuracy-cost plot of `pond bench accuracy`.

One panel per scene; x = median time per frame (ms), y = relative RMS error of
E against the reference, both logarithmic; one marker per method (filled for
the GL backend, hollow for the CPU), one line per grid size joining its
methods in order of time. The kernel sweep rows (K != 7) are left out here;
they are in the table, as are the splat's sub-sampling rows and the
float16 (RGBA16F) rows on GL."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src, out = sys.argv[1], sys.argv[2]
rows = [r for r in csv.DictReader(open(src))
        if r["rel_rms"] and r["method"] != "reference" and r["kernel"] == "7" and r.get("subsample", "1") == "1"
        and r.get("targets", "float32") in ("", "float32")]
scenes = list(dict.fromkeys(r["scene"] for r in rows))
markers = {"exact": "o", "splat": "s", "paper": "^", "paper8": "v"}
colours = {"128": "#1b9e77", "256": "#d95f02", "512": "#7570b3", "1024": "#e7298a"}

fig, axes = plt.subplots(1, len(scenes), figsize=(4.2 * len(scenes), 4.2), squeeze=False)
for ax, scene in zip(axes[0], scenes):
    lines = defaultdict(list)
    for r in rows:
        if r["scene"] != scene:
            continue
        t, e = float(r["median_ms"]), max(float(r["rel_rms"]), 1e-8)
        lines[(r["grid"], r["backend"])].append((t, e, r["method"]))
        ax.scatter([t], [e], marker=markers.get(r["method"], "x"), s=46,
                   facecolors=colours.get(r["grid"], "k") if r["backend"] == "gl" else "none",
                   edgecolors=colours.get(r["grid"], "k"), zorder=3)
    for (grid, backend), pts in lines.items():
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colours.get(grid, "k"),
                linestyle="-" if backend == "cpu" else "--", linewidth=1, alpha=0.7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title(scene)
    ax.set_xlabel("median time per frame (ms)")
    ax.grid(True, which="both", alpha=0.25)
axes[0][0].set_ylabel("relative RMS error of E against reference")
handles = [plt.Line2D([], [], marker=m, linestyle="none", color="k", markerfacecolor="none", label=k)
           for k, m in markers.items()]
handles += [plt.Line2D([], [], color=c, label=f"N = {g}") for g, c in colours.items()
            if any(r["grid"] == g for r in rows)]
handles += [plt.Line2D([], [], color="k", linestyle="-", label="CPU (hollow)"),
            plt.Line2D([], [], color="k", linestyle="--", label="GL llvmpipe (filled)")]
fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
fig.tight_layout(rect=(0, 0.08, 1, 1))
fig.savefig(out, dpi=110)
print(f"wrote {out}")
