"""roadprof: road profiles from vehicle accelerations.

The C++ library of the `roadprof` command-line tool, over numpy arrays: every
function calls the library function the matching command calls, so the
results equal the command's to the last bit. See docs/python.md.

    import roadprof as rp
    road = rp.synthesize_road(iso_class="D", length_m=600, seed=5)
    run = rp.simulate(road, rp.load_vehicle(), speed_m_per_s=20)
    est = rp.estimate_kalman(run)
    print(rp.evaluate(run, est)["mean"])

Bad input raises ValueError with the library's message (file:line: field
'...': ... where a file is involved); any other roadprof error RuntimeError.
"""
from ._roadprof import (  # noqa: F401
    Estimate,
    Model,
    Road,
    Run,
    Vehicle,
    __version__,
    classify,
    estimate,
    estimate_kalman,
    evaluate,
    iri,
    load_model,
    load_vehicle,
    read_estimate,
    read_road,
    read_run,
    simulate,
    synthesize_road,
    welch_psd,
)

__all__ = [
    "Estimate",
    "Model",
    "Road",
    "Run",
    "Vehicle",
    "classify",
    "estimate",
    "estimate_kalman",
    "evaluate",
    "iri",
    "load_model",
    "load_vehicle",
    "read_estimate",
    "read_road",
    "read_run",
    "simulate",
    "synthesize_road",
    "welch_psd",
]
