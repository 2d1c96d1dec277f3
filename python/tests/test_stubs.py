"""The shipped stubs (__init__.pyi) list exactly the public API of the module."""
import ast
import pathlib

import herd


def test_stubs_match_the_module():
    stub = pathlib.Path(herd.__file__).with_name("__init__.pyi")
    assert pathlib.Path(herd.__file__).with_name("py.typed").exists()
    tree = ast.parse(stub.read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    for name in ("Scenario", "Result", "World", "Simulator", "BatchResult", "Env", "VectorEnv", "Box", "Discrete"):
        declared = {m.name for m in classes[name].body if isinstance(m, ast.FunctionDef) and not m.name.startswith("_")}
        declared |= {m.target.id for m in classes[name].body if isinstance(m, ast.AnnAssign)}
        public = {a for a in dir(getattr(herd, name)) if not a.startswith("_")}
        public |= set(getattr(getattr(herd, name), "__dataclass_fields__", {}))
        if name in ("Env", "VectorEnv", "Box", "Discrete"):  # plain classes: instance attributes are not in dir()
            assert public <= declared, (name, public - declared)
        else:
            assert declared == public, name
    callables = {n for n in herd.__all__ if callable(getattr(herd, n)) and not isinstance(getattr(herd, n), type)}
    assert callables == functions
