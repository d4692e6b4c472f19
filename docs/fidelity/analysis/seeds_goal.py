#!/usr/bin/env python3
"""The fidelity table's measurement: 2-, 3- and 4-Takeaway, seeds 1-8, 10 simulated hours each,
two runs at a time, then `aarl compare --goal` per setup against the pooled reference logs
(the eight seeds pooled, and each seed alone).

    python3 docs/fidelity/analysis/seeds_goal.py OUT [aarl-server flags ...]

e.g. `... OUT --say-encoding characters`. Run from the repository root after
`cargo build --release --bins`; runs already in OUT (a summary.json) are kept."""
import concurrent.futures as cf
import os
import subprocess
import sys
import time

out, flags = sys.argv[1], sys.argv[2:]
server, aarl = "target/release/aarl-server", "target/release/aarl"
refs = "tests/data/rcssserver/"
ref = {2: ["ta2_3v2_40x40.kwy", "ta2_3v2_40x40_b.kwy"],
       3: ["ta3_4v3_40x40.kwy", "ta3_4v3_40x40_trace.kwy"],
       4: ["ta4_5v4_40x40.kwy", "ta4_5v4_40x40_b.kwy"]}
os.makedirs(out, exist_ok=True)


def run(job):
    n, s = job
    run_dir = f"{out}/t{n}-s{s}"
    if os.path.exists(f"{run_dir}/summary.json"):
        return job, 0.0
    t = time.time()
    with open(f"{run_dir}.log", "w") as log:
        subprocess.run([server, "--standalone", "--takers", str(n), "--hours", "10",
                        "--seed", str(s), "--out", run_dir, *flags],
                       stdout=log, stderr=subprocess.STDOUT, check=True)
    return job, time.time() - t


t0 = time.time()
with cf.ThreadPoolExecutor(2) as ex:
    for job, dt in ex.map(run, [(n, s) for n in (2, 3, 4) for s in range(1, 9)]):
        print(job, f"{dt:.1f} s", flush=True)
print(f"wall {time.time() - t0:.0f} s", flush=True)
for n in (2, 3, 4):
    print(f"== {n}-Takeaway", flush=True)
    pooled = "+".join(f"{out}/t{n}-s{s}/episodes.kwy" for s in range(1, 9))
    subprocess.run([aarl, "compare", "--goal", "--plot", f"{out}/cdf-{n}t",
                    "+".join(refs + r for r in ref[n]), f"pooled={pooled}",
                    *(f"s{s}={out}/t{n}-s{s}/episodes.kwy" for s in range(1, 9))])
