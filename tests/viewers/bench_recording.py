#!/usr/bin/env python3
"""Cost of recording a run, side by side: the figure-1 nominal scenario
without recordings, with `--mcap --rrd` at the default `--log-every`, and
with `--log-every 1`, in alternation (so that a change of machine load hits
every configuration alike), N rounds. Prints, per configuration, the median
of `wall_secs` from `taskgram run --format json` (the run itself, closing
the recordings included), the median wall time of the whole process, their
ratios to the run without recordings, and the file sizes per simulated
second.

    cargo build --release -p taskgram
    python3 tests/viewers/bench_recording.py target/release/taskgram [ROUNDS]
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

SCENARIO = "scenarios/paper-fig1/nominal.toml"


def main() -> int:
    taskgram = sys.argv[1]
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 11
    with tempfile.TemporaryDirectory() as tmp:
        mcap, rrd = os.path.join(tmp, "run.mcap"), os.path.join(tmp, "run.rrd")
        configs = {
            "off": [],
            "--mcap --rrd (default --log-every)": ["--mcap", mcap, "--rrd", rrd],
            "--mcap --rrd --log-every 1": ["--mcap", mcap, "--rrd", rrd, "--log-every", "1"],
        }
        runs = {name: [] for name in configs}
        sizes = {}
        for _ in range(rounds):
            for name, extra in configs.items():
                cmd = [taskgram, "run", SCENARIO, "--format", "json", *extra]
                start = time.perf_counter()
                out = subprocess.run(cmd, capture_output=True, text=True, check=True)
                process_secs = time.perf_counter() - start
                report = json.loads(out.stdout)
                runs[name].append((report["wall_secs"], process_secs))
                if extra:
                    sim_secs = report["sim_secs"]
                    sizes[name] = (
                        os.path.getsize(mcap) / sim_secs,
                        os.path.getsize(rrd) / sim_secs,
                        sim_secs,
                    )
    base_run = statistics.median(r for r, _ in runs["off"])
    base_process = statistics.median(p for _, p in runs["off"])
    print(f"{rounds} alternating rounds, medians")
    print(f"{'recording':<38} {'run s':>7} {'ratio':>6} {'process s':>10} {'ratio':>6}")
    for name, values in runs.items():
        run = statistics.median(r for r, _ in values)
        process = statistics.median(p for _, p in values)
        print(
            f"{name:<38} {run:>7.3f} {run / base_run:>6.2f} "
            f"{process:>10.3f} {process / base_process:>6.2f}"
        )
    for name, (mcap_bps, rrd_bps, sim_secs) in sizes.items():
        print(
            f"{name}: {sim_secs:.3f} s simulated; MCAP {mcap_bps / 1024:.0f} KiB/s, "
            f".rrd {rrd_bps / 1024:.0f} KiB/s of simulated time"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
