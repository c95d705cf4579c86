#!/usr/bin/env python3
"""Fails on any include that runs against the architecture's arrows.

tools -> planner -> core: core includes no planner, tools or LCM header; planner includes
no tools or LCM header. Inside planner, each folder is a layer (lowest first, below) and
includes only its own layer and those before it. Core and planner print nothing and open
no files. Usage: tools/scripts/check_layers.py [ROOT]  (exit 1 and one line per arrow)
"""
import pathlib
import re
import sys

PLANNER_LAYERS = ["map", "problem", "transcription", "solver", "solver/reference", "verify",
                  "guide", "refine", "horizon"]
TOOLS_LIBRARIES = ("config", "daemon", "sim", "messages", "terrain", "process", "fuzz",
                   "diagnostics")
COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
FORBIDDEN_CALLS = re.compile(r"\b(std::cout|std::cerr|std::printf|printf|puts|fopen|std::ifstream|"
                             r"std::ofstream|std::fstream|fprintf|fputs|fwrite)\b|<iostream>|<fstream>")


def layer_of_path(relative):
    """The planner layer of a path below include/dmoc/planner or src, or None."""
    parts = relative.parts
    for depth in (2, 1):
        key = "/".join(parts[:depth])
        if len(parts) > depth and key in PLANNER_LAYERS:
            return key
    return None


def planner_layer(path, root):
    planner = root / "planner"
    for base in (planner / "include" / "dmoc" / "planner", planner / "src"):
        try:
            return layer_of_path(path.relative_to(base))
        except ValueError:
            continue
    return None


def included_layer(header, including_file, root):
    if header.startswith("dmoc/planner/"):
        return layer_of_path(pathlib.PurePosixPath(header[len("dmoc/planner/"):]))
    local = (including_file.parent / header).resolve()
    if local.exists():
        return planner_layer(local, root)
    return None


def check(root):
    errors = []
    for folder in ("core", "planner"):
        for path in sorted((root / folder).rglob("*")):
            if path.suffix not in (".hpp", ".cpp"):
                continue
            text = path.read_text()
            name = path.relative_to(root)
            own = planner_layer(path.resolve(), root) if folder == "planner" else None
            if folder == "planner" and own is None:
                errors.append(f"{name}: not in a layer folder ({', '.join(PLANNER_LAYERS)})")
            code = COMMENT.sub("", text)
            if FORBIDDEN_CALLS.search(code):
                errors.append(f"{name}: prints or opens files ({FORBIDDEN_CALLS.search(code)[0]})")
            for _, header in INCLUDE.findall(text):
                if header.startswith("lcm/") or header.startswith("dmoc/lcmtypes") or \
                        header.startswith(tuple(f"dmoc/{t}/" for t in TOOLS_LIBRARIES)):
                    errors.append(f"{name}: includes {header} (tools or LCM)")
                if folder == "core" and header.startswith("dmoc/planner/"):
                    errors.append(f"{name}: includes {header} (core below planner)")
                if own is None:
                    continue
                theirs = included_layer(header, path.resolve(), root)
                if theirs is not None and PLANNER_LAYERS.index(theirs) > PLANNER_LAYERS.index(own):
                    errors.append(f"{name}: includes {header}, layer {theirs} above {own}")
    return errors


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                        pathlib.Path(__file__).resolve().parents[2]).resolve()
    errors = check(root)
    for line in errors:
        print(f"check_layers: {line}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
