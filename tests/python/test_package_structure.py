"""The package's shape: no import cycle among baxter2048's modules (imports inside functions count)
and no Python file in python/ over 600 lines. Read from the source with `ast`; nothing is imported."""

import ast
import pathlib

import pytest

PYTHON = pathlib.Path(__file__).resolve().parents[2] / "python"
PACKAGE = "baxter2048"
MAX_LINES = 600


def package_modules(root: pathlib.Path = PYTHON, package: str = PACKAGE) -> dict[str, pathlib.Path]:
    """Dotted module name -> file, for every .py file of the package (a package is its __init__.py)."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def imported_modules(name: str, path: pathlib.Path, modules: dict[str, pathlib.Path]) -> set[str]:
    """The package's modules that module `name` imports anywhere in its file (at the top, inside
    functions or under `if TYPE_CHECKING`). `from X import y` names module X.y when that is a module,
    else X; relative imports are resolved against the module's package."""
    is_package = path.name == "__init__.py"
    own_package = name if is_package else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = own_package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module
            for alias in node.names:
                sub = f"{source}.{alias.name}"
                found.add(sub if sub in modules else source)
    # `import baxter2048.a.b` runs baxter2048.a.b; a name outside the package's .py files (the C++
    # extension, the standard library) cannot be part of a cycle.
    return {m for m in found if m in modules and m != name}


def import_graph(root: pathlib.Path = PYTHON, package: str = PACKAGE) -> dict[str, set[str]]:
    modules = package_modules(root, package)
    return {name: imported_modules(name, path, modules) for name, path in modules.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_among_the_packages_modules():
    found = cycles(import_graph())
    assert not found, "import cycles (imports inside functions count): " + "; ".join(
        " <-> ".join(c) for c in found)


def test_no_python_file_is_over_600_lines():
    long = {}
    for p in sorted(PYTHON.rglob("*.py")):
        n = len(p.read_text().splitlines())
        if n > MAX_LINES:
            long[str(p.relative_to(PYTHON))] = n
    assert not long, f"files over {MAX_LINES} lines: {long}"


# --- the checks themselves, on a package written for the purpose ----------------------------------
def write_package(root: pathlib.Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / "pkg" / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


@pytest.mark.parametrize("files, cycle", [
    # a cycle hidden inside a function
    ({"__init__.py": "", "a.py": "from pkg import b\n", "b.py": "def f():\n    import pkg.a\n"},
     ["pkg.a", "pkg.b"]),
    # relative imports: `from .sub import c` is module pkg.sub.c; `from .. import a` two levels up
    ({"__init__.py": "", "a.py": "from .sub import c\n", "sub/__init__.py": "from . import c\n",
      "sub/c.py": "from .. import a\n"},
     ["pkg.a", "pkg.sub.c"]),
    # `from pkg.sub import name` where name is not a module: an import of the package pkg.sub
    ({"__init__.py": "", "a.py": "from pkg.sub import VALUE\n", "sub/__init__.py": "from pkg.sub.c import VALUE\n",
      "sub/c.py": "from pkg.a import x\nVALUE = 1\n"},
     ["pkg.a", "pkg.sub", "pkg.sub.c"]),
    # no cycle: a package's __init__ importing its own submodules, which import a sibling
    ({"__init__.py": "", "sub/__init__.py": "from pkg.sub.c import d\n", "sub/c.py": "from pkg.sub import e\n",
      "sub/e.py": "import json\nfrom pkg import other\n", "other.py": ""},
     None),
])
def test_the_cycle_check_finds_cycles_and_only_cycles(tmp_path, files, cycle):
    write_package(tmp_path, files)
    found = cycles(import_graph(tmp_path, "pkg"))
    assert found == ([cycle] if cycle else [])
