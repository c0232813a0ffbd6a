"""Import layering, read from the source (every import statement, also those inside functions):
no cycle between modules, analysis/ never imports solver_adapters/, pipebench/ never analysis/;
and the one module that starts solver processes (pipebench/runner.py)."""

import ast

from conftest import ROOT

PACKAGES = ("pipebench", "analysis", "solver_adapters", "references", "reports", "verification")
FORBIDDEN = [("analysis", "solver_adapters"), ("pipebench", "analysis")]


def module_name(path):
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules():
    found = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            found[module_name(path)] = path
    return found


def imports(name, path, known):
    """Project modules that module `name` imports, each resolved to the deepest known module."""
    is_package = path.name == "__init__.py"
    targets = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = name.split(".") if is_package else name.split(".")[:-1]
                anchor = anchor[:len(anchor) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            candidates = [f"{base}.{alias.name}" for alias in node.names] + [base]
        else:
            continue
        for candidate in candidates:
            parts = candidate.split(".")
            while parts and ".".join(parts) not in known:
                parts.pop()
            if parts:
                targets.add(".".join(parts))
                break
    targets.discard(name)
    return targets


def graph():
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def cycles(edges):
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_walk_sees_the_imports_it_must_judge():
    edges = graph()
    assert "pipebench.binning" in edges["pipebench.result"]
    assert "verification.dem.contact" in edges["solver_adapters.yade.contact"]
    assert "solver_adapters.yade.contact" in edges["verification.dem.run"]  # inside a function
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle():
    assert cycles(graph()) == []


def test_no_forbidden_arrow():
    bad = [(src, dst) for src, targets in graph().items() for dst in sorted(targets)
           for low, high in FORBIDDEN
           if src.split(".")[0] == low and dst.split(".")[0] == high]
    assert bad == []


def test_every_room_is_an_adapter_and_dispatch_covers_every_schema_solver():
    import types

    import solver_adapters
    from pipebench.adapter import Adapter, protocol_errors
    from pipebench.config import load_schema

    def solver_enums(node):
        """Every enum of the schema that names a solver (cases, stability points, solvers_to_run)."""
        if isinstance(node, dict):
            if {"openfoam", "sph"} <= set(node.get("enum", [])):
                yield set(node["enum"])
            for value in node.values():
                yield from solver_enums(value)
        elif isinstance(node, list):
            for value in node:
                yield from solver_enums(value)

    enums = list(solver_enums(load_schema()))
    assert len(enums) >= 2  # the case's `solvers` and the stability point's `solver` at least
    allowed = set().union(*enums)
    assert allowed == set(solver_adapters.ADAPTERS)  # every solver the config may name has a room
    assert set(solver_adapters.ROOMS) == allowed | {"yade"}
    for name in solver_adapters.ROOMS:
        room = solver_adapters.adapter(name)
        assert isinstance(room, Adapter) and protocol_errors(room) == [], name
    # the check can fail: a room without read, and one whose run takes other parameters
    half = types.ModuleType("half")
    half.render, half.run = (lambda scene, case_dir: None), (lambda scene, case_dir, budget=1: None)
    assert not isinstance(half, Adapter)
    assert protocol_errors(half) == [
        "half.run('scene', 'case_dir'): must take ('scene', 'case_dir', 'budget_s')", "half: no read()"]


# The one place that starts a process and keeps it running beside this one (budget, log, group
# kill, death signal, monitor): pipebench/runner.py. tests/test_faults.py starts Snakemake itself,
# the workflow under test, reading its output while it runs so as to SIGKILL it mid-run.
POPEN_ALLOWED = {"pipebench/runner.py", "tests/test_faults.py"}
# subprocess.run of a short tool that ends by itself, outside the tests (which run snakemake, ss,
# sacct, mount and ps freely): git rev-parse for provenance, the plugin's cmake build, the Snakemake
# report, a picture drawn in a process of its own with a timeout (VTK), the SPH probe's one child
# per sweep point; a solver is never started this way.
RUN_ALLOWED = {"pipebench/result.py", "solver_adapters/lammps/plugin.py", "reports/build.py",
               "reports/pictures.py", "scripts/sph_probe.py"}
# the diagnostic scripts' helper, which re-executes a script with the LAMMPS loader path: it starts
# no other program
EXEC_SELF_ALLOWED = {"scripts/lammps_diag.py"}
SPAWNERS = {"os": {"system", "popen", "fork", "forkpty", "posix_spawn", "posix_spawnp", "spawnl",
                   "spawnle", "spawnlp", "spawnv", "spawnve", "spawnvp", "execv", "execve", "execvp"},
            "subprocess": {"Popen", "run", "call", "check_call", "check_output", "getoutput",
                           "getstatusoutput"}}


def process_starts(source):
    """(line, 'module.name') for each process started in the source: an attribute call of
    os/subprocess, a name imported from them, or shell=True anywhere."""
    tree = ast.parse(source)
    imported = {alias.asname or alias.name: f"{node.module}.{alias.name}"
                for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module in SPAWNERS
                for alias in node.names if alias.name in SPAWNERS[node.module]}
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        func = node.func
        if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name) \
                and func.attr in SPAWNERS.get(func.value.id, ()):
            found.append((node.lineno, f"{func.value.id}.{func.attr}"))
        elif isinstance(func, ast.Name) and func.id in imported:
            found.append((node.lineno, imported[func.id]))
        if any(k.arg == "shell" and not (isinstance(k.value, ast.Constant) and k.value.value is False)
               for k in node.keywords):
            found.append((node.lineno, "shell=True"))
    return found


def python_sources():
    for folder in (*PACKAGES, "scripts", "workflows", "tests"):
        yield from sorted((ROOT / folder).rglob("*.py"))


def test_only_the_runner_starts_a_solver():
    bad = []
    for path in python_sources():
        rel = path.relative_to(ROOT).as_posix()
        for line, call in process_starts(path.read_text()):
            allowed = ((call == "subprocess.Popen" and rel in POPEN_ALLOWED)
                       or (call == "subprocess.run" and (rel in RUN_ALLOWED or rel.startswith("tests/")))
                       or (call == "os.execve" and rel in EXEC_SELF_ALLOWED))
            if not allowed:
                bad.append(f"{rel}:{line}: {call} (start solvers with pipebench.runner.run_logged)")
    assert bad == []
    for smk in [ROOT / "Snakefile", *sorted((ROOT / "workflows").rglob("*.smk"))]:
        assert "Popen" not in smk.read_text() and "shell=True" not in smk.read_text(), smk
    # the walk sees what it must judge: the runner's Popen, an imported name, shell=True
    assert (ROOT / "pipebench/runner.py") in set(python_sources())
    runner = (ROOT / "pipebench/runner.py").read_text()
    assert [call for _, call in process_starts(runner)] == ["subprocess.Popen"]
    probe = "from subprocess import Popen as P\nimport os\nP(['x'])\nos.system('x')\nrun(['x'], shell=True)\n"
    assert process_starts(probe) == [(3, "subprocess.Popen"), (4, "os.system"), (5, "shell=True")]
