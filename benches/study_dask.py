"""A 2,000-task study (3 patterns x sizes 2^4..2^14 x 2 integrands x 31 seeds, d = 2) on the
local cores and on a 2-worker dask.distributed.LocalCluster (processes, one thread each) on
the same machine: median wall time of 5 runs each after one warm-up run (the workers import
samplekit and build their tables), tasks per second, and the ratio cluster / local.

    .venv/bin/python benches/study_dask.py
"""

import statistics
import time

import samplekit as sk

SPEC = {"patterns": ["sobol", {"name": "halton", "scramble": "owen"}, "random"], "dims": 2,
        "log2_n": [4, 14], "seeds": 31, "integrands": ["product", "gauss"]}


def timed(f, runs=5):
    f()  # warm-up
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    from distributed import Client, LocalCluster

    tasks = sk._samplekit.StudySpec(SPEC).task_count
    chunks = sk._samplekit.StudySpec(SPEC).chunk_count
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      host="127.0.0.1") as cluster, Client(cluster) as client:
        local = timed(lambda: sk.study(SPEC))
        dask = timed(lambda: sk.study(SPEC, client=client))
    print(f"study: {tasks} tasks in {chunks} chunks")
    print(f"{'runner':<28}{'seconds':>10}{'tasks/s':>10}")
    print(f"{'local (in-process)':<28}{local:>10.3f}{tasks / local:>10.0f}")
    print(f"{'LocalCluster, 2 workers':<28}{dask:>10.3f}{tasks / dask:>10.0f}")
    print(f"ratio cluster / local: {dask / local:.2f} (target <= 1.3)")


if __name__ == "__main__":
    main()
