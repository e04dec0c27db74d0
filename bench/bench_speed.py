"""Benchmark of the trip-speed estimate: draws per second and the time of one estimate.

Run: ``.venv/bin/python bench/bench_speed.py [--repeats R]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

from fit.inference.speed import Evidence, estimate
from fit.model.paper import published_tests
from fit.model.priors import Priors
from fit.model.units import ft_to_m, rolls_to_rad


def main() -> None:
    """Time estimates with several numbers of draws."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    priors = Priors.from_tests(published_tests(), "dirt")
    ev = Evidence(distance_m=ft_to_m(150.0), thetaf_rad=rolls_to_rad(4.5), r_m=ft_to_m(3.6),
                  k_m=ft_to_m(2.25))
    for draws in (100_000, 400_000, 1_000_000):
        times = []
        for i in range(args.repeats):
            start = time.perf_counter()
            est = estimate(ev, priors, draws=draws, seed=i)
            times.append(time.perf_counter() - start)
        t = statistics.median(times)
        print(f"{draws} draws: median {1000 * t:.0f} ms per estimate, {draws / t / 1e6:.2f} M "
              f"draws/s, {est.effective_draws:.0f} effective draws")


if __name__ == "__main__":
    main()
