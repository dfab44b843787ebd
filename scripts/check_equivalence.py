#!/usr/bin/env python3
"""Checks that two sdslam builds produce the same outputs (a refactor's proof).

  scripts/check_equivalence.py --old OLD/bin/sdslam --new NEW/bin/sdslam --work DIR
      [--frames 150] [--scenes mandala:0,mandala:1,...,organ:2] [--jobs 2]

For every scene it runs, with both binaries: `simulate`, `run --sequential`, `evaluate`
(of that run), `sft` (and its evaluation), `nrsfm` and `track`, and compares what they
wrote:
  - images, depth, vertices.bin, CSV and TUM files: byte-identical, except the timing
    columns (frames.csv `ms_total`, timing.csv `*_ms`) and the milliseconds in mapping.log;
  - JSON, YAML and PLY files: equal in content once parsed (numbers to a relative 1e-9),
    ignoring timing keys (`*_ms*`, `*_us*`), `command` (it holds the binary's path) and the
    side's name in paths. A key the new
    build adds is listed, not an error; a key it drops or changes is an error.
Exits 0 when everything matches, 1 otherwise (every difference is printed).
Needs python3-yaml (Debian), nothing else.
"""
import argparse
import concurrent.futures
import json
import math
import os
import re
import shutil
import subprocess
import sys

import yaml

TIMING_KEY = re.compile(r"(^|_)(ms|us)($|_)")
IGNORED_KEYS = {"command"}


def run(cmd, log):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    return r.returncode


def load_yaml(path):
    with open(path) as f:
        text = f.read()
    # OpenCV FileStorage files start with "%YAML:1.0", which PyYAML does not accept.
    text = re.sub(r"^%YAML:1\.0\n", "", text)
    text = text.replace("!!opencv-matrix", "")
    return yaml.safe_load(text)


def load_ply(path):
    with open(path) as f:
        lines = f.read().split("\n")
    header, i = [], 0
    while lines[i] != "end_header":
        header.append(lines[i])
        i += 1
    body = [l for l in lines[i + 1:] if l.strip()]
    return {"header": [h for h in header if not h.startswith("comment")],
            "rows": [[float(x) for x in l.split()] for l in body]}


def numbers_equal(a, b, rel=1e-9):
    if isinstance(a, bool) or isinstance(b, bool):
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if math.isnan(a) and math.isnan(b):
            return True
        return a == b or abs(a - b) <= rel * max(abs(a), abs(b))
    return a == b


def compare_tree(a, b, where, diffs, added):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k in IGNORED_KEYS or TIMING_KEY.search(str(k)):
                continue
            if k not in b:
                diffs.append(f"{where}.{k}: missing in the new output")
            else:
                compare_tree(a[k], b[k], f"{where}.{k}", diffs, added)
        for k in b:
            if k not in a:
                added.append(f"{where}.{k}")
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{where}: {len(a)} items against {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            compare_tree(x, y, f"{where}[{i}]", diffs, added)
        return
    if isinstance(a, str) and isinstance(b, str):
        # Paths name the side that wrote them (run_old, run_new): compare them without it;
        # a shipped asset is named by the build's source tree, which differs between the two
        # clones: compare from `assets/` on.
        a, b = (re.sub(r"_(old|new)\b", "_SIDE", x) for x in (a, b))
        a, b = (re.sub(r"^.*/(assets/)", r"\1", x) for x in (a, b))
    if not numbers_equal(a, b):
        diffs.append(f"{where}: {a!r} against {b!r}")


def drop_columns(text, drop):
    lines = text.split("\n")
    if not lines:
        return text
    cols = lines[0].split(",")
    keep = [i for i, c in enumerate(cols) if not drop(c)]
    out = []
    for l in lines:
        if not l:
            out.append(l)
            continue
        parts = l.split(",")
        # The last column may hold free text with no commas (timing.csv's reason).
        out.append(",".join(parts[i] for i in keep if i < len(parts)))
    return "\n".join(out)


def compare_file(pa, pb, rel, diffs, added):
    name = os.path.basename(pa)
    ext = os.path.splitext(name)[1]
    try:
        if ext == ".json":
            with open(pa) as f:
                ja = json.load(f)
            with open(pb) as f:
                jb = json.load(f)
            compare_tree(ja, jb, rel, diffs, added)
        elif ext == ".yaml":
            compare_tree(load_yaml(pa), load_yaml(pb), rel, diffs, added)
        elif ext == ".ply":
            compare_tree(load_ply(pa), load_ply(pb), rel, diffs, added)
        elif name == ".sdslam_manifest":
            # The folder's entries: the new build may write more (listed as added).
            la, lb = (set(open(p).read().split("\n")) - {""} for p in (pa, pb))
            for e in sorted(la - lb):
                diffs.append(f"{rel}: entry {e} missing in the new output")
            for e in sorted(lb - la):
                added.append(f"{rel}: entry {e}")
        elif name in ("frames.csv", "timing.csv", "mapping.log"):
            ta, tb = open(pa).read(), open(pb).read()
            if name == "frames.csv":
                ta, tb = (drop_columns(t, lambda c: c == "ms_total") for t in (ta, tb))
            elif name == "timing.csv":
                ta, tb = (drop_columns(t, lambda c: c.endswith("_ms")) for t in (ta, tb))
            else:
                ta, tb = (re.sub(r"[0-9.]+ ms", "X ms", t) for t in (ta, tb))
            if ta != tb:
                diffs.append(f"{rel}: differs beyond its timing columns")
        else:
            with open(pa, "rb") as f:
                ba = f.read()
            with open(pb, "rb") as f:
                bb = f.read()
            if ba != bb:
                diffs.append(f"{rel}: not byte-identical ({len(ba)} against {len(bb)} bytes)")
    except Exception as e:  # a parse failure is a difference too
        diffs.append(f"{rel}: could not compare ({e})")


def compare_dirs(da, db, label):
    diffs, added = [], []
    files_a, files_b = set(), set()
    for root, _, files in os.walk(da):
        for f in files:
            files_a.add(os.path.relpath(os.path.join(root, f), da))
    for root, _, files in os.walk(db):
        for f in files:
            files_b.add(os.path.relpath(os.path.join(root, f), db))
    for f in sorted(files_a - files_b):
        diffs.append(f"{label}/{f}: missing in the new output")
    for f in sorted(files_b - files_a):
        added.append(f"{label}/{f}")
    for f in sorted(files_a & files_b):
        compare_file(os.path.join(da, f), os.path.join(db, f), f"{label}/{f}", diffs, added)
    return diffs, added


def check_scene(args, scene, level):
    tag = f"{scene}{level}"
    work = os.path.join(args.work, tag)
    if not args.compare_only:
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
    log = os.path.join(work, "commands.log")
    results = []
    failures = []

    def both(name, make_cmd):
        outs = []
        for side, binary in (("old", args.old), ("new", args.new)):
            out = os.path.join(work, f"{name}_{side}")
            if args.compare_only:
                outs.append(out)
                continue
            rc = run(make_cmd(binary, out, side), log)
            if rc != 0:
                failures.append(f"{tag} {name} ({side}): exit {rc}, see {log}")
            outs.append(out)
        if not failures:
            results.append((f"{tag}/{name}", *compare_dirs(outs[0], outs[1], f"{tag}/{name}")))
        return outs

    seq_old, _ = both("sequence", lambda b, o, s: [b, "simulate", "--scene", scene, "--level", str(level),
                                                    "--frames", str(args.frames), "--quiet", "--out", o])
    if failures:
        return results, failures
    seq = seq_old  # every later command reads the same sequence
    both("run", lambda b, o, s: [b, "run", "--sequence", seq, "--sequential", "--quiet", "--out", o])
    if not failures:
        # evaluate writes into the run folder: score copies, so the run comparison above stays clean.
        both("evaluate", lambda b, o, s: (shutil.copytree(os.path.join(work, "run_" + s), o) and None) or
             [b, "evaluate", "--run", o, "--sequence", seq])
    both("sft", lambda b, o, s: [b, "sft", "--sequence", seq, "--noise-px", "0.5", "--quiet", "--out", o])
    both("nrsfm", lambda b, o, s: [b, "nrsfm", "--sequence", seq, "--keyframes", "0,15,30,45,60", "--out", o])
    both("track", lambda b, o, s: [b, "track", "--sequence", seq, "--out", o])
    return results, failures


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--old", required=True, help="the sdslam binary before the change")
    p.add_argument("--new", required=True, help="the sdslam binary after it")
    p.add_argument("--work", required=True, help="scratch folder (replaced)")
    p.add_argument("--frames", type=int, default=150)
    p.add_argument("--scenes", default="mandala:0,mandala:1,mandala:2,mandala:3,mandala:4,organ:2")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--compare-only", action="store_true",
                   help="compare the outputs a previous check left in --work, run nothing")
    args = p.parse_args()
    args.old, args.new, args.work = (os.path.abspath(x) for x in (args.old, args.new, args.work))
    scenes = [(s.split(":")[0], int(s.split(":")[1])) for s in args.scenes.split(",")]
    os.makedirs(args.work, exist_ok=True)
    bad = 0
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(check_scene, args, s, l): (s, l) for s, l in scenes}
        for fut in concurrent.futures.as_completed(futures):
            s, l = futures[fut]
            results, failures = fut.result()
            for f in failures:
                print("FAIL", f)
                bad += 1
            for label, diffs, added in results:
                status = "same" if not diffs else f"{len(diffs)} differences"
                print(f"{label}: {status}" + (f" ({len(added)} added: {', '.join(added[:6])}"
                                               f"{' ...' if len(added) > 6 else ''})" if added else ""))
                for d in diffs[:20]:
                    print("   ", d)
                bad += bool(diffs)
            sys.stdout.flush()
    print("equivalence: " + ("PASSED" if bad == 0 else f"FAILED ({bad} comparisons differ)"))
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
