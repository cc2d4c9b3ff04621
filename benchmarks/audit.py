"""Bad-input audit: every class of input a user can pass, tried many times, each case
judged by what the process did with it.

    python -m benchmarks.audit            # a few minutes here; writes results/audit.md
    python -m benchmarks.audit --cases 50 # a quick look

The before/after table of ``results/audit.md``: the same script, first with an earlier
build's ``rmp_gym`` installed, ``--label c508a01 --json results/data/audit_before.json``, then
with this tree's, ``--before results/data/audit_before.json``.

Cases run in worker processes (one per class), so a crash or a hang costs one case, not
the audit: a worker that dies is counted as a **crash** on the case it was running and
is restarted; a case that takes longer than ``--timeout`` seconds is a **hang** (its
worker is killed). Every other case is one of

- **accepted**: the call worked and what it returned is finite and inside its box;
- **clean error**: ``ValueError``/``TypeError``/``MemoryError`` whose message starts
  with the path of a field, and the env's snapshot unchanged;
- **internal error**: any other exception, or a message with "internal error";
- **silent nonsense**: accepted with a NaN or out-of-box output, or an error that names
  no field, or an env changed by a refused call.

Inputs are drawn from a seeded generator (``--seed``): configurations with 1–3 fields
changed to extreme, wrong-typed or junk values, start states near and past the limits,
action arrays of every float width with NaN/inf/huge entries, seeds and counts of every
type, edited snapshots, physics parameters, and closed-loop sizes (of which a valid run
longer than 10⁵ steps is shortened: Ctrl-C within such runs is `tests/test_reliability.py`'s).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import queue
import re
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

CLASSES = [
    "configs",
    "states",
    "actions",
    "seeds",
    "counts",
    "snapshots",
    "physics",
    "sizes",
    "threads",
    "artefacts",
    "physics extremes",
]
OUTCOMES = [
    "accepted",
    "clean error",
    "internal error",
    "silent nonsense",
    "unbounded allocation",
    "crash",
    "hang",
]
# Classes whose worker runs under an address-space limit (what it has mapped after its
# imports, plus this): an allocation past it is a MemoryError, counted as unbounded.
LIMITED = {"artefacts": 2 << 30, "physics extremes": 2 << 30}
# The artefact mutations (`artefacts` class).
ARTEFACT_KINDS = [
    "none",
    "missing",
    "edited",
    "digest line",
    "zip entry",
    "npz entry",
    "net_arch",
    "oversized",
]
# The shipped policy whose files the `artefacts` class mutates.
ARTEFACT_POLICY = "ppo_fast"
# The inflated size of the `oversized` entry: past `artifacts.MAX_ENTRY_BYTES` (256 MiB),
# and the same file for a build that has no such bound (the before run).
OVERSIZED_BYTES = (256 << 20) + (16 << 20)
FIELD = re.compile(r"^[A-Za-z_]\w*(\.\w+|\[\d+\])*(:|\s|=|$)")


def _junk(rng: np.random.Generator) -> Any:
    kind = rng.integers(9)
    return [
        lambda: float(rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -1.0, 1e-300])),
        lambda: int(rng.choice([-1, 0, 2**31, 2**63, -(2**63)])) * int(rng.integers(1, 3)),
        lambda: 2**70,
        lambda: "0.5",
        lambda: None,
        lambda: bool(rng.integers(2)),
        lambda: [1.0, 2.0],
        lambda: {"x": 1.0},
        lambda: float(rng.normal() * 10.0 ** rng.integers(-10, 300)),
    ][kind]()


def _leaves(d: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out = []
    for k, v in d.items():
        p = f"{prefix}.{k}" if prefix else k
        out += _leaves(v, p) if isinstance(v, dict) else [(p, v)]
    return out


def _mutated(rng: np.random.Generator, default: Any) -> Any:
    if isinstance(default, list) and rng.random() < 0.6:
        a = np.array(default, dtype=object)
        a.reshape(-1)[rng.integers(a.size)] = _junk(rng)
        return a.tolist()
    if isinstance(default, int | float) and not isinstance(default, bool) and rng.random() < 0.5:
        return float(default) * float(rng.choice([-1.0, 0.0, 1e3, 1e9, 1e300]))
    return _junk(rng)


def case(cls: str, rng: np.random.Generator) -> dict[str, Any]:
    """One input of class ``cls``, as plain data (sent to the worker)."""
    import rmp_gym

    if cls == "configs":
        leaves = _leaves(rmp_gym.EnvConfig().to_dict())
        kwargs: dict[str, Any] = {}
        for i in rng.choice(len(leaves), size=rng.integers(1, 4), replace=False):
            path, default = leaves[i]
            *head, last = path.split(".")
            node = kwargs
            for part in head:
                node = node.setdefault(part, {})
            node[last] = _mutated(rng, default)
        return {"kwargs": kwargs}
    if cls == "states":
        x: list[Any] = rmp_gym.physics.paper_initial_state().to_array().tolist()
        x[rng.integers(32)] = _junk(rng) if rng.random() < 0.7 else float(rng.normal() * 10)
        return {"state": x}
    if cls == "actions":
        dtype = str(rng.choice(["float16", "float32", "float64", "int64", "object"]))
        a: list[Any] = (
            rng.normal(size=int(rng.choice([7, 7, 7, 6, 14]))) * 10.0 ** rng.integers(0, 40)
        ).tolist()
        j = _junk(rng)
        a[rng.integers(len(a))] = j if isinstance(j, float) else 0.0
        if dtype == "int64":  # a float beyond int64 would fail in numpy, before our code
            a = [int(np.clip(v, -9, 9)) if np.isfinite(v) else 0 for v in a]
        return {"action": a, "dtype": dtype}
    if cls == "seeds":
        return {"seed": _junk(rng) if rng.random() < 0.7 else int(rng.integers(0, 2**63))}
    if cls == "counts":
        return {"num_envs": _junk(rng), "threads": _junk(rng) if rng.random() < 0.5 else 1}
    if cls == "snapshots":
        return {"where": int(rng.integers(1 << 30)), "value": _junk(rng)}
    if cls == "physics":
        leaves = _leaves(rmp_gym.Params().to_dict())
        path, default = leaves[rng.integers(len(leaves))]
        return {"params": {path: _mutated(rng, default)}, "fn": int(rng.integers(4))}
    if cls == "sizes":
        h = float(10.0 ** rng.uniform(-15, 0))
        duration = float(10.0 ** rng.uniform(-3, 300))
        if 1e5 < duration / h <= 1e9:  # valid but minutes long: keep the audit short
            duration = 1e5 * h * float(rng.uniform(0.1, 1.0))
        return {"duration": duration, "h": h, "record_every": float(10.0 ** rng.uniform(-15, 2))}
    if cls == "threads":
        op = str(rng.choice(["step", "reset", "state", "snapshot", "set_config", "pickle", "fork"]))
        return {
            "op": op,
            "num_envs": int(rng.choice([64, 512, 2048])),
            "threads": int(rng.integers(1, 3)),
        }
    if cls == "artefacts":
        kind = ARTEFACT_KINDS[int(rng.integers(len(ARTEFACT_KINDS)))]
        if kind == "oversized" and rng.random() < 0.8:  # 256 MiB of deflate each: a few
            kind = "zip entry"
        return {"kind": kind, "pick": int(rng.integers(1 << 30)), "value": _junk(rng)}
    if cls == "physics extremes":
        fn = str(rng.choice(["step", "energy", "lyapunov", "power", "reset"]))
        return {
            "fn": fn,
            "dt": float(10.0 ** rng.uniform(-330, 300)) if rng.random() < 0.5 else 0.01,
            "input": float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-3, 300)),
            "substeps": int(rng.choice([1, 2, 100, 10_000])),
            "rate": (int(rng.choice([1, 11, 12, 13, 23, 24, 25, 29, 30, 31]))),
            "rate_value": float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-3, 300)),
        }
    raise ValueError(cls)


def _in_box(env: Any, obs: Any) -> bool:
    o = np.asarray(obs, dtype=np.float32)
    return bool(np.all(np.isfinite(o)) and env.observation_space.contains(o))


def _edit_json(value: Any, where: int, new: Any) -> Any:
    """Replace the ``where``-th leaf (mod their count) of a JSON value by ``new``."""
    leaves: list[tuple[Any, Any]] = []

    def walk(v: Any) -> None:
        items = v.items() if isinstance(v, dict) else enumerate(v) if isinstance(v, list) else []
        for k, c in items:
            if isinstance(c, dict | list) and c:
                walk(c)
            else:
                leaves.append((v, k))

    walk(value)
    parent, key = leaves[where % len(leaves)]
    parent[key] = new
    return value


def run(cls: str, c: dict[str, Any]) -> str:
    """Apply one case; its outcome (not crash/hang, which the parent sees)."""
    import gymnasium as gym

    import rmp_gym
    from rmp_gym import _rmp_gym, physics
    from rmp_gym.sb3 import RMPVecEnv

    if cls == "threads":
        return _threads(c)
    if cls == "artefacts":
        return _artefacts(c)
    env: Any = None
    before = None
    try:
        if cls == "configs":
            env = rmp_gym.RMPBalanceEnv(**c["kwargs"])
            obs, _ = env.reset(seed=0)
            ok = _in_box(env, obs)
            for _ in range(10):
                obs, r, term, trunc, info = env.step(np.full(7, 0.5, np.float32))
                ok &= _in_box(env, obs) and 0 <= r <= 1 and not np.isnan(info["energy"])
                if term or trunc:
                    break
            return "accepted" if ok else "silent nonsense"
        env = gym.make("RMPBalance-v0", obs_noise_std=0.01)
        env.reset(seed=1)
        before = env.unwrapped._core.snapshot()
        if cls == "states":
            obs, _ = env.reset(options={"state": c["state"]})
            return "accepted" if _in_box(env, obs) else "silent nonsense"
        if cls == "actions":
            a = np.array(c["action"], dtype=c["dtype"])
            obs, r, *_ = env.step(a)
            return "accepted" if _in_box(env, obs) and 0 <= r <= 1 else "silent nonsense"
        if cls == "seeds":
            env.reset(seed=c["seed"])
            s = c["seed"]
            valid = s is None or (isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**64)
            return "accepted" if valid else "silent nonsense"
        if cls == "counts":
            v = RMPVecEnv(num_envs=c["num_envs"], threads=c["threads"], seed=0)
            n = c["num_envs"]
            valid = isinstance(n, int) and not isinstance(n, bool)
            return "accepted" if valid and v.num_envs == n else "silent nonsense"
        if cls == "snapshots":
            core = _rmp_gym.BatchEnv(None, 3, 0, "same_step", 1)
            core.step(np.zeros((3, 7), np.float32))
            snap = _edit_json(json.loads(core.snapshot()), c["where"], c["value"])
            again = _rmp_gym.BatchEnv.from_snapshot(json.dumps(snap))
            obs, r, *_ = again.step(np.zeros((3, 7), np.float32))
            ok = bool(np.all(np.isfinite(obs)) and np.all((r >= 0) & (r <= 1)))
            return "accepted" if ok else "silent nonsense"
        if cls == "physics":
            x = physics.paper_initial_state()
            fn = [physics.energy, physics.lyapunov, physics.theorem1, physics.jacobian][c["fn"]]
            args = (x, np.zeros(7)) if c["fn"] == 3 else (x,)
            out = fn(*args, params=c["params"])
            parts = out if isinstance(out, tuple) else (out,)
            finite = all(np.all(np.isfinite(np.asarray(o, dtype=float))) for o in parts)
            return "accepted" if finite else "silent nonsense"
        if cls == "sizes":
            out = physics.closed_loop(**c)
            return "accepted" if np.all(np.isfinite(out["states"])) else "silent nonsense"
        if cls == "physics extremes":
            return _physics_extremes(c)
        raise ValueError(cls)
    except (ValueError, TypeError, MemoryError, OverflowError) as e:
        msg = str(e)
        if "internal error" in msg:
            return "internal error"
        if isinstance(e, OverflowError) or not FIELD.match(msg):
            return "silent nonsense"  # an error that names no field
        if before is not None and env.unwrapped._core.snapshot() != before:
            return "silent nonsense"  # refused, but changed the env
        return "clean error"
    except Exception:
        return "internal error"


def _physics_extremes(c: dict[str, Any]) -> str:
    """``physics`` at extreme steps, inputs and rates, and ``reset`` to a state with an
    extreme rate: a finite, valid answer or an error naming a field."""
    import gymnasium as gym

    from rmp_gym import physics

    x = physics.paper_initial_state().to_array()
    u = np.full(7, c["input"])
    if c["fn"] == "step":
        y = physics.step(x, u, c["dt"], substeps=c["substeps"]).to_array()
        return "accepted" if np.all(np.isfinite(y)) else "silent nonsense"
    x[c["rate"]] = c["rate_value"]
    if c["fn"] == "reset":
        env = gym.make("RMPBalance-v0")
        obs, info = env.reset(seed=0, options={"state": x})
        finite = np.isfinite(info["energy"]) and np.isfinite(info["lyapunov"])
        return "accepted" if finite and env.observation_space.contains(obs) else "silent nonsense"
    f: Any = {"energy": physics.energy, "lyapunov": physics.lyapunov, "power": physics.power}[
        c["fn"]
    ]
    out = f(x, u) if c["fn"] == "power" else f(x)
    return "accepted" if np.isfinite(out) else "silent nonsense"


def _threads(c: dict[str, Any]) -> str:
    """One batch stepped by a second thread while this one makes another call (or
    forks): every call works, or fails with a clear error (a fork child's names the fork)."""
    import os
    import pickle
    import threading

    from rmp_gym import _rmp_gym

    n = c["num_envs"]
    core = _rmp_gym.BatchEnv({"substeps": 10}, n, 0, "next_step", c["threads"])
    a = np.zeros((n, 7), np.float32)
    errors: list[BaseException] = []
    started = threading.Event()

    def stepper() -> None:
        started.set()
        for _ in range(20):
            try:
                core.step(a)
            except BaseException as e:
                errors.append(e)
                return

    t = threading.Thread(target=stepper)
    t.start()
    started.wait()
    ok = True
    try:
        for _ in range(5):
            if c["op"] == "step":
                obs, *_ = core.step(a)
                ok &= bool(np.all(np.isfinite(obs)))
            elif c["op"] == "reset":
                core.reset()
            elif c["op"] == "state":
                ok &= bool(np.all(np.isfinite(core.states())))
            elif c["op"] == "snapshot":
                _rmp_gym.BatchEnv.from_snapshot(core.snapshot())
            elif c["op"] == "set_config":
                core.set_config({"substeps": 10})
            elif c["op"] == "pickle":
                from rmp_gym.sb3 import RMPVecEnv

                v = RMPVecEnv(num_envs=4, seed=0)
                pickle.loads(pickle.dumps(v))
                _rmp_gym.BatchEnv.from_snapshot(core.snapshot())
            elif c["op"] == "fork":
                pid = os.fork()
                if pid == 0:  # a usable env, or an error that names the fork
                    code = 0
                    try:
                        core.states()
                    except RuntimeError as e:
                        code = 0 if "forked" in str(e) else 3
                    except BaseException:
                        code = 4
                    os._exit(code)
                _, status = os.waitpid(pid, 0)  # a hang is the parent's timeout
                ok &= os.waitstatus_to_exitcode(status) == 0
    except Exception as e:
        errors.append(e)
    t.join()
    if errors:
        return "internal error"
    return "accepted" if ok else "silent nonsense"


def _artefacts(c: dict[str, Any]) -> str:
    """A copy of a shipped policy's files with one mutation, loaded through
    ``policies.load`` (digests) and ``artifacts.load_policy``/``load_normalization`` (a
    user's own files): an unchanged copy loads; a changed one is a ``ValueError`` that
    names the file, or loads only where the change leaves every checked value valid."""
    import shutil
    import tempfile
    import zipfile
    from pathlib import Path

    from rmp_gym import artifacts, policies
    from rmp_gym.envs.common import spaces_for

    name = ARTEFACT_POLICY
    tmp = Path(tempfile.mkdtemp())
    src = policies.POLICY_DIR
    for f in src.iterdir():
        if f.name.startswith(name) or f.name == artifacts.DIGESTS:
            shutil.copy(f, tmp / f.name)
    files = sorted(f.name for f in tmp.iterdir() if f.name.startswith(name))
    pick, kind, value = c["pick"], c["kind"], c["value"]
    target = tmp / files[pick % len(files)]
    direct = None  # a file read without digests, by the user-file loaders
    if kind == "missing":
        target.unlink()
    elif kind == "edited":
        data = bytearray(target.read_bytes())
        data[pick % len(data)] ^= 1 + pick % 255
        target.write_bytes(bytes(data))
    elif kind == "digest line":
        sums = tmp / artifacts.DIGESTS
        sums.write_text(sums.read_text() + str(value)[:80] + "\n")
    elif kind in ("zip entry", "net_arch", "oversized"):
        zpath = tmp / f"{name}.zip"
        out = tmp / "user.zip"
        with zipfile.ZipFile(zpath) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
            entries = zin.namelist()
            victim = entries[pick % len(entries)]
            for e in entries:
                blob = zin.read(e)
                if kind == "net_arch" and e == "data":
                    d = json.loads(blob)
                    d["policy_kwargs"]["net_arch"] = [int(10 ** (2 + pick % 4))] * (1 + pick % 3)
                    blob = json.dumps(d).encode()
                elif kind == "zip entry" and e == victim:
                    if pick % 3 == 0:
                        continue  # dropped
                    blob = (
                        json.dumps(value).encode()
                        if pick % 3 == 1
                        else bytes(blob[: len(blob) // 2])
                    )
                if kind == "oversized" and e == "data":
                    with zout.open("data", "w", force_zip64=True) as stream:
                        bound = getattr(artifacts, "MAX_ENTRY_BYTES", 0) + (16 << 20)
                        for _ in range(max(OVERSIZED_BYTES, bound) // (1 << 24)):
                            stream.write(b" " * (1 << 24))
                    continue
                zout.writestr(e, blob)
        direct = out
    elif kind == "npz entry":
        npz = tmp / f"{name}_vecnormalize.npz"
        with np.load(npz) as f:
            d = {k: f[k] for k in f.files}
        key = sorted(d)[pick % len(d)]
        d[key] = np.asarray(value) if not isinstance(value, dict) else np.zeros(3)
        np.savez(tmp / "user.npz", **d)
        direct = tmp / "user.npz"
    changed = kind != "none"
    saved = policies.POLICY_DIR
    policies.POLICY_DIR = tmp
    try:
        if direct is None:
            policy = policies.load(name)
            obs = np.zeros(32, np.float32)
            action = policy(obs)
            fine = bool(np.all(np.isfinite(action)))
            # A change that reached a checked file must have been refused.
            return "accepted" if fine and not changed else "silent nonsense"
        if direct.suffix == ".npz":
            norm = artifacts.load_normalization(direct)
            if norm is None:
                return "accepted"
            z = norm(np.zeros(norm.mean.shape))
            return "accepted" if np.all(np.isfinite(z)) else "silent nonsense"
        obs_space, act_space = spaces_for(rmp_gym_config())
        model = artifacts.load_policy(direct, obs_space, act_space)
        a, _ = model.predict(np.zeros(32, np.float32), deterministic=True)
        return "accepted" if np.all(np.isfinite(a)) else "silent nonsense"
    except MemoryError:
        return "unbounded allocation"
    except (ValueError, TypeError) as e:
        # Names the file (its path or name) it refuses.
        return "clean error" if tmp.name in str(e) or name in str(e) else "silent nonsense"
    except Exception:
        return "internal error"
    finally:
        policies.POLICY_DIR = saved
        shutil.rmtree(tmp, ignore_errors=True)


def rmp_gym_config() -> Any:
    import rmp_gym

    return rmp_gym.EnvConfig()


def _limit_memory(extra: int) -> None:
    import resource

    with open("/proc/self/statm") as f:
        mapped = int(f.read().split()[0]) * resource.getpagesize()
    resource.setrlimit(resource.RLIMIT_AS, (mapped + extra, mapped + extra))


def _warm_up(cls: str) -> None:
    """What the first case of a kind would pay once, paid before any case: every module a
    case imports, and for ``artefacts`` one policy built (SB3's first policy imports
    ``torch._dynamo`` through its optimiser: 13 s of one core here, where no ``.pyc`` is
    written). Without it, a restarted worker whose first case built no policy charged
    that to a later case, whose ``--timeout`` a loaded machine then missed: a hang that was
    an import."""
    import gymnasium  # noqa: F401
    import stable_baselines3  # noqa: F401
    import torch  # noqa: F401

    import rmp_gym
    from rmp_gym.sb3 import RMPVecEnv  # noqa: F401

    if cls == "artefacts":
        rmp_gym.policies.load(ARTEFACT_POLICY)(np.zeros(32, np.float32))


def _worker(cls: str, jobs: Any, results: Any) -> None:
    import warnings

    warnings.simplefilter("ignore")
    _warm_up(cls)  # within the start-up allowance, and before the memory limit
    if cls in LIMITED:
        _limit_memory(LIMITED[cls])
    while (job := jobs.get()) is not None:
        results.put((job[0], run(cls, job[1])))


def audit_class(
    cls: str, cases: list[dict[str, Any]], timeout: float, startup: float = 300.0
) -> Counter[str]:
    ctx = mp.get_context("spawn")
    counts: Counter[str] = Counter()
    i = 0
    while i < len(cases):
        jobs, results = ctx.Queue(), ctx.Queue()
        w = ctx.Process(target=_worker, args=(cls, jobs, results), daemon=True)
        w.start()
        first = True
        while i < len(cases):
            jobs.put((i, cases[i]))
            try:
                # Each worker's first case also waits for its start-up (imports), which
                # a loaded machine makes long: a restarted worker gets it too.
                _, outcome = results.get(timeout=timeout + startup * first)
                first = False
            except queue.Empty:
                counts["crash" if not w.is_alive() else "hang"] += 1
                w.kill()
                i += 1
                break
            counts[outcome] += 1
            i += 1
        else:
            jobs.put(None)
            w.join(10)
    return counts


def _table(rows: list[tuple[str, int, Counter[str]]]) -> list[str]:
    total: Counter[str] = sum((c for *_, c in rows), Counter())
    lines = [
        "| class | cases | " + " | ".join(OUTCOMES) + " |",
        "|" + "---|" * (len(OUTCOMES) + 2),
    ]
    for cls, n, counts in [*rows, ("**all**", sum(n for _, n, _ in rows), total)]:
        lines.append(f"| {cls} | {n} | " + " | ".join(str(counts[o]) for o in OUTCOMES) + " |")
    return lines


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--cases", type=int, default=250, help="cases per class")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timeout", type=float, default=20.0, help="seconds before a case is a hang")
    p.add_argument("--out", default="results/audit.md")
    p.add_argument("--classes", nargs="+", default=CLASSES, choices=CLASSES, help="a subset")
    p.add_argument("--label", default="this tree", help="the build audited, for --json")
    p.add_argument("--json", help="also write this run's counts here (for --before)")
    p.add_argument(
        "--before",
        help="the --json of a run on an earlier build: its table goes under this one's",
    )
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows = []
    t0 = time.perf_counter()
    for cls in CLASSES:
        cases = [case(cls, rng) for _ in range(args.cases)]  # drawn for every class
        if cls not in args.classes:
            continue
        counts = audit_class(cls, cases, args.timeout)
        rows.append((cls, args.cases, counts))
        print(cls, dict(counts), flush=True)
    subset = "" if args.classes == CLASSES else " --classes " + " ".join(map(repr, args.classes))
    command = (
        f"python -m benchmarks.audit --cases {args.cases} --seed {args.seed} "
        f"--timeout {args.timeout:g}{subset}"
    )
    seconds = time.perf_counter() - t0
    again = f" --before {args.before}" if args.before else ""
    lines = [
        "# Bad-input audit",
        "",
        f"`{command}{again}` ({seconds:.0f} s). Outcomes as defined in `benchmarks/audit.py`.",
        "",
        *_table(rows),
    ]
    if args.json:
        record = {
            "label": args.label,
            "command": command,
            "seconds": round(seconds),
            "rows": [{"class": c, "cases": n, "counts": dict(k)} for c, n, k in rows],
        }
        Path(args.json).write_text(json.dumps(record, indent=1) + "\n")
    if args.before:
        before = json.loads(Path(args.before).read_text())
        old = [(r["class"], r["cases"], Counter(r["counts"])) for r in before["rows"]]
        lines += [
            "",
            f"## Before: {before['label']}",
            "",
            "The same audit (the same `benchmarks/audit.py`, seed and cases) run with the "
            f"`rmp_gym` of `{before['label']}` installed: `{before['command']} --label "
            f"{before['label']} --json {args.before}` ({before['seconds']} s). Where that "
            "build lacks an API a case calls, the case counts what the call did there (an "
            "`AttributeError` is an internal error).",
            "",
            *_table(old),
        ]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
