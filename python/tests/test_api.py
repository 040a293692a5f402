"""Checks that keep the package Python: every flag of the command line has a keyword, the
design table drives every per-variable name, the stubs name every public attribute."""

import ast
import inspect
import pathlib

import numpy as np
import pytest

from conftest import run

import octcd
from octcd import _octcd
from octcd._design import TABLE

PACKAGE = pathlib.Path(octcd.__file__).resolve().parent
SOURCE = pathlib.Path(__file__).resolve().parents[1] / "octcd"

# The Python function of each subcommand; the commands that write output files and sets
# only are the command line's (docs/python.md, "Tests").
FUNCTIONS = {
    "plan": [octcd.plan, octcd.Planner],
    "optimize": [octcd.optimize],
    "sensitivity": [octcd.sensitivity],
    "certify": [octcd.certify],
    "mass": [octcd.mass],
    "currents": [octcd.read_currents, octcd.CurrentField.planning],
    "sweep": [octcd.sweep, octcd.sweep_site],
}
COMMAND_LINE_ONLY = {
    "reproduce": "writes the study's output set of tables and figures",
    "synth": "writes a synthetic record or region to a file (read it back with read_currents)",
    "site": "writes a scenario file sized to the data (every function takes it as scenario=)",
    "sweep merge": "joins output sets of the command line's sharded sweeps",
}
# Flags that are the command line's only, each with its reason.
FLAG_EXCEPTIONS = {
    "--json": "a result is an object; its report is `.report`",
    "--out": "the command line's output file or set; results are objects",
    "--figures": "the command line's figures; results convert to xarray and pandas",
    "--force": "replaces an output set of the command line",
    "--quiet": "Python prints nothing unless progress=True",
    "--currents": "the field argument (read_currents, CurrentField), or the Dataset of sweep",
    "--shard": "a sweep's share of the sites; Dask's chunks are the Python sweep's",
}
# The reading flags of the planning commands are keywords of the field's constructors.
READING = {"--site", "--max-site-distance-km", "--step-minutes", "--max-gap", "--qc", "--columns",
           "--depth-positive", "--time-units",
           "--calendar", "--allow-moving", "--depth-from-pressure", "--water-density"}


def keywords(functions):
    out = set()
    for f in functions:
        out |= set(inspect.signature(f).parameters)
    return out


def test_every_flag_of_every_subcommand_has_a_python_keyword():
    reading = keywords([octcd.read_currents, octcd.CurrentField, octcd.CurrentField.from_xarray])
    commands = dict(_octcd.cli_options())
    assert set(commands) == set(FUNCTIONS) | set(COMMAND_LINE_ONLY)
    for command, flags in commands.items():
        if command in COMMAND_LINE_ONLY:
            continue
        taken = keywords(FUNCTIONS[command])
        for flag in flags:
            if flag in FLAG_EXCEPTIONS:
                continue
            key = flag[2:].replace("-", "_")
            where = reading if flag in READING and command != "currents" else taken
            assert key in where, f"octcd {command} {flag} has no keyword `{key}`"


def test_every_keyword_is_a_parameter_of_its_request():
    # A keyword the request does not hold would be refused at the first call.
    own = {"field", "report", "progress", "objective", "ds", "column", "lat", "lon", "lat_dim", "lon_dim", "path"}
    for command, functions in FUNCTIONS.items():
        keys = set(_octcd.request_keys(command))
        for f in functions:
            for name in inspect.signature(f).parameters:
                if name in own or name == "self":
                    continue
                assert name in keys, f"{f.__name__}({name}=) is not a parameter of {command}"


def test_the_design_table_drives_every_variable():
    fields = [v.field for v in TABLE]
    design = octcd.Design(*[v.base for v in TABLE])
    assert octcd.Design.vars == tuple(v.name for v in TABLE) and list(design) == list(octcd.Design.vars)
    quantities = [q[0] for q in octcd.SWEEP_QUANTITIES]
    masses = octcd.mass()
    for v in TABLE:
        assert getattr(design, v.field) == getattr(design, v.name) == design[v.name] == v.base
        assert f"{v.name}={v.base:g} {v.unit}" in repr(design)
        assert f"{v.part}_kg" in octcd.MASS_FIELDS and getattr(masses, f"{v.part}_kg") > 0
        assert v.field in quantities, v
    np.testing.assert_array_equal(octcd.Design.from_array(design.to_array(), design.vars).to_array(), design.to_array())
    assert octcd.Design(cable=700.0) == octcd.Design(cable_length_m=700.0) == octcd.Design.base().replace(cable=700.0)
    # every result's design holds every variable
    field = octcd.CurrentField(np.arange(48.0), np.array([0.0, 100.0, 200.0, 300.0, 400.0]),
                               np.full((48, 5), 1.6))
    small = dict(depths=5)
    opt = octcd.optimize(field, "nelder-mead", **small)
    cert = octcd.certify(field, vars=["d"], tolerance=0.05, **small)
    designs = [
        octcd.plan(field, **small).design,
        opt.runs[0].best.design,
        cert.best.design,
        octcd.polish(field, octcd.Design.base(), **small).start,
        octcd.sensitivity(field, span=0.05, points=2, **small).centre,
    ]
    for d in designs:
        assert list(d.to_dict()) == fields
    assert set(fields) <= set(opt.to_pandas().columns)


def stub_names(path, cls):
    tree = ast.parse(path.read_text())
    node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    names = set()
    for item in node.body:
        if isinstance(item, ast.AnnAssign):
            names.add(item.target.id)
        elif isinstance(item, ast.FunctionDef):
            names.add(item.name)
    return names


def test_the_stubs_name_every_attribute():
    design = stub_names(SOURCE / "_design.pyi", "Design")
    for v in TABLE:
        assert v.field in design and v.name in design, v
    mass = stub_names(SOURCE / "_design.pyi", "MassBreakdown")
    assert set(octcd.MASS_FIELDS) <= mass
    result = stub_names(SOURCE / "_octcd.pyi", "PlanResult")
    public = {n for n in dir(octcd.PlanResult) if not n.startswith("_")}
    assert public == result - {"__init__"}, public ^ result
    # every public name of the package is typed: defined in a module with annotations
    for name in octcd.__all__:
        assert hasattr(octcd, name), name
    assert (SOURCE / "py.typed").exists()


def test_no_command_line_flag_is_built_or_parsed():
    repo = SOURCE.parents[1]
    # The issue's own check, the pattern cut so that this file does not match it.
    pattern = "arg" + r"v|_flags\(|try_get_" + "matches_from"
    done = run(["git", "grep", "-n", "-E", pattern, "--", "python/"], cwd=repo, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        pytest.skip("not a git checkout")
    assert done.stdout == "", done.stdout


def test_report_is_the_command_lines_json_its_path_as_columns(cli):
    import json

    result = octcd.plan(depths=9, report=True)
    want = json.loads(cli("plan", "--depths", "9", "--json"))
    got = result.report
    for r in (got, want):
        r.pop("timing_s")
    path = got.pop("path")
    rows = want.pop("path")
    assert got == want
    assert [dict(zip(path, values)) for values in zip(*path.values())] == rows
