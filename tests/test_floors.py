"""The house's floors, read from the source: no module imports a floor above its own.

Every module of ``gist``, ``handio`` and ``backends`` is parsed (ast, nothing imported), and
every import in it is read, function-level and ``TYPE_CHECKING`` ones included: a lazy import
is still a dependency. From the bottom up:

* ``gist``: pure algorithms; imports nothing from ``handio`` or ``backends``.
* the ``handio`` core (:data:`CORE`, flat modules and the package's ``__init__``): ``gist``
  and the core; no wing, no ``handio.cli``, no ``backends``.
* ``backends.<name>``: ``gist``, the core and its own package. Across backends only the edges
  in :data:`BACKEND_EDGES`, each with its reason.
* the wings (``handio.recording``, ``handio.learning``, ``handio.teleop``): anything below,
  each other, never ``handio.cli``.
* ``handio.cli``: anything.

A module in none of these (a new flat ``handio`` module) fails until it is given a floor.
:data:`KNOWN_VIOLATIONS` lists the upward imports that exist today and are being removed;
the test fails on any other, and on a listed one that no longer exists, so the list shrinks
as they go and cannot go stale.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("gist", "handio", "backends")

CORE = frozenset(
    {
        "errors",
        "types",
        "clock",
        "config",
        "files",
        "cli_args",
        "spec",
        "gloves",
        "safety",
        "interface",
        "registry",
        "tactile",
        "controller",
        "testing",
        "health",
        "canlog",
    }
)
"""The flat modules of the ``handio`` core."""

WINGS = frozenset({"recording", "learning", "teleop"})

BACKEND_EDGES = {
    # The Shadow hand carries BioTac fingertips: its driver decodes their SPI readings and the
    # emulated firmware models them; BioTacs are not a hand of their own.
    ("shadow_can", "biotac"),
    # 'handio vcan-server', the CAN test bench the virtual hand and the host meet on, is one of
    # shadow_can's commands (backends/shadow_can/cli.py).
    ("shadow_can", "vcan"),
    # The virtual hand's '--plant mujoco' steps a MuJoCo hand behind the emulated firmware
    # (imported only when that plant is built).
    ("shadow_can", "mujoco"),
}
"""Backend -> backend imports allowed, ``(importer, imported)`` by backend package name."""

KNOWN_VIOLATIONS: set[tuple[str, str]] = set()
"""``(importer, imported)`` upward imports tolerated while they are being removed: none now."""


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path: Path) -> set[str]:
    """Every first-party module the file at ``path`` imports."""
    return read_imports(path.read_text(encoding="utf-8"), module_name(path), path.name == "__init__.py")


def read_imports(text: str, name: str, is_package: bool = False) -> set[str]:
    """Every first-party module the source ``text`` of module ``name`` imports.

    ``from a import b`` counts as ``a`` and ``a.b`` (``b`` may be a module; callers drop the
    ``a.b`` that are not, :func:`is_module`).
    """
    package = name if is_package else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolved against the importing package
                parts = package.split(".")
                module = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names if alias.name != "*")
    return {m for m in found if m.split(".")[0] in PACKAGES}


def is_module(name: str) -> bool:
    """Whether ``name`` is a module or package of the tree (not a class or function in one)."""
    head = ROOT.joinpath(*name.split("."))
    return head.with_suffix(".py").exists() or (head / "__init__.py").exists()


def floor(module: str) -> str:
    """``gist``, ``core``, ``backend:<name>``, ``backends``, ``wing:<name>`` or ``cli``."""
    parts = module.split(".")
    top = parts[0]
    if top == "gist":
        return "gist"
    if top == "backends":
        return "backends" if len(parts) == 1 else f"backend:{parts[1]}"
    if len(parts) == 1 or parts[1] in CORE:
        return "core"
    if parts[1] in WINGS:
        return f"wing:{parts[1]}"
    if parts[1] == "cli":
        return "cli"
    if parts[1] == "configs":
        return "data"
    raise AssertionError(f"{module}: on no floor; add it to CORE, WINGS or the CLI in tests/test_floors.py")


def allowed(importer: str, imported: str) -> bool:
    """Whether a module on ``importer``'s floor may import one on ``imported``'s (module docstring)."""
    low, high = floor(importer), floor(imported)
    if high == "data":
        return True
    if low == "gist":
        return high == "gist"
    if low == "core":
        return high in ("gist", "core")
    if low.startswith("backend:") or low == "backends":
        if high in ("gist", "core", "backends", low):
            return True
        return high.startswith("backend:") and (low.split(":")[-1], high.split(":")[1]) in BACKEND_EDGES
    if low.startswith("wing:"):
        return high != "cli"
    return True  # the CLI


def modules() -> list[Path]:
    return sorted(p for package in PACKAGES for p in (ROOT / package).rglob("*.py"))


def violations() -> set[tuple[str, str]]:
    found = set()
    for path in modules():
        importer = module_name(path)
        for imported in imports(path):
            if is_module(imported) and not allowed(importer, imported):
                found.add((importer, imported))
    return found


def test_no_module_imports_a_floor_above_its_own():
    assert len(modules()) > 100  # the tree was found
    found = violations()
    new = sorted(found - KNOWN_VIOLATIONS)
    assert not new, "upward imports (importer, imported): " + "; ".join(f"{a} -> {b}" for a, b in new)


def test_every_known_violation_still_exists():
    """A fixed violation leaves the list, so the list cannot hide a new one of the same name."""
    found = violations()
    gone = sorted(KNOWN_VIOLATIONS - found)
    assert not gone, "fixed, remove from KNOWN_VIOLATIONS: " + "; ".join(f"{a} -> {b}" for a, b in gone)


def test_the_rule_reads_function_level_relative_and_from_imports():
    """The reader itself: an upward import hidden in a function, under TYPE_CHECKING or relative is found."""
    text = (
        "from __future__ import annotations\n"
        "from typing import TYPE_CHECKING\n"
        "def f():\n    from handio.recording import trials\n"
        "if TYPE_CHECKING:\n    import backends.mujoco\n"
        "from .cli import sim\n"
    )
    found = {m for m in read_imports(text, "handio.errors") if is_module(m)}
    assert found == {"handio.recording", "handio.recording.trials", "backends.mujoco", "handio.cli", "handio.cli.sim"}
    assert not any(allowed("handio.errors", m) for m in found)
    assert allowed("handio.cli.sim", "backends.mujoco") and allowed("backends.shadow_can.driver", "backends.biotac")
    assert not allowed("backends.cyberglove.driver", "backends.shadow_can")
    assert not allowed("backends.mujoco.hand", "handio.learning")
    assert not allowed("gist.state", "handio.errors") and not allowed("handio.learning", "handio.cli.learn")
