#!/usr/bin/env python3
"""The Python module's call overhead on a long call: IRI of 10 km at 0.05 m
(200 001 samples, 100 m segments) through roadprof.iri, against the
library's own time for the same track (the same road: class C, one track,
seed 1): bench_road's BM_IriOfSamples, the library function roadprof.iri
calls (the track's checks, then the IRI), and BM_Iri, the IRI alone. Each
the best of N single calls (min_time 0: one iteration per repetition, as
the Python side times them), so that the machine's other work shows as
little as it can; CPU time of the calling thread on both sides (the
library runs in the caller's thread), which a busy machine disturbs less
than wall time.

    ninja -C build bench_road roadprof_python
    PYTHONPATH=build/python python3 bench/python_iri_overhead.py [--repeats 15]
"""
import argparse
import json
import pathlib
import subprocess
import time

import numpy as np

import roadprof as rp

REPO = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=40)
    ap.add_argument("--bench", default=str(REPO / "build" / "bench" / "bench_road"))
    a = ap.parse_args()

    road = rp.synthesize_road("C", length_m=10000, spacing_m=0.05, tracks=1)
    x, z = road.x_m, road.left_m
    times = []
    for _ in range(a.repeats):
        t0 = time.thread_time()
        table = rp.iri(x, z, segment_m=100)
        times.append(time.thread_time() - t0)
    python_s = min(times)

    out = subprocess.run(
        [a.bench, "--benchmark_filter=^BM_Iri(OfSamples)?$", "--benchmark_min_time=0",
         f"--benchmark_repetitions={a.repeats}", "--benchmark_format=json"],
        capture_output=True, text=True, check=True).stdout
    to_s = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    library_s = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            t = b["cpu_time"] * to_s[b["time_unit"]]
            name = b["run_name"]
            library_s[name] = min(t, library_s.get(name, t))

    print(f"{len(table['iri_m_per_km'])} segments, {len(x)} samples; mean IRI "
          f"{np.mean(table['iri_m_per_km']):.3f} m/km")
    same = library_s["BM_IriOfSamples"]
    print(f"library, the function roadprof.iri calls (BM_IriOfSamples): {1e3 * same:.2f} ms")
    print(f"library, the IRI alone (BM_Iri):                            "
          f"{1e3 * library_s['BM_Iri']:.2f} ms")
    print(f"Python roadprof.iri:                                        {1e3 * python_s:.2f} ms "
          f"({100 * (python_s / same - 1):+.1f} % over BM_IriOfSamples, "
          f"{100 * (python_s / library_s['BM_Iri'] - 1):+.1f} % over BM_Iri)")

if __name__ == "__main__":
    main()
