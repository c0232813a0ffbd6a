"""Campaign archive: finished runs kept in the repository, restored on a new machine.

    python -m pipebench.campaign archive --preset default
    python -m pipebench.campaign restore --preset default [--configfile extra.yaml ...]
    python -m pipebench.campaign stale --preset default [--configfile ...] [--delete]

`archive` copies each run's result.nc, the tail of its monitor.jsonl, the tails of its solver
logs and its Snakemake log line (never the case directory) from
results/runs/{preset}/{key}/{case}/{level}/ to campaign/{preset}/{key}/{case}/{level}/ (key: the
solver, or solver@scheme for a further SPH scheme; stability points:
results/runs/{preset}/stability/{solver}/{point}/{level}/, judged against the point's own config),
with a manifest.json (git commit, config_hash, date, cores, wall time, status) and an index.csv
of all manifests of the preset. `restore` copies back every archived run whose config_hash is
today's (the same config the workflow gets: built-in matrix, configfiles, preset) and lists the
others as stale with the fields that changed; a restored result.nc and its log leave Snakemake
no job for that run, and downstream tables rebuild. A particle-laden run's packing (its run
rule's one input, rule `packing`) is archived with it and restored to results/packings/ (made
anew by YADE, the same particles, where an older archive lacks it), so that the workflow makes
no packing and so reruns no restored run that shares it. `stale` lists the results in results/
that today's config judges stale and, with --delete, removes them so that the workflow runs them
again.
"""

from __future__ import annotations

import argparse
import datetime
import filecmp
import json
import shutil
import sys
from collections import deque
from pathlib import Path

from .config import builtin_config, load_yaml, merge, validate_config
from .provenance import stale_reason
from .tables import copy_atomic, write_csv_atomic
from .result import UnreadableResult, git_commit, read_result, write_text_atomic

MONITOR_LINES = 20  # last monitor records: the run's final state and how it got there
LOG_LINES = 200  # solver log tail: the end of the run and any error
RESULT = "result.nc"
MANIFEST = "manifest.json"
INDEX_COLUMNS = ["path", "solver", "scheme", "case", "level", "status", "config_hash",
                 "git_commit", "date", "cores", "wall_s", "reason"]
PACKING = Path("packing") / "packing.nc"  # a particle-laden run's packing, beside its case
PACKING_NAME = "packing.nc"  # its archived copy
STABILITY = "stability"  # the folder of the stability points' runs (workflows/stability.smk)


def tail(path, n):
    with open(path, errors="replace") as fh:
        return "".join(deque(fh, maxlen=n))


def run_dirs(root):
    """{key}/{case}/{level} and stability/{solver}/{point}/{level} folders under root that
    hold a result.nc, sorted."""
    root = Path(root)
    figure = [p.parent for p in root.glob(f"*/*/*/{RESULT}") if p.parent.parent.parent.name != STABILITY]
    return sorted(figure + [p.parent for p in root.glob(f"{STABILITY}/*/*/*/{RESULT}")])


def run_config(config, rel):
    """(config the run at `rel` is judged against, why none): today's, or for a stability
    point the point's own (its case under the point's name, its settings)."""
    parts = Path(rel).parts
    if parts[0] != STABILITY:
        return config, ""
    from .config import stability_config, stability_points

    if parts[2] not in stability_points(config):
        return None, f"stability point {parts[2]!r} is no longer in preset {config['preset']!r}"
    return stability_config(config, parts[2])[0], ""


def rule_log(results, preset, rel):
    """The Snakemake rule's log of a run (workflows/*.smk `log:`), a declared output."""
    return Path(results) / "logs" / "runs" / preset / f"{rel}.log"


def archive(preset, results="results", campaign="campaign", unreadable=None, unchanged=None):
    """Copy every finished run of the preset into the campaign; returns the manifests. A run
    whose result.nc is unreadable is not archived (its archived copy, if any, stays): appended
    to unreadable as (run, reason). A run whose result.nc is byte for byte the archived one (put
    back by restore, or archived before and not rerun since) is left as archived (appended to
    unchanged): archiving it again would only replace its commit, and a restored run's logs and
    date with the restore's."""
    source = Path(results) / "runs" / preset
    dest_root = Path(campaign) / preset
    commit = git_commit()
    manifests = []
    for run in run_dirs(source):
        rel = run.relative_to(source)
        dest = dest_root / rel
        if archived_unchanged(run, dest):
            if unchanged is not None:
                unchanged.append(str(rel))
            continue
        try:
            a = read_result(run / RESULT).attrs
        except UnreadableResult as exc:
            if unreadable is not None:
                unreadable.append((str(rel), str(exc)))
            continue
        # a rerun replaces the archived run as a whole: no log, packing or monitor tail of the
        # earlier run is left beside the new result
        for old in (dest / "logs", dest / "run.log", dest / PACKING_NAME, dest / "monitor_tail.jsonl"):
            if old.is_dir():
                shutil.rmtree(old)
            elif old.exists():
                old.unlink()
        copy_atomic(run / RESULT, dest / RESULT)
        if (run / "monitor.jsonl").exists():
            write_text_atomic(tail(run / "monitor.jsonl", MONITOR_LINES),
                              dest / "monitor_tail.jsonl")
        logs = sorted(p for p in run.iterdir() if p.is_file() and
                      (p.suffix == ".log" or p.name.startswith("log.")))
        for log in logs:
            write_text_atomic(tail(log, LOG_LINES), dest / "logs" / f"{log.name}.tail")
        if rule_log(results, preset, rel).exists():
            copy_atomic(rule_log(results, preset, rel), dest / "run.log")
        if (run / PACKING).exists():
            copy_atomic(run / PACKING, dest / PACKING_NAME)
        manifest = {
            "path": str(rel), "preset": preset, "solver": a["solver"], "scheme": a.get("scheme", ""),
            "run_key": a.get("run_key", a["solver"]), "case": a["case"], "level": a["level"],
            "status": a["status"], "reason": a["reason"], "config_hash": a["config_hash"],
            "git_commit": a["git_commit"], "archived_at_commit": commit,
            "date": datetime.datetime.fromtimestamp((run / RESULT).stat().st_mtime,
                                                    datetime.timezone.utc).isoformat(timespec="seconds"),
            "cores": a["cores"], "wall_s": a["wall_s"], "logs": [p.name for p in logs],
        }
        write_text_atomic(json.dumps(manifest, indent=1, default=str) + "\n", dest / MANIFEST)
        manifests.append(manifest)
    write_index(dest_root)
    return manifests


def archived_unchanged(run, dest):
    """Whether run's result.nc, and its packing where it keeps one, are byte for byte the ones
    archived at dest."""
    def same(mine, kept):
        return kept.exists() and filecmp.cmp(mine, kept, shallow=False)
    return same(run / RESULT, dest / RESULT) and (not (run / PACKING).exists() or same(run / PACKING, dest / PACKING_NAME))


def write_index(dest_root):
    """index.csv: one row per archived run of the preset (old and new sittings alike)."""
    rows = [json.loads(p.read_text()) for p in sorted(Path(dest_root).rglob(MANIFEST))]
    for row in rows:
        row.setdefault("path", f"{row.get('run_key', row['solver'])}/{row['case']}/{row['level']}")
    if not rows:
        return
    write_csv_atomic(rows, Path(dest_root) / "index.csv", INDEX_COLUMNS)


def workflow_config(preset, configfiles=()):
    """The config the Snakefile builds: built-in matrix, then each configfile, then the preset."""
    config = builtin_config()
    for path in configfiles:
        config = merge(config, load_yaml(path))
    config["preset"] = preset
    return validate_config(config)


def restore(preset, config, results="results", campaign="campaign", force=False):
    """Copy archived runs that are current by today's config (pipebench.provenance) into
    results/runs/; returns (restored, kept, stale): kept are runs already present with the same
    hash or current themselves (left alone unless force), stale are (run, reason) not restored."""
    source = Path(campaign) / preset
    dest_root = Path(results) / "runs" / preset
    restored, kept, stale = [], [], []
    for run in run_dirs(source):
        rel = run.relative_to(source)
        judged, reason = run_config(config, rel)
        try:
            archived = read_result(run / RESULT).attrs
        except UnreadableResult as exc:  # never copied over a run: listed like a stale one
            stale.append((str(rel), str(exc)))
            continue
        reason = reason or stale_reason(judged, archived)
        if reason:
            stale.append((str(rel), reason))
            continue
        dest = dest_root / rel
        if (dest / RESULT).exists() and not force and present_current(judged, dest / RESULT, archived):
            kept.append(str(rel))
            continue
        for path in sorted(p for p in run.rglob("*") if p.is_file() and p.name != RESULT):
            name = "restored_from.json" if path.name == MANIFEST else path.relative_to(run)
            if path.name != "run.log":
                copy_atomic(path, dest / "archived" / name)
        if (run / "run.log").exists():
            copy_atomic(run / "run.log", rule_log(results, preset, rel))
        else:
            write_text_atomic(f"{rel}: restored from {run}\n", rule_log(results, preset, rel))
        restore_packing(judged, rel, run, results)
        copy_atomic(run / RESULT, dest / RESULT)  # last: its presence means the run is complete
        restored.append(str(rel))
    return restored, kept, stale


def restore_packing(judged, rel, archived, results):
    """The packing file a restored run takes as input, where it is missing: the archived copy,
    or made by the YADE room from the run's numbers (seeded: the same particles)."""
    from .pipeline import packing_path, run_packing

    parts = Path(rel).parts
    key, case, level = parts[1:] if parts[0] == STABILITY else parts
    packing = run_packing(judged, key, case, level)
    if packing is None:
        return
    path = Path(packing_path(judged["preset"], packing, results))
    if path.exists():
        return
    if (archived / PACKING_NAME).exists():
        copy_atomic(archived / PACKING_NAME, path)
        return
    from solver_adapters.yade.packing import make

    if make(packing, path, path.with_suffix("")).attrs["status"] != "ok":
        path.unlink()  # the workflow's own packing job then makes it, and says why it fails


def present_current(config, path, archived):
    """Whether a result already in results/ is to be kept: readable, and the archived run's hash or
    current by today's config (it may differ from the archived one in run-only settings only);
    an unreadable or stale one is restored over."""
    try:
        attrs = read_result(path).attrs
    except UnreadableResult:
        return False
    return attrs["config_hash"] == archived["config_hash"] or stale_reason(config, attrs) == ""


def present_stale(preset, config, results="results", delete=False):
    """(run, reason) for every result in results/runs/{preset}/ that today's config judges stale
    (pipebench.provenance), unreadable ones among them; with delete, their result.nc is removed
    so that the workflow runs them again (Snakemake has no record that would: a restored result,
    or a raised budget, which is no rerun trigger). Case directories and logs stay."""
    root = Path(results) / "runs" / preset
    found = []
    for run in run_dirs(root):
        rel = run.relative_to(root)
        judged, reason = run_config(config, rel)
        if not reason:
            try:
                reason = stale_reason(judged, read_result(run / RESULT).attrs)
            except UnreadableResult as exc:
                reason = str(exc)
        if reason:
            found.append((str(rel), reason))
            if delete:
                (run / RESULT).unlink()
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m pipebench.campaign", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("action", choices=("archive", "restore", "stale"))
    parser.add_argument("--preset", default="default")
    parser.add_argument("--results", default="results")
    parser.add_argument("--campaign", default="campaign")
    parser.add_argument("--configfile", nargs="*", default=[],
                        help="restore: the same --configfile files the workflow is given")
    parser.add_argument("--force", action="store_true",
                        help="restore: overwrite runs already present with the same hash")
    parser.add_argument("--delete", action="store_true",
                        help="stale: remove the stale results' result.nc, so that the workflow runs them again")
    args = parser.parse_args(argv)
    if args.action == "archive":
        unreadable, unchanged = [], []
        manifests = archive(args.preset, args.results, args.campaign, unreadable, unchanged)
        size = sum(p.stat().st_size for p in (Path(args.campaign) / args.preset).rglob("*")
                   if p.is_file())
        print(f"archived {len(manifests)} runs of preset {args.preset!r} into "
              f"{Path(args.campaign) / args.preset} ({size / 1e6:.2f} MB in all), "
              f"{len(unreadable)} unreadable (not archived), {len(unchanged)} already archived and unchanged "
              f"(left as archived)")
        for rel, reason in unreadable:
            print(f"not archived {rel}: {reason}")
        return 0
    config = workflow_config(args.preset, args.configfile)
    if args.action == "stale":
        found = present_stale(args.preset, config, args.results, args.delete)
        print(f"{len(found)} stale results in {Path(args.results) / 'runs' / args.preset}"
              + (" (result.nc removed)" if args.delete and found else ""))
        for rel, reason in found:
            print(f"stale {rel}: {reason}")
        return 0
    restored, kept, stale = restore(args.preset, config, args.results, args.campaign, args.force)
    print(f"restored {len(restored)} runs of preset {args.preset!r}, {len(kept)} already present, "
          f"{len(stale)} stale (not restored)")
    for rel, reason in stale:
        print(f"stale {rel}: {reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
