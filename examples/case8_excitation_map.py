"""The excitation map of case 8 (ES, EO+IO, G, IP) from the Python API: each channel's excitation
over the posture grid (trunk pitch x roll), white where the case cannot hold the posture, with the
feasible region's boundary. The study report's excitation_case_08_*.png figures, in one figure.

    PYTHONPATH=build/python python3 examples/case8_excitation_map.py --out results/
"""
import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import trunkfes as tf

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default=".", help="folder for case_08_excitation_map.png")
parser.add_argument("--study", help="study file (default: the built-in reference study)")
args = parser.parse_args()

study = tf.load_study(args.study) if args.study else tf.builtin_study()
result = tf.run_study(study, cases=[8])
case = result.case(8)
roll, pitch = result.roll_deg, result.pitch_deg
channels = case["channel_names"]

fig, axes = plt.subplots(2, (len(channels) + 1) // 2, figsize=(13, 7), sharex=True, sharey=True, constrained_layout=True)
for ax, name, excitation in zip(axes.flat, channels, case["excitation"]):
    mesh = ax.pcolormesh(roll, pitch, np.ma.masked_invalid(excitation), vmin=0, vmax=1, cmap="viridis", shading="nearest")
    ax.contour(roll, pitch, case["feasible"].astype(float), levels=[0.5], colors="k", linewidths=0.8)
    ax.set_title(name)
for ax in axes[-1]:
    ax.set_xlabel("trunk roll (deg)")
for ax in axes[:, 0]:
    ax.set_ylabel("trunk pitch (deg)")
fig.colorbar(mesh, ax=axes, label="excitation (0-1)")
fig.suptitle(f"Case 8: {case['name']} ({case['summary']['feasible_count']} feasible postures)")
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "case_08_excitation_map.png", dpi=100)
print(out / "case_08_excitation_map.png")
