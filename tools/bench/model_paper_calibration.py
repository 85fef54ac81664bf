#!/usr/bin/env python3
"""The paper-fidelity calibration's wall time on 1 to N nodes, modelled from
measured per-case costs (BENCHMARKS.md, "Lab tests" and "Engine speed") and the
case list of a calibration file (default scenarios/calibration_table1.toml with
the paper's specimen sizes). The stages run one after another (each needs the
previous one's fits); inside a stage the cases are independent and spread over
the ranks (`mpirun terron calibrate`), one per core, or with 2 threads when a
stage has fewer cases than cores. No gain is assumed beyond 2 threads per case
(not measured here: this machine has 2 cores).

    tools/bench/model_paper_calibration.py [CALIBRATION.toml] [--cores-per-node 32]
"""
import argparse
import math
import tomllib

# Measured, seconds per case (BENCHMARKS.md):
COST = {
    # paper box 70 x 60 mm, 15,975 grains, one pressure: consolidation + 20 mm at
    # 0.02 m/s ("Lab tests": 4 pressures ~6.5 h on 1 thread, ~4.1 h on 2)
    "shear": {1: 6.5 * 3600 / 4, 2: 4.1 * 3600 / 4},
    # paper cylinder 50 x 100 mm, 4,919 grains, to 20 % ("The paper-sized
    # compression": 312 s on 1 thread before issue 16; 165.6-195.4 s on 2 after)
    "compression": {1: 312.0, 2: 195.4},
    # making the paper shear specimen ~24 min on 1 core (shared machine); the
    # compression specimen scaled by its grains (an estimate, not measured)
    "shear_specimen": {1: 24 * 60, 2: 24 * 60},
    "compression_specimen": {1: 24 * 60 * 4919 / 15975, 2: 24 * 60 * 4919 / 15975},
}


def stage_time(tasks, cores):
    """Makespan of independent tasks (kind names) on `cores`, longest first."""
    if not tasks:
        return 0.0
    threads = 2 if len(tasks) * 2 <= cores else 1
    slots = [0.0] * max(1, cores // threads)
    for kind in sorted(tasks, key=lambda k: -COST[k][threads]):
        i = slots.index(min(slots))
        slots[i] += COST[kind][threads]
    return max(slots)


def stages(spec, iterations):
    sweep, ver = spec["sweep"], spec["verification"]
    phis, ps = len(sweep["micro_friction_deg"]), len(sweep["normal_pressures"])
    cs = len(sweep["micro_cohesion"])
    route = sweep.get("cohesion_from", "compression")
    reps, creps = ver.get("replicates", 1), ver.get("compression_replicates", ver.get("replicates", 1))
    if route == "direct_shear":
        sweep_cases = ["shear"] * (phis * cs * ps)
    else:
        sweep_cases = ["shear"] * (phis * ps) + ["compression"] * (phis * cs)
    out = [("specimens", ["shear_specimen"] * reps + ["compression_specimen"] * creps),
           ("sweep", sweep_cases)]
    for k in range(iterations):
        out.append((f"verification {k + 1}", ["shear"] * (reps * ps) + ["compression"] * creps))
    if route != "direct_shear":  # the direct-shear route's last run is the delivered soil's shear
        out.append(("delivered soil", ["shear"] * (reps * ps)))
    return out


def main():
    a = argparse.ArgumentParser()
    a.add_argument("file", nargs="?", default="scenarios/calibration_table1.toml")
    a.add_argument("--cores-per-node", type=int, default=32)
    args = a.parse_args()
    with open(args.file, "rb") as f:
        spec = tomllib.load(f)
    iters = spec["verification"].get("max_iterations", 1)
    machines = [("this machine (2 cores)", 2)] + [
        (f"{n} node{'s' if n > 1 else ''} x {args.cores_per_node} cores", n * args.cores_per_node)
        for n in (1, 4, 16)]
    print(f"{args.file}: paper specimens; {iters} verification runs at most (1 at least)")
    print("| machine | cases | 1 verification run | %d verification runs |" % iters)
    print("|---|---|---|---|")
    for name, cores in machines:
        row = []
        for it in (1, iters):
            row.append(sum(stage_time(t, cores) for _, t in stages(spec, it)) / 3600)
        n = sum(len(t) for _, t in stages(spec, iters))
        print(f"| {name} | {n} | {row[0]:.1f} h | {row[1]:.1f} h |")
    one = stages(spec, iters)
    print("\nstage sizes:", ", ".join(f"{s} {len(t)}" for s, t in one))
    print("critical path (one case per stage, 2 threads each): %.1f h" %
          (sum(max(COST[k][2] for k in t) for _, t in one if t) / 3600))


main()
