#!/usr/bin/env python3
"""Every failure mode of the trade study's laws, through `tether-opt dispersion`
(docs/feedback.md, "Trade study"): reads the JSON the study writes (`feedback_trade --json`),
builds one config per law from the study's own `system`, `initial_state` and `dispersion`
sections (the samples it judged, with their requirements), runs it and prints the counts of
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
    missing = [k for k in ("system", "initial_state", "dispersion") if k not in table]
    if missing:
        sys.exit(f"{a.table}: no {', '.join(missing)} (written by an older feedback_trade?)")
    limit = table["dispersion"]["requirements"].get("max_docking_speed_mps")
    over = f"docking speed > {limit} m/s" if limit is not None else "docking speed (no limit)"
    print(f"| law | collision | no docking | {over} | error | docking speed p50, p90 (m/s) | peak tension p50, max (N) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, law in laws(table):
            cfg = {
                "system": table["system"],
                "initial_state": table["initial_state"],
                "law": law,
                "dispersion": table["dispersion"],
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
                f"| {name} | {m['collision']} | {m['no_docking']} | {m.get('docking_speed', '—')} | "
                f"{m['error']} | {speeds} | {p['p50']:.0f}, {p['max']:.0f} |"
            )


if __name__ == "__main__":
    main()
