"""Kernel benchmark script: the same as `cfdyn bench --json` (see cfdyn/bench.py)."""

import json

from cfdyn.bench import run_all

if __name__ == "__main__":
    print(json.dumps(run_all(), indent=2))
