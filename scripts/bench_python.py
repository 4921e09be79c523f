"""The Python package's two-thread speed-up: the same runs on one thread and
split over two Python threads (the GIL is released while the core
integrates, so two threads run two integrations at once). Prints the times
side by side and their ratio; run it on a quiet machine.

    target/pyvenv/bin/python scripts/bench_python.py
"""

import concurrent.futures
import time

import casimir

RUNS = 8
T_END = 4000.0


def one(body):
    return casimir.simulate(body, t_end=T_END, every=100.0).x[-1]


def timed(workers):
    body = casimir.System.rigid_body()
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        list(pool.map(one, [body] * RUNS))
    return time.perf_counter() - start


def main():
    timed(1)  # warm up
    one_thread = min(timed(1) for _ in range(3))
    two_threads = min(timed(2) for _ in range(3))
    print(f"{RUNS} runs of Case I to t = {T_END:g}: 1 thread {one_thread:.3f} s, "
          f"2 threads {two_threads:.3f} s, speed-up {one_thread / two_threads:.2f}x")


if __name__ == "__main__":
    main()
