#!/usr/bin/env python3
"""validate.py: check a JSON document against a JSON Schema (the subset results.schema.json uses).

usage: validate.py SCHEMA.json DOC.json      exit 0 if valid, 1 with one line per error, 2 on
                                             unreadable input

Supported keywords: type (incl. lists), enum, required, properties, additionalProperties (bool),
items, minItems, maxItems, minimum, maximum, exclusiveMinimum, exclusiveMaximum, oneOf, anyOf,
allOf, $ref to "#/..." pointers, $defs. Standard library only (no new dependency)."""
import json
import math
import sys

_TYPES = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
    "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)
    and math.isfinite(v),
}


def _resolve(root, ref):
    if not ref.startswith("#/"):
        raise ValueError("only local $ref are supported: %s" % ref)
    node = root
    for part in ref[2:].split("/"):
        node = node[part.replace("~1", "/").replace("~0", "~")]
    return node


def validate(root, schema, doc, path="$"):
    """Return a list of error strings (empty when doc matches schema)."""
    errs = []
    if "$ref" in schema:
        errs += validate(root, _resolve(root, schema["$ref"]), doc, path)
    if "type" in schema:
        types = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        if not any(_TYPES[t](doc) for t in types):
            return errs + ["%s: expected %s, got %s" % (path, "/".join(types),
                                                       type(doc).__name__)]
    if "enum" in schema and doc not in schema["enum"]:
        errs.append("%s: %r not in %r" % (path, doc, schema["enum"]))
    if isinstance(doc, dict):
        for k in schema.get("required", []):
            if k not in doc:
                errs.append("%s: missing required key '%s'" % (path, k))
        props = schema.get("properties", {})
        for k, v in doc.items():
            if k in props:
                errs += validate(root, props[k], v, "%s.%s" % (path, k))
            elif schema.get("additionalProperties") is False:
                errs.append("%s: unexpected key '%s'" % (path, k))
    if isinstance(doc, list):
        if "minItems" in schema and len(doc) < schema["minItems"]:
            errs.append("%s: %d items, want at least %d" % (path, len(doc), schema["minItems"]))
        if "maxItems" in schema and len(doc) > schema["maxItems"]:
            errs.append("%s: %d items, want at most %d" % (path, len(doc), schema["maxItems"]))
        if "items" in schema:
            for i, v in enumerate(doc):
                errs += validate(root, schema["items"], v, "%s[%d]" % (path, i))
    if _TYPES["number"](doc):
        if "minimum" in schema and doc < schema["minimum"]:
            errs.append("%s: %r < minimum %r" % (path, doc, schema["minimum"]))
        if "maximum" in schema and doc > schema["maximum"]:
            errs.append("%s: %r > maximum %r" % (path, doc, schema["maximum"]))
        if "exclusiveMinimum" in schema and doc <= schema["exclusiveMinimum"]:
            errs.append("%s: %r <= exclusiveMinimum %r" % (path, doc, schema["exclusiveMinimum"]))
        if "exclusiveMaximum" in schema and doc >= schema["exclusiveMaximum"]:
            errs.append("%s: %r >= exclusiveMaximum %r" % (path, doc, schema["exclusiveMaximum"]))
    for sub in schema.get("allOf", []):
        errs += validate(root, sub, doc, path)
    if "anyOf" in schema:
        if not any(not validate(root, s, doc, path) for s in schema["anyOf"]):
            errs.append("%s: matches none of anyOf" % path)
    if "oneOf" in schema:
        results = [validate(root, s, doc, path) for s in schema["oneOf"]]
        ok = sum(1 for r in results if not r)
        if ok != 1:
            detail = "; ".join(e for r in results for e in r[:2])
            errs.append("%s: matches %d of oneOf (want 1): %s" % (path, ok, detail))
    return errs


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__.split("\n\n")[1] + "\n")
        return 2
    try:
        with open(argv[1]) as f:
            schema = json.load(f)
        with open(argv[2]) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        sys.stderr.write("validate.py: %s\n" % e)
        return 2
    errs = validate(schema, schema, doc)
    for e in errs:
        print("validate.py: %s: %s" % (argv[2], e))
    if not errs:
        print("validate.py: %s matches %s" % (argv[2], argv[1]))
    return 1 if errs else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
