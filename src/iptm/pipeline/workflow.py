"""Helpers of the Snakefile and its rule files (kept out of them: ``snakemake --lint`` wants rules
and functions apart).

Code dependencies are *computed*: :func:`code_deps` parses a rule script (``ast``, nothing is
imported or run), follows every ``import`` of an ``iptm`` module (or of a helper module beside the
script, ``workflow/scripts/<name>.py``) transitively, and returns the files as paths relative to the
workflow folder, so results are reused from another checkout of the same code and a change in any
module a rule really imports reruns it. What counts as an import:

- ``import iptm.a.b`` / ``from iptm.a import b`` / relative imports, also inside functions (lazy
  imports run too); importing ``iptm.a.b`` runs ``iptm/__init__.py`` and ``iptm/a/__init__.py``, so
  those count as well;
- a string constant naming an ``iptm`` module (``resources.files("iptm.data.cycles")``): dynamic
  imports and package data; a string naming a folder brings every file in it (the drive cycles);
- config validation imports a group's schema module by name (``GROUP_SCHEMAS``): a call
  ``validate_group("mpc", ...)`` counts as an import of the mpc schema's module; a call with a
  computed group name counts every group name written as a string in that module; a call of
  ``load_config`` or ``validate_config`` counts every schema. The config package itself
  (``iptm/config/``: the registry and its own calls) is not scanned for these, else every rule
  would depend on every stage through ``GROUP_SCHEMAS``.
"""
from __future__ import annotations

import ast
import functools
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:   # the Snakefile imports this module first: the sweep's types only for mypy
    from iptm.run.sweep import SweepSetup

_MODULE_STRING = re.compile(r"^(iptm(?:\.\w+)*)(?::\w+)?$")


class CodeIndex:
    """Static import graph of ``src/iptm`` (and the rule scripts) below ``workflow_dir``."""

    def __init__(self, workflow_dir: str | os.PathLike):
        self.root = Path(workflow_dir).resolve()
        self.src = self.root / "src"
        self.scripts = self.root / "workflow" / "scripts"

    # -- module name <-> file ---------------------------------------------------------------
    def module_file(self, name: str) -> Path | None:
        """The file (or package folder, for data packages) of an ``iptm`` module name."""
        base = self.src.joinpath(*name.split("."))
        if base.with_suffix(".py").is_file():
            return base.with_suffix(".py")
        if (base / "__init__.py").is_file():
            return base / "__init__.py"
        if base.is_dir():
            return base
        return None

    def _package_inits(self, name: str) -> list[Path]:
        parts = name.split(".")
        out = []
        for i in range(1, len(parts)):
            init = self.src.joinpath(*parts[:i], "__init__.py")
            if init.is_file():
                out.append(init)
        return out

    def _module_name(self, path: Path) -> str | None:
        try:
            rel = path.relative_to(self.src)
        except ValueError:
            return None
        parts = list(rel.with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        return ".".join(parts)

    # -- imports of one file ---------------------------------------------------------------
    @functools.lru_cache(maxsize=None)  # noqa: B019 (one index per workflow, lives as long)
    def direct(self, path: Path) -> tuple[Path, ...]:
        """Files a module or script imports directly (iptm modules and sibling helpers)."""
        tree = ast.parse(path.read_text(), filename=str(path))
        mod = self._module_name(path)
        is_pkg = path.name == "__init__.py"
        names: set[str] = set()
        local: set[Path] = set()
        strings: set[str] = set()
        groups: set[str] = set()
        computed_group = False
        in_config_pkg = mod is not None and (mod == "iptm.config" or mod.startswith("iptm.config."))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and not in_config_pkg:
                fn = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
                if fn in ("load_config", "validate_config"):
                    groups.update(_group_schemas())
                elif fn == "validate_group" and node.args:
                    a0 = node.args[0]
                    if isinstance(a0, ast.Constant) and isinstance(a0.value, str):
                        groups.add(a0.value)
                    else:
                        computed_group = True
            if isinstance(node, ast.Import):
                for a in node.names:
                    names.add(a.name)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    if mod is None:
                        continue
                    pkg = mod.split(".") if is_pkg else mod.split(".")[:-1]
                    pkg = pkg[: len(pkg) - (node.level - 1)]
                    base = ".".join([*pkg, *([base] if base else [])])
                names.add(base)
                for a in node.names:
                    names.add(f"{base}.{a.name}")  # a submodule, if such a file exists
            elif isinstance(node, ast.Constant) and isinstance(node.value, str):
                strings.add(node.value)
        if not in_config_pkg:
            for v in strings:
                m = _MODULE_STRING.match(v)
                if m and "." in m.group(1):
                    names.add(m.group(1))
                    pkg_dir = self.src.joinpath(*m.group(1).split("."))
                    if pkg_dir.is_dir():  # a package named in a string: its data files too
                        local.add(pkg_dir)
            schemas = _group_schemas()
            if computed_group:
                groups.update(v for v in strings if v in schemas)
            names.update(schemas[g].split(":")[0] for g in groups if g in schemas)
        out: set[Path] = set()
        for n in names:
            top = n.split(".")[0]
            if top == "iptm":
                f = self.module_file(n)
                if f is not None:
                    out.add(f)
                    out.update(self._package_inits(n))
            elif path.parent != self.src and (path.parent / f"{top}.py").is_file():
                local.add(path.parent / f"{top}.py")  # a helper module beside the script
        out.update(local)
        out.discard(path)
        return tuple(sorted(out))

    def closure(self, paths: Iterable[Path]) -> list[Path]:
        """Every file reachable from ``paths`` through imports (``paths`` included)."""
        seen: set[Path] = set()
        todo = [Path(p).resolve() for p in paths]
        while todo:
            p = todo.pop()
            if p in seen:
                continue
            seen.add(p)
            if p.is_dir():  # a data package: every file in it
                seen.update(f for f in p.rglob("*") if f.is_file() and "__pycache__" not in f.parts)
                continue
            if p.suffix == ".py":
                todo.extend(self.direct(p))
        return sorted(f for f in seen if f.is_file())

    def relative(self, files: Iterable[Path]) -> list[str]:
        """Paths relative to the working directory, which is the workflow folder unless
        ``--directory`` says otherwise (then they still name the same files)."""
        cwd = Path.cwd().resolve()
        return [str(f.relative_to(self.root)) if cwd == self.root else os.path.relpath(f, cwd) for f in files]


def _group_schemas() -> dict[str, str]:
    from iptm.config.schema import GROUP_SCHEMAS

    return GROUP_SCHEMAS


@functools.lru_cache(maxsize=None)
def _index(workflow_dir: str) -> CodeIndex:
    return CodeIndex(workflow_dir)


def code_deps(script: str, workflow_dir: str | os.PathLike) -> list[str]:
    """Inputs for a rule's ``code=``: the rule script and every file it imports, transitively
    within iptm, relative to ``workflow_dir``. ``script`` is written as in the rule's ``script:``
    (``"../scripts/x.py"``) or relative to ``workflow/scripts`` (``"x.py"``)."""
    idx = _index(str(Path(workflow_dir).resolve()))
    path = idx.scripts / Path(script).name if script.startswith("../scripts/") else idx.scripts / script
    if not path.is_file():
        raise FileNotFoundError(f"rule script {script!r} not found at {path}")
    return idx.relative(idx.closure([path]))


def module_deps(*modules: str, workflow_dir: str | os.PathLike) -> list[str]:
    """As :func:`code_deps` for a ``run:`` block: the files of the named iptm modules and of
    everything they import."""
    idx = _index(str(Path(workflow_dir).resolve()))
    files = []
    for m in modules:
        f = idx.module_file(m)
        if f is None:
            raise ModuleNotFoundError(f"module {m!r} not found under {idx.src}")
        files += [f, *idx._package_inits(m)]
    return idx.relative(idx.closure(files))


def slices(cfg: Mapping[str, Any], *groups: str) -> dict[str, Any]:
    """Only the config groups a rule uses, for params: a change elsewhere does not rerun it."""
    return {g: cfg[g] for g in groups}


# -- input and params functions of the rule files --------------------------------------------
def catalyst_trip(wildcards, drives: Mapping[str, Any], res: str) -> dict[str, str]:
    trip = drives[wildcards.drive].get("trip")
    return {"trip": f"{res}/{trip}"} if trip else {}


# the ego trips and condition tags of run ids (rules run_<drive>): bin7, bin7_q30; warm_m20
TRIP_PATTERN = r"bin\d+(_q[0-9.]+)?"
CONDITION_TAG_PATTERN = r"(warm|cold)_[mp][0-9.]+"


# -- run batches: the closed-loop runs of one ego trip in one job ----------------------------
# A run takes 1-10 s of CPU; as a job of its own it also paid about 2 s: a Python start with its
# imports, and Snakemake's bookkeeping of one more of ~500 ready jobs (sweep=bins_all). So rule
# run_<drive> makes every run of one ego trip (and condition) in one process.
BATCH_CONTROLLERS_EXCLUDED = ("dp", "ecms")   # rule optimum_run's: a DP is a long job of its own


RunKind = tuple[str, str | None, int | None]   # (controller, preview, h_r) of a run in a batch


@dataclass(frozen=True)
class RunBatch:
    """The runs that one job of rule ``run_<drive>`` (``run_<drive>_conditions``) makes: every run
    of the sweep in that drive on one ego trip (wildcard ``trip``) and one condition (``tag``).
    ``kinds`` are their (controller, preview, h_r), in the order of their ids: the same for every
    trip and tag, as the sweep's runs are the product of cases, trips, horizons and conditions."""
    drive: str
    kinds: tuple[RunKind, ...]
    tagged: bool

    @property
    def rule(self) -> str:
        return f"run_{self.drive}_conditions" if self.tagged else f"run_{self.drive}"

    @property
    def name(self) -> str:
        """The job's name pattern (logs, benchmarks): ``{trip}`` or ``{trip}-{tag}``."""
        return "{trip}-{tag}" if self.tagged else "{trip}"

    def run_id_pattern(self, kind: RunKind) -> str:
        """The id of the run of ``kind`` with wildcards ``{trip}`` (and ``{tag}``): iptm.run.spec's
        run_id, the one place that spells a run id."""
        from iptm.run.spec import run_id

        return run_id("{trip}", self.drive, *kind, tag="{tag}" if self.tagged else None)

    def run_ids(self, wildcards) -> list[str]:
        values = {"trip": wildcards.trip, "tag": getattr(wildcards, "tag", "")}
        return [self.run_id_pattern(k).format(**values) for k in self.kinds]


def run_batches(runs: Iterable[Any]) -> dict[str, RunBatch]:
    """rule name -> its batch, for the sweep's runs (``RunSpec``s; the DP and A-ECMS runs are rule
    optimum_run's and left out): ``run_<drive>``, and ``run_<drive>_conditions`` for the runs of a
    conditions sweep's tagged conditions (its untagged one, the conditions group itself, is the
    first's)."""
    from types import SimpleNamespace

    from iptm.run.spec import run_id

    kinds: dict[tuple[str, str, str | None], set[RunKind]] = {}
    for r in runs:
        if r.controller not in BATCH_CONTROLLERS_EXCLUDED:
            kinds.setdefault((r.drive, r.trip, r.tag), set()).add((r.controller, r.preview, r.h_r))
    out: dict[str, RunBatch] = {}
    first: dict[str, str] = {}   # rule -> the trip its batch was made from (for the error)
    for (drive, trip, tag), ks in sorted(kinds.items(), key=lambda kv: (kv[0][0], kv[0][1], kv[0][2] or "")):
        batch = RunBatch(drive, tuple(sorted(ks, key=lambda k: run_id("", drive, *k))), tag is not None)
        if out.setdefault(batch.rule, batch) != batch:   # not a product: a sweep these rules cannot batch
            this, other = SimpleNamespace(trip=trip, tag=tag), SimpleNamespace(trip=first[batch.rule], tag=tag)
            raise ValueError(f"runs of {trip} ({drive}{f', {tag}' if tag else ''}): {batch.run_ids(this)}; every "
                             f"ego trip and condition of a drive must have the same runs, here those of "
                             f"{other.trip}: {out[batch.rule].run_ids(other)}")
        first.setdefault(batch.rule, trip)
    return out


def batch_inputs(wildcards, batch: RunBatch, res: str, code: list[str], nlp: str | None = None,
                 sweep: SweepSetup | None = None) -> dict[str, Any]:
    """The inputs of a batch: those of its runs (:func:`run_inputs`), each file once."""
    from types import SimpleNamespace

    inp: dict[str, Any] = {}
    for rid in batch.run_ids(wildcards):
        for key, value in run_inputs(SimpleNamespace(run_id=rid), res, code, nlp, sweep).items():
            if key == "code":
                inp["code"] = list(dict.fromkeys([*inp.get("code", []), *value]))
            else:
                inp[key] = value
    return inp


def batch_params(wildcards, batch: RunBatch, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """``params.runs`` of a batch: run id -> that run's config (:func:`run_params`), so a change
    of any reruns the batch and a change elsewhere none."""
    from types import SimpleNamespace

    return {rid: run_params(SimpleNamespace(run_id=rid), cfg) for rid in batch.run_ids(wildcards)}


def plugin_code(wildcards, s: SweepSetup) -> list[str]:
    """The source file of a plug-in controller's module (a user's package, outside the checkout:
    an absolute path), so that a change of it reruns its runs; none for the project's controllers,
    whose code is the run script's (``code``)."""
    import importlib.util

    from iptm.run.config import catalogue_entry
    from iptm.run.spec import CONTROLLERS, parse_run_id

    spec = parse_run_id(wildcards.run_id)
    if spec.controller in CONTROLLERS:
        return []
    module = catalogue_entry(s.controllers, spec.controller).cls.partition(":")[0]
    if module.split(".")[0] == "iptm":
        return []
    try:
        found = importlib.util.find_spec(module)
    except ModuleNotFoundError:
        found = None
    return [found.origin] if found is not None and found.origin and os.path.isfile(found.origin) else []


def run_inputs(wildcards, res: str, code: list[str], nlp: str | None = None,
               sweep: SweepSetup | None = None) -> dict[str, Any]:
    """The inputs of a run rule: the driven trip, the forecast of an estimated preview, the eco
    plans of an eco run with a preview, (``nlp``) the compiled NLPs an MPC run waits for, and
    (``sweep``, its controller catalogue) a plug-in controller's module file."""
    from iptm.run.spec import parse_run_id

    spec = parse_run_id(wildcards.run_id)
    ego = f"{res}/ego/{spec.trip}"
    inp: dict[str, Any] = {"trip": f"{ego}/trip_{spec.drive}.parquet", "code": code}
    if sweep is not None:
        extra = plugin_code(wildcards, sweep)
        if extra:
            inp["code"] = [*code, *extra]
    if spec.needs_forecast:
        inp["forecast"] = f"{ego}/forecast.parquet"
    if spec.needs_plans:
        inp["plans"] = f"{ego}/eco_plans.parquet"
    if nlp is not None and spec.controller == "mpc":
        inp["nlp"] = nlp
    return inp


def run_params(wildcards, cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The config of the run the wildcard names (:func:`iptm.run.config.run_config`; a run rule's
    ``params.runs`` maps its run ids to these), so a change elsewhere does not rerun it."""
    from iptm.run.config import run_config
    from iptm.run.spec import parse_run_id

    return run_config(parse_run_id(wildcards.run_id), cfg)


def optimum_trips(s: SweepSetup, runs: Iterable[Any], rep: Mapping[int, str]) -> list[tuple[str, str]]:
    """(trip, drive) pairs that get a DP optimum and an A-ECMS run: every ego trip of the sweep's
    runs, or (``sweep.optimum: representative``) only each bin's representative ego's."""
    from iptm.traffic.ego import label_bin

    pairs = {(r.trip, r.drive) for r in runs}
    if s.sweep.optimum == "representative":
        pairs = {(t, d) for t, d in pairs if rep.get(label_bin(t) or 0) == t}
    return sorted(pairs)


def convergence_trips(s: SweepSetup, opt_trips: Iterable[tuple[str, str]]) -> list[tuple[str, str]]:
    """The optimum trips whose DP is solved again on the refined grid (rule optimum_refine):
    those in the bins of ``sweep.convergence_bins`` (a listed bin the sweep does not run has none),
    or every one when it is null."""
    from iptm.traffic.ego import label_bin

    bins = s.sweep.convergence_bins
    return [(t, d) for t, d in opt_trips if bins is None or label_bin(t) in bins]


# -- Snakemake's own config ------------------------------------------------------------------
SNAKEMAKE_KEYS = ("results_dir", "overrides", "seed")


def split_overrides(value: Any) -> list[str]:
    """``overrides`` as given: a list of Hydra overrides, or one string (``overrides=sweep=bins_all``,
    several separated by commas outside brackets: ``overrides=sweep=bins_all,mpc.h_r=10``)."""
    from iptm.config import ConfigError

    if value is None:
        return []
    if isinstance(value, str):
        out, depth, cur = [], 0, ""
        for ch in value:
            if ch in "[{(":
                depth += 1
            elif ch in "]})":
                depth -= 1
            if ch == "," and depth == 0:
                out.append(cur)
                cur = ""
            else:
                cur += ch
        out.append(cur)
        return [o.strip() for o in out if o.strip()]
    if isinstance(value, (list, tuple)) and all(isinstance(o, str) for o in value):
        return list(value)
    raise ConfigError(f"overrides = {value!r}: not allowed; allowed: a list of Hydra overrides "
                      "(overrides='[\"sweep=bins_all\",\"mpc.h_r=10\"]') or one string (overrides=sweep=bins_all)")


def check_snakemake_keys(config: Mapping[str, Any]) -> None:
    """Every top-level key of Snakemake's config is ours: results_dir, overrides, seed, or a conf/
    group (from a --configfile). A typo (results_dri) is an error naming the allowed keys."""
    import difflib

    from iptm.config import GROUP_SCHEMAS, ConfigError

    allowed = [*SNAKEMAKE_KEYS, *sorted(GROUP_SCHEMAS)]
    bad = [k for k in config if k not in allowed]
    if bad:
        k = bad[0]
        near = difflib.get_close_matches(str(k), allowed, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise ConfigError(f"config key {k!r} = {config[k]!r}: unknown{hint}; allowed keys: {', '.join(allowed)} "
                          "(a conf/ group takes a mapping of its values or the name of one of its files)")


def snakemake_config(config: Mapping[str, Any], basedir: str | os.PathLike) -> tuple[dict[str, Any], str, list[str]]:
    """Snakemake's ``config`` -> (validated Hydra config, results folder, overrides).

    Group values from a ``--configfile`` (``vehicle: {mass_kg: 1700}``) are merged over the
    composed tree; a group given as a string selects a file of the group (``conditions: cold_start``).
    Everything is validated once, here, before any job: each group, then the rules between groups.
    """
    from iptm.config import GROUP_SCHEMAS, ConfigError, load_config

    check_snakemake_keys(config)
    overrides = split_overrides(config.get("overrides"))
    values: dict[str, Any] = {}
    for k, v in config.items():
        if k in GROUP_SCHEMAS:
            if isinstance(v, str):
                overrides.append(f"{k}={v}")
            else:
                values[k] = v
    if "seed" in config:
        values["seed"] = config["seed"]
    res = config.get("results_dir", "results")
    if not isinstance(res, str) or not res:
        raise ConfigError(f"results_dir = {res!r}: not allowed; allowed: a folder name")
    cfg = load_config(overrides, config_dir=Path(basedir) / "conf", values=values or None, for_sweep=True)
    return cfg, res, overrides


def is_default_config(config: Mapping[str, Any], overrides: list[str]) -> bool:
    """The run uses the config the README documents (no overrides, no conf/ group values from a
    --configfile, the default seed; any results_dir): its README blocks are checked."""
    from iptm.config import GROUP_SCHEMAS

    return not overrides and not any(k in GROUP_SCHEMAS for k in config) and "seed" not in config


# -- the HTML report (workflow/rules/report_html.smk) ---------------------------------------------
CAPTIONS_DIR = "workflow/report/captions"   # relative to the workflow folder


def report_item(path: str, workflow_dir: str | os.PathLike, name: str | None = None):
    """``path`` flagged for Snakemake's report with the caption, category and labels of its entry
    in :mod:`iptm.report.contents` (looked up by ``name``, default the file's name: a table's HTML
    page takes its CSV's entry). No entry, or no caption file: an error naming the file."""
    from snakemake.io import report

    from iptm.report.contents import caption_file, entry, labels

    key = name or Path(path).name
    e = entry(key)
    caption = caption_file(e, Path(workflow_dir) / CAPTIONS_DIR)
    # captions are resolved against the rule file's folder (workflow/rules)
    rel = os.path.relpath(caption, Path(workflow_dir) / "workflow" / "rules")
    return report(path, caption=rel, category=e.category, subcategory=e.subcategory or e.kind + "s",
                  labels=labels(key))

