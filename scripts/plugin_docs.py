#!/usr/bin/python3
"""Write docs/plugins.md from `vibroheap describe --json` (every plugin, every parameter).

usage: build/vibroheap describe --json | /usr/bin/python3 scripts/plugin_docs.py > docs/plugins.md

The test `Cli.PluginDocsAreGeneratedFromTheRegistry` fails when docs/plugins.md differs from what
this script writes, so the reference cannot drift from the code.
"""
import json
import sys


def cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def default(p):
    d = p.get("default")
    if d is None:
        return "required" if p["required"] else "unset"
    if isinstance(d, bool):
        return "true" if d else "false"
    if isinstance(d, list):
        return "[" + ", ".join(format(x) for x in d) + "]"
    if isinstance(d, str):
        return d if p["type"] not in ("string", "choice") else '"' + d + '"'
    return format(d)


def format(x):
    return repr(x) if isinstance(x, float) else str(x)


def main():
    data = json.load(sys.stdin)
    kinds = []
    for p in data["plugins"]:
        if p["kind"] not in kinds:
            kinds.append(p["kind"])
    out = ["# Plugins", "",
           "Generated from `vibroheap describe --json` by `scripts/plugin_docs.py`; do not edit by hand.",
           "Units are those of the study file; `SI` is the factor `p.si()` applies (none for the DEM's own",
           "units, which are relative to the study's largest grain). `follows` marks a value taken from the",
           "study (docs/ensembles.md, derived values).", ""]
    for kind in kinds:
        out.append("- **" + kind + "**: " + ", ".join(
            "[" + p["name"] + "](#" + kind + "-" + p["name"].replace("_", "-") + ")" for p in data["plugins"] if p["kind"] == kind))
    out.append("")
    for kind in kinds:
        out += ["## " + kind, ""]
        for p in [p for p in data["plugins"] if p["kind"] == kind]:
            out += ['<a id="' + kind + "-" + p["name"].replace("_", "-") + '"></a>', "",
                    "### " + kind + "/" + p["name"], "", p["summary"], "", "```", p["doc"], "```", "",
                    "Source: `" + p["source_file"] + "`", ""]
            if not p["parameters"]:
                out += ["No parameters.", ""]
                continue
            out += ["| parameter | type | unit | SI | default | constraint | description |", "|---|---|---|---|---|---|---|"]
            for q in p["parameters"]:
                if "si_factor" not in q or q["unit"] == "1":
                    si = ""
                else:
                    si = "-" if q["si_factor"] is None else format(q["si_factor"]) + " " + q["si_unit"]
                doc = q["doc"]
                if "follows" in q:
                    doc += " (follows the study's " + q["follows"]["quantity"] + ")"
                constraint = q["constraint"] or ("one of " + ", ".join(q["choices"]) if q.get("choices") else "")
                out.append("| " + " | ".join(cell(x) for x in [q["name"], q["type"], q["unit"], si, default(q), constraint, doc]) + " |")
            out.append("")
    sys.stdout.write("\n".join(out))


if __name__ == "__main__":
    main()
