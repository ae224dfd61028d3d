"""The package's layers (docs/architecture.md): no module imports from a layer above its own.

Read from the source with ``ast``; every import counts, at module top or inside a function.
From the bottom up: the shared leaves (errors, threads, share, node_list, launch_defaults);
core.config; core.model; core.control; core.simulation; core.viz; messages (the contract's
layouts and types, pure Python: ROS message packages only inside its conversion functions);
core.bagio; core.analysis; core.runtime; study; nodes; tools and the CLI. ``core`` imports no
rclpy and installs no signal handler; imports of the package itself sit at module top, except in
the tools: ``fatigue-dhm`` imports every tool module to build its parser (cli.py), so a tool
imports what its subcommand needs (Pinocchio, matplotlib, rosbags, the nodes) when it runs, and
``fatigue-dhm bag info`` starts without loading the model.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "fatigue_dhm_ros"
TOP = "fatigue_dhm_ros"

LAYERS = [
    ("errors", "threads", "share", "node_list", "launch_defaults"),
    ("core.config",),
    ("core.model",),
    ("core.control",),
    ("core.simulation",),
    ("core.viz",),
    ("messages",),
    ("core.bagio",),
    ("core.analysis",),
    ("core.runtime",),
    ("study",),
    ("nodes",),
    ("tools", "cli"),
]
PACKAGES_ONLY = (TOP, f"{TOP}.core")        # empty __init__ files: no layer of their own
ROS = ("rclpy", "rosidl_runtime_py", "std_msgs", "sensor_msgs", "geometry_msgs", "rosgraph_msgs",
       "builtin_interfaces", "tf2_msgs", "visualization_msgs")


def layer_of(module: str) -> int | None:
    """Rank of ``module`` (a dotted name of the package), the longest matching prefix; None outside."""
    if not module.startswith(TOP + "."):
        return None
    rest = module[len(TOP) + 1:]
    best = None
    for rank, prefixes in enumerate(LAYERS):
        for p in prefixes:
            if (rest == p or rest.startswith(p + ".")) and (best is None or len(p) > best[1]):
                best = (rank, len(p))
    return None if best is None else best[0]


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path):
    """(line, imported module, at module top) for every import of ``path``."""
    mod = module_name(path)
    tree = ast.parse(path.read_text(), str(path))
    top_level = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name, id(node) in top_level
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                sub = f"{target}.{a.name}"
                yield node.lineno, sub if layer_of(sub) is not None else target, id(node) in top_level


SOURCES = sorted(PACKAGE.rglob("*.py"))


def violations(paths=SOURCES) -> list[str]:
    out = []
    for path in paths:
        mod = module_name(path)
        where = path.relative_to(PACKAGE.parent)
        own = layer_of(mod)
        if own is None:
            if mod not in PACKAGES_ONLY:
                out.append(f"{mod}: in no layer (add it to test/test_layers.py LAYERS)")
            continue
        for line, target, _ in imports_of(path):
            their = layer_of(target)
            if their is not None and their > own:
                out.append(f"{where}:{line}: {mod} imports {target}, a layer above it")
            if target.split(".")[0] in ROS and mod.startswith(f"{TOP}.core"):
                out.append(f"{where}:{line}: {mod} imports {target} (no ROS in core)")
    return out


LAZY_BY_DESIGN = (PACKAGE / "tools", PACKAGE / "cli.py")     # see the module docstring


def inner_imports(paths=SOURCES) -> list[str]:
    """Imports of the package's own modules inside a function (they belong at module top)."""
    return [f"{path.relative_to(PACKAGE.parent)}:{line}: {target}"
            for path in paths if not any(path == d or d in path.parents for d in LAZY_BY_DESIGN)
            for line, target, at_top in imports_of(path)
            if not at_top and target.startswith(TOP + ".")]


def test_no_module_imports_from_a_layer_above_its_own():
    found = violations()
    assert not found, "\n".join(found)


def test_the_check_catches_an_upward_import_and_ros_in_core():
    """A core.model module importing the tools, or rclpy, is named (the check can fail)."""
    probe = PACKAGE / "core" / "model" / "_layer_probe_test.py"
    try:
        probe.write_text("from fatigue_dhm_ros.tools import analyze\n\n\ndef f():\n    import rclpy\n")
        found = violations([probe])
        inner = inner_imports([probe])
    finally:
        probe.unlink()
    assert len(found) == 2 and "a layer above it" in found[0] and "no ROS in core" in found[1]
    assert inner == []          # rclpy is not the package's own


def test_the_package_imports_itself_at_module_top():
    found = inner_imports()
    assert not found, "move these imports to the module top (or say why not):\n" + "\n".join(found)


def test_core_installs_no_signal_handler_and_keeps_no_exit_hook_at_module_level():
    for path in (PACKAGE / "core").rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and (
                    node.value.id, node.attr) == ("signal", "signal"):
                pytest.fail(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: signal.signal in core")
        for node in tree.body:       # a module-level atexit hook (a writer registers its own close)
            decorators = getattr(node, "decorator_list", [])
            if any(ast.unparse(d) == "atexit.register" for d in decorators) or (
                    isinstance(node, ast.Expr) and ast.unparse(node.value).startswith("atexit.register")):
                pytest.fail(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: module-level atexit hook in core")
