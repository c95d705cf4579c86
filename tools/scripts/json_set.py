#!/usr/bin/env python3
"""Sets one key of a JSON object file to a number (or null), through json: the file stays
valid JSON and keeps its order. usage: json_set.py FILE KEY VALUE"""
import json
import sys


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    path, key, value = sys.argv[1:]
    with open(path) as file:
        data = json.load(file)
    try:
        data[key] = None if value in ("", "null") else float(value)
    except ValueError:
        print(f"json_set.py: {value!r} is not a number", file=sys.stderr)
        return 2
    # One top-level key a line, nested values on theirs, as dmoc-flight-report writes it.
    lines = [f"  {json.dumps(k)}: {json.dumps(v)}" for k, v in data.items()]
    with open(path, "w") as file:
        file.write("{\n" + ",\n".join(lines) + "\n}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
