#!/usr/bin/env python3
"""Every failure mode of the trade study's laws, through `tether-opt dispersion`
(docs/feedback.md, "Trade study"): reads the JSON the study writes (`feedback_trade --json`),
builds one config per law on the study's dispersion (seed 7, Dormand-Prince at rtol 1e-6,
the default requirements: docking speed at most 0.1 m/s), runs it and prints the counts of
each mode with the docking speed's and the peak tension's quantiles. The collision counts are
the study's, computed again by another path (the CLI instead of the example).

    python3 scripts/trade_check.py feedback-trade.json [--bin target/debug/tether-opt]
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

DISPERSION = {
    "seed": 7,
    "integrator": {"rtol": 1e-6},
    "parameters": {
        "tug_position_m": {"uniform": [20, 26]},
        "debris_mass_kg": {"uniform": [1400, 2100]},
        "stiffness_n": {"lognormal": {"median": 6000, "sigma": 0.2}},
        "damping_ns": {"uniform": [3200, 4800]},
    },
}

LAW8 = {"family": "odd_cosine", "coefficients": [1.0]}


def laws(table):
    """(name, law) of every row that can be rebuilt: law (8), each designed feedback law and
    the robust feedforward law (the reference of a feedback law about it)."""
    out = [("law (8)", LAW8)]
    for row in table["rows"]:
        law = row.get("designed_law")
        if law is None:
            continue
        speed = row.get("winch_speed_mps")
        out.append((f"{row['law']} at {speed} m/s", law))
        if row["law"].startswith("feedback about robust feedforward"):
            out.append(("robust feedforward", law["reference"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table")
    ap.add_argument("--bin", default="target/debug/tether-opt")
    a = ap.parse_args()
    table = json.loads(pathlib.Path(a.table).read_text())
    samples = table["samples"]
    print("| law | collision | no docking | docking speed > 0.1 m/s | error | docking speed p50, p90 (m/s) | peak tension p50, max (N) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, law in laws(table):
            cfg = {
                "system": {"thrust_n": 100},
                "law": law,
                "dispersion": dict(DISPERSION, samples=samples),
            }
            path = pathlib.Path(tmp) / "cfg.json"
            out = pathlib.Path(tmp) / "summary.json"
            path.write_text(json.dumps(cfg))
            run = subprocess.run(
                [a.bin, "dispersion", str(path), "--out", str(out)],
                capture_output=True,
                text=True,
            )
            if run.returncode not in (0, 1):
                sys.exit(f"{name}: {run.stderr}")
            d = json.loads(out.read_text())
            m = {x["mode"]: x["count"] for x in d["modes"]}
            v, p = d["docking_speed_mps"], d["peak_tension_n"]
            speeds = (
                f"{v['p50']:.3f}, {v['p90']:.3f}" if v.get("count") else "—"
            )
            print(
                f"| {name} | {m['collision']} | {m['no_docking']} | {m['docking_speed']} | "
                f"{m['error']} | {speeds} | {p['p50']:.0f}, {p['max']:.0f} |"
            )


if __name__ == "__main__":
    main()
