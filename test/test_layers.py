"""Every import between the package's parts points down the layers (the brief's layout):
core/ and bag/ at the bottom; config loading; gait/ (computes results); analysis/ (draws
them); ros/; bringup and the CLI on top. Lazy imports inside functions count too."""
import ast
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "tslip_vp"
LAYER = {"__init__": -1, "core": 0, "bag": 0, "provenance": 0, "parameters": 0, "rclyaml": 0, "config": 1, "gait": 2,
         "analysis": 3, "ros": 4, "bringup": 5, "cli": 6}


def _imports(path: Path, text: str = None):
    """(line, part of tslip_vp imported) for every import in a module (`text`: its source,
    if not the file's)."""
    rel = path.relative_to(PKG)
    here = ["tslip_vp", *rel.with_suffix("").parts]
    if rel.name == "__init__.py":
        here = here[:-1] + ["__init__"]
    for node in ast.walk(ast.parse(path.read_text() if text is None else text)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:-node.level]
                names = [".".join(base + ([node.module] if node.module else []))]
                if not node.module:                   # from .. import x
                    names = [".".join(base + [a.name]) for a in node.names]
            else:
                names = [node.module or ""]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for n in names:
            parts = n.split(".")
            if parts[0] == "tslip_vp" and len(parts) > 1:
                is_module = (PKG / parts[1]).is_dir() or (PKG / f"{parts[1]}.py").is_file()
                yield node.lineno, parts[1] if is_module else "__init__"   # from .. import __version__


def _part(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def test_imports_point_down_the_layers():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        src = _part(path)
        assert src in LAYER, f"{path}: part {src!r} has no layer: add it to LAYER"
        for line, dst in _imports(path):
            assert dst in LAYER, f"{path}:{line} imports unknown part {dst!r}"
            if dst != src and LAYER[dst] >= LAYER[src]:
                bad.append(f"{path.relative_to(PKG.parent)}:{line}: {src} imports {dst}")
    assert not bad, "imports that point up or sideways:\n" + "\n".join(bad)


def test_the_scan_sees_lazy_and_relative_imports():
    # the check itself: what gait/sweep.py imported before the arrows were made one way
    probe = PKG / "gait" / "probe.py"
    src = ("from ..config import load_scenario\n"
           "def f():\n    from ..analysis.paper_figures import all_figures\n"
           "import tslip_vp.ros.topics\n")
    assert sorted(d for _, d in _imports(probe, src)) == ["analysis", "config", "ros"]
