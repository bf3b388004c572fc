#!/usr/bin/env python3
"""Whole-process timing of `samara sysid wing` against the scipy reference.

    compare_scipy.py --build BUILD_DIR --python VENV_PYTHON [--count N] [--runs R] [--before SAMARA]

Writes N random lift/drag problems with BUILD_DIR/test/benchmarks/sysid/
wing_problems (six random wings, 29 configurations, the example dataset's
noise through the ctcq fit; seeds 5000...), then on each times
`samara sysid wing` as a whole process (median of R runs, start-up
included) and scipy_lift_drag.py under VENV_PYTHON (one run, numpy and
scipy imports included), and compares the two optima on the scipy script's
own evaluation of Eq. 21 (its --at mode), so "no worse" is judged by one
model. With --before, an older `samara` binary is timed the same way
(before/after). Prints a Markdown table and the summary (the README's). Only the
standard library here; numpy and scipy only in the venv. Not run in CI.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def cpu_children():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(cmd, cpu=None):
    """Wall seconds of `cmd` (and its CPU seconds appended to `cpu`)."""
    start, cpu_start = time.perf_counter(), cpu_children()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if cpu is not None:
        cpu.append(cpu_children() - cpu_start)
    return wall, proc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", required=True)
    parser.add_argument("--python", required=True, help="a python with numpy and scipy")
    parser.add_argument("--count", type=int, default=10)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--before", help="an older samara binary to time the same way")
    args = parser.parse_args()
    samara = os.path.join(args.build, "apps/samara/samara")
    problems = os.path.join(args.build, "test/benchmarks/sysid/wing_problems")
    script = os.path.join(HERE, "scipy_lift_drag.py")
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([problems, tmp, str(args.count)], check=True)
        print("| problem | before (ms) | samara (ms, median of %d) | scipy (s) | ratio before | ratio | objective samara | objective scipy |"
              % args.runs)
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
        ratios, samara_ms, scipy_s, worse = [], [], [], 0
        before_ms, before_ratios = [], []
        cpu_ms, before_cpu_ms, scipy_cpu_s = [], [], []
        for k in range(args.count):
            d = os.path.join(tmp, "p%03d" % k)
            coeffs, geometry = os.path.join(d, "coeffs.csv"), os.path.join(d, "geometry.csv")
            out = os.path.join(d, "samara.json")
            times, old_times, cpu, old_cpu, scipy_cpu = [], [], [], [], []
            for _ in range(args.runs):
                if os.path.exists(out):
                    os.remove(out)
                t, proc = timed([samara, "sysid", "wing", "--coeffs", coeffs, "--geometry", geometry,
                                 "--json", out], cpu)
                if proc.returncode != 0:
                    sys.exit("samara failed on %s: %s" % (d, proc.stderr))
                times.append(t)
                if args.before:
                    t, proc = timed([args.before, "sysid", "wing", "--coeffs", coeffs, "--geometry",
                                     geometry], old_cpu)
                    if proc.returncode != 0:
                        sys.exit("the before binary failed on %s: %s" % (d, proc.stderr))
                    old_times.append(t)
            fit = json.load(open(out))
            t_scipy, proc = timed([args.python, script, "--coeffs", coeffs, "--geometry", geometry],
                                  scipy_cpu)
            if proc.returncode != 0:
                sys.exit("scipy script failed on %s: %s" % (d, proc.stderr))
            ref = json.loads(proc.stdout)
            theta = ",".join(repr(fit[n]) for n in ("C_L0", "C_L1", "C_D0", "C_D1"))
            at = subprocess.run([args.python, script, "--coeffs", coeffs, "--geometry", geometry,
                                 "--at=" + theta], capture_output=True, text=True, check=True)
            ours = json.loads(at.stdout)["objective"]
            if ours > ref["objective"] * (1 + 1e-9):
                worse += 1
            median = statistics.median(times)
            samara_ms.append(1e3 * median)
            scipy_s.append(t_scipy)
            ratios.append(t_scipy / median)
            old = statistics.median(old_times) if old_times else float("nan")
            if old_times:
                before_ms.append(1e3 * old)
                before_ratios.append(t_scipy / old)
                before_cpu_ms.append(1e3 * statistics.median(old_cpu))
            cpu_ms.append(1e3 * statistics.median(cpu))
            scipy_cpu_s.append(scipy_cpu[0])
            print("| p%03d | %.1f | %.1f | %.2f | %.0f | %.0f | %.10g | %.10g |"
                  % (k, 1e3 * old, 1e3 * median, t_scipy, t_scipy / old, t_scipy / median, ours,
                     ref["objective"]))
        print()
        print("samara median %.1f ms (range %.1f-%.1f), scipy median %.2f s (range %.2f-%.2f), "
              "ratio median %.0fx (range %.0f-%.0fx); samara's objective worse than scipy's "
              "(beyond 1e-9 relative) on %d of %d problems"
              % (statistics.median(samara_ms), min(samara_ms), max(samara_ms),
                 statistics.median(scipy_s), min(scipy_s), max(scipy_s),
                 statistics.median(ratios), min(ratios), max(ratios), worse, args.count))
        if before_ms:
            print("before: median %.1f ms (range %.1f-%.1f), ratio median %.0fx (range %.0f-%.0fx)"
                  % (statistics.median(before_ms), min(before_ms), max(before_ms),
                     statistics.median(before_ratios), min(before_ratios), max(before_ratios)))
            print("CPU time (user + system, all threads): before median %.1f ms"
                  % statistics.median(before_cpu_ms))
        print("CPU time (user + system, all threads): samara median %.1f ms (range %.1f-%.1f), "
              "scipy median %.2f s (range %.2f-%.2f)"
              % (statistics.median(cpu_ms), min(cpu_ms), max(cpu_ms), statistics.median(scipy_cpu_s),
                 min(scipy_cpu_s), max(scipy_cpu_s)))
        with open("/proc/loadavg") as f:
            print("load average during the run: %s" % " ".join(f.read().split()[:3]))


if __name__ == "__main__":
    main()
