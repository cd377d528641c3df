"""The package layout: one package per paper, generic modules that name no paper, no import cycle,
and an open registry (a user's module registers experiments the way a paper package does).
Reads source files and builds configs only: no compilation."""

import ast
import dataclasses
import pathlib
import re
import sys
import textwrap

import pytest

import mjxgait as mg
from mjxgait import config, experiments, registry

PACKAGE = pathlib.Path(mg.__file__).resolve().parent
PAPERS = sorted(p.name for p in (PACKAGE / "papers").iterdir() if (p / "__init__.py").exists())
PAPER_WORDS = re.compile(r"\b(rong2009|niehaus2007|hornby2005|hornby|kawai|lima)\w*")
PAPER_FILES = ("__init__.py", "config.py", "gait.py", "fitness.py", "experiment.py", "study.py")


def _modules() -> dict[str, pathlib.Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def test_every_paper_is_one_package_with_the_same_files():
    assert PAPERS == ["hornby2005", "kawai", "lima", "niehaus2007", "rong2009"]
    for paper in PAPERS:
        missing = [f for f in PAPER_FILES if not (PACKAGE / "papers" / paper / f).exists()]
        assert not missing, f"papers/{paper} lacks {missing}"
    assert sorted(p.name for p in (PACKAGE / "papers").glob("*.py")) == ["__init__.py"]


def test_generic_modules_name_no_paper():
    """Generic code may cite a paper as prose ("Rong et al. 2009, eq. 7"), never by its package
    name: a paper's constants, gaits and fitness live in ``mjxgait/papers/<paper>/``."""
    offenders = []
    for name, path in _modules().items():
        if name == "mjxgait.papers" or name.startswith("mjxgait.papers."):
            continue
        for i, line in enumerate(path.read_text().splitlines(), 1):
            if PAPER_WORDS.search(line):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{i}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


def _imports(path: pathlib.Path, module: str, known: set[str]) -> set[str]:
    """mjxgait modules imported anywhere in ``path`` (top level or inside functions)."""
    out = set()
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1] + ([base] if base else []))
            names = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for n in names:
            while n and n not in known:
                n = n.rpartition(".")[0]
            if n and n != module:
                out.add(n)
    return out


def test_no_import_cycle():
    """A package's ``__init__`` importing its own submodules is not a cycle; anything else is."""
    mods = _modules()
    known = set(mods)
    graph = {m: {d for d in _imports(p, m, known) if not m.startswith(d + ".")} for m, p in mods.items()}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycle = stack[stack.index(d):] + [d]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_registry_is_discovered_from_the_paper_packages():
    names = experiments.available()
    assert {"rong2009", "niehaus2007", "lima", "kawai", "hornby2005-openr-pace", "hornby2005-ers110-seeded"} <= set(names)
    for name, entry in experiments.entries().items():
        assert issubclass(entry.config, config.BaseConfig), name
        # a paper's package, or the one built-in entry (a robot of one's own, mjxgait.experiment)
        assert entry.config.__module__.startswith("mjxgait.papers.") or name == "own", name


def test_configs_check_ranges_choices_and_presets_before_building():
    with pytest.raises(config.ConfigError, match="swarm_size must be >= 2"):
        experiments.get("rong2009", swarm_size=1)
    with pytest.raises(config.ConfigError, match="schedule must be one of"):
        experiments.get("rong2009", schedule="eq9")
    with pytest.raises(config.ConfigError, match="duration must be a finite number"):
        experiments.get("rong2009", duration=float("inf"))
    with pytest.raises(config.ConfigError, match="robot must be one of"):
        experiments.get("niehaus2007", robot="no_such_robot")
    with pytest.raises(config.ConfigError, match="fixes gait"):
        experiments.get("hornby2005-ers110", gait="openr-pace")
    with pytest.raises(config.ConfigError, match="unknown Rong2009Config key"):
        experiments.get("rong2009", swarm=3)
    cfg = config.make_config(mg.papers.lima.LimaConfig, {"accept_tol": "inf", "iterations": "7"})
    assert cfg.accept_tol == float("inf") and cfg.iterations == 7
    # the base class's ranges hold for a field a subclass re-declares with a plain default
    with pytest.raises(config.ConfigError, match="iterations must be >= 1"):
        config.make_config(mg.papers.kawai.KawaiConfig, {"iterations": 0})
    # every preset of a paper with several experiments is a plain value of the shared config
    hb = {n: e for n, e in experiments.entries().items() if n.startswith("hornby2005")}
    assert len(hb) == 5 and len({e.config for e in hb.values()}) == 1
    for name, e in hb.items():
        c = config.make_config(e.config, e.preset)
        assert all(getattr(c, k) == v for k, v in e.preset.items()), name


def test_every_experiment_states_its_fitness_unit():
    """Each entry's experiment carries the unit of its own fitness (cm/min for the §II-C score,
    not the cm/s of a forward speed)."""
    units = {}
    for name in ("rong2009", "hornby2005-ers110", "lima", "kawai", "niehaus2007"):
        units[name] = experiments.get(name).fitness_unit
    assert units == {"rong2009": "cm/s", "hornby2005-ers110": "cm/min", "lima": "m", "kawai": "cm",
                     "niehaus2007": "cm"}


def test_a_users_module_registers_experiments_like_a_paper(tmp_path, monkeypatch):
    (tmp_path / "my_sphere.py").write_text(textwrap.dedent('''
        import dataclasses
        import mjxgait as mg
        from mjxgait.config import BaseConfig, param
        from mjxgait.experiments import Entry, Experiment

        @dataclasses.dataclass(frozen=True)
        class SphereConfig(BaseConfig):
            iterations: int = 3
            robot: str = "aibo_ers7"
            dim: int = param(2, ge=1)

        def build(c):
            return Experiment("my-sphere", c, mg.benchmarks.benchmark("sphere", c.dim),
                              mg.optim.PSO(swarm_size=4), c.iterations, fitness_unit="1")

        ENTRIES = (Entry("my-sphere", SphereConfig, build, "a user's sphere"),)
    '''))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(registry, "_REGISTRY", dict(experiments.entries()))
    assert experiments.register_module("my_sphere") == ("my-sphere",)
    exp = experiments.get("my-sphere", dim=3)
    assert exp.problem.space.dim == 3 and dataclasses.asdict(exp.config)["dim"] == 3
    with pytest.raises(config.ConfigError, match="registered twice"):
        experiments.register(dataclasses.replace(experiments.entries()["my-sphere"], description="another"))
    with pytest.raises(config.ConfigError, match="cannot import experiment module"):
        experiments.register_module("no_such_module_here")
    sys.modules.pop("my_sphere", None)


def test_no_paper_looks_itself_up_in_the_registry():
    """A paper builds its experiments from its own entries (``build(ENTRY, ...)``); a lookup by name
    (``experiments.get("lima")``) is the registry calling back into the package it is loading."""
    calls = []
    for name, path in _modules().items():
        if not name.startswith("mjxgait.papers."):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr in ("get", "entries", "available")
                    and isinstance(node.func.value, ast.Name) and node.func.value.id in ("experiments", "registry")):
                calls.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {node.func.value.id}.{node.func.attr}")
    assert not calls, "\n".join(calls)


def test_papers_import_the_experiment_module_not_the_registry():
    """Only the registry loads papers: a paper importing it (or the ``experiments`` facade over it)
    would be imported by what it imports."""
    mods = _modules()
    known = set(mods)
    bad = [f"{m}: {d}" for m, p in mods.items() if m.startswith("mjxgait.papers.")
           for d in _imports(p, m, known) if d in ("mjxgait.registry", "mjxgait.experiments")]
    assert not bad, "\n".join(bad)


def test_a_broken_entry_point_is_named_and_skipped(monkeypatch, capsys):
    """A third-party plugin that fails to import leaves every other experiment (and `mjxgait run`'s
    lookup) working, with a warning naming it."""
    import importlib.metadata

    from mjxgait import cli

    class Broken:
        name, value, group = "broken_plugin", "no_such_module_xyz", registry.ENTRY_POINT_GROUP

        def load(self):
            raise ImportError("No module named 'no_such_module_xyz'")

    monkeypatch.setattr(registry, "_REGISTRY", {})
    monkeypatch.setattr(registry, "_SKIPPED", {})
    monkeypatch.setattr(registry, "_DISCOVERED", False)
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda group=None: [Broken()])
    with pytest.warns(RuntimeWarning, match="entry point 'broken_plugin' is skipped"):
        assert "rong2009" in registry.available()
    assert "no_such_module_xyz" in registry.skipped()["broken_plugin"]
    assert registry.get("rong2009", iterations=2).iterations == 2
    assert cli.main(["list"]) == 0 and "rong2009" in capsys.readouterr().out


def test_no_private_name_crosses_a_module():
    """``module._name`` of another mjxgait module is a private name used across modules: make it public
    or keep it at home."""
    mods = _modules()
    known = set(mods)
    offenders = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text())
        aliases: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mjxgait"):
                for a in node.names:
                    if f"{node.module}.{a.name}" in known:
                        aliases[a.asname or a.name] = f"{node.module}.{a.name}"
                    elif a.name.startswith("_") and not a.name.startswith("__") and node.module != name:
                        offenders.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: from {node.module} "
                                         f"import {a.name}")
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in known and a.asname:
                        aliases[a.asname] = a.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                    and node.attr.startswith("_") and not node.attr.startswith("__")
                    and aliases[node.value.id] != name):
                offenders.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {node.value.id}.{node.attr}")
    assert not offenders, "\n".join(offenders)
