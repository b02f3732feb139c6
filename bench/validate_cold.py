"""Benchmark: `sct validate` of the bundled library in a cold process (budget: 1 s wall).

Runs the real console command N times in fresh processes and prints JSON with the median and
the spread, so that the figure in issue notes can be reproduced:

    python bench/validate_cold.py [-n 10]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=10, help="number of cold runs")
    args = parser.parse_args()
    sct = shutil.which("sct")
    cmd = [sct, "validate"] if sct else [sys.executable, "-m", "sctkit", "validate"]
    times = []
    for _ in range(args.n):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    print(
        json.dumps(
            {
                "command": " ".join(cmd),
                "runs": args.n,
                "median_s": round(statistics.median(times), 3),
                "min_s": round(min(times), 3),
                "max_s": round(max(times), 3),
                "budget_s": 1.0,
                "within_budget": statistics.median(times) <= 1.0,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
