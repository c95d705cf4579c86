#!/usr/bin/env python3
"""Send dmoc-planner a goal and print the plans it publishes.

usage: tools/scripts/goal_client.py X Y Z [YAW] [--lcm-url URL] [--id N] [--count N]
                             [--timeout S]

Needs PyPI's lcm (tools/scripts/setup installs it in build/python-venv; run this script with
build/python-venv/bin/python) and the Python message types that the build generates in
build/release/lcmtypes/python (found automatically, or set DMOC_LCM_PYTHON_PATH). Prints
one line per plan and per planner status; exits 0 after --count plans of this goal, 1 on
timeout. Over udpm, run it in the same network namespace as the daemon (see README).
"""
import argparse
import math
import os
import select
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.environ.get("DMOC_LCM_PYTHON_PATH",
                                  os.path.join(HERE, "..", "..", "build", "release", "lcmtypes",
                                               "python")))
try:
    import lcm
    from dmoc import goal_t, plan_t, planner_status_t
except ImportError as error:
    sys.exit(f"goal_client: {error}; run with build/python-venv/bin/python after tools/scripts/setup")

PLAN_STATUS = {0: "ok", 1: "previous plan, shifted", 2: "hover", 3: "failed"}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("goal", nargs="+", type=float, help="x y z [yaw]")
    parser.add_argument("--lcm-url", default="")
    parser.add_argument("--id", type=int, default=1)
    parser.add_argument("--count", type=int, default=10)
    parser.add_argument("--timeout", type=float, default=30.0)
    args = parser.parse_args()
    if len(args.goal) not in (3, 4) or not all(math.isfinite(v) for v in args.goal):
        parser.error("the goal is x y z [yaw], all finite")

    bus = lcm.LCM(args.lcm_url)
    state = {"plans": 0, "goal_plan": None}

    def on_status(channel, data):
        s = planner_status_t.decode(data)
        text = bytes(s.text).split(b"\0", 1)[0].decode(errors="replace")
        print(f"status plan {s.plan_id}: goal {s.goal_id}, {s.iterations} iterations, "
              f"{s.solve_us / 1000:.1f} ms, clearance {s.min_clearance:.2f} m, {text}")
        if s.goal_id == args.id and state["goal_plan"] is None:
            state["goal_plan"] = s.plan_id

    def on_plan(channel, data):
        p = plan_t.decode(data)
        first, last = p.knots[0], p.knots[p.n - 1]
        print(f"plan {p.plan_id}: {PLAN_STATUS.get(p.status, p.status)}, {p.n} knots over "
              f"{last.t:.2f} s, from ({first.p[0]:.2f}, {first.p[1]:.2f}, {first.p[2]:.2f}) "
              f"to ({last.p[0]:.2f}, {last.p[1]:.2f}, {last.p[2]:.2f})")
        if state["goal_plan"] is not None and p.plan_id >= state["goal_plan"]:
            state["plans"] += 1

    bus.subscribe("DMOC_PLANNER_STATUS", on_status)
    bus.subscribe("DMOC_PLAN", on_plan)

    goal = goal_t()
    goal.utime = int(time.time() * 1e6)
    goal.goal_id = args.id
    goal.p = list(args.goal[:3])
    goal.yaw = args.goal[3] if len(args.goal) == 4 else 0.0
    goal.has_arrival_time = False
    goal.arrival_time = 0.0
    deadline = time.monotonic() + args.timeout
    last_sent = 0.0
    while state["plans"] < args.count:
        now = time.monotonic()
        if now > deadline:
            print(f"goal_client: {state['plans']} plans for goal {args.id} within "
                  f"{args.timeout} s", file=sys.stderr)
            return 1
        if state["goal_plan"] is None and now - last_sent > 0.5:
            bus.publish("DMOC_GOAL", goal.encode())  # until the planner takes it
            last_sent = now
        ready, _, _ = select.select([bus.fileno()], [], [], 0.1)
        if ready:
            bus.handle()
    return 0


if __name__ == "__main__":
    sys.exit(main())
