#!/usr/bin/env python3
"""The summary of a tools/scripts/stress series: DIR/table.md (one row per run) and DIR/summary.json.

Each run k has DIR/run_k/outcome (the mission's outcome: done, timed out, ...) and, when
its flight report ran, DIR/run_k/summary.json. Written through json, so it is valid JSON
whatever a run left behind.

usage: stress_summary.py DIR RUNS [--load TEXT] [--realtime]
       stress_summary.py --line DIR/run_k   (one run's line, for the progress log)
"""
import argparse
import json
import pathlib
import sys

COLUMNS = ("| run | mission | arrived | tracking error max (m) | reference jump max (m) | "
           "exact min clearance (m) | replan p50 / p99 / max (ms) | fallbacks | "
           "vehicle holding (s) | end-game: arrival / settle delay (s), from plan (m), "
           "sink (m), heading off (deg) |")
END_GAME = ("arrival_delay_s", "settle_delay_s", "max_distance_at_equal_times_m", "max_sink_m",
            "max_heading_deviation_deg")


def read_run(directory, run):
    """The run's record for summary.json: its outcome and its flight summary's fields."""
    outcome_file = directory / "outcome"
    outcome = outcome_file.read_text().strip() if outcome_file.exists() else "not run"
    record = {"run": run, "mission": outcome, "arrived": False}
    try:
        flight = json.loads((directory / "summary.json").read_text())
    except (OSError, ValueError):
        return record, None
    replan = flight.get("replan_ms") or {}
    jump = flight.get("reference_jump_m") or {}
    record.update({
        "arrived": flight.get("arrived") is True,
        "holding_s": flight.get("holding_s"),
        "tracking_error_max_m": flight.get("tracking_error_max_m"),
        "reference_jump_max_m": jump.get("max"),
        "min_clearance_m": flight.get("min_clearance"),
        "replan_ms": {key: replan.get(key) for key in ("p50", "p99", "max")},
        "fallbacks": flight.get("fallback_plans"),
        "end_game": {key: (flight.get("end_game") or {}).get(key) for key in END_GAME},
    })
    return record, flight


def text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.3f}"
    return "null" if value is None else str(value)


def table_row(record, flight):
    if flight is None:
        return f"| {record['run']} | {record['mission']} | no summary | | | | | | | |"
    r = record["replan_ms"]
    e = record["end_game"]
    cells = (record["run"], record["mission"], record["arrived"], record["tracking_error_max_m"],
             record["reference_jump_max_m"], record["min_clearance_m"],
             f"{text(r['p50'])} / {text(r['p99'])} / {text(r['max'])}", record["fallbacks"],
             record["holding_s"], " / ".join(text(e[key]) for key in END_GAME))
    return "| " + " | ".join(text(c) if not isinstance(c, str) else c for c in cells) + " |"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("directory", type=pathlib.Path)
    parser.add_argument("runs", type=int, nargs="?")
    parser.add_argument("--load", default="")
    parser.add_argument("--realtime", action="store_true")
    parser.add_argument("--line", action="store_true")
    args = parser.parse_args()
    if args.line:
        run = int(args.directory.name.rsplit("_", 1)[-1])
        record, flight = read_run(args.directory, run)
        if flight is None:
            print(f"stress run {run}: {record['mission']}, no summary")
        else:
            r = record["replan_ms"]
            print(f"stress run {run}: {record['mission']}, arrived {text(record['arrived'])}, "
                  f"holding {text(record['holding_s'])} s, tracking "
                  f"{text(record['tracking_error_max_m'])} m, reference jump "
                  f"{text(record['reference_jump_max_m'])} m, clearance "
                  f"{text(record['min_clearance_m'])} m, replan p50 {text(r['p50'])} p99 "
                  f"{text(r['p99'])} max {text(r['max'])} ms, fallbacks "
                  f"{text(record['fallbacks'])}")
        return 0
    if args.runs is None:
        parser.error("RUNS is needed")
    rows, flights = [], []
    for run in range(1, args.runs + 1):
        record, flight = read_run(args.directory / f"run_{run}", run)
        flights.append(record)
        rows.append(table_row(record, flight))
    summary = {
        "runs": args.runs,
        "load": args.load,
        "realtime_options": args.realtime,
        "arrived": sum(1 for f in flights if f["arrived"]),
        "missions_done": sum(1 for f in flights if f["mission"] == "done"),
        "flights": flights,
    }
    (args.directory / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    table = "\n".join([COLUMNS, "|---|---|---|---|---|---|---|---|---|---|"] + rows) + "\n"
    (args.directory / "table.md").write_text(table)
    sys.stdout.write(table)
    print(f"tools/scripts/stress: {summary['arrived']} of {args.runs} arrived, {summary['missions_done']} "
          f"missions done (arrived and held); {args.directory / 'summary.json'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
