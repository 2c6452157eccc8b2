"""The import structure: fdm imports neither cases, bfm_reference nor reporting (the
CLI and the run/sweep renderers are found through entry points, `fdm.plugins`), and no module imports itself back through others.
The report layer by role: the studies (`cases`) import no `reporting`, the pages (`reporting.pages`)
import no `cases`; `reporting.registry` names both (as "module:function" strings).
Read from the source with `ast` (every import statement, lazy ones inside functions included)."""
import ast
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGES = ("fdm", "cases", "bfm_reference", "reporting")


def _modules():
    mods = {}
    for p in PACKAGES:
        for root, _, files in os.walk(os.path.join(ROOT, p)):
            for f in files:
                if f.endswith(".py"):
                    path = os.path.join(root, f)
                    name = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
                    mods[name.removesuffix(".__init__")] = path
    return mods


def _imports(name, path, mods):
    """The project modules that `name` imports (a `from pkg import sub` counts the submodule)."""
    out = set()
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = name.split(".") if path.endswith("__init__.py") else name.split(".")[:-1]
                parts = parts[: len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in mods]
            targets = subs + ([base] if len(subs) < len(node.names) else [])
        else:
            continue
        for t in targets:
            while t and t not in mods:
                t = t.rpartition(".")[0]
            if t and t != name:
                out.add(t)
    return out


def _graph():
    mods = _modules()
    return {m: _imports(m, p, mods) for m, p in mods.items()}


def test_the_resolver_sees_lazy_and_relative_imports():
    g = _graph()
    assert "fdm.solver" in g["fdm"]                 # lazy, inside a function of fdm/__init__.py
    assert "fdm.mesh" in g["fdm.assemble"]          # from . import mesh as fmesh
    assert "fdm.production.region" in g["bfm_reference.solver"]


def test_fdm_imports_neither_cases_nor_the_reference_nor_the_reports():
    bad = sorted((m, t) for m, ts in _graph().items() if m.split(".")[0] == "fdm" for t in ts
                 if t.split(".")[0] in ("cases", "bfm_reference", "reporting"))
    assert not bad, bad


def _crossing(graph, src, dst):
    """(module, imported) pairs where a module of package `src` imports one of package `dst`."""
    def inside(m, pkg):
        return m == pkg or m.startswith(pkg + ".")

    return sorted((m, t) for m, ts in graph.items() if inside(m, src) for t in ts if inside(t, dst))


def test_the_studies_import_no_reporting():
    """No module of `cases` imports `reporting`, lazily or not (`fdm case`, which stores and
    renders, is `reporting.case_command`)."""
    bad = _crossing(_graph(), "cases", "reporting")
    assert not bad, bad


def test_the_pages_import_no_cases():
    """No module of `reporting.pages` imports `cases`: a page reads nothing but its data."""
    bad = _crossing(_graph(), "reporting.pages", "cases")
    assert not bad, bad


def test_package_level_direction():
    """As packages: `cases` reaches no `reporting` module and `reporting.pages` no `cases`
    module, through any chain of project imports."""
    g = _graph()

    def reach(start):
        seen, todo = set(), [m for m in g if m == start or m.startswith(start + ".")]
        while todo:
            m = todo.pop()
            if m in seen:
                continue
            seen.add(m)
            todo.extend(g[m])
        return seen

    assert not [m for m in reach("cases") if m.split(".")[0] == "reporting"]
    assert not [m for m in reach("reporting.pages") if m.split(".")[0] == "cases"]


def test_only_the_registry_names_both():
    """Of the report layer only `reporting.registry` names modules of both `cases` and
    `reporting.pages` in its "module:function" strings."""
    import re

    both = []
    for name, path in _modules().items():
        if name.split(".")[0] not in ("cases", "reporting"):
            continue
        text = open(path).read()
        if re.search(r"[\"']cases\.\w+:\w+", text) and re.search(r"[\"']reporting\.pages\.\w+:\w+", text):
            both.append(name)
    assert both in ([], ["reporting.registry"]), both


def _quoted_reads(path):
    """The names a page reads from the constants its study quotes: ``<data>["quoted"]["name"]``
    and ``q["name"]`` (the pages call that dict ``q``)."""
    names = set()
    for node in ast.walk(ast.parse(open(path).read())):
        if not (isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant) and isinstance(node.slice.value, str)):
            continue
        v = node.value
        if (isinstance(v, ast.Name) and v.id == "q") or \
                (isinstance(v, ast.Subscript) and isinstance(v.slice, ast.Constant) and v.slice.value == "quoted"):
            names.add(node.slice.value)
    return names


def test_a_page_reads_what_its_study_quotes():
    """Each page of `reporting.pages` reads from ``data["quoted"]`` exactly the names its study
    declares in ``QUOTED`` (`reporting.registry.quoted`): none it is not given, none left unread;
    the values are plain (storable) data."""
    from reporting import registry, store

    mods = _modules()
    for r in registry.REPORTS:
        page = (r.render or "").partition(":")[0]
        if not page.startswith("reporting.pages."):
            continue
        given = registry.quoted(r)
        assert _quoted_reads(mods[page]) == set(given), (r.name, sorted(_quoted_reads(mods[page])), sorted(given))
        store.encode(given, f"{r.name} QUOTED")


def test_the_quoted_reads_are_found():
    """`_quoted_reads` sees both spellings, nested reads and reads in helpers."""
    mods = _modules()
    assert _quoted_reads(mods["reporting.pages.near_contact"]) == {"angles", "ref", "targets"}
    assert _quoted_reads(mods["reporting.pages.lubrication_effect"]) == {"command", "runs"}


def test_no_import_cycle():
    g = _graph()
    state, cycles = {}, []

    def visit(v, stack):
        state[v] = 1
        stack.append(v)
        for w in sorted(g[v]):
            if state.get(w) == 1:
                cycles.append(stack[stack.index(w):] + [w])
            elif w not in state:
                visit(w, stack)
        stack.pop()
        state[v] = 2

    for v in sorted(g):
        if v not in state:
            visit(v, [])
    assert not cycles, cycles[:5]


def test_no_function_over_100_lines():
    """No function of the packages is over 100 lines (the report layer's computed reports read
    analyse -> render rather than computing and rendering in one function)."""
    long = []
    for name, path in _modules().items():
        for node in ast.walk(ast.parse(open(path).read())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno + 1 > 100:
                long.append((name, node.name, node.end_lineno - node.lineno + 1))
    assert not long, long


def test_report_layer_functions_under_60_lines():
    """In the report layer (cases/, reporting/) no function is over 60 lines (the
    longest, the page writers, are 50-59)."""
    long = []
    for name, path in _modules().items():
        if name.split(".")[0] not in ("cases", "reporting"):
            continue
        for node in ast.walk(ast.parse(open(path).read())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno + 1 > 60:
                long.append((name, node.name, node.end_lineno - node.lineno + 1))
    assert not long, long
