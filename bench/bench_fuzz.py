"""Fuzz the CLI at scale: hostile command lines over every command and option, corrupted files
of every kind the tool reads, the second campaign's families (tests/fuzz_hardening.py:
tampered shards, special-file outputs, scheduler peers, large inputs, a full disk, stdout
faults, odd Unicode) and the third's (tests/fuzz_trust.py: the GUI over HTTP, recording paths,
shard values, store keys, argument files of every command).  Prints "N tried, M failed" per class, and what failed: tracebacks, exit
codes other than 0 and 2, signals, hangs over 20 s, multi-line errors, stores changed by a
rejected command, files written outside --out, special files replaced, bad names accepted.

    .venv/bin/python bench/bench_fuzz.py                     # 10,000 command lines, 1,000 files per kind, 100 per family
    .venv/bin/python bench/bench_fuzz.py --cli 500 --files 30   # a quick look
    .venv/bin/python bench/bench_fuzz.py --cli 0 --files 0 --family-cases 50   # only the families

Cases run in worker processes (in-process CLI invocations through typer's runner, fast), and a
share of them (--subprocess-share) as real `python -m breakfast_cli` processes; a worker killed
by a signal is restarted after the case it died on, which is counted as a signal.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


# The cases run as the invoking user, root here: a command the fuzz rightly accepts writes where
# it is told.  The generator aims writes only inside the sandbox (fuzz_cases.assert_sandboxed checks
# every command line), and the run ends by comparing what lies outside it (outside_fingerprint).
# Dropping to nobody is not possible on this machine: the Python in use lives under /root (0700).


def outside_fingerprint() -> dict:
    """What a stray write outside the sandbox would change: the listings of /, /etc, /root and this
    repository, and /etc/passwd."""
    out = {}
    for d in ("/", "/etc", "/root", str(HERE.parent)):  # not /work: other sessions add worktrees there
        try:
            out[d] = sorted(os.listdir(d))
        except OSError:
            out[d] = None
    out["/etc/passwd"] = Path("/etc/passwd").read_bytes() if Path("/etc/passwd").exists() else None
    return out


def worker(cases_path: Path, results_path: Path, template: Path, work: Path, share: float) -> None:
    import fuzz_cases as fc

    files = json.loads((template / "files.json").read_text())
    files = {k: Path(v) for k, v in files.items()}
    cases = json.loads(cases_path.read_text())
    done = 0
    if results_path.exists():
        done = sum(1 for _ in results_path.open())
    with results_path.open("a") as out:
        for case in cases[done:]:
            out.write(json.dumps({"started": case["id"]}) + "\n")  # so a signal is pinned on its case
            out.flush()
            if case["type"] == "cli":
                o = fc.run_cli_case(random.Random(case["seed"]), files, work, share)
            elif case["type"] == "family":
                import fuzz_hardening as fh

                o = fh.run_family_case(case["family"], case["seed"], files, work)
            else:
                o = fc.run_file_case(case["kind"], case["recipe"], case["seed"], files, work, share)
            out.write(json.dumps({"id": case["id"], "class": case["class"], "exit": o.exit_code,
                                  "seconds": round(o.seconds, 3),
                                  "cpu": None if o.cpu is None else round(o.cpu, 3), "failures": o.failures, "args": o.args[:40],
                                  "stderr": o.stderr[:300]}) + "\n")
            out.flush()


def read_results(path: Path) -> tuple[list[dict], int | None]:
    """Finished cases, and the id of a case that started but never finished (the worker died)."""
    done, started = [], None
    if not path.exists():
        return done, None
    for line in path.open():
        rec = json.loads(line)
        if "started" in rec:
            started = rec["started"]
        else:
            done.append(rec)
            started = None
    return done, started


def run_shard(shard: int, cases: list[dict], template: Path, root: Path, share: float) -> list[dict]:
    """Run one shard in a worker process, restarting it past any case that killed it."""
    cases_path, results_path = root / f"cases-{shard}.json", root / f"results-{shard}.jsonl"
    work = root / f"work-{shard}"
    work.mkdir(exist_ok=True)
    remaining = list(cases)
    results: list[dict] = []
    while remaining:
        cases_path.write_text(json.dumps(remaining))
        results_path.write_text("")
        proc = subprocess.run([sys.executable, __file__, "--worker", str(cases_path), str(results_path), str(template),
                               str(work), str(share)], capture_output=True, text=True)
        done, died_on = read_results(results_path)
        results += done
        finished = {r["id"] for r in done}
        if proc.returncode == 0 and died_on is None:
            break
        if died_on is None:  # died between cases (should not happen): report and stop this shard
            results.append({"id": -1, "class": "worker", "exit": proc.returncode, "seconds": 0,
                            "failures": [f"worker exit {proc.returncode}"], "args": [], "stderr": proc.stderr[-300:]})
            break
        case = next(c for c in remaining if c["id"] == died_on)
        results.append({"id": died_on, "class": case["class"], "exit": proc.returncode, "seconds": 0,
                        "failures": [f"signal:{-proc.returncode}" if proc.returncode < 0 else f"worker died:{proc.returncode}"],
                        "args": [json.dumps(case)], "stderr": proc.stderr[-300:]})
        finished.add(died_on)
        remaining = [c for c in remaining if c["id"] not in finished]
    return results


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(Path(sys.argv[2]), Path(sys.argv[3]), Path(sys.argv[4]), Path(sys.argv[5]), float(sys.argv[6]))
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", type=int, default=10_000, help="hostile command lines")
    ap.add_argument("--files", type=int, default=1_000, help="corrupted files per file kind")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--subprocess-share", type=float, default=0.03, help="share of cases run as real processes")
    ap.add_argument("--kinds", default=None, help="comma-separated file kinds (default: all)")
    ap.add_argument("--family-cases", type=int, default=100,
                    help="cases per family of the second and third campaigns (merge tampering, special-file outputs, "
                         "scheduler peers, large inputs, disk full, stdout faults, odd unicode; gui http, recording "
                         "paths, shard values, store keys, argument files)")
    ap.add_argument("--families", default=None, help="comma-separated families (default: all)")
    args = ap.parse_args()

    import fuzz_cases as fc

    rng = random.Random(args.seed)
    cases = [{"type": "cli", "class": "command lines", "seed": rng.randrange(2**63)} for _ in range(args.cli)]
    kinds = args.kinds.split(",") if args.kinds else list(fc.FILE_KINDS)
    for kind in kinds:
        for i in range(args.files):
            cases.append({"type": "file", "class": f"file: {kind}", "kind": kind,
                          "recipe": fc.RECIPES[i % len(fc.RECIPES)], "seed": rng.randrange(2**63)})
    import fuzz_hardening as fh

    families = args.families.split(",") if args.families else list(fh.FAMILIES)
    skipped = []
    if "disk full" in families and not fh.can_mount():
        families.remove("disk full")
        skipped.append("disk full (mounting a tmpfs needs root on Linux)")
    for family in families:
        for _ in range(args.family_cases):
            cases.append({"type": "family", "class": family, "family": family, "seed": rng.randrange(2**63)})
    for i, c in enumerate(cases):
        c["id"] = i
    random.Random(args.seed + 1).shuffle(cases)  # spread slow kinds over the shards

    t0 = time.time()
    before = outside_fingerprint()
    with tempfile.TemporaryDirectory(prefix="bench-fuzz-") as tmp:
        root = Path(tmp)
        template = root / "template"
        files = fh.build_extras(template, fc.build_template(template))
        (template / "files.json").write_text(json.dumps({k: str(v) for k, v in files.items()}))
        from concurrent.futures import ThreadPoolExecutor

        shards = [cases[i::args.workers] for i in range(args.workers)]
        with ThreadPoolExecutor(args.workers) as pool:
            parts = list(pool.map(lambda s: run_shard(s[0], s[1], template, root, args.subprocess_share),
                                  enumerate(shards)))
    results = [r for part in parts for r in part]
    wall = time.time() - t0
    changed_outside = [k for k, v in outside_fingerprint().items() if before.get(k) != v]

    by_class: dict[str, list[dict]] = collections.defaultdict(list)
    for r in results:
        by_class[r["class"]].append(r)
    print(f"bench_fuzz: {len(results)} cases in {wall:.0f} s on {args.workers} workers "
          f"(seed {args.seed}, {args.subprocess_share:.0%} as real processes, hang limit {fc.HANG_S:.0f} s; the "
          f"families: {fh.WALL_S:.0f} s blocked or {fh.CPU_S:.0f} CPU s)\n")
    print(f"{'class':<22} {'tried':>7} {'failed':>7}   exit 0 / 2   slowest (wall, CPU)   failures")
    total_failed = 0
    for cls in sorted(by_class, key=lambda c: (not c.startswith("command"), c)):
        rs = by_class[cls]
        failed = [r for r in rs if r["failures"]]
        total_failed += len(failed)
        kinds = collections.Counter(f.split(":")[0] for r in failed for f in r["failures"])
        codes = collections.Counter(r["exit"] for r in rs)
        slow = max(r["seconds"] for r in rs)
        cpus = [r["cpu"] for r in rs if r.get("cpu") is not None]
        cpu = f"{max(cpus):>5.1f} s" if cpus else "    - "
        print(f"{cls:<22} {len(rs):>7} {len(failed):>7}   {codes.get(0, 0):>5} / {codes.get(2, 0):<5} {slow:>6.1f} s {cpu}   "
              f"{dict(kinds) if kinds else '-'}")
    print(f"\n{len(results)} tried, {total_failed} failed")
    for what in skipped:
        print(f"  skipped: {what}")
    print(f"  changed outside the sandbox (/, /etc, /root, repository listings, /etc/passwd): {changed_outside or 'nothing'}")
    counts = collections.Counter(f.split(":")[0] for r in results for f in r["failures"])
    for what in ("traceback", "exit", "signal", "hang", "slow", "multi-line error", "store changed by a rejected command",
                 "wrote outside --out", "a refused merge wrote --out", "replaced", "accepted"):
        print(f"  {what}: {counts.get(what, 0)}")
    for r in [r for r in results if r["failures"]][:15]:
        print(f"  FAILED {r['failures']} exit={r['exit']}: {' '.join(map(str, r['args']))[:200]}\n     {r['stderr'][:200]}")


if __name__ == "__main__":
    main()
