"""The cost of a vector env's ``render()`` per frame, against the batch size.

    python -m benchmarks.render_vector                 # N = 1, 64, 1024
    python -m benchmarks.render_vector --sizes 1024 --repeats 5

A vector ``render()`` draws one frame per env. Before ``BatchEnv.state(i)`` each frame
fetched the state of its env by copying all ``N`` states (``states()[i]``), so a render was
O(N²); with it, each frame reads its own 32 values and a render is O(N). The frames are
small (48 × 48 pixels; below that the renderer overflows or draws its tilt bar off the
frame), so that the drawing itself, which does not depend on ``N``, hides the copies less.
Printed: the median over ``--repeats`` of ``render()``'s wall time, and of the state
look-ups alone (``N`` calls of ``_state_of(i)``, what ``_frame(i)`` does first; also at the
larger ``--lookup-sizes``, without rendering), with and without ``overlay`` (which also
reads the episode's step count and parameters).
Results: ``results/render_vector.md``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from rmp_gym import RMPBalanceVectorEnv


def median_s(f: Callable[[], object], repeats: int) -> float:
    """The median wall time of ``f()`` over ``repeats`` calls, in seconds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def measure(n: int, repeats: int, overlay: bool, render: bool = True) -> tuple[float, float]:
    """``(render, state look-ups)``: seconds per ``render()`` of ``n`` envs (NaN unless
    ``render``), and per ``n`` look-ups of one env's state (as ``_frame`` makes them)."""
    env = RMPBalanceVectorEnv(
        num_envs=n,
        render_mode="rgb_array",
        render_options={"width": 48, "height": 48, "overlay": overlay},
    )
    env.reset(seed=0)
    if render:
        env.render()  # the renderer's one-time set-up
    lookup = getattr(env, "_state_of", None) or (lambda i: env._core.states()[i])

    def lookups() -> None:
        for i in range(n):
            lookup(i)

    render_s = median_s(env.render, repeats) if render else float("nan")
    return render_s, median_s(lookups, repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    ap.add_argument("--lookup-sizes", type=int, nargs="*", default=[4096], help="look-ups only")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    print("| N | overlay | render() (ms) | per frame (ms) | state look-ups (ms) |")
    print("|---|---|---|---|---|")
    for n in args.sizes:
        for overlay in (False, True):
            render_s, lookup_s = measure(n, args.repeats, overlay)
            print(
                f"| {n} | {overlay} | {render_s * 1e3:.1f} | {render_s / n * 1e3:.3f} "
                f"| {lookup_s * 1e3:.2f} |"
            )
    for n in args.lookup_sizes:
        _, lookup_s = measure(n, args.repeats, False, render=False)
        print(f"| {n} | – | – | – | {lookup_s * 1e3:.2f} |")


if __name__ == "__main__":
    main()
