"""Cold start: what the first run on a machine (an empty kernel cache) costs, against a warm run.

Run:  python benchmarks/bench_cold.py [--reps 3] [--n 10000]

Each repetition, in a fresh empty cache directory (``GRAVTURN_CACHE_DIR``, a new temporary
directory, removed afterwards), runs as subprocesses, in this order:

1. ``gravturn simulate --preset paper-regular``: cold (nothing compiled; the command
   interprets its step loops, gravturn.cli.choose_step_loops);
2. the same again: warm;
3. ``gravturn simulate --preset paper-regular --tol 1e-9``: a new tolerance (a new order: its
   coefficient kernel is new, the step loop is cached);
4. ``python -c`` running ``gt.sweep`` over ``--n`` launch angles (70..89 deg) in the same
   directory: the first sweep after a simulate (the command's simulate interprets its loops:
   the sweep compiles the step loop and flies its rows one at a time, while a background
   process compiles the batch loop, gravturn.series.warmup); the script then waits for that
   process's marker in the cache and prints how long after the sweep it came;
5. the same sweep again: warm (the batch loop);
6. the same sweep in another fresh directory: the first sweep on a machine (nothing compiled;
   the background compilation waited for as in 4);
7. the same in a fresh directory with ``GRAVTURN_BACKGROUND_COMPILE=0``: the first sweep
   compiling the batch loop itself (the behaviour before the background compilation);
8. in a fresh directory, one ``python -c`` process: ``gt.simulate`` (its compiled step loop),
   then the first sweep, timed inside the process (what a Python session's first sweep
   waits for after a first simulate);
9. ``python -c 'import gravturn'``;
10. ``gravturn simulate`` with ``GRAVTURN_NO_JIT=0`` (the compiled step loop) in a third fresh
   directory, then again: what a compiled first run costs, for comparison;

and then heyoka's cold start: a subprocess that imports heyoka and builds
``taylor_adaptive`` for the system at tol 1e-12 (order 15) twice, the second time from its
in-memory cache, with heyoka's on-disk cache (``llvm_state.set_diskcache_path``) in a fresh
directory; then the same subprocess again with that directory (a build from the disk cache).

Times are the wall time of each subprocess (Python start-up and imports included) and its CPU
time (user + system, from the children's resource usage); the machine is shared, so the CPU
time is the steadier of the two.  The medians over the repetitions are printed, with the
ratios cold/warm and new-tol/warm of the medians and the issue's targets (cold simulate at most
4x warm, a new tolerance at most 1.5x warm, the first 10,000-point sweep at most 3 s).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from _timing import load

SWEEP = ("import numpy as np, gravturn as gt; "
         "r = gt.sweep(gt.preset('paper-regular'), "
         "{{'launch.gamma_deg': np.linspace(70, 89, {n})}}, progress=False); print(r.counts())")
SIM_SWEEP = ("import time, numpy as np, gravturn as gt; c = gt.preset('paper-regular'); "
             "gt.simulate(c); t = time.perf_counter(); "
             "r = gt.sweep(c, {{'launch.gamma_deg': np.linspace(70, 89, {n})}}, progress=False); "
             "print('SWEEP_S', time.perf_counter() - t)")
HEYOKA = """
import sys, time
t = time.perf_counter()
import heyoka as hy
import gravturn as gt
import _heyoka
hy.llvm_state.set_diskcache_path(sys.argv[1])
case = gt.preset('paper-regular'); la = case.launch
sys_ = _heyoka.system(case)
t_import = time.perf_counter() - t
builds = []
for _ in range(2):
    t = time.perf_counter()
    ta = hy.taylor_adaptive(sys_, [la.x0, la.z0, la.u0, la.w0], time=la.t0, tol=1e-12)
    builds.append(time.perf_counter() - t)
t = time.perf_counter()
ta.propagate_until(case.t1)
print(t_import, builds[0], builds[1], time.perf_counter() - t, ta.order)
"""


def gravturn_cli():
    """The ``gravturn`` console script next to this Python, else ``python -m gravturn.cli``."""
    exe = shutil.which("gravturn", path=os.path.dirname(sys.executable))
    return [exe] if exe else [sys.executable, "-m", "gravturn.cli"]


def timed(cmd, cache, cwd=None, extra=None):
    """Run ``cmd`` with ``GRAVTURN_CACHE_DIR=cache`` (and the environment variables ``extra``):
    (wall s, CPU s, stdout, stderr)."""
    env = dict(os.environ, GRAVTURN_CACHE_DIR=cache, **(extra or {}))
    env.pop("NUMBA_CACHE_DIR", None)
    if not extra or "GRAVTURN_NO_JIT" not in extra:
        env.pop("GRAVTURN_NO_JIT", None)  # the command's own choice
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"{cmd} failed ({p.returncode}):\n{p.stderr}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, p.stdout, p.stderr


def wait_for_batch_loop(cache, limit=300.0):
    """Seconds until the background compilation's marker appears in ``cache`` (None if it
    does not within ``limit``)."""
    from gravturn._cachepath import kernel_cache_path, loop_marker
    marker = loop_marker(kernel_cache_path(cache), "batch")
    t = time.perf_counter()
    while time.perf_counter() - t < limit:
        if os.path.exists(marker):
            return time.perf_counter() - t
        time.sleep(0.1)
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--parts", default="gravturn,heyoka", help="gravturn, heyoka or both")
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    if "gravturn" in args.parts:
        cold_gravturn(args, here)
    if "heyoka" in args.parts:
        cold_heyoka(args, here)


def cold_gravturn(args, here):
    cli = gravturn_cli()
    where = subprocess.run([sys.executable, "-c", "import gravturn; print(gravturn.__file__)"],
                           capture_output=True, text=True).stdout.strip()
    print(f"cold start, {args.reps} repetitions; gravturn from {where}; CLI {' '.join(cli)}; "
          f"{os.cpu_count()} CPUs, {load()}")
    sim = cli + ["simulate", "--preset", "paper-regular"]
    sweep = [sys.executable, "-c", SWEEP.format(n=args.n)]
    compiled = {"GRAVTURN_NO_JIT": "0"}
    bg = {"GRAVTURN_BACKGROUND_COMPILE": "1"}
    steps = [("simulate, cold (empty cache)", sim, "a", None),
             ("simulate, warm", sim, "a", None),
             ("simulate --tol 1e-9, new tolerance", sim + ["--tol", "1e-9"], "a", None),
             (f"sweep {args.n}, first after simulate", sweep, "a", bg),
             (f"sweep {args.n}, warm", sweep, "a", bg),
             (f"sweep {args.n}, cold (empty cache)", sweep, "b", bg),
             (f"sweep {args.n}, cold, no background", sweep, "d",
              {"GRAVTURN_BACKGROUND_COMPILE": "0"}),
             (f"simulate then sweep {args.n}, one process, cold",
              [sys.executable, "-c", SIM_SWEEP.format(n=args.n)], "e", bg),
             ("python -c 'import gravturn' (warm)", [sys.executable, "-c", "import gravturn"],
              "a", None),
             ("simulate, loop compiled (NO_JIT=0), cold", sim, "c", compiled),
             ("simulate, loop compiled (NO_JIT=0), warm", sim, "c", compiled)]
    W = {name: [] for name, *_ in steps}
    C = {name: [] for name, *_ in steps}
    notes = {}
    inner, behind = [], []
    for rep in range(args.reps):
        dirs = {k: tempfile.mkdtemp(prefix="gravturn-cold-") for k in "abcde"}
        try:
            for name, cmd, d, extra in steps:
                wall, cpu, out, err = timed(cmd, dirs[d], cwd=here, extra=extra)
                W[name].append(wall)
                C[name].append(cpu)
                msgs = [ln.split("gravturn: ", 1)[-1] for ln in err.splitlines()
                        if ": done in" in ln or "background" in ln]
                if msgs and rep == 0:
                    notes[name] = msgs
                if "SWEEP_S" in out:
                    inner.append(float(out.split("SWEEP_S")[1].split()[0]))
                if extra is bg:  # (the background compilation done before the next run)
                    late = wait_for_batch_loop(dirs[d])
                    if d == "a" and "first" in name:
                        behind.append(late)
        finally:
            for d in dirs.values():
                shutil.rmtree(d, ignore_errors=True)
        print(f"  repetition {rep + 1}: " + ", ".join(f"{W[n][-1]:.2f}" for n, *_ in steps)
              + f" s wall ({load()})")
    med = {n: float(np.median(W[n])) for n in W}
    medc = {n: float(np.median(C[n])) for n in C}
    print(f"\n{'run':44s} {'wall (median)':>14s} {'range':>13s} {'CPU (median)':>13s}")
    for name, *_ in steps:
        print(f"{name:44s} {med[name]:12.2f} s {min(W[name]):5.2f}-{max(W[name]):5.2f} s "
              f"{medc[name]:11.2f} s")
        for m in notes.get(name, []):
            print(f"{'':6s}{m}")
    s_cold, s_warm, s_tol = (med[steps[i][0]] for i in range(3))
    c_cold, c_warm, c_tol = (medc[steps[i][0]] for i in range(3))
    print(f"\nsimulate cold / warm: {s_cold / s_warm:.2f}x wall, {c_cold / c_warm:.2f}x CPU "
          f"(target <= 4x)")
    print(f"simulate new tol / warm: {s_tol / s_warm:.2f}x wall, {c_tol / c_warm:.2f}x CPU "
          f"(target <= 1.5x)")
    for i in (3, 5, 6):
        name = steps[i][0]
        print(f"{name}: {med[name]:.2f} s wall, {med[name] / med[steps[4][0]]:.2f}x the warm "
              f"sweep (target <= 3 s)")
    print(f"the first sweep after gt.simulate in one process: {np.median(inner):.2f} s inside "
          f"the process (range {min(inner):.2f}-{max(inner):.2f} s; target <= 3 s)")
    done = [b for b in behind if b is not None]
    print(f"the background compilation of the batch loop ended {np.median(done):.1f} s after "
          f"the first sweep (median of {len(done)}; {len(behind) - len(done)} not within "
          f"300 s)" if done else "the background compilation did not end within 300 s")


def cold_heyoka(args, here):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [here] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    rows = {"cold": [], "disk": []}
    for _ in range(args.reps):
        hdir = tempfile.mkdtemp(prefix="heyoka-cold-")
        try:
            for kind in ("cold", "disk"):
                t = time.perf_counter()
                p = subprocess.run([sys.executable, "-c", HEYOKA, hdir], env=env,
                                   capture_output=True, text=True)
                wall = time.perf_counter() - t
                if p.returncode != 0:
                    print(f"\nheyoka: not run ({p.stderr.strip().splitlines()[-1]})")
                    return
                rows[kind].append([wall] + [float(x) for x in p.stdout.split()])
        finally:
            shutil.rmtree(hdir, ignore_errors=True)
    print(f"\nheyoka taylor_adaptive, tol 1e-12, median of {args.reps} ({load()}); heyoka keeps "
          f"compiled code in memory and on disk (llvm_state's disk cache, here a fresh "
          f"directory per repetition):")
    for kind, what in (("cold", "fresh process, empty disk cache"),
                       ("disk", "fresh process, the disk cache of the first")):
        R = np.median(np.array(rows[kind]), axis=0)
        print(f"  {what}: process {R[0]:.2f} s wall; import heyoka + gravturn and the system "
              f"{R[1]:.2f} s; first build {R[2] * 1e3:.0f} ms; second build in the same "
              f"process {R[3] * 1e3:.1f} ms; one integration to burn-out {R[4] * 1e6:.0f} us "
              f"(order {int(R[5])})")


if __name__ == "__main__":
    main()
