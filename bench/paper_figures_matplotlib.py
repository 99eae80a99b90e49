#!/usr/bin/env python3
"""The paper's Figs. 8-15 as a researcher would draw them with pandas and matplotlib.

The baseline of bench/figures_vs_matplotlib.sh: the same 8 figures fhc-plot paper renders
(tracking error e_i = x_i - x_i^d in mm of robot 1 and 2 along X and Y, without and with
coordination, each without/with pair on a shared y scale, the load change marked), 1600x1000
px PNG at 150 dpi, one file per figure, named as fhc names them.

    paper_figures_matplotlib.py WITHOUT_SESSION WITH_SESSION OUT_DIR
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

COLUMNS = ["t", "r1_x", "r1_y", "r1_xd", "r1_yd", "r2_x", "r2_y", "r2_xd", "r2_yd"]
FIGURES = [  # (number, robot, axis, which)
    (8, 1, "x", "without"), (9, 1, "x", "with"), (10, 1, "y", "without"), (11, 1, "y", "with"),
    (12, 2, "x", "without"), (13, 2, "x", "with"), (14, 2, "y", "without"), (15, 2, "y", "with"),
]


def load(session):
    data = pd.read_csv(os.path.join(session, "samples.csv"), usecols=COLUMNS)
    with open(os.path.join(session, "session.yaml"), encoding="utf-8") as f:
        meta = yaml.safe_load(f)
    loads = [e["t"] for e in meta.get("events") or [] if e.get("kind") == "load_change"]
    for r in (1, 2):
        for a in ("x", "y"):
            data[f"e{r}_{a}"] = (data[f"r{r}_{a}"] - data[f"r{r}_{a}d"]) * 1e3  # mm
    return data, loads


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    runs = {"without": load(argv[1]), "with": load(argv[2])}
    out = argv[3]
    os.makedirs(out, exist_ok=True)
    for number, robot, axis, which in FIGURES:
        column = f"e{robot}_{axis}"
        # The pair's shared y scale.
        low = min(runs[w][0][column].min() for w in runs)
        high = max(runs[w][0][column].max() for w in runs)
        pad = 0.05 * (high - low or 1.0)
        data, loads = runs[which]
        fig, ax = plt.subplots(figsize=(1600 / 150, 1000 / 150), dpi=150)
        ax.plot(data["t"], data[column], linewidth=1.0,
                label=f"e_{robot},{axis} = {axis}_{robot} - {axis}_{robot}^d")
        for t in loads:
            ax.axvline(t, color="black", linestyle="--", linewidth=1.0, label="load change")
        ax.set_ylim(low - pad, high + pad)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel(f"tracking error e_{robot},{axis} (mm)")
        ax.set_title(f"Fig. {number}. Robot {robot} {axis} error {which} coordination")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right")
        fig.savefig(os.path.join(out, f"fig{number:02d}_robot{robot}_{axis}_{which}.png"))
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv)
