"""The error model over Python: every row of tests/errors/error_table.json (one input per error kind, shared with
the command line's tests/errors/error_table_test.cc) raises its herd exception class with file, key and rule."""
import json

import pytest

import herd
from conftest import ROOT

TABLE = json.loads((ROOT / "tests" / "errors" / "error_table.json").read_text())


def expand(text, tmp_path):
    return text.replace("{dir}", str(tmp_path)).replace("{data}", str(ROOT / "data"))


def write_files(tmp_path):
    for name, f in TABLE["files"].items():
        if "text" in f:
            (tmp_path / name).write_bytes(f["text"].encode())
            continue
        s = json.loads((ROOT / "data" / "scenarios" / f"{f['scenario']}.json").read_text())
        for dotted, v in f["set"].items():
            node = s
            *path, last = dotted.split(".")
            for k in path:
                node = node.setdefault(k, {})
            node[last] = expand(v, tmp_path) if isinstance(v, str) else v
        (tmp_path / name).write_text(json.dumps(s, indent=2))


CALLS = {
    "scenario_file": lambda path: herd.Scenario.from_file(path),
    "plan": lambda path: herd.plan(herd.Scenario.from_file(path)),
    "world": lambda path: herd.World.load(path),
    "formation": lambda branch: herd.formation(2, 4, 1.0, branch=branch),
    "raise_for_test": lambda *a: herd._herd._raise_for_test(*a),
}


@pytest.mark.parametrize("case", TABLE["cases"], ids=[c["name"] for c in TABLE["cases"]])
def test_each_kind_raises_its_class_naming_file_key_and_rule(case, tmp_path):
    write_files(tmp_path)
    py = case["python"]
    with pytest.raises(herd.Error) as e:
        CALLS[py["call"]](*[expand(a, tmp_path) for a in py["args"]])
    err = e.value
    assert type(err) is getattr(herd, py["class"]), (type(err), err)
    assert err.kind == case["kind"], err
    assert err.file.startswith(expand(py["file"], tmp_path)) and (py["file"] or not err.file), err.file
    assert err.key == py["key"], err
    assert err.rule.startswith(expand(py["rule"], tmp_path)) and err.rule, err
    assert str(err).startswith(err.file) and err.rule in str(err), err


def test_the_table_covers_every_kind():
    assert {c["kind"] for c in TABLE["cases"]} == {"input", "environment", "internal"}
