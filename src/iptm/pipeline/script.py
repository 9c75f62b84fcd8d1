"""What every rule script in ``workflow/scripts/`` shares: logging to the rule's log file, and a
way to run the script outside Snakemake (for debugging), PyPSA-Eur's ``mock_snakemake`` idiom.

Snakemake runs a rule's script with a ``snakemake`` object in its globals (``input``, ``output``,
``params``, ``wildcards``, ``log``, ...). Each script starts with::

    from iptm.pipeline.script import mock_snakemake, setup_logging

    if "snakemake" not in globals():  # run on its own: python workflow/scripts/<script>.py
        snakemake = mock_snakemake("<rule>", <wildcard>="<example>")

so that ``python workflow/scripts/<script>.py`` builds the very job Snakemake would run: the rule
read from the checkout's real Snakefile with the project's config (``conf/``, composed and
validated as for ``snakemake``), its inputs, outputs, params, log and resources evaluated for the
given wildcards. The command line overrides the example wildcards and takes Snakemake's config
as ``snakemake`` does (``--config`` last)::

    python workflow/scripts/run_case.py --rule run_eco trip=bin8 \\
        --config results_dir=results_small 'overrides=["traffic=small"]'
    python workflow/scripts/run_case.py --rule optimum_run run_id=bin8-eco-dp

The script then runs in the checkout's folder (Snakemake's working directory), with its inputs
as a previous ``snakemake`` run left them: a missing input stops it with a message naming the
file and the command that makes it.

This module imports only the standard library at the top (Snakemake lazily, inside the
functions that need it): every rule's code inputs include it (``iptm.pipeline.workflow.code_deps``).
"""
from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any


def setup_logging(snakemake: Any) -> logging.Logger:
    """Send the library's logging to the rule's ``log:`` file (the first; ``main`` where there are two) and stderr."""
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if snakemake.log:
        handlers.append(logging.FileHandler(str(snakemake.log[0]), mode="w"))
    logging.basicConfig(level=logging.INFO, handlers=handlers, force=True,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    return logging.getLogger("iptm.workflow")


class MockError(ValueError):
    """A script run outside Snakemake was given something its rule does not allow."""


def _parse_argv(argv: Sequence[str], rule: str, example: Mapping[str, str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog=Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "script",
        description=f"Run the script of rule {rule!r} outside Snakemake (iptm.pipeline.script.mock_snakemake).")
    p.add_argument("wildcards", nargs="*", metavar="NAME=VALUE",
                   help="wildcard values (default: the script's example"
                   + (f": {' '.join(f'{k}={v}' for k, v in example.items())})" if example else ")"))
    p.add_argument("--rule", help=f"another rule that runs this script (default: {rule})")
    p.add_argument("--configfile", nargs="+", default=[], metavar="FILE",
                   help="Snakemake config files, as for snakemake")
    p.add_argument("--config", nargs="+", default=[], metavar="KEY=VALUE",
                   help="Snakemake config, as for snakemake (results_dir=..., 'overrides=[...]')")
    return p.parse_args(list(argv))


def _split_pairs(pairs: Sequence[str]) -> dict[str, str]:
    out = {}
    for item in pairs:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise MockError(f"argument {item!r}: not allowed; allowed: a wildcard as NAME=VALUE "
                            "(Snakemake config goes after --config)")
        out[name] = value
    return out


def find_root(start: str | os.PathLike | None = None) -> Path:
    """The checkout: the first folder from ``start`` (default: the running script's folder, else
    the working directory) upwards that holds a ``Snakefile``."""
    if start is None:
        main_file = getattr(sys.modules.get("__main__"), "__file__", None)
        start = Path(main_file).parent if main_file else Path.cwd()
    here = Path(start).resolve()
    for d in (here, *here.parents):
        if (d / "Snakefile").is_file():
            return d
    raise MockError(f"no Snakefile in {here} or above it: run the script from inside the checkout")


@contextlib.contextmanager
def open_workflow(root: str | os.PathLike, config: Mapping[str, Any] | None = None,
                  configfiles: Sequence[str | os.PathLike] = ()) -> Iterator[Any]:
    """The checkout's Snakefile parsed as ``snakemake`` parses it (same config and checks), as a
    Snakemake ``Workflow``; the working directory is ``root`` while it is open."""
    from snakemake.api import SnakemakeApi
    from snakemake.settings.enums import Quietness
    from snakemake.settings.types import ConfigSettings, DAGSettings, OutputSettings, ResourceSettings

    root = Path(root).resolve()
    for f in configfiles:
        if not Path(f).is_file():
            raise MockError(f"--configfile {f}: no such file")
    settings = ConfigSettings(config=dict(config or {}), configfiles=[Path(f).resolve() for f in configfiles])
    with SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
        wapi = api.workflow(ResourceSettings(), settings, snakefile=root / "Snakefile", workdir=root)
        workflow = wapi._workflow  # the parsed workflow (what WorkflowApi.dag() runs on)
        workflow.dag_settings = DAGSettings(rerun_triggers=[])
        yield workflow


def rule_job(workflow: Any, rule: str, wildcards: Mapping[str, str], check_inputs: bool = True) -> Any:
    """The ``snakemake`` object Snakemake gives the script of ``rule`` for ``wildcards``: inputs,
    outputs, params, log, resources evaluated by Snakemake itself on the parsed workflow."""
    from snakemake.dag import DAG
    from snakemake.iocontainers import Snakemake
    from snakemake.jobs import Job

    names = sorted(r.name for r in workflow.rules if r.script)
    if rule not in names:
        raise MockError(f"rule {rule!r}: not a rule with a script; allowed: {', '.join(names)}")
    r = workflow.get_rule(rule)
    given, wanted = set(wildcards), set(r.wildcard_names)
    if given != wanted:
        raise MockError(f"rule {rule} wildcards {sorted(given) or 'none'}: not allowed; "
                        f"allowed: exactly {sorted(wanted) or 'none'}")
    wc = {k: str(v) for k, v in wildcards.items()}
    out, _ = r.expand_output(wc)
    if not all(r.is_producer(str(f)) for f in out):
        constraints = {**workflow.wildcard_constraints, **r.wildcard_constraints}
        raise MockError(f"rule {rule} wildcards {wc}: not allowed by its wildcard_constraints "
                        f"{ {k: constraints[k] for k in wanted if k in constraints} }")
    job = Job(r, DAG(workflow, rules=[r]), wc)
    missing = [f for f in job.input if not os.path.exists(f)]
    if check_inputs and missing:
        raise MockError(f"rule {rule}: input {missing[0]} does not exist ({len(missing)} missing); make it "
                        f"first: .venv/bin/snakemake -j2 {missing[0]} (with the same --config)")
    scriptdir = (Path(r.snakefile).parent / r.script).resolve().parent
    return Snakemake(job.input, job.output, job.params, job.wildcards, job.threads, job.resources, job.log,
                     workflow.config, r.name, None, scriptdir=str(scriptdir))


def mock_snakemake(rule: str, argv: Sequence[str] | None = None, root: str | os.PathLike | None = None,
                   **wildcards: str) -> Any:
    """The ``snakemake`` object of ``rule`` for a script run outside Snakemake (see the module
    docstring). ``wildcards`` are the script's example; ``argv`` (default ``sys.argv[1:]``)
    overrides them and passes ``--config``/``--configfile``/``--rule``. Leaves the working
    directory at the checkout, where Snakemake runs its scripts."""
    from snakemake.cli import parse_config

    args = _parse_argv(sys.argv[1:] if argv is None else argv, rule, wildcards)
    example = wildcards if args.rule in (None, rule) else {}  # the example is of the script's own rule
    rule = args.rule or rule
    try:
        wc = {**example, **_split_pairs(args.wildcards)}
        root = find_root(root)
        with open_workflow(root, parse_config(args.config), args.configfile) as workflow:
            sm = rule_job(workflow, rule, wc)
    except MockError as e:  # one line, as argparse's own errors
        raise SystemExit(f"error: {e}") from None
    os.chdir(root)
    for f in [*sm.output, *sm.log]:  # as Snakemake does before it starts a job
        Path(f).parent.mkdir(parents=True, exist_ok=True)
    logging.getLogger(__name__).info("rule %s%s outside Snakemake, in %s", rule, f" {wc}" if wc else "", root)
    return sm
