"""The step of the 12000-grain bench bed from a Python loop of step(1000), beside
`polydem bench` on the same bed, one CSV row each in the bench's columns.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_stepping.py \\
        [--grains 12000] [--steps 2000] [--warmup 100] [--threads N] [--no-plate]
        [--base-grains 2000] [--polydem PATH]

Both build the bed with the same library function (io/bench_bed: the cached 2000-grain
bed copied side by side, the plate moving through it), warm up by --warmup untimed steps
and time --steps steps; polydem.bench_bed steps them as step(1000) calls from Python
(the GIL released inside). `polydem bench --write-state` keeps the command line's final
state, and the last column says whether the two ended bit for bit the same. The first
run deposits the base bed into the bed cache (minutes); later runs load it. Timings are
only comparable on an otherwise idle machine (bench/README.md); the load average at the
start is printed on stderr.
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import polydem

ROOT = Path(__file__).resolve().parents[1]
HEADER = (
    "grains,threads,steps,contacts_per_grain,wall_s,particle_steps_per_s,ns_per_particle_step,"
    "candidates_per_grain,list_builds,plate,peak_rss_bytes,baseline_rss_bytes,bytes_per_grain,"
    "kick_drift_ns,world_vertices_ns,list_check_ns,list_rebuild_ns,pair_forces_ns,gather_ns,kick_ns,mpi_ranks"
)


def peak_rss_bytes():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux reports KiB


def python_row(args, threads):
    """The bench's row for the Python loop, and the final state hash."""
    baseline = peak_rss_bytes()
    bed = polydem.bench_bed(grains=args.grains, plate=not args.no_plate, base_grains=args.base_grains,
                            threads=threads)
    bed.step(args.warmup)
    builds = bed.world.candidate_list_builds
    start = time.perf_counter()
    done = 0
    while done < args.steps:
        done += bed.step(min(1000, args.steps - done))
    wall = time.perf_counter() - start
    grains = bed.grains
    world = bed.world
    particle_steps = grains * done
    peak = peak_rss_bytes()
    row = (
        f"{grains},{bed.threads},{done},{2 * world.contact_count / grains:.4f},{wall:.6g},"
        f"{particle_steps / wall:.6g},{1e9 * wall / particle_steps:.2f},"
        f"{2 * world.candidate_pair_count / grains:.4f},{world.candidate_list_builds - builds},"
        f"{0 if args.no_plate else 1},{peak},{baseline},{peak / grains:.0f},,,,,,,,1"
    )
    return row, bed.state_hash()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grains", type=int, default=12000)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=100)
    parser.add_argument("--threads", type=int, default=0, help="0: all cores")
    parser.add_argument("--no-plate", action="store_true")
    parser.add_argument("--base-grains", type=int, default=2000, help="grains of the replicated bed")
    parser.add_argument("--polydem", default=str(ROOT / "build" / "release" / "apps" / "polydem" / "polydem"))
    args = parser.parse_args()
    threads = args.threads or os.cpu_count()
    print(f"python_stepping: load average {os.getloadavg()[0]:.2f} at the start", file=sys.stderr)

    with tempfile.TemporaryDirectory() as work:
        state = Path(work) / "bench.pdw"
        command = [args.polydem, "bench", "--grains", str(args.grains), "--steps", str(args.steps), "--warmup",
                   str(args.warmup), "--threads", str(threads), "--base-grains", str(args.base_grains),
                   "--write-state", str(state)]
        if args.no_plate:
            command.append("--no-plate")
        done = subprocess.run(command, check=True, capture_output=True, text=True)
        cli_row = done.stdout.splitlines()[1]
        cli_hash = polydem.load_world(str(state)).state_hash()

    py_row, py_hash = python_row(args, threads)
    same = py_hash == cli_hash
    print("how," + HEADER + ",same_final_state")
    print(f"polydem bench,{cli_row},{same}")
    print(f"python step(1000),{py_row},{same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
