"""The type stubs (`_native.pyi`) and `__all__` against the module: every public name of the
native module is in the stubs' `__all__` and the other way round, every class's stubbed method
exists, and the package's `__all__` (with `feel`) names what it exports."""

import ast
from pathlib import Path

import steerfeel
from steerfeel import _native

STUBS = Path(steerfeel.__file__).with_name("_native.pyi")


def stub_tree():
    return ast.parse(STUBS.read_text())


def stub_all(tree):
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            return [ast.literal_eval(e) for e in node.value.elts]
    raise AssertionError("the stubs have no __all__")


def test_the_stubs_all_is_the_native_modules_names():
    names = set(stub_all(stub_tree()))
    native = {n for n in dir(_native) if not (n.startswith("__") and n != "__version__")}
    assert names == native, (sorted(names - native), sorted(native - names))
    assert "feel" in names and "feel" in steerfeel.__all__


def test_every_stubbed_function_and_method_exists():
    tree = stub_tree()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert callable(getattr(_native, node.name)), node.name
        if isinstance(node, ast.ClassDef):
            cls = getattr(_native, node.name)
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and item.name != "__new__":
                    assert hasattr(cls, item.name), f"{node.name}.{item.name}"


def test_the_package_exports_what_its_all_names():
    for name in steerfeel.__all__:
        assert hasattr(steerfeel, name), name
