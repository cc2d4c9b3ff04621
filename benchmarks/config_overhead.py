"""What configuration overrides cost a physics call, in one run on one machine.

    python -m benchmarks.config_overhead            # about a minute on 2 cores
    python -m benchmarks.config_overhead --quick    # fewer repeats

Microseconds per call of ``physics.energy`` and ``physics.lyapunov`` without overrides
(plain), with dict overrides (``params={"m_l": 0.9}``; for ``lyapunov`` also ``gains``
and ``targets``), and with the same overrides as typed objects made once
(``Params(m_l=0.9)``, ``Gains(...)``, ``Targets(...)``), for a ``physics.State`` and for
the flat 32-value array. Every repeat times each case in turn (interleaved), so a load
that comes and goes touches them alike; the table gives the median and the range over
the repeats, and each override's ratio to the plain call of the same repeat (median of
the per-repeat ratios). Issue 10's target: an override within 3× of the plain call.

Before the typed configuration (issue 10) the same calls measured 9 µs plain against
117–271 µs with ``params={"m_l": 0.9}`` (``energy``) and 6–11 µs against 389–880 µs with
params, gains and targets (``lyapunov``).

Writes ``results/config_overhead.md``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from benchmarks.throughput import cpu_name

ROOT = Path(__file__).resolve().parents[1]
TARGET_RATIO = 3.0

PARAMS = {"m_l": 0.9}
GAINS = {"k": 1.0}
TARGETS = {"rho_e": 0.36}

Case = tuple[str, str, str, Callable[[], Any]]


def cases() -> list[Case]:
    """``(function, state given as, overrides, call)`` for every measured call."""
    from rmp_gym import Gains, Params, Targets, physics

    typed_p, typed_g, typed_t = Params(PARAMS), Gains(GAINS), Targets(TARGETS)
    x = physics.paper_initial_state()
    out: list[Case] = []
    for given, s in (("State", x), ("flat array", x.to_array())):
        out += [
            ("energy", given, "none", partial(physics.energy, s)),
            ("energy", given, "dict", partial(physics.energy, s, params={"m_l": 0.9})),
            ("energy", given, "typed", partial(physics.energy, s, params=typed_p)),
            ("lyapunov", given, "none", partial(physics.lyapunov, s)),
            (
                "lyapunov",
                given,
                "dict",
                partial(
                    physics.lyapunov,
                    s,
                    params={"m_l": 0.9},
                    gains={"k": 1.0},
                    targets={"rho_e": 0.36},
                ),
            ),
            (
                "lyapunov",
                given,
                "typed",
                partial(physics.lyapunov, s, params=typed_p, gains=typed_g, targets=typed_t),
            ),
        ]
    return out


def check_same_bits(all_cases: list[Case]) -> None:
    """A dict and the typed object give the same bits (and an override changes them)."""
    by_key = {(f, g, o): call() for f, g, o, call in all_cases}
    for f, g, _, _ in all_cases:
        assert by_key[(f, g, "dict")] == by_key[(f, g, "typed")], (f, g)
        assert by_key[(f, g, "dict")] != by_key[(f, g, "none")], (f, g)


def per_call_us(call: Callable[[], Any], calls: int) -> float:
    t0 = time.perf_counter()
    for _ in range(calls):
        call()
    return (time.perf_counter() - t0) / calls * 1e6


def calls_for(call: Callable[[], Any], min_time: float) -> int:
    """Calls that take about ``min_time`` seconds."""
    n = 16
    while True:
        t0 = time.perf_counter()
        for _ in range(n):
            call()
        if time.perf_counter() - t0 >= min_time or n >= 1 << 20:
            return n
        n *= 2


def measure(all_cases: list[Case], repeats: int, min_time: float) -> list[list[float]]:
    """µs per call of every case, one list per case, repeats interleaved."""
    counts = [calls_for(call, min_time) for *_, call in all_cases]
    times: list[list[float]] = [[] for _ in all_cases]
    for _ in range(repeats):
        for i, (*_, call) in enumerate(all_cases):
            times[i].append(per_call_us(call, counts[i]))
    return times


def report(all_cases: list[Case], times: list[list[float]], header: str) -> str:
    lines = [
        header,
        "",
        "| function | state given as | overrides | µs per call (median) | min | max "
        "| ratio to plain (median) | within 3× |",
        "|---|---|---|---|---|---|---|---|",
    ]
    plain = {(f, g): times[i] for i, (f, g, o, _) in enumerate(all_cases) if o == "none"}
    worst = 0.0
    for i, (f, g, o, _) in enumerate(all_cases):
        t = times[i]
        med = statistics.median(t)
        if o == "none":
            ratio, within = "1", ""
        else:
            r = statistics.median(a / b for a, b in zip(t, plain[(f, g)], strict=True))
            worst = max(worst, r)
            ratio, within = f"{r:.2f}", "yes" if r <= TARGET_RATIO else "**no**"
        lines.append(
            f"| `physics.{f}` | {g} | {o} | {med:.2f} | {min(t):.2f} | {max(t):.2f} "
            f"| {ratio} | {within} |"
        )
    met = "met" if worst <= TARGET_RATIO else "**not met**"
    lines += [
        "",
        f"Target (issue 10): a physics call with overrides within {TARGET_RATIO:g}× of the "
        f"plain call: {met} (the largest median ratio is {worst:.2f}).",
        "",
        'Overrides: `params={"m_l": 0.9}` for `energy`; `params={"m_l": 0.9}, '
        'gains={"k": 1.0}, targets={"rho_e": 0.36}` for `lyapunov`; "typed" passes the same '
        "values as `Params`, `Gains` and `Targets` made once, outside the timed loop. A "
        "`State` is converted to the flat array in Python on every call (`State.to_array`), "
        "which the flat-array rows leave out. The dict and the typed object give the same "
        "bits (checked by the run).",
        "",
        "Before the typed configuration (issue 10), the same calls measured 9 µs plain "
        'against 117–271 µs with `params={"m_l": 0.9}` (`energy`) and 6–11 µs against '
        "389–880 µs with params, gains and targets (`lyapunov`): 13–80×.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--quick", action="store_true", help="fewer, shorter repeats")
    p.add_argument("--repeats", type=int, default=None, help="interleaved repeats (15)")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "config_overhead.md")
    args = p.parse_args(argv)
    repeats = args.repeats or (5 if args.quick else 15)
    min_time = 0.02 if args.quick else 0.1
    all_cases = cases()
    check_same_bits(all_cases)
    times = measure(all_cases, repeats, min_time)
    load = ", ".join(f"{v:.1f}" for v in os.getloadavg())
    cmd = "python -m benchmarks.config_overhead" + (" --quick" if args.quick else "")
    header = (
        f"Machine: {cpu_name()}, {os.cpu_count()} logical cores, Python "
        f"{platform.python_version()}; load average at the end {load}; `{cmd}`, median of "
        f"{repeats} interleaved repeats (min–max) of about {min_time:g} s of calls each."
    )
    text = report(all_cases, times, header)
    print(text, end="")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
