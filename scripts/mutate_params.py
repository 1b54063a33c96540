#!/usr/bin/env python3
"""The mutation runs of issues 14 and 20: N mutated parameter or car files through the release binary.

Makes N (default 1000) parameter files from params/paper.toml, each with a few mutations:
a value scaled by 10^U(-6, 6), a sign flipped, a key deleted or a key duplicated (TOML
refuses a duplicate, so a duplicated key tests that refusal). Runs on each

    steerfeel simulate --system eps --amplitude 4.5 --params F --t-end 1 --out OUT.csv
    steerfeel paper --params F --no-family --json

with a timeout (default 30 s), and summarises: the count of each exit code, aborts (killed
by a signal, or exit 134), runs past the timeout, and any exit 0 whose output holds a
non-finite number (NaN or inf in the CSV or the JSON). The summary is written as text and
JSON (--summary-dir, default target/mutation-run/), with the files behind every abort, timeout
or non-finite output kept beside it (kept/), and every run's exit code and time (runs.json).

    cargo build --release -p steerfeel-cli
    python3 scripts/mutate_params.py --binary target/release/steerfeel [--count 1000] [--seed 1]

With `--input car` (issue 20) the files are mutated car files (`steerfeel params --car`), each run
through `steerfeel feel --manoeuvre parking --car F --json`; with `--commands match` the parameter
files go through `steerfeel match --params F --json --out DIR` instead (`--commands` picks any of
simulate, paper, match, predict for parameter files). With both `paper` and `predict`
(`scaling predict --params F --json`), the summary lists every file where the search found s*
and the prediction had no answer, with the prediction's reason (issue 20: it answers wherever
the search does, or says truthfully why not).

Python 3.11 standard library only. Same seed, same files.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
KEY_LINE = re.compile(r"^(?P<key>[a-z_]+)(?P<eq>\s*=\s*)(?P<value>[-+0-9.eE]+)(?P<rest>.*)$")
NON_FINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)

# Per file, how many mutations, and the kinds with their weights.
MUTATIONS_PER_FILE = (1, 3)
KINDS = (("scale", 6), ("flip", 2), ("delete", 1), ("duplicate", 1))


def key_lines(lines: list[str]) -> list[int]:
    """The indices of the `key = number` lines."""
    return [i for i, line in enumerate(lines) if KEY_LINE.match(line)]


def mutate(lines: list[str], rng: random.Random) -> tuple[list[str], list[str]]:
    """A mutated copy of `lines` and the list of what was done (section.key: change)."""
    lines = list(lines)
    done = []
    kinds = [k for k, _ in KINDS]
    weights = [w for _, w in KINDS]
    for _ in range(rng.randint(*MUTATIONS_PER_FILE)):
        candidates = key_lines(lines)
        if not candidates:
            break
        i = rng.choice(candidates)
        section = next((lines[j].strip() for j in range(i, -1, -1) if lines[j].startswith("[")), "?")
        m = KEY_LINE.match(lines[i])
        key, value = m["key"], float(m["value"])
        kind = rng.choices(kinds, weights)[0]
        if kind == "scale":
            factor = 10.0 ** rng.uniform(-6.0, 6.0)
            new = value * factor
            lines[i] = f"{key}{m['eq']}{new!r}{m['rest']}"
            done.append(f"{section}.{key}: {value!r} x {factor:.3e} = {new!r}")
        elif kind == "flip":
            new = -value
            lines[i] = f"{key}{m['eq']}{new!r}{m['rest']}"
            done.append(f"{section}.{key}: sign flipped to {new!r}")
        elif kind == "delete":
            del lines[i]
            done.append(f"{section}.{key}: deleted")
        else:
            lines.insert(i + 1, lines[i])
            done.append(f"{section}.{key}: duplicated")
    return lines, done


def run(cmd: list[str], timeout: float) -> dict:
    """Runs `cmd` in its own process group; returns exit code, signal, seconds, timed out, output."""
    start = time.monotonic()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True, text=True, errors="replace"
    )
    try:
        out, err = proc.communicate(timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        timed_out = True
    seconds = time.monotonic() - start
    code = proc.returncode
    return {
        "exit": code,
        "signal": -code if code is not None and code < 0 else None,
        "seconds": seconds,
        "timed_out": timed_out,
        "stdout": out,
        "stderr": err,
    }


def non_finite_in(text: str) -> str | None:
    """The first non-finite number in `text`, if any: in a JSON document its NaN/Infinity values
    (not the words inside its strings: a reason may say a state "became NaN"), elsewhere (CSV,
    text) any NaN/inf token."""
    found: list[str] = []
    try:
        json.loads(text, parse_constant=lambda c: found.append(c) or 0.0)
        return found[0] if found else None
    except ValueError:
        pass
    m = NON_FINITE.search(text)
    return m.group(0) if m else None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("--binary", required=True, type=Path, help="the release steerfeel binary")
    ap.add_argument("--count", type=int, default=1000, help="mutated files (default 1000)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the mutations (default 1)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per run (default 30)")
    ap.add_argument("--base", type=Path, default=None, help="the file mutated (default: params/paper.toml, params/car.toml)")
    ap.add_argument("--input", choices=("params", "car"), default="params", help="what is mutated (default params)")
    ap.add_argument("--commands", default=None, help="comma separated: simulate,paper,match,predict (params); feel (car)")
    ap.add_argument(
        "--summary-dir",
        type=Path,
        default=REPO / "target" / "mutation-run",
        help="where the summary goes (default target/mutation-run, which git ignores)",
    )
    args = ap.parse_args()
    binary = args.binary.resolve()
    if not binary.is_file():
        print(f"{binary}: no such binary (cargo build --release -p steerfeel-cli)", file=sys.stderr)
        return 2
    if args.count < 1 or args.timeout <= 0:
        print("--count must be >= 1 and --timeout > 0", file=sys.stderr)
        return 2

    if args.base is None:
        args.base = REPO / "params" / ("car.toml" if args.input == "car" else "paper.toml")
    base = args.base.read_text().splitlines()
    rng = random.Random(args.seed)
    out_dir = args.summary_dir
    kept_dir = out_dir / "kept"
    if kept_dir.exists():
        shutil.rmtree(kept_dir)
    kept_dir.mkdir(parents=True)
    commands = {
        # simulate needs a system and a pulse amplitude: the EPS under T_max = 4.5 N m, the
        # reference pulse of the default set.
        "simulate": lambda f, o: [
            *(str(binary), "simulate", "--system", "eps", "--amplitude", "4.5"),
            *("--params", str(f), "--t-end", "1", "--out", str(o)),
        ],
        "paper": lambda f, o: [str(binary), "paper", "--params", str(f), "--no-family", "--json"],
        "match": lambda f, o: [str(binary), "match", "-q", "--params", str(f), "--json", "--out", str(o) + ".d"],
        "feel": lambda f, o: [str(binary), "feel", "--manoeuvre", "parking", "--car", str(f), "--json"],
        "predict": lambda f, o: [str(binary), "scaling", "predict", "--params", str(f), "--json"],
    }
    default = "feel" if args.input == "car" else "simulate,paper"
    chosen = (args.commands or default).split(",")
    unknown = [c for c in chosen if c not in commands]
    if unknown:
        print(f"--commands: unknown {unknown}; expected some of {sorted(commands)}", file=sys.stderr)
        return 2
    commands = {name: commands[name] for name in chosen}
    exits = {name: Counter() for name in commands}
    aborts, timeouts, lies, records = [], [], [], []
    slowest = {name: (0.0, None) for name in commands}
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="mutate_params.") as tmp:
        tmp = Path(tmp)
        for n in range(args.count):
            lines, done = mutate(base, rng)
            name = f"{args.input}-mutant-{n:04d}.toml"
            params = tmp / name
            header = [f"# mutant {n} of {args.base.name}, seed {args.seed}: " + "; ".join(done)]
            params.write_text("\n".join(header + lines) + "\n")
            record = {"file": name, "mutations": done, "runs": {}}
            for cmd_name, make in commands.items():
                csv_out = tmp / f"{name}.csv"
                if csv_out.exists():
                    csv_out.unlink()
                r = run(make(params, csv_out), args.timeout)
                code = "timeout" if r["timed_out"] else (f"signal {r['signal']}" if r["signal"] else str(r["exit"]))
                exits[cmd_name][code] += 1
                if r["seconds"] > slowest[cmd_name][0] and not r["timed_out"]:
                    slowest[cmd_name] = (r["seconds"], name)
                problem = None
                if r["timed_out"]:
                    timeouts.append((name, cmd_name))
                    problem = "timeout"
                elif r["signal"] or r["exit"] == 134:
                    aborts.append((name, cmd_name, code, r["stderr"][-500:]))
                    problem = "abort"
                elif r["exit"] == 0:
                    output = r["stdout"]
                    if cmd_name == "simulate" and csv_out.exists():
                        output += csv_out.read_text()
                    token = non_finite_in(output)
                    if token:
                        lies.append((name, cmd_name, token))
                        problem = f"non-finite `{token}` in the output"
                record["runs"][cmd_name] = {
                    "exit": code,
                    "seconds": round(r["seconds"], 3),
                    "stderr": r["stderr"].strip().splitlines()[-1][:300] if r["stderr"].strip() else "",
                }
                if problem:
                    shutil.copy(params, kept_dir / name)
                    record["runs"][cmd_name]["problem"] = problem
            records.append(record)
            if (n + 1) % 50 == 0:
                print(f"{n + 1}/{args.count} files, {time.monotonic() - started:.0f} s", file=sys.stderr, flush=True)

    # Issue 20: `scaling predict` answers wherever the search does, or says why not truthfully.
    # The files where `paper` found s* (exit 0) and the prediction had no answer, with its reason.
    unanswered = [
        {"file": r["file"], "mutations": r["mutations"], "predict": r["runs"]["predict"]["stderr"]}
        for r in records
        if "paper" in r["runs"] and "predict" in r["runs"]
        and r["runs"]["paper"]["exit"] == "0" and r["runs"]["predict"]["exit"] != "0"
    ]
    summary = {
        "files": args.count,
        "seed": args.seed,
        "timeout_s": args.timeout,
        "binary": str(binary),
        "input": args.input,
        "commands": {
            name: text
            for name, text in {
                "simulate": "simulate --system eps --amplitude 4.5 --params F --t-end 1 --out F.csv",
                "paper": "paper --params F --no-family --json",
                "match": "match -q --params F --json --out DIR",
                "feel": "feel --manoeuvre parking --car F --json",
                "predict": "scaling predict --params F --json",
            }.items()
            if name in commands
        },
        "exit_codes": {k: dict(sorted(v.items())) for k, v in exits.items()},
        "aborts": [{"file": f, "command": c, "exit": e, "stderr_tail": s} for f, c, e, s in aborts],
        "past_timeout": [{"file": f, "command": c} for f, c in timeouts],
        "non_finite_outputs": [{"file": f, "command": c, "token": t} for f, c, t in lies],
        "slowest_completed": {k: {"seconds": round(s, 3), "file": f} for k, (s, f) in slowest.items()},
        "searched_but_not_predicted": unanswered,
        "wall_seconds": round(time.monotonic() - started, 1),
    }
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out_dir / "runs.json").write_text(json.dumps(records, indent=1) + "\n")
    text = [
        f"mutation run: {args.count} files from {args.base.name}, seed {args.seed}, timeout {args.timeout:g} s",
        f"binary: {binary}",
        "",
    ]
    for cmd_name, counts in exits.items():
        text.append(f"{summary['commands'][cmd_name]}: " + ", ".join(f"exit {k}: {v}" for k, v in sorted(counts.items())))
    text += [
        "",
        f"aborts (signal or exit 134): {len(aborts)}",
        *[f"  {f} {c}: {e}" for f, c, e, _ in aborts],
        f"runs past {args.timeout:g} s: {len(timeouts)}",
        *[f"  {f} {c}" for f, c in timeouts],
        f"exit 0 with a non-finite number in the output: {len(lies)}",
        *[f"  {f} {c}: {t}" for f, c, t in lies],
        "",
        *(
            [f"paper found s* but scaling predict had no answer: {len(unanswered)}"]
            + [f"  {u['file']} ({'; '.join(u['mutations'])}): {u['predict']}" for u in unanswered]
            if "paper" in commands and "predict" in commands
            else []
        ),
        "slowest completed: "
        + ", ".join(f"{k} {s:.2f} s ({f})" for k, (s, f) in slowest.items()),
        f"wall time: {summary['wall_seconds']} s",
        f"files behind every problem: {kept_dir}",
    ]
    (out_dir / "summary.txt").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    return 1 if aborts or timeouts or lies else 0


if __name__ == "__main__":
    sys.exit(main())
