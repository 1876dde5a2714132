#!/usr/bin/env python3
"""schema_check.py: proto/scene.schema.json against proto/examples: every
file in valid/ must pass, every file in invalid/ must fail. Its twin,
schema_test.cpp, holds the C++ validator to the same files."""
import json
import pathlib
import sys

import jsonschema

root = pathlib.Path(sys.argv[1])
schema = json.loads((root / "scene.schema.json").read_text())
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)
passed = failed = 0
for kind in ("valid", "invalid"):
    files = sorted((root / "examples" / kind).glob("*.json"))
    assert files, f"no examples in {kind}/"
    for path in files:
        errors = list(validator.iter_errors(json.loads(path.read_text())))
        ok = (not errors) if kind == "valid" else bool(errors)
        if ok:
            passed += 1
        else:
            failed += 1
            print(f"FAIL {kind}/{path.name}: {errors[0].message if errors else 'accepted'}")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
