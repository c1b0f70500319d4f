#!/usr/bin/python3
"""The reference of the rig's JSON files as Markdown, from their schemas (schemas/*.schema.json):
a table per object (key, type, required, meaning). docs/rig/files.md is its output:
  scripts/schema_reference.py index controller session"""
import json
import os
import sys

SCHEMAS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "schemas")


def type_of(s, defs):
    if "$ref" in s:
        name = s["$ref"].split("/")[-1]
        t = defs[name]
        return f"{name}" if t.get("type") == "object" else type_of(t, defs)
    if "enum" in s:
        return " \\| ".join(json.dumps(v) for v in s["enum"])
    if "const" in s:
        return json.dumps(s["const"])
    if "oneOf" in s:
        return " \\| ".join(type_of(x, defs) for x in s["oneOf"])
    t = s.get("type", "any")
    if isinstance(t, list):
        t = " \\| ".join(t)
    if t == "array" and "items" in s:
        return f"array of {type_of(s['items'], defs)}"
    return t


def table(title, obj, defs, described=True):
    req = set(obj.get("required", []))
    conditional = set(obj.get("then", {}).get("required", []))
    for keys in obj.get("dependentRequired", {}).values():
        conditional |= set(keys)
    about = f": {obj['description']}" if described and "description" in obj else ""
    out = [f"**{title}**{about}", "",
           "| key | type | | meaning |", "|---|---|---|---|"]
    for key, s in obj["properties"].items():
        mark = "required" if key in req else "with the others" if key in conditional else "optional"
        out.append(f"| `{key}` | {type_of(s, defs)} | {mark} | {s.get('description', '')} |")
    return out + [""]


def reference(kind):
    with open(os.path.join(SCHEMAS, f"{kind}.schema.json")) as f:
        schema = json.load(f)
    defs = schema.get("$defs", {})
    out = [f"### {schema['title']}", "", schema["description"], ""]
    out += table(schema["title"], schema, defs, described=False)
    for name, d in defs.items():
        if d.get("type") == "object" and "properties" in d:
            out += table(name, d, defs)
    return "\n".join(out)


if __name__ == "__main__":
    print("\n".join(reference(k) for k in sys.argv[1:] or ["index", "controller", "session"]))
