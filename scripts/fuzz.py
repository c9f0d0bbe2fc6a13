#!/usr/bin/env python3
"""Fuzzes the targets of fuzz/entries.rs (every parser a user's input reaches) for a given time
each, then merges what each found into its committed seeds and prints a Markdown table of the
runs: executions, executions per second, crashes, timeouts, out-of-memory runs, the seeds kept.
Exits 1 when a run crashed, timed out or ran out of memory (its input is in fuzz/artifacts/).

A target's seeds are one file, fuzz/seeds/<target>.seeds: its inputs one after another, each a
little-endian u32 length and the bytes (libFuzzer's merge of the working corpus, the smallest
inputs first, at most SEED_BYTES), replayed by `cargo test`
(crates/ihos-cli/tests/it/fuzz_seeds.rs). The working corpus (fuzz/corpus/<target>/, not
committed) grows across runs; each run starts from it, the seeds and the repository's own
inputs (tests/data, the malformed corpus, examples/). Built with `cargo +nightly fuzz`
(`cargo install cargo-fuzz`), without a sanitizer (the parsers hold no unsafe code) and with
debug assertions (an overflow panics). Each run: at most 10 s an input, 2 GB of memory.

Usage: scripts/fuzz.py [--seconds S] [--jobs J] [--merge-only] [TARGET...]
       (default: 60 s, every target)
"""

import argparse
import datetime
import fcntl
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
FUZZ = ROOT / "fuzz"
DATA = ROOT / "tests" / "data"
MALFORMED = DATA / "malformed"

# The committed seeds of a target are its merged corpus up to this many bytes (smallest inputs
# first: libFuzzer's merge keeps the smallest input for each feature).
SEED_BYTES = 1 << 20
# The longest input a run makes, per target (the readers' fixtures are larger than libFuzzer's
# default of 4 KB).
MAX_LEN = {"vtu": 65536, "pyfr": 65536, "gmsh": 16384, "mfem": 8192}
TARGETS = ["vtu", "collection", "mfem", "pyfr", "gmsh", "scene", "script", "probe"]


def initial_inputs(target):
    """The repository's own inputs for `target`, as the bytes its entry takes."""
    files = lambda pattern, *dirs: [p for d in dirs for p in sorted(d.glob(pattern))]
    if target == "vtu":
        return [p.read_bytes() for p in files("*.vtu", DATA, MALFORMED)]
    if target == "collection":
        return [b"\0" + p.read_bytes() for p in files("*.pvd", DATA)] + [
            b"\1" + p.read_bytes() for p in files("**/*.pvtu", DATA)
        ]
    if target == "mfem":
        out = []
        for mesh in files("*.mesh", DATA) + files("*.mfem", MALFORMED):
            gf = mesh.with_suffix(".gf")
            out.append(mesh.read_bytes() + b"\0" + (gf.read_bytes() if gf.exists() else b""))
        return out
    if target == "pyfr":
        return [b"\0" + p.read_bytes() for p in files("**/*.pyfrs", DATA)] + [
            b"\1" + p.read_bytes() for p in files("**/*.pyfrm", DATA)
        ]
    if target == "gmsh":
        return [p.read_bytes() for p in files("**/*.msh", DATA)]
    if target == "scene":
        isos = [b"", b"\x000.5", b"\x00-1, 2e3 0.25", b"\x00nan", b"\x00" + b" 1" * 300]
        return [p.read_bytes() + i for p in files("*.toml", ROOT / "examples" / "scenes") for i in isos]
    if target == "script":
        return [p.read_bytes() for p in files("*.txt", ROOT / "examples" / "view")]
    if target == "probe":
        return [p.read_bytes() for p in files("*.csv", DATA)]
    raise SystemExit(f"no target {target}")


def read_seeds(path):
    """The inputs of a .seeds file (none where it does not exist)."""
    data = path.read_bytes() if path.exists() else b""
    out, at = [], 0
    while at < len(data):
        n = struct.unpack_from("<I", data, at)[0]
        out.append(data[at + 4:at + 4 + n])
        at += 4 + n
    return out


def write_seeds(path, inputs):
    path.write_bytes(b"".join(struct.pack("<I", len(x)) + x for x in inputs))


def cargo_fuzz(*args, **kw):
    cmd = ["cargo", "+nightly", "fuzz", *args]
    return subprocess.run(cmd, cwd=FUZZ, text=True, **kw)


def fuzz(target, seconds, jobs, merge_only=False):
    corpus, seeds = FUZZ / "corpus" / target, FUZZ / "seeds" / f"{target}.seeds"
    corpus.mkdir(parents=True, exist_ok=True)
    # One run of a target at a time: two merges of one corpus at once keep a fraction of it.
    lock = open(FUZZ / "corpus" / f"{target}.lock", "w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise SystemExit(f"{target}: another scripts/fuzz.py run of this target is under way")
    seeds.parent.mkdir(parents=True, exist_ok=True)
    artifacts = FUZZ / "artifacts" / target
    artifacts.mkdir(parents=True, exist_ok=True)
    before = set(artifacts.iterdir())
    flags = ["-s", "none", "-a"]
    max_len = f"-max_len={MAX_LEN.get(target, 4096)}"
    with tempfile.TemporaryDirectory() as tmp:
        start = pathlib.Path(tmp) / "start"
        start.mkdir()
        for k, data in enumerate(read_seeds(seeds) + initial_inputs(target)):
            (start / f"input-{k:04}").write_bytes(data)
        options = [f"-max_total_time={seconds}", "-timeout=10", "-rss_limit_mb=2048", max_len,
                   "-print_final_stats=1"]
        if jobs > 1:
            options += [f"-fork={jobs}"]
        if merge_only:
            run = subprocess.CompletedProcess([], 0, "", "")
        else:
            run = cargo_fuzz("run", *flags, target, str(corpus), str(start), "--", *options,
                             capture_output=True)
        log = run.stderr
        execs = sum(int(n) for n in re.findall(r"stat::number_of_executed_units:\s*(\d+)", log))
        if execs == 0:  # fork mode reports on its status lines only
            found = re.findall(r"#(\d+)\s.*exec/s", log)
            execs = int(found[-1]) if found else 0
        merged = pathlib.Path(tmp) / "merged"
        merged.mkdir()
        cargo_fuzz("run", *flags, target, str(merged), str(corpus), str(start), "--", "-merge=1",
                   max_len, capture_output=True)
        found = sorted(merged.iterdir(), key=lambda p: (p.stat().st_size, p.name))
        kept, total = [], 0
        for p in found:
            if total + p.stat().st_size > SEED_BYTES and kept:
                break
            total += p.stat().st_size
            kept.append(p.read_bytes())
        write_seeds(seeds, kept)
    new = sorted(set(artifacts.iterdir()) - before)
    kinds = {k: sum(1 for p in new if p.name.startswith(k)) for k in ("crash", "timeout", "oom")}
    if run.returncode != 0 and not new:
        sys.stderr.write(log[-4000:])
        kinds["crash"] += 1
    return {"target": target, "seconds": seconds, "execs": execs, "kinds": kinds,
            "seeds": len(kept), "seed_kb": total / 1024, "merged": len(found), "new": new}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=int, default=60, help="time per target (default 60)")
    ap.add_argument("--jobs", type=int, default=1, help="processes per target (default 1)")
    ap.add_argument("--merge-only", action="store_true",
                    help="no fuzzing: merge the working corpus into the seeds again")
    ap.add_argument("targets", nargs="*", default=TARGETS)
    args = ap.parse_args()
    for t in args.targets:
        if t not in TARGETS:
            raise SystemExit(f"no target {t} (targets: {', '.join(TARGETS)})")
    if cargo_fuzz("build", "-s", "none", "-a").returncode != 0:
        raise SystemExit("cargo +nightly fuzz build failed (is cargo-fuzz installed?)")
    rows = [fuzz(t, args.seconds, args.jobs, args.merge_only) for t in args.targets]
    print(f"{datetime.date.today()}, {args.seconds} s a target, {args.jobs} process(es)\n")
    print("| target | executions | per second | crashes | timeouts | out of memory | seeds kept (of merged) |")
    print("|---|---|---|---|---|---|---|")
    bad = False
    for r in rows:
        k = r["kinds"]
        bad |= any(k.values())
        print(f"| {r['target']} | {r['execs']:,} | {r['execs'] / r['seconds']:,.0f} | {k['crash']} | "
              f"{k['timeout']} | {k['oom']} | {r['seeds']} of {r['merged']}, {r['seed_kb']:.0f} KB |")
        for p in r["new"]:
            print(f"  {r['target']}: {p.relative_to(ROOT)}", file=sys.stderr)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
