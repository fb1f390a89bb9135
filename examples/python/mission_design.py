"""Mission design sweep: debris mass 1000–3000 kg against thrust, one certified solve each.

For each debris mass (the rest of the system as in Table 1) this solves

- the peak-optimal law with the thrust free in [0, 500] N (the least peak tension and the
  thrust F* that reaches it),
- the least-thrust law (objective ``work``: W = (m2/m)·L0·F, so least work is least thrust),
- the peak-optimal law at each fixed thrust of ``THRUSTS_N`` (infeasible below the least
  thrust: an answer, not an error),

collects one row per solve in a plain table (a pandas DataFrame when pandas is installed) and
plots peak tension and least thrust against debris mass when matplotlib is installed.

    python examples/python/mission_design.py [--plot mission_design.png]
"""

from __future__ import annotations

import argparse
from typing import Any, Dict, List, Optional

import tether_opt

DEBRIS_MASSES_KG = [1000.0, 1250.0, 1500.0, 1750.0, 2000.0, 2250.0, 2500.0, 2750.0, 3000.0]
THRUSTS_N = [10.0, 50.0, 100.0, 200.0]
TERMS = 10

#: One solve: (debris mass, objective, thrust: a number or None for free).
Case = Dict[str, Any]


def cases() -> List[Case]:
    """Every solve of the sweep, in table order."""
    out: List[Case] = []
    for m in DEBRIS_MASSES_KG:
        out.append({"debris_mass_kg": m, "objective": "peak_tension", "thrust": None})
        out.append({"debris_mass_kg": m, "objective": "work", "thrust": None})
        for f in THRUSTS_N:
            out.append({"debris_mass_kg": m, "objective": "peak_tension", "thrust": f})
    return out


def config(case: Case) -> Dict[str, Any]:
    """The config of one case."""
    thrust = case["thrust"]
    return {
        "system": {"debris_mass_kg": case["debris_mass_kg"]},
        "optimise": {
            "objective": case["objective"],
            "terms": TERMS,
            "thrust_n": {"min": 0.0, "max": 500.0} if thrust is None else thrust,
        },
    }


def run_case(case: Case) -> Dict[str, Any]:
    """Solves one case; the row of the table."""
    r = tether_opt.solve(config(case), name=f"m2={case['debris_mass_kg']:g}")
    return {
        "debris_mass_kg": case["debris_mass_kg"],
        "objective": case["objective"],
        "thrust_given": "free" if case["thrust"] is None else case["thrust"],
        "status": r["status"],
        "thrust_n": r.get("thrust_n"),
        "peak_tension_n": r.get("peak_tension_n"),
        "min_tension_n": r.get("min_tension_n"),
    }


def serial(all_cases: List[Case]) -> List[Dict[str, Any]]:
    """The sweep, one solve after the other."""
    return [run_case(c) for c in all_cases]


def table(rows: List[Dict[str, Any]]) -> Any:
    """A pandas DataFrame when pandas is installed, else the rows as they are."""
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


def print_table(rows: List[Dict[str, Any]]) -> None:
    """Prints the rows as aligned text."""

    def cell(v: Any) -> str:
        return f"{v:.3f}" if isinstance(v, float) else str(v)

    keys = list(rows[0])
    cells = [[cell(r[k]) for k in keys] for r in rows]
    width = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(keys)]
    print("  ".join(k.rjust(w) for k, w in zip(keys, width)))
    for c in cells:
        print("  ".join(v.rjust(w) for v, w in zip(c, width)))


def plot(rows: List[Dict[str, Any]], path: str) -> Optional[str]:
    """Peak tension (thrust free and each fixed thrust) and least thrust against debris
    mass; returns the file written, or None without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for given in ["free", *THRUSTS_N]:
        pts = [
            (r["debris_mass_kg"], r["peak_tension_n"])
            for r in rows
            if r["objective"] == "peak_tension"
            and r["thrust_given"] == given
            and r["status"] == "optimal"
        ]
        if pts:
            label = "F free (F*)" if given == "free" else f"F = {given:g} N"
            a.plot(*zip(*pts), marker="o", label=label)
    a.set_xlabel("debris mass m2 (kg)")
    a.set_ylabel("certified peak tension (N)")
    a.legend()
    least = [
        (r["debris_mass_kg"], r["thrust_n"])
        for r in rows
        if r["objective"] == "work" and r["status"] == "optimal"
    ]
    b.plot(*zip(*least), marker="o")
    b.set_xlabel("debris mass m2 (kg)")
    b.set_ylabel("least thrust (N)")
    fig.tight_layout()
    fig.savefig(path)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plot", default="mission_design.png", help="figure file")
    args = ap.parse_args()
    rows = serial(cases())
    print_table(rows)
    written = plot(rows, args.plot)
    if written:
        print(f"wrote {written}")


if __name__ == "__main__":
    main()
