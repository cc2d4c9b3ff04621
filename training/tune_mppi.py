"""How MPPI's settings were chosen: variants scored on held-out seeds.

    python -m training.tune_mppi                  # 10 episodes per variant, ~10 min
    python -m training.tune_mppi --episodes 4     # a quick look

Every variant plans with ``K = 256`` samples over ``H = 25`` steps (the issue's real-time
floor) on the nominal task, from starts seeded 100 000 + i (the tuning seeds of
``training.tune_expert``, disjoint from the benchmark's 0 + i). The variants:

* the structure: sequences as the actions themselves or as offsets from the LQR's feedback
  law (``feedback``), and the horizon ending in nothing or in the LQR's cost-to-go
  (``terminal``), at the default temperature and noise;
* with both, the temperature ``λ`` and the noise ``σ`` around the defaults.

Success is the task's test at the end of the 20 s episode. Writes
``results/mppi_tuning.md``. The defaults of ``rmp_core::mpc::MppiSettings`` are the row
with the highest mean return among those that balance every episode.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from tqdm import tqdm

from rmp_gym import MPPIPolicy
from rmp_gym.evaluation import markdown, run_episodes, summarize

SEED = 100_000
ROOT = Path(__file__).resolve().parents[1]
#: (feedback, terminal, temperature, noise_std); None: the core's default.
VARIANTS: list[tuple[str | None, str | None, float | None, float | None]] = [
    (None, None, None, None),
    (None, "lqr", None, None),
    ("lqr", None, None, None),
    ("lqr", "lqr", 0.02, 0.05),
    ("lqr", "lqr", 0.02, 0.1),
    ("lqr", "lqr", 0.05, 0.05),
    ("lqr", "lqr", None, None),
    ("lqr", "lqr", 0.05, 0.15),
    ("lqr", "lqr", 0.2, 0.1),
    ("lqr", "lqr", 0.2, 0.2),
]


def label(
    feedback: str | None, terminal: str | None, lam: float | None, sigma: float | None
) -> str:
    d = MPPIPolicy(terminal=None, feedback=None).settings
    lam = d["temperature"] if lam is None else lam
    sigma = d["noise_std"] if sigma is None else sigma
    return f"feedback={feedback or '—'} terminal={terminal or '—'} λ={lam:g} σ={sigma:g}"


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default=str(ROOT / "results" / "mppi_tuning.md"))
    args = p.parse_args(argv)
    rows: list[dict[str, Any]] = []
    with tqdm(total=len(VARIANTS) * args.episodes, unit="ep", desc="mppi variants") as bar:
        for fb, term, lam, sigma in VARIANTS:

            def factory(
                env: Any, fb: Any = fb, term: Any = term, lam: Any = lam, sigma: Any = sigma
            ) -> Any:
                return MPPIPolicy(
                    env,
                    feedback=fb,
                    terminal=term,
                    temperature=lam,
                    noise_std=sigma,
                    threads=args.threads,
                )

            ep, _ = run_episodes(factory, {}, args.episodes, SEED, False, args.threads, bar)
            rows.append(summarize(label(fb, term, lam, sigma), "nominal", ep))
    text = (
        "# MPPI: the variants tried\n\n"
        f"`python -m training.tune_mppi --episodes {args.episodes}`: K = 256, H = 25 on the "
        f"nominal task, {args.episodes} episodes seeded {SEED:,}+i (held out from the "
        "benchmark's seeds). `feedback=lqr`: the sequences are offsets from the LQR's law; "
        "`terminal=lqr`: the horizon ends in the LQR's cost-to-go; λ the temperature, σ the "
        "noise (action units).\n\n" + markdown(rows)
    )
    Path(args.out).write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
