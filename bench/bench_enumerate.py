"""Benchmarks of enumeration (issue 10). Prints figures and their targets; asserts nothing.

1. Certificates: nauty (pynauty), bliss (igraph), the oriented-map code (engine/mapcode.py) and
   the old networkx WL hash (the baseline), on 20-100-face meshes, 1,000 and 10,000 faces
   (targets: < 10 ms at 1,000, < 200 ms at 10,000), in wall time and in CPU time.
2. Attempts per second on one core for 20-100-face meshes (target >= 2,000/s), with the cost
   split apply / certificate / bookkeeping, beside the old way (a copy, the WL hash and VF2 per
   attempt) measured in the same run.
3. G-G-G from topology 0, exhaustive, on 2 cores (target < 60 s), with its exact count.
4. G-G-G-G-J-J from topology 0 into a folder, with a time limit (default 600 s): first result on
   disk (target < 5 s), and the count, or the budget stop with its estimate.
5. The README's command: G-G-G through the CLI into a folder, from the British Museum's
   decomposition (a start with 100 kB of curved edges), on 1 and 2 workers: time and folder size;
   with ``--baseline CHECKOUT`` beside another checkout's CLI (its own .venv), interleaved, with
   the ratio, and the two folders compared byte for byte. Then the same through the library
   (no folder, the results kept as meshes), with the CPU time of the run's process.

With ``--baseline CHECKOUT`` parts 1 and 2 also measure the 1,000- and 10,000-face certificates
and the attempts of part 2 in that checkout (its own .venv) and in this one, each in a fresh
process, interleaved ``--repeat`` times (at least 3), and print the ratios: on a shared machine
the ratio of the two, measured side by side, is the figure to read.

The machine may be shared: the load average is printed before and after; read the ratios.

Run: ``.venv/bin/python bench/bench_enumerate.py [--quick] [--limit SECONDS] [--skip 1,2,3,4]
[--baseline /path/to/main-clone --repeat 3]``.
"""

from __future__ import annotations

import argparse
import gc
import os
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

from topofind.engine.canonical import canonical_form, certificate, default_backend
from topofind.engine.enumeration import batch_choices, enumerate_sequence
from topofind.engine.examples import grid, topology_0
from topofind.engine.isomorphism import TopologySet, canonical_hash
from topofind.engine.library import builtin_library
from topofind.grammar.sequence import parse_sequence

LIBRARY = builtin_library()


def load() -> str:
    a, b, c = os.getloadavg()
    return f"load average {a:.1f} {b:.1f} {c:.1f} on {os.cpu_count()} cores"


def per_call(f, seconds=0.5, least=3, clock=time.perf_counter) -> float:
    """Median seconds per call of f() over about ``seconds`` (at least ``least`` calls), by ``clock``."""
    times = []
    t_end = time.perf_counter() + seconds
    while len(times) < least or time.perf_counter() < t_end:
        t0 = clock()
        f()
        times.append(clock() - t0)
    return statistics.median(times)


def cpu_per_call(f) -> float:
    """Median CPU seconds per call (process time: what a shared machine's load does not add)."""
    return per_call(f, 0.3, 3, clock=time.process_time)


def small_meshes():
    """20-100-face meshes: results of G-G, J-G and K-G from topology 0, and grids."""
    out = []
    for seq in ("G-G", "K-G", "J-G"):
        out += enumerate_sequence(topology_0(), seq, LIBRARY, max_results=15).meshes
    out += [grid(5, 5), grid(6, 8), grid(10, 10)]
    return [m for m in out if 12 <= m.number_of_faces() <= 100]


def bench_certificates(quick: bool) -> None:
    print("\n1. certificates (median ms per mesh)")
    smalls = small_meshes()
    faces = sorted(m.number_of_faces() for m in smalls)
    rows = [(f"{len(smalls)} meshes of {faces[0]}-{faces[-1]} faces", smalls), ("1,000 faces (32 x 32 grid)", [grid(32, 32)])]
    if not quick:
        rows.append(("10,000 faces (100 x 100 grid)", [grid(100, 100)]))
    print(f"   {'':34s} {'nauty':>9s} {'bliss':>9s} {'map':>9s} {'WL hash':>9s}  default  target")
    for name, meshes in rows:
        big = meshes[0].number_of_faces() > 5000
        t = {}
        for backend in ("nauty", "bliss", "map"):
            if backend == "nauty" and big:
                t[backend] = None  # dense nauty on 20,000 nodes: minutes, and 50 MB per graph
                continue
            t[backend] = statistics.mean(per_call(lambda m=m: certificate(m, backend), 0.3, 2) for m in meshes)
        t["wl"] = None if big else statistics.mean(per_call(lambda m=m: canonical_hash(m), 0.3, 2) for m in meshes)
        chosen = default_backend(meshes[0].number_of_vertices() + meshes[0].number_of_faces())
        target = {"1,000": "< 10 ms", "10,000": "< 200 ms"}.get(name.split()[0], "")
        cells = " ".join(f"{t[k] * 1e3:9.3f}" if t[k] is not None else f"{'-':>9s}" for k in ("nauty", "bliss", "map", "wl"))
        print(f"   {name:34s} {cells}  {chosen:7s}  {target}")
        cpu = statistics.mean(cpu_per_call(lambda m=m: certificate(m)) for m in meshes)
        print(f"   {'':34s} default in CPU time: {cpu * 1e3:.3f} ms")
        if t["wl"] and t[chosen]:
            print(f"   {'':34s} default is {t['wl'] / t[chosen]:.0f} x faster than the WL hash")
    m = grid(32, 32) if quick else grid(100, 100)
    print(f"   with the automorphism group, {m.number_of_faces()} faces: {per_call(lambda: canonical_form(m), 0.3, 2) * 1e3:.1f} ms")


def bench_attempts() -> None:
    print("\n2. attempts on one core, 20-100-face meshes (G at every site class of each mesh)")
    from topofind.engine.apply import apply_batch
    from topofind.engine.enumeration import attempt

    parents = [m for m in small_meshes() if m.number_of_faces() <= 60][:12]
    batch = parse_sequence("G").steps[0]
    work = [(m, c) for m in parents for c in batch_choices(batch, LIBRARY, m, prune=False)[0]]
    faces = sorted(m.number_of_faces() for m in parents)
    # the split: copy and apply, certificate, the whole attempt (attempts on these meshes run on
    # copies: enumeration.COPY_LIMIT)
    splits = []
    for _ in range(3):
        t_apply = t_cert = 0.0
        for m, combo in work:
            t0 = time.perf_counter()
            c = m.copy()
            try:
                apply_batch(c, combo, atomic=False)
            except Exception:  # noqa: BLE001 - a refused attempt is timed all the same
                pass
            t1 = time.perf_counter()
            certificate(c)
            t2 = time.perf_counter()
            t_apply += t1 - t0
            t_cert += t2 - t1
        splits.append((t_apply + t_cert, t_apply, t_cert))
    _, t_apply, t_cert = min(splits)
    # the whole attempts, five passes: the best is the steady rate (the first pass also pays
    # first calls, and a shared machine slows some passes), the median is printed beside it
    passes = []
    for _ in range(5):
        seen: set = set()
        gc.collect()
        t0, c0 = time.perf_counter(), time.process_time()
        for m, combo in work:
            attempt(m, combo, seen, "")
        passes.append((time.perf_counter() - t0, time.process_time() - c0))
    t_total, c_total = min(passes)
    t_median = statistics.median(t for t, _ in passes)
    n = len(work)
    book = max(0.0, t_total - t_apply - t_cert)
    print(f"   {n} attempts on {len(parents)} meshes of {faces[0]}-{faces[-1]} faces: {n / t_total:,.0f} attempts/s, "
          f"the best of 5 passes (median {n / t_median:,.0f}/s; {n / c_total:,.0f} per CPU second; target >= 2,000/s)")
    print(f"   split: copy and apply {t_apply / t_total:.0%} ({t_apply / n * 1e3:.3f} ms), certificate "
          f"{t_cert / t_total:.0%} ({t_cert / n * 1e3:.3f} ms), bookkeeping (census, records) "
          f"{book / t_total:.0%} ({book / n * 1e3:.3f} ms)")
    old = TopologySet()
    t0 = time.perf_counter()
    k = 0
    for m, combo in work[: max(50, n // 4)]:
        c = m.copy()
        try:
            apply_batch(c, combo)
        except Exception:  # noqa: BLE001 - counted as an attempt, as the old code did
            pass
        old.add(c)
        k += 1
    t_old = (time.perf_counter() - t0) / k
    print(f"   the old way (copy, WL hash, VF2 per attempt): {1 / t_old:,.0f} attempts/s; "
          f"now {t_old / (t_total / n):.1f} x faster")


# Parts 1 and 2 of a checkout, in a fresh process of its own python (only the engine's public
# API, so that another checkout runs it too): the median wall and the least CPU ms of the
# certificate of a 32 x 32 and a 100 x 100 grid, and the attempts of part 2 (best and median
# passes of 5, wall, and the best pass in CPU time, as attempts per second)
_SIDE_RUN = """
import statistics, sys, time
from topofind.engine.canonical import certificate
from topofind.engine.enumeration import attempt, batch_choices, enumerate_sequence
from topofind.engine.examples import grid, topology_0
from topofind.engine.library import builtin_library
from topofind.grammar.sequence import parse_sequence
library = builtin_library()
out = []
for m, reps in ((grid(32, 32), 30), (grid(100, 100), 5)):
    certificate(m)
    w, c = [], []
    for _ in range(reps):
        t0, c0 = time.perf_counter(), time.process_time()
        certificate(m)
        w.append(time.perf_counter() - t0)
        c.append(time.process_time() - c0)
    out += [statistics.median(w) * 1e3, min(c) * 1e3]
meshes = []
for seq in ("G-G", "K-G", "J-G"):
    meshes += enumerate_sequence(topology_0(), seq, library, max_results=15).meshes
meshes += [grid(5, 5), grid(6, 8), grid(10, 10)]
parents = [m for m in meshes if 12 <= m.number_of_faces() <= 60][:12]
batch = parse_sequence("G").steps[0]
work = [(m, c) for m in parents for c in batch_choices(batch, library, m, prune=False)[0]]
passes = []
for _ in range(5):
    seen = set()
    t0, c0 = time.perf_counter(), time.process_time()
    for m, combo in work:
        attempt(m, combo, seen, "")
    passes.append((time.perf_counter() - t0, time.process_time() - c0))
n = len(work)
out += [n / min(t for t, _ in passes), n / statistics.median(t for t, _ in passes), n / min(c for _, c in passes), n]
print(" ".join(map(str, out)))
"""


def side_by_side(baseline: str, repeat: int) -> dict[str, list[list[float]]]:
    """Run `_SIDE_RUN` in the baseline checkout and in this one, alternately, ``repeat`` times."""
    import subprocess

    pythons = {"baseline": Path(baseline) / ".venv" / "bin" / "python", "this": Path(sys.executable)}
    runs: dict[str, list[list[float]]] = {name: [] for name in pythons}
    for _ in range(max(3, repeat)):
        for name, python in pythons.items():
            done = subprocess.run([str(python), "-c", _SIDE_RUN], capture_output=True, text=True,
                                  cwd=Path(python).parent.parent.parent)
            if done.returncode:
                raise RuntimeError(f"{name} checkout: {done.stderr.strip().splitlines()[-1:]}")
            runs[name].append([float(x) for x in done.stdout.split()])
    return runs


def print_side_by_side(runs: dict[str, list[list[float]]], baseline: str) -> None:
    """Certificates (median wall ms, least CPU ms) and attempts/s of both checkouts, with ratios."""
    def best(name, i, low=True):
        values = [r[i] for r in runs[name]]
        return min(values) if low else max(values)

    print(f"   side by side with the baseline {baseline}, each in a fresh process, interleaved, the best "
          f"of {len(runs['this'])} runs:")
    for label, i in (("1,000-face certificate (map code)", 0), ("10,000-face certificate (map code)", 2)):
        bw, tw, bc, tc = best("baseline", i), best("this", i), best("baseline", i + 1), best("this", i + 1)
        print(f"   {label}: {tw:.1f} ms wall ({tc:.1f} ms CPU) against {bw:.1f} ms ({bc:.1f} ms CPU): "
              f"{bw / tw:.2f} x faster in wall time, {bc / tc:.2f} x in CPU time")
    n = int(runs["this"][0][7])
    b = [best("baseline", i, low=False) for i in (4, 5, 6)]
    t = [best("this", i, low=False) for i in (4, 5, 6)]
    print(f"   {n} attempts (part 2): {t[0]:,.0f} attempts/s best, {t[1]:,.0f} median, {t[2]:,.0f} per CPU second, "
          f"against {b[0]:,.0f}, {b[1]:,.0f} and {b[2]:,.0f}: {t[0] / b[0]:.2f} x, {t[1] / b[1]:.2f} x, "
          f"{t[2] / b[2]:.2f} x")
    # a run of each, one after the other, shares the machine's state of the moment: the median of
    # their ratios is steadier than the ratio of the best runs when the load comes and goes
    paired = [(statistics.median(bb[i] / tt[i] for bb, tt in zip(runs["baseline"], runs["this"])), what)
              for i, what in ((1, "1,000-face certificate, CPU"), (3, "10,000-face, CPU"))]
    paired.append((statistics.median(tt[6] / bb[6] for bb, tt in zip(runs["baseline"], runs["this"])), "attempts per CPU second"))
    print("   the median of the paired runs' ratios: " + ", ".join(f"{what} {r:.2f} x" for r, what in paired))


def bench_ggg(workers: int) -> None:
    print(f"\n3. G-G-G from topology 0, exhaustive, {workers} worker processes (target < 60 s)")
    t0 = time.perf_counter()
    r = enumerate_sequence(topology_0(), "G-G-G", LIBRARY, workers=workers, sink=_NullSink())
    t = time.perf_counter() - t0
    pruned = sum(lv.pruned for lv in r.levels)
    print(f"   {r.count:,} distinct, exhaustive={r.exhaustive}, {r.attempts:,} attempts ({pruned:,} saved by "
          f"symmetry), {t:.1f} s, {r.attempts / t:,.0f} attempts/s")
    print("   levels: " + ", ".join(f"{lv.step} {lv.distinct} distinct / {lv.attempts} attempts" for lv in r.levels))


class _NullSink:
    """Keeps the frontier meshes, drops the last level's (counting only)."""

    def __init__(self):
        from topofind.engine.enumeration import MemorySink

        self.inner = MemorySink()
        self.last = None

    def start_level(self, index, last):
        return self.inner.start_level(index, last)

    def add(self, index, last, result, mesh):
        if not last:
            self.inner.add(index, last, result, mesh)

    def checkpoint(self, state):
        pass

    def frontier(self, index):
        return self.inner.frontier(index)

    def level_size(self, index):
        return self.inner.level_size(index)

    def finish(self, e):
        pass


def bench_long(limit: float, workers: int) -> None:
    from topofind.cli import main as cli
    from topofind.formats import write_mesh

    seq = "G-G-G-G-J-J"
    print(f"\n4. topofind enumerate --sequence {seq} from topology 0, {workers} workers, --time-limit {limit:g} s")
    tmp = Path(tempfile.mkdtemp())
    write_mesh(topology_0(), tmp / "t0.json")
    out = tmp / "run"
    first = {}
    t0 = time.perf_counter()
    parse_sequence(seq)  # lark builds the sequence grammar once per process: not the enumeration's time
    print(f"   (building the sequence parser, once per process: {time.perf_counter() - t0:.1f} s)")
    t0 = time.perf_counter()

    def watch():
        while "t" not in first and time.perf_counter() - t0 < 3 * limit + 60:
            if (out / "result-00000.json").exists() or (out / "sample" / "result-00000.json").exists():
                first["t"] = time.perf_counter() - t0
                return
            time.sleep(0.05)

    threading.Thread(target=watch, daemon=True).start()
    code = cli(["enumerate", str(tmp / "t0.json"), "--sequence", seq, "-o", str(out), "--time-limit", str(limit),
                "--workers", str(workers), "--json"])
    t = time.perf_counter() - t0
    first_t = first.get("t")
    print(f"   exit {code} after {t:.0f} s; first result on disk after {first_t:.1f} s (target < 5 s)"
          if first_t is not None else f"   exit {code}; no result on disk")
    sample = out / "sample" / "index.jsonl"
    if sample.exists():
        print(f"   random sample on disk: {len(sample.read_text().splitlines())} results in {out / 'sample'}")
    print(f"   folder: {out}")


def bench_folder(workers: int, baseline: str | None, repeat: int) -> None:
    """The README's command: G-G-G from the British Museum's decomposition into a folder.

    Each run is a fresh ``topofind`` process (this checkout's, and with ``baseline`` that
    checkout's own, from its ``.venv``), interleaved, the best of ``repeat``; the folders of the
    two checkouts are compared file by file (all but state.json, which holds times, and the
    preview sample, drawn for 3 seconds).
    """
    import subprocess

    print(f"\n5. topofind enumerate bm.json --sequence G-G-G -o DIR (the decomposition's start, with its "
          f"curved edges), 1 and {workers} workers, the best of {repeat}")
    tmp = Path(tempfile.mkdtemp())
    here = Path(sys.executable).parent / "topofind"
    subprocess.run([str(here), "decompose", "--example", "british-museum", "-o", str(tmp / "bm.json")],
                   check=True, capture_output=True)
    print(f"   start file: {(tmp / 'bm.json').stat().st_size / 1e3:.0f} kB")
    checkouts = [("this checkout", here)]
    if baseline:
        checkouts.insert(0, (f"baseline {baseline}", Path(baseline) / ".venv" / "bin" / "topofind"))
    for w in sorted({1, workers}):
        best: dict[str, float] = {}
        for _ in range(repeat):
            for name, exe in checkouts:
                out = tmp / f"ggg-{w}-{name.split()[0]}"
                shutil.rmtree(out, ignore_errors=True)
                t0 = time.perf_counter()
                code = subprocess.run([str(exe), "enumerate", str(tmp / "bm.json"), "--sequence", "G-G-G", "-o", str(out),
                                       "--workers", str(w)], capture_output=True).returncode
                t = time.perf_counter() - t0
                best[name] = min(best.get(name, t), t)
                n = len((out / "index.jsonl").read_text().splitlines())
                size = sum(f.stat().st_size for f in out.rglob("*") if f.is_file())
                print(f"   {w} worker(s), {name}: exit {code}, {n:,} results in {t:.1f} s, folder {size / 1e6:.0f} MB "
                      f"({size / max(n, 1) / 1e3:.1f} kB a result)", flush=True)
            if baseline:
                print(f"   {w} worker(s): the folders are {_same_folders(tmp / f'ggg-{w}-baseline', tmp / f'ggg-{w}-this')}")
            for out in tmp.glob(f"ggg-{w}-*"):
                shutil.rmtree(out)
        if baseline:
            ratio = best[checkouts[0][0]] / best["this checkout"]
            print(f"   {w} worker(s): best {best['this checkout']:.1f} s against {best[checkouts[0][0]]:.1f} s, "
                  f"{ratio:.2f} x faster than the baseline")
    _library_path(tmp / "bm.json", workers, checkouts, repeat)


_LIBRARY_RUN = """
import sys, time
from topofind.engine.enumeration import enumerate_sequence
from topofind.engine.library import builtin_library
from topofind.formats import read_mesh
if __name__ == "__main__":
    mesh, library = read_mesh(sys.argv[1]), builtin_library()
    t0, c0 = time.perf_counter(), time.process_time()
    r = enumerate_sequence(mesh, "G-G-G", library, workers=int(sys.argv[2]))
    print(r.count, len(r.meshes), time.perf_counter() - t0, time.process_time() - c0)
"""


def _library_path(start: Path, workers: int, checkouts, repeat: int) -> None:
    """The same run through the library (no folder: the results kept in memory, as meshes)."""
    import subprocess

    script = start.parent / "library_run.py"
    script.write_text(_LIBRARY_RUN)
    print(f"   the library path (enumerate_sequence, no folder: {len(checkouts)} checkout(s), results kept as meshes)")
    for w in sorted({1, workers}):
        best: dict[str, tuple[float, float]] = {}
        for _ in range(repeat):
            for name, exe in checkouts:
                python = exe.parent / "python"
                out = subprocess.run([str(python), str(script), str(start), str(w)], capture_output=True, text=True)
                count, kept, t, cpu = out.stdout.split()
                t, cpu = float(t), float(cpu)
                best[name] = min(best.get(name, (t, cpu)), (t, cpu))
                print(f"   {w} worker(s), {name}: {int(count):,} results ({int(kept):,} meshes) in {t:.1f} s, "
                      f"the run's process {cpu:.1f} CPU s", flush=True)
        if len(checkouts) > 1:
            (t0, c0), (t1, c1) = best[checkouts[0][0]], best["this checkout"]
            print(f"   {w} worker(s), library path: best {t1:.1f} s against {t0:.1f} s, {t0 / t1:.2f} x faster; "
                  f"the run's process {c1:.1f} against {c0:.1f} CPU s")


def _same_folders(a: Path, b: Path) -> str:
    """``"identical"``, or what differs, between two enumeration folders (state and sample aside)."""
    def files(folder):
        return {p.relative_to(folder).as_posix() for p in folder.rglob("*")
                if p.is_file() and p.name != "state.json" and "sample" not in p.relative_to(folder).parts}

    fa, fb = files(a), files(b)
    if fa != fb:
        return f"different: {len(fa ^ fb)} files in one only"
    differ = [name for name in sorted(fa) if (a / name).read_bytes() != (b / name).read_bytes()]
    return f"identical, byte for byte ({len(fa):,} files)" if not differ else f"different: {len(differ)} files, {differ[:3]}"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="skip 10,000 faces and the long run")
    p.add_argument("--limit", type=float, default=600.0, help="time limit of the long run (s)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--skip", default="", help="comma-separated parts to skip (1,2,3,4,5)")
    p.add_argument("--baseline", metavar="CHECKOUT", help="parts 1-2 and 5 also run CHECKOUT's .venv (e.g. a clone of "
                   "main), interleaved: certificates and attempts side by side, and part 5 compares the folders")
    p.add_argument("--repeat", type=int, default=1, help="parts 1-2 (at least 3) and 5: the best of N runs (default 1)")
    args = p.parse_args(argv)
    skip = set(args.skip.split(",")) - {""}
    print(f"bench_enumerate: {load()}; canonical backends: nauty up to 600 nodes, the map code above (bliss where it does not apply)")
    if "1" not in skip:
        bench_certificates(args.quick)
    if "2" not in skip:
        bench_attempts()
    if args.baseline and not {"1", "2"} <= skip:
        print("\n1-2. the same figures in the baseline checkout and in this one")
        print_side_by_side(side_by_side(args.baseline, args.repeat), args.baseline)
    if "3" not in skip:
        bench_ggg(args.workers)
    if "4" not in skip and not args.quick:
        bench_long(args.limit, args.workers)
    if "5" not in skip:
        bench_folder(args.workers, args.baseline, args.repeat)
    print(f"\nafter: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
