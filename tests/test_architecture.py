"""The layering docs/architecture.md describes: the engine imports no mechanism module, no
Pinocchio, no YAML and no front end; the mechanism layer imports no atlas, search or planner."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "sfplanner"
ENGINE = ["codes.py", "coords.py", "manifold.py", "search.py", "path.py", "options.py", "contract.py", "errors.py",
          "_jit.py", "_dense.py",
          "atlas/atlas.py", "atlas/chart.py", "atlas/polytope.py", "atlas/spatial_index.py", "atlas/storage.py"]


def imports(path: Path) -> set[str]:
    """Absolute names of everything a module imports (relative imports resolved), anywhere in it."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = parts[:-node.level]
                mod = ".".join(base + ([node.module] if node.module else []))
                out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
            else:
                out.add(node.module)
    return out


def test_the_engine_imports_no_mechanism_and_no_front_end():
    banned = ("sfplanner.mechanism", "sfplanner.viz", "sfplanner.cli", "sfplanner.demos", "sfplanner.paper",
              "sfplanner.stewart", "pinocchio", "yaml", "sfplanner._yaml", "meshcat", "matplotlib")
    for f in ENGINE:
        bad = sorted(m for m in imports(PKG / f) if m.startswith(banned))
        # the atlas file names the mechanism's source file; loading it again is the caller's or
        # storage's lazy, optional step (sfplanner.load_mechanism only)
        bad = [m for m in bad if not (f == "atlas/storage.py" and m in ("sfplanner.load_mechanism",))]
        assert not bad, f"{f} imports {bad}"


def test_the_mechanism_layer_imports_no_atlas_search_or_planner():
    banned = ("sfplanner.atlas", "sfplanner.search", "sfplanner.planner", "sfplanner.planners", "sfplanner.path",
              "sfplanner.viz", "sfplanner.cli")
    for f in sorted((PKG / "mechanism").glob("*.py")):
        bad = sorted(m for m in imports(f) if m.startswith(banned))
        assert not bad, f"{f.name} imports {bad}"


def test_the_architecture_page_names_every_module():
    text = (ROOT / "docs" / "architecture.md").read_text()
    for f in ENGINE + ["planner.py", "cli.py", "paper.py", "planners/", "viz/", "mechanism/joints.py",
                       "mechanism/loops.py", "contract.py"]:
        assert f.split("/")[-1] in text, f


def test_angles_are_wrapped_in_one_place():
    """Angle differences are wrapped by sfplanner/coords.py only (wrap, wrap_diff, wrap_columns):
    no module writes the nearest-turn formula ``d - p round(d / p)`` itself."""
    import re

    formula = re.compile(r"round\(\s*\w+(\[[^\]]*\])?\s*/\s*(p|per|period\[\w+\]|TWO_PI|2\s*\*\s*(np|math)\.pi)\s*\)")
    hits = [f"{f.relative_to(ROOT)}:{n}" for f in sorted(PKG.rglob("*.py")) if f.name != "coords.py"
            for n, line in enumerate(f.read_text().splitlines(), 1) if formula.search(line)]
    assert not hits, hits


def test_the_engine_imports_no_private_kernel_of_another_module():
    """The kernels one engine module calls from another are public (documented) there."""
    for f in ENGINE:
        tree = ast.parse((PKG / f).read_text())
        private = [f"{node.module}.{a.name}" for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                   and node.module not in ("__future__",) for a in node.names
                   if a.name.startswith("_") and not a.name.startswith("__")]
        assert not private, f"{f} imports {private}"
