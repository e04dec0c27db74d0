"""Benchmark of the model: vectorised endpoints vs a Python loop over the scalar path, and
time histories. Run: ``.venv/bin/python bench/bench_model.py [--sets N] [--loop N]``.

Prints medians over repeats and ratios measured in the same run (machines here are noisy:
read the ratios, not the absolute times). Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse

import numpy as np
import numpy.typing as npt
from timing import median_time

from fit.model import RolloverParams, history, solve


def random_params(n: int, seed: int = 1) -> RolloverParams:
    """n valid parameter sets around the Table 3 population (SI)."""
    rng = np.random.default_rng(seed)
    return RolloverParams(
        r_m=rng.uniform(0.95, 1.17, n), k_m=rng.uniform(0.61, 0.70, n),
        v0_m_s=rng.uniform(12.0, 26.0, n), omega0_rad_s=rng.uniform(1.3, 7.0, n),
        theta0_rad=rng.uniform(0.8, 1.6, n), t1_s=rng.uniform(0.05, 0.45, n),
        f_s=rng.uniform(0.5, 1.5, n), h1_m=rng.uniform(0.1, 0.8, n),
        h2_m=rng.uniform(0.3, 0.6, n),
    )


def subset(params: RolloverParams, idx: int | npt.NDArray[np.intp]) -> RolloverParams:
    """The parameter sets at ``idx`` (an int gives one scalar set: the scalar path)."""
    def pick(x: object) -> float | npt.NDArray[np.float64]:
        arr = np.asarray(x, dtype=np.float64)[idx]
        return float(arr) if np.ndim(arr) == 0 else arr

    return RolloverParams(
        r_m=pick(params.r_m), k_m=pick(params.k_m), v0_m_s=pick(params.v0_m_s),
        omega0_rad_s=pick(params.omega0_rad_s), theta0_rad=pick(params.theta0_rad),
        t1_s=pick(params.t1_s), f_s=pick(params.f_s), h1_m=pick(params.h1_m),
        h2_m=pick(params.h2_m),
    )


def main() -> None:
    """Run the benchmarks and print the figures."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sets", type=int, default=1_000_000, help="parameter sets (vectorised)")
    ap.add_argument("--loop", type=int, default=2_000, help="parameter sets in the scalar loop")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    params = random_params(args.sets)
    sol = solve(params, invalid="mask")
    print(f"valid parameter sets: {int(sol.valid.sum())} of {args.sets}")

    t_vec = median_time(lambda: solve(params, invalid="mask"), args.repeats)
    per_vec = t_vec / args.sets

    valid_idx = np.flatnonzero(sol.valid)
    scalar_sets = [subset(params, int(i)) for i in valid_idx[: args.loop]]

    def loop() -> None:
        for p in scalar_sets:
            s = solve(p, invalid="mask")
            _ = (s.t2_s, s.tf_s, s.df_m, s.thetaf_rad)

    t_loop = median_time(loop, max(1, args.repeats // 2))
    per_loop = t_loop / args.loop

    print(f"endpoints (t2, tf, df, θf), {args.sets} sets vectorised: median {t_vec:.3f} s, "
          f"{1 / per_vec / 1e6:.2f} M sets/s")
    print(f"endpoints, Python loop over the scalar path ({args.loop} sets): median "
          f"{per_loop * 1e6:.1f} µs/set, {1 / per_loop:.0f} sets/s "
          f"(10^6 sets would take ~{per_loop * 1e6:.0f} s)")
    print(f"ratio loop/vectorised per set: {per_loop / per_vec:.0f}x")

    one = solve(scalar_sets[0])
    t = np.linspace(-0.5, 10.0, 1_000_000)
    t_hist = median_time(lambda: history(one, t), args.repeats)
    print(f"time history, one set, 10^6 time points: median {t_hist * 1e3:.1f} ms, "
          f"{1 / t_hist:.1f} M points/s")
    many = solve(subset(params, valid_idx[:1000]))
    t1000 = np.linspace(0.0, 10.0, 1000)
    t_many = median_time(lambda: history(many, t1000), args.repeats)
    print(f"time history, 1000 sets x 1000 times: median {t_many * 1e3:.1f} ms, "
          f"{1 / t_many:.1f} M points/s")


if __name__ == "__main__":
    main()
