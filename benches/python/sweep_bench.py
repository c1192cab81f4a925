"""Benchmark of esg.sweep (opt-in, not a test): Panda (example-robot-data, TCP panda_hand_tcp), 20 000
configurations × 100 directions × weak TMP + H2c (K = 500 Nm/rad, φmax = 8°).

    .venv/bin/python benches/python/sweep_bench.py [--configurations 20000] [--repeats 5]

"serial" is the batched esg.max_speed called in-process, one call per set over all configurations, on
one thread (a single hypothesis in a single sense never enters esg-core's rayon pool, so this is one
core). It is
compared with esg.sweep.max_speed on a 2-worker LocalCluster (processes, one thread each; start-up not
counted), and with the in-process parallel alternative: esg.sweep.max_speed(client=None), Dask's
threaded scheduler on every core, and with a LocalCluster whose two workers are threads of this
process (processes=False). The serial call and the LocalCluster sweep are timed in turns,
--repeats times each (the machine's speed drifts between minutes, so a ratio of two single timings
taken far apart measures the drift as much as the sweep): the figure is the median of the per-turn
ratios, beside the ratio of the fastest timings. The per-chunk overhead is the time of a sweep of one-configuration
chunks minus the same work in one chunk, per chunk.

Controls, in the same turns, say where a shortfall from 2× comes from: inside the two plain
processes, the esg kernel on half of the configurations run by one process alone and then by both at
once (no results transferred), and the same for a pure-Python integer loop that touches no memory and
for a matrix product that stays in each core's own L2 cache (vector floating point, as the kernel).
If the loop and the product reach 2× and the kernel not, the two cores share something the kernel
needs (the L3 cache, memory bandwidth); if the product falls short as the kernel does, the two virtual
cores share floating-point units on the host (e.g. hyperthreads of one physical core); if nothing
reaches 2×, the machine does not give two full cores."""

from __future__ import annotations

import argparse
import importlib.metadata
import multiprocessing
import os
import time
from pathlib import Path

# One BLAS thread for the in-cache floating-point control below (before numpy loads OpenBLAS; the
# esg kernel itself calls no BLAS).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import esg  # noqa: E402
import esg.sweep  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402


def panda() -> esg.Robot:
    dist = importlib.metadata.distribution("example-robot-data")
    robots = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return esg.Robot.from_urdf(robots / "panda_description/urdf/panda.urdf", tcp="panda_hand_tcp")


_POOL_STATE: dict = {}


def _pool_init(configurations: int) -> None:
    """A plain worker process (multiprocessing, no Dask): the same robot, configurations, directions."""
    robot = panda()
    limits = robot.position_limits
    q = np.random.default_rng(1).uniform(limits[:, 0], limits[:, 1], size=(configurations, robot.dof))
    _POOL_STATE.update(robot=robot, q=q, u=esg.directions(3, 100))


def _pool_part(part: tuple[int, int]) -> np.ndarray:
    """Every parts-th configuration from index start: the serial work on that share, in this process."""
    start, parts = part
    robot, q, u = _POOL_STATE["robot"], _POOL_STATE["q"][start::parts], _POOL_STATE["u"]
    tmp = esg.max_speed(robot, q, u, hypothesis="tmp", sense="weak")
    h2c = esg.max_speed(robot, q, u, hypothesis="h2c", sense="weak", stiffness=500.0, phi_max=np.radians(8.0))
    return np.stack([tmp, h2c], axis=-1)


def _pool_timed_part(part: tuple[int, int]) -> float:
    """Seconds of _pool_part alone in this process: the kernel without the results' transfer."""
    t = time.perf_counter()
    _pool_part(part)
    return time.perf_counter() - t


def _pool_spin(_: int) -> float:
    """Seconds of a pure-Python integer loop: compute without memory traffic, the control."""
    t = time.perf_counter()
    total = 0
    for i in range(10_000_000):
        total += i * i
    return time.perf_counter() - t


def _pool_flops(_: int) -> float:
    """Seconds of floating-point work that stays in the core's own L2 cache (a 128×128 matrix product,
    384 KB of operands, repeated on one BLAS thread): the second control, with the vector units busy as
    in the esg kernel but no traffic to the shared L3 or memory."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((128, 128)), rng.standard_normal((128, 128))
    c = np.empty_like(a)
    t = time.perf_counter()
    for _ in range(4000):
        np.matmul(a, b, out=c)
    return time.perf_counter() - t


def _pair_scaling(pool, work, arg_alone, args_pair) -> float:
    """Two cores' throughput against one for `work`: one process alone, then both at once,
    2 t_alone / max(t_pair) (2.0 when the second core costs the first nothing)."""
    alone = pool.apply(work, (arg_alone,))
    pair = pool.map(work, args_pair, chunksize=1)
    return 2.0 * alone / max(pair)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--configurations", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    robot = panda()
    limits = robot.position_limits
    q = np.random.default_rng(1).uniform(limits[:, 0], limits[:, 1], size=(args.configurations, robot.dof))
    u = esg.directions(3, 100)
    springs = dict(stiffness=500.0, phi_max=np.radians(8.0))

    def run_serial() -> tuple[np.ndarray, float]:
        t = time.perf_counter()
        out = np.empty((len(q), 1, len(u), 2, 1))
        # One batched call per set over all N configurations: esg moves one analysis along the rows,
        # on this thread (a single set in a single sense never enters esg-core's rayon pool).
        out[:, 0, :, 0, 0] = esg.max_speed(robot, q, u, hypothesis="tmp", sense="weak")
        out[:, 0, :, 1, 0] = esg.max_speed(robot, q, u, hypothesis="h2c", sense="weak", **springs)
        return out, time.perf_counter() - t

    serial, _ = run_serial()

    def sweep(**kw):
        t = time.perf_counter()
        result = esg.sweep.max_speed(robot, q, u, hypothesis="tmp,h2c", sense="weak", **springs, progress=False, **kw)
        elapsed = time.perf_counter() - t
        assert np.array_equal(result.speed, serial)
        return elapsed

    t_threads = sweep(client=None)

    # The same work split over two plain processes (multiprocessing, started and warmed up before the
    # timing): what two cores of this machine give without Dask, the ceiling for the LocalCluster.
    pool = multiprocessing.get_context("spawn").Pool(2, initializer=_pool_init, initargs=(len(q),))
    pool.map(_pool_part, [(0, 2), (1, 2)])

    def run_pool() -> float:
        t = time.perf_counter()
        halves = pool.map(_pool_part, [(0, 2), (1, 2)])
        elapsed = time.perf_counter() - t
        assert np.array_equal(halves[0], serial[0::2, 0, :, :, 0]) and np.array_equal(halves[1], serial[1::2, 0, :, :, 0])
        return elapsed
    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            sweep(client=client, chunk_size=1000)  # warm-up: workers import esg, receive the robot
            turns, controls = [], []
            for _ in range(args.repeats):
                again, t_serial = run_serial()
                assert np.array_equal(again, serial)
                turns.append((t_serial, sweep(client=client), run_pool()))
                controls.append(
                    (
                        _pair_scaling(pool, _pool_timed_part, (0, 2), [(0, 2), (1, 2)]),
                        _pair_scaling(pool, _pool_spin, 0, [0, 1]),
                        _pair_scaling(pool, _pool_flops, 0, [0, 1]),
                    )
                )
            # Per-chunk overhead: 400 one-configuration chunks against one chunk of the same 400.
            few = q[:400]
            t = time.perf_counter()
            esg.sweep.max_speed(robot, few, u, hypothesis="tmp,h2c", **springs, client=client, chunk_size=1, progress=False)
            t_small = time.perf_counter() - t
            t = time.perf_counter()
            esg.sweep.max_speed(robot, few, u, hypothesis="tmp,h2c", **springs, client=client, chunk_size=400, progress=False)
            t_one = time.perf_counter() - t
    overhead = (t_small - t_one) / (len(few) - 1)
    pool.close()
    # The same 2-worker LocalCluster with its workers as threads of this process (processes=False;
    # esg releases the GIL), in turns with the serial call.
    thread_turns = []
    with LocalCluster(n_workers=2, processes=False, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            sweep(client=client, chunk_size=1000)
            for _ in range(args.repeats):
                _, t_serial = run_serial()
                thread_turns.append((t_serial, sweep(client=client)))
    ratios = [a / b for a, b, _ in turns]
    pool_ratios = [a / c for a, _, c in turns]
    t_serial = float(np.median([a for a, _, _ in turns]))
    t_cluster = float(np.median([b for _, b, _ in turns]))
    t_pool = float(np.median([c for _, _, c in turns]))
    print(f"Panda, {len(q)} configurations x {len(u)} directions x weak tmp + h2c, {os.cpu_count()} cores")
    print(f"serial (one thread, in-process)        {t_serial:7.3f} s  (median of {len(turns)})")
    print(f"client=None (dask threads, all cores)  {t_threads:7.3f} s  speed-up {t_serial / t_threads:.2f}x")
    print(f"LocalCluster, 2 workers x 1 thread     {t_cluster:7.3f} s  (median of {len(turns)})"
          f" (vs client=None {t_threads / t_cluster:.2f}x)")
    print(f"two plain processes (multiprocessing)   {t_pool:7.3f} s  (median of {len(turns)})")
    print("  turns (serial s, cluster s, plain processes s): " + ", ".join(f"({a:.2f}, {b:.2f}, {c:.2f})" for a, b, c in turns))
    print(f"  LocalCluster speed-up: median of the turns {np.median(ratios):.2f}x,"
          f" fastest against fastest {min(a for a, _, _ in turns) / min(b for _, b, _ in turns):.2f}x")
    print(f"  two plain processes:   median of the turns {np.median(pool_ratios):.2f}x"
          f" (the machine's ceiling for two workers; LocalCluster / plain {np.median([c / b for _, b, c in turns]):.2f})")
    print(
        "two-core scaling inside the plain processes (2 t_alone / t_pair, 2.0 = ideal; median of the turns):"
        f" the esg kernel without the transfer {np.median([a for a, _, _ in controls]):.2f}x,"
        f" a pure-Python integer loop (no memory traffic) {np.median([b for _, b, _ in controls]):.2f}x,"
        f" an in-cache matrix product (vector units, no memory traffic) {np.median([c for _, _, c in controls]):.2f}x"
    )
    print("  turns (kernel, loop, matrix product): " + ", ".join(f"({a:.2f}, {b:.2f}, {c:.2f})" for a, b, c in controls))
    print("LocalCluster, 2 thread workers (processes=False), turns (serial s, cluster s): "
          + ", ".join(f"({a:.2f}, {b:.2f})" for a, b in thread_turns))
    print(f"  speed-up: median of the turns {np.median([a / b for a, b in thread_turns]):.2f}x")
    print(f"per-chunk overhead of the LocalCluster {1e3 * overhead:7.3f} ms  (400 one-configuration chunks vs one chunk)")
    print("all results bit-identical to the serial ones")


if __name__ == "__main__":
    main()
