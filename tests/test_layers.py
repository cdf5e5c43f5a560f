"""The package's layers: imports point up, never to a private name of another module.

Read from the source with :mod:`ast`, so the check is independent of import order.
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "suspension_ctrl"

#: Each layer may import from the layers before it (and itself), never after.
LAYERS = [
    {"errors", "constants", "validation", "roots", "_generated", "sweep", "rows", "blas"},
    {"models"},
    {"roads"},
    {"engine"},
    {"analysis"},
    {"hybrid"},
    {"measurements"},
    {"comfort"},
    {"files"},
    {"data"},
    {"plotting"},
    {"report"},
    {"cli", "__main__", "__init__"},
]
RANK = {name: i for i, group in enumerate(LAYERS) for name in group}
#: Figures are drawn by ``.plot()`` methods of lower layers' results: matplotlib and the
#: plotting module are imported inside those methods, when a figure is asked for.
LAZY_ANYWHERE = {"plotting"}


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        name = ".".join(rel.parts)
        yield name, path


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    top = set(id(n) for n in tree.body)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and (
                node.module.split(".")[0] == "suspension_ctrl"):
            yield node, id(node) in top


def test_every_layer_is_known():
    for name, _ in _modules():
        assert _layer(name) in RANK, f"{name}: its layer is not in LAYERS"


def test_imports_point_up():
    bad = []
    for name, path in _modules():
        here = RANK[_layer(name)]
        for node, _at_top in _imports(path):
            targets = [node.module] if node.module != "suspension_ctrl" else [
                f"suspension_ctrl.{a.name}" for a in node.names]
            for target in targets:
                layer = _layer(target)
                if layer not in RANK:  # a name from the package's __init__
                    layer = "__init__"
                if layer in LAZY_ANYWHERE and not _at_top:
                    continue
                if RANK[layer] > here:
                    bad.append(f"{name}:{node.lineno} imports {target}")
    assert not bad, bad


def test_no_private_name_is_imported_across_modules():
    bad = []
    for name, path in _modules():
        modules = set()  # local names bound to a package module
        for node, _ in _imports(path):
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__") and (
                        alias.name != "_generated" and node.module != name):
                    bad.append(f"{name}:{node.lineno} imports {node.module}.{alias.name}")
                modules.add(alias.asname or alias.name)
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.startswith("suspension_ctrl"):
                        modules.add(alias.asname or alias.name.split(".")[0])
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in modules and node.attr.startswith("_")
                    and not node.attr.startswith("__")):
                bad.append(f"{name}:{node.lineno} uses {node.value.id}.{node.attr}")
    assert not bad, bad
