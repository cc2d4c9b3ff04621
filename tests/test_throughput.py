"""The report sections of benchmarks/throughput.py: kernels, machine limit, targets."""

from __future__ import annotations

import os
import time

import pytest

from benchmarks import throughput as tp

CPUINFO_AVX2 = """processor\t: 0
model name\t: Intel(R) Core(TM) i7-8700 CPU @ 3.20GHz
cpu MHz\t\t: 4300.123
flags\t\t: fpu sse sse2 avx fma avx2
"""
CPUINFO_VM = """processor\t: 0
model name\t: Intel(R) Xeon(R) Processor
cpu MHz\t\t: 2600.000
flags\t\t: fpu sse sse2 avx fma avx2 avx512f
"""


def test_clock_from_model_name_else_cpu_mhz():
    assert tp.nominal_ghz(CPUINFO_AVX2)[0] == pytest.approx(3.2)
    assert tp.nominal_ghz(CPUINFO_VM)[0] == pytest.approx(2.6)
    assert tp.nominal_ghz("")[0] is None


def test_peak_flops_per_cycle_by_simd():
    assert [c for _, c in tp.peak_rates({"sse2", "avx2", "fma"})] == [16, 8]
    assert [c for _, c in tp.peak_rates({"sse2", "avx"})] == [4]
    assert tp.peak_rates(set()) == []


def _results(core1: float, core2: float, vector1: float) -> tp.Results:
    n = tp.KERNEL_N
    r = (1.0, 1.0, 1.0)
    return [
        (tp.CORE, 1, n, (core1, *r[1:])),
        (tp.CORE, 2, n, (core2, *r[1:])),
        ("RMPBalanceVectorEnv", 1, n, (vector1, *r[1:])),
        ("RMPBalanceVectorEnv", 2, n, (0.5 * core2, *r[1:])),
        ("numpy peer", 1, n, (core1 / 20, *r[1:])),
        ("gymnasium.make RMPBalance-v0", 1, 1, (50_000.0, *r[1:])),
    ]


def test_targets_met_missed_and_missing():
    rows = {t: (m, ok) for t, m, ok in tp.target_rows(_results(2.5e6, 3.0e6, 2.4e6))}
    met = [ok for _, ok in rows.values()]
    assert len(rows) == 15
    # The six SB3-path rows have no RMPVecEnv figures here: n/a.
    sb3 = ["n/a"] * 6
    assert met == ["yes", "no", "yes", "no", *sb3, "yes", "n/a", "no", "by test", "by test"]
    assert rows[next(t for t in rows if "numpy" in t)][0] == "20.0×"
    assert rows[next(t for t in rows if "MuJoCo" in t)][0] == "n/a"


def test_sb3_path_target_uses_the_paired_ratio():
    n = tp.KERNEL_N
    res = [*_results(2.5e6, 3.0e6, 2.4e6), (tp.SB3, 1, n, (1.0e6, 1.0, 1.0))]
    # The medians say 58 % slower, the paired repeats 5 %: the pairs decide.
    pairs = {(1, n, tp.VECTOR): 0.95}
    rows = {t: (m, ok) for t, m, ok in tp.target_rows(res, None, pairs)}
    name = f"{tp.SB3} step within 10 % of the {tp.VECTOR} step (1 thr, N = {n})"
    assert rows[name] == ("5.0 % slower (median of paired repeats)", "yes")


def test_sections_render():
    kernels = [("scalar", (1e6, 0.9e6, 1.1e6)), ("lanes_avx2", (3e6, 2.9e6, 3.1e6))]
    text = "\n".join(tp.kernel_lines(kernels, "lanes_avx2"))
    assert "| lanes_avx2 | 3,000,000 | 2,900,000 | 3,100,000 | 3.00× |" in text
    limit = "\n".join(tp.limit_lines(5000, "test", 3e6, "lanes_avx2", kernels, CPUINFO_AVX2))
    # 5000 flops × 3e6 env-steps/s = 15 GFLOP/s against 16 × 3.2 = 51.2 and 8 × 3.2 = 25.6
    assert "15.00 GFLOP/s | 29 % / 59 %" in limit and "51.2 GFLOP/s" in limit
    assert "Not computed" in "\n".join(tp.limit_lines(None, "no cargo", 3e6, "x", [], ""))
    assert "| target | measured | met |" in "\n".join(tp.target_lines(_results(1, 1, 1)))


@pytest.mark.skipif(os.name == "nt", reason="a shell script stands in for the example")
def test_flop_count_from_a_built_example(tmp_path, monkeypatch):
    exe = tmp_path / "release" / "examples" / "flop_count"
    exe.parent.mkdir(parents=True)
    exe.write_text("#!/bin/sh\necho table\necho flops_per_env_step_integration=1234\n")
    exe.chmod(0o755)
    future = time.time() + 3600  # newer than every source: used without cargo
    os.utime(exe, (future, future))
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path))
    monkeypatch.setattr(tp.shutil, "which", lambda _: None)
    assert tp.flops_per_env_step()[0] == 1234
    exe.unlink()
    flops, why = tp.flops_per_env_step()
    assert flops is None and "cargo is not on PATH" in why


def test_paired_ratio_cancels_load_between_repeats():
    # A load that halves both implementations in repeat 2 leaves every paired ratio at 0.95.
    core = [3.0e6, 1.5e6, 3.0e6]
    vector = [2.85e6, 1.425e6, 2.85e6]
    assert tp.paired_ratio(vector, core) == pytest.approx(0.95)
    rows = {
        t: (m, ok) for t, m, ok in tp.target_rows(_results(2.5e6, 3.0e6, 2.4e6), {(1, 4096): 0.95})
    }
    paired = next(k for k in rows if "within 10 %" in k and "(1 thr" in k)
    assert rows[paired][0].startswith("5.0 % slower") and rows[paired][1] == "yes"
    assert "paired" in rows[paired][0]
