#!/usr/bin/env python3
"""A survey in Python: a road (synthesised, or read with --road), the jeep
driven over it, the profiles estimated from the accelerations alone by the
Kalman/RTS smoother and by a trained network (--model, or the field
study's when it is there), then IRI per 100 m of the true and estimated
left tracks, and a figure if matplotlib is installed.

From a build of the repository:

    PYTHONPATH=build/python python3 examples/python/survey.py --out survey.png
    PYTHONPATH=build/python python3 examples/python/survey.py \
        --road data/profile_1.txt --model my_model.json

A NARX network from `roadprof train` works as --model too, if trained at the
run's rate (200 Hz); a field model (`roadprof reproduce --study
data/studies/field.toml`) is the one made for any speed.
"""
import argparse
import pathlib

import numpy as np

import roadprof as rp

# What `roadprof reproduce --study data/studies/field.toml --out results_field` trains.
DEFAULT_MODEL = "results_field/models/field.json"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--road", help="measured road (text 'x z', CSV or OpenCRG); default: synthesise")
    ap.add_argument("--class", dest="iso_class", default="D", help="ISO 8608 class to synthesise")
    ap.add_argument("--length", type=float, default=1000.0, help="synthesised length, m")
    ap.add_argument("--speed", type=float, default=20.0, help="speed, m/s")
    ap.add_argument("--model", default=DEFAULT_MODEL if pathlib.Path(DEFAULT_MODEL).exists() else None,
                    help="a trained model (NARX or field) beside the Kalman smoother; default: "
                         f"{DEFAULT_MODEL} if the field study was run")
    ap.add_argument("--out", default="survey.png", help="figure file (PNG or SVG)")
    a = ap.parse_args()

    road = (rp.read_road(a.road) if a.road else
            rp.synthesize_road(iso_class=a.iso_class, length_m=a.length, spacing_m=0.05,
                               band=(0.01, 10), seed=5))
    print(road)
    veh = rp.load_vehicle()
    run = rp.simulate(road, veh, speed_m_per_s=a.speed, rate_hz=200, seed=1,
                      noise_rms_m_per_s2=0.05)
    print(run)

    estimates = {"Kalman/RTS": rp.estimate_kalman(run, veh, iso_class=a.iso_class)}
    if a.model:
        estimates["network"] = rp.estimate(run, rp.load_model(a.model))

    x = run["x_m"]
    truth = rp.iri(x, run["road_fl"], segment_m=100)
    iris = {name: rp.iri(e.x_m, e.road_fl, segment_m=100) for name, e in estimates.items()}
    print(f"{'segment, m':>15} {'true':>7}" + "".join(f" {n:>11}" for n in iris))
    for i, (s, e) in enumerate(zip(truth["start_m"], truth["end_m"])):
        row = "".join(f" {t['iri_m_per_km'][i]:11.2f}" for t in iris.values())
        print(f"{s:7.0f}-{e:7.0f} {truth['iri_m_per_km'][i]:7.2f}{row}   m/km")
    for name, e in estimates.items():
        m = rp.evaluate(run, e, skip_m=20)["mean"]
        print(f"{name}: mean r {m['time_correlation']:.3f}, PSD r {m['psd_log_correlation']:.3f}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7), constrained_layout=True)
    window = (x >= x[0] + 200) & (x <= x[0] + 260)
    ax1.plot(x[window], 1e3 * run["road_fl"][window], "k", lw=1.5, label="true")
    for name, e in estimates.items():
        ax1.plot(e.x_m[window], 1e3 * e.road_fl[window], lw=1, label=name)
    ax1.set(xlabel="front axle position x, m", ylabel="road under the front left wheel, mm",
            title="Profile: true and estimated from the accelerations alone")
    ax1.legend()
    mid = 0.5 * (truth["start_m"] + truth["end_m"])
    width = 0.8 * 100 / (1 + len(iris))
    ax2.bar(mid - 0.5 * len(iris) * width, truth["iri_m_per_km"], width, color="k", label="true")
    for k, (name, t) in enumerate(iris.items()):
        ax2.bar(mid + (k + 0.5 - 0.5 * len(iris)) * width, t["iri_m_per_km"], width, label=name)
    ax2.set(xlabel="segment centre, m", ylabel="IRI, m/km", title="IRI per 100 m, left track")
    ax2.legend(loc="lower right")
    fig.savefig(a.out, dpi=100)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
