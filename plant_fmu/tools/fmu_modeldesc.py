"""One variable table -> FMI 2.0 and FMI 3.0 modelDescription.xml + a C header.

Reusable by every FMU built on plant_fmu/fmi/ (the plant FiveBar, the controller
FiveBarController). Standard library only (runs at build time).

Command line::

    python plant_fmu/tools/fmu_modeldesc.py TABLE.toml [--params fivebar.toml]
        [--fmi2 OUT.xml] [--fmi3 OUT.xml] [--header OUT.h] [--markdown OUT.md]

Python::

    from plant_fmu.tools.fmu_modeldesc import load_table, fmi2_xml, fmi3_xml, c_header
    table = load_table("vars.toml", params_file=None)

The table (TOML)::

    [model]
    modelIdentifier = "FiveBar"            # also the C prefix unless c_prefix is given
    modelName = "FiveBar"                  # optional, default modelIdentifier
    description = "..."
    version = "1.0"                        # optional
    author = "..."                         # optional
    c_prefix = "FIVEBAR"                   # optional: prefix of the generated C names
    canHandleVariableCommunicationStepSize = true   # optional capability flags
    canGetAndSetFMUstate = true
    canSerializeFMUstate = true
    outputDependencies = []                # optional: default dependencies of the outputs
    initialOutputDependencies = []         # optional: default initial_dependencies (default:
                                           #   outputDependencies)
    initialDependsOnParameters = true      # optional (default true), see below
    [model.defaultExperiment]              # optional: startTime, stopTime, stepSize, tolerance
    stopTime = 2.0

    [[enumeration]]                        # optional: an enumeration type (TypeDefinitions)
    name = "CrossingState"                 # the declaredType of its variables
    description = "..."
    items = [{name = "approaching", value = 0, description = "..."}, ...]

    [[variable]]                           # one per variable, in value-reference order
    name = "tau[1]"                        # structured name
    type = "Real"                          # Real | Integer | Boolean | String | Enumeration
                                           #   (String: fixed parameters only, start = "...";
                                           #   Enumeration: declaredType = "CrossingState")
    causality = "input"                    # parameter | calculatedParameter | input | output | local
    variability = "continuous"             # optional (default: fixed for parameters,
                                           #   continuous for Real, discrete otherwise)
    unit = "N.m"                           # Real only; must be a unit known to UNITS below
    start = 0.0                            # or start_param = "l1": taken from fivebar_params.load()
    min = ...; max = ...                   # optional
    description = "motor torque command"
    c_name = "TAU_1"                       # optional; default from the name
    dependencies = ["tau[1]"]              # outputs, optional: the inputs this output depends
                                           #   on at the same communication point ([] = none;
                                           #   default [model] outputDependencies; neither =
                                           #   undeclared: FMI then says "on every input")
    initial_dependencies = ["tau[1]"]      # outputs, optional: the inputs it depends on in
                                           #   initialization mode (default: its dependencies
                                           #   if given, else [model] initialOutputDependencies)

With dependencies, the InitialUnknowns get dependencies too: the initial inputs, plus every
parameter when [model] initialDependsOnParameters = true (the outputs are computed from them
in initialization mode; false: they are constant there).

GUID / instantiationToken: not in the table. It is a fingerprint of the interface
(model identifier, every variable's name, value reference, type, causality, variability,
unit and that unit's base units; see interface_token), so a changed interface gets a new
token and an importer's stale model description is refused by the binary.

Value references: "time" (causality independent) is always vr 0 and is added by
the generator (FMI 3.0 requires it; the FMI layers answer it with get_time); the
table's variables get 1, 2, ... in table order, so appending keeps them stable.

Enumerations: FMI 2 reads and writes them with fmi2Get/SetInteger, FMI 3 with
fmi3Get/SetInt64 only (the layers refuse fmi3GetInt32 of one).

The C header defines, for a prefix P (c_prefix or upper-case modelIdentifier):
``P_VR_<C_NAME>`` value references, ``P_ENUM_<TYPE>_<ITEM>`` enumeration item values
(the model checks its own C enum against them at compile time), ``P_INSTANTIATION_TOKEN``, ``P_MODEL_IDENTIFIER``,
``static const fmu_var_info P_VARS[]`` (the table fmu_model_desc.vars points to),
``P_N_VARS``, and ``static const struct {uint32_t vr; double start;} P_STARTS[]`` with
``P_N_STARTS`` (every non-String variable that has a start value; Integer/Boolean as
doubles), so that a model sets its defaults from the table and never types them twice.
String start values are in the ``string_start`` column of ``P_VARS``: the FMI layer keeps
the String values and hands them to the model (fmu_model.h, set_string).
"""
from __future__ import annotations

import argparse
import math
import re
import sys
import tomllib
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.sax.saxutils import quoteattr

# unit name -> SI base-unit exponents (FMI BaseUnit attributes)
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
}

# must match fmu_log_category in plant_fmu/fmi/fmu_model.h (same order)
LOG_CATEGORIES: list[tuple[str, str]] = [
    ("logStatusError", "Errors: bad input, wrong call sequence, solver failure"),
    ("logStatusWarning", "Warnings"),
    ("logCalls", "One line per FMI function call"),
    ("logEvents", "Model information: initialization, solver statistics"),
]

CAUSALITIES = ("parameter", "calculatedParameter", "input", "output", "local")
VARIABILITIES = ("constant", "fixed", "tunable", "discrete", "continuous")
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")
STRING_MAX = 4096  # FMU_STRING_MAX in plant_fmu/fmi/fmu_model.h: longest value is 4095 bytes
_C_CAUS = {"parameter": "FMU_PARAMETER", "calculatedParameter": "FMU_CALCULATED_PARAMETER",
           "input": "FMU_INPUT", "output": "FMU_OUTPUT", "local": "FMU_LOCAL",
           "independent": "FMU_INDEPENDENT"}
_C_TYPE = {"Real": "FMU_REAL", "Integer": "FMU_INTEGER", "Boolean": "FMU_BOOLEAN",
           "String": "FMU_STRING", "Enumeration": "FMU_ENUMERATION"}


# namespace of the interface fingerprints (a fixed random UUID: tokens are stable across builds)
_TOKEN_NAMESPACE = uuid.UUID("3f6c1d9e-8b2a-4e57-9c0d-5a7e1b2f4c68")


class TableError(ValueError):
    """A variable table that cannot describe an FMU; the message names the entry."""


@dataclass
class Variable:
    vr: int
    name: str
    type: str
    causality: str
    variability: str
    description: str = ""
    unit: str | None = None
    start: float | int | bool | str | None = None
    min: float | None = None
    max: float | None = None
    c_name: str = ""
    dependencies: list[str] | None = None
    initial_dependencies: list[str] | None = None
    declared_type: str | None = None  # Enumeration: the name of its [[enumeration]]

    @property
    def initial(self) -> str | None:
        """FMI 'initial' attribute (None where the standard forbids it)."""
        if self.causality in ("parameter",):
            return "exact"
        if self.causality == "calculatedParameter":
            return "calculated"
        if self.causality == "output":
            return "calculated"
        return None


@dataclass
class EnumItem:
    name: str
    value: int
    description: str = ""


@dataclass
class EnumType:
    name: str
    description: str
    items: list[EnumItem]


@dataclass
class Table:
    model: dict[str, Any]
    variables: list[Variable] = field(default_factory=list)
    enumerations: dict[str, EnumType] = field(default_factory=dict)

    @property
    def identifier(self) -> str:
        return self.model["modelIdentifier"]

    @property
    def prefix(self) -> str:
        return self.model.get("c_prefix", self.identifier.upper())


def _c_name(name: str) -> str:
    s = re.sub(r"[^0-9A-Za-z]+", "_", name).strip("_").upper()
    if not s or s[0].isdigit():
        s = "V_" + s
    return s


def _names(x: Any) -> bool:
    return isinstance(x, list) and all(isinstance(d, str) for d in x)


def _is_int32(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and -2**31 <= x < 2**31


def _load_enumerations(path: Path, raw: list[Any]) -> dict[str, EnumType]:
    out: dict[str, EnumType] = {}
    for i, e in enumerate(raw, start=1):
        where = f"{path}: enumeration #{i} ({e.get('name', '?') if isinstance(e, dict) else '?'!r})"
        if not isinstance(e, dict) or not isinstance(e.get("name"), str) or not e["name"]:
            raise TableError(f"{where}: name missing or not a string")
        if e["name"] in out:
            raise TableError(f"{where}: a second enumeration of that name")
        items = e.get("items")
        if not isinstance(items, list) or not items:
            raise TableError(f"{where}: items missing or empty")
        parsed: list[EnumItem] = []
        for it in items:
            if (not isinstance(it, dict) or not isinstance(it.get("name"), str) or not it["name"]
                    or not _is_int32(it.get("value"))):
                raise TableError(f"{where}: item {it!r} needs a name and an Integer value (int32)")
            parsed.append(EnumItem(it["name"], it["value"], str(it.get("description", ""))))
        for key in ("name", "value"):
            vals = [getattr(x, key) for x in parsed]
            if len(set(vals)) != len(vals):
                raise TableError(f"{where}: item {key}s {vals} are not unique")
        out[e["name"]] = EnumType(e["name"], str(e.get("description", "")), parsed)
    return out


def load_table(path: str | Path, params_file: str | Path | None = None) -> Table:
    """Read and check a variable table; start_param entries come from fivebar_params.load()."""
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise TableError(f"{path}: cannot read variable table: {e}") from None
    model = raw.get("model")
    if not isinstance(model, dict):
        raise TableError(f"{path}: missing [model] table")
    for key in ("modelIdentifier", "description"):
        if not isinstance(model.get(key), str) or not model[key]:
            raise TableError(f"{path}: [model] {key} missing or not a string")
    if "instantiationToken" in model:
        raise TableError(f"{path}: [model] instantiationToken must not be given: it is computed "
                         "as the fingerprint of the variables (interface_token)")
    default_deps = model.get("outputDependencies")
    default_ideps = model.get("initialOutputDependencies", default_deps)
    for key, val in (("outputDependencies", default_deps),
                     ("initialOutputDependencies", default_ideps)):
        if val is not None and not _names(val):
            raise TableError(f"{path}: [model] {key} = {val!r} must be a list of input names")
    params = None
    table = Table(model=model, enumerations=_load_enumerations(path, raw.get("enumeration", [])))
    seen: dict[str, str] = {}
    for i, v in enumerate(raw.get("variable", []), start=1):
        where = f"{path}: variable #{i} ({v.get('name', '?')!r})"
        name = v.get("name")
        if not isinstance(name, str) or not name or name == "time":
            raise TableError(f"{where}: name missing, empty or reserved ('time')")
        typ = v.get("type", "Real")
        if typ not in TYPES:
            raise TableError(f"{where}: type = {typ!r} must be one of {TYPES}")
        caus = v.get("causality", "local")
        if caus not in CAUSALITIES:
            raise TableError(f"{where}: causality = {caus!r} must be one of {CAUSALITIES}")
        default_var = ("fixed" if caus in ("parameter", "calculatedParameter")
                       else "continuous" if typ == "Real" else "discrete")
        var = v.get("variability", default_var)
        if var not in VARIABILITIES or (var == "continuous" and typ != "Real"):
            raise TableError(f"{where}: variability = {var!r} not allowed for a {typ}")
        if typ == "String" and (caus, var) != ("parameter", "fixed"):
            # the layer keeps Strings outside the model's FMU state: only values that cannot
            # change after initialization are safe
            raise TableError(f"{where}: a String must be a fixed parameter "
                             f"(causality = {caus!r}, variability = {var!r})")
        declared = v.get("declaredType")
        if (typ == "Enumeration") != (declared is not None) or (
                declared is not None and declared not in table.enumerations):
            raise TableError(f"{where}: declaredType = {declared!r}: an Enumeration needs one, "
                             f"naming an [[enumeration]] ({sorted(table.enumerations)}); other "
                             "types have none")
        unit = v.get("unit")
        if unit is not None and (typ != "Real" or unit not in UNITS):
            raise TableError(f"{where}: unit = {unit!r} unknown (known: {sorted(UNITS)}) or not Real")
        start = v.get("start")
        if "start_param" in v:
            if params is None:
                sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
                import fivebar_params  # noqa: E402  (repo root on the path)
                params = fivebar_params.load(params_file)
            if not hasattr(params, v["start_param"]):
                raise TableError(f"{where}: start_param = {v['start_param']!r} is no parameter")
            start = getattr(params, v["start_param"])
        needs_start = caus in ("parameter", "input")
        if needs_start and start is None:
            raise TableError(f"{where}: a {caus} needs a start value")
        if caus in ("output", "calculatedParameter") and start is not None:
            raise TableError(f"{where}: a calculated {caus} must not have a start value")
        if start is not None:
            ok = {"Real": lambda s: isinstance(s, (int, float)) and not isinstance(s, bool)
                  and math.isfinite(s),
                  "Integer": _is_int32,
                  "Enumeration": lambda s: s in [x.value for x in
                                                 table.enumerations[declared].items]
                  and _is_int32(s),
                  "Boolean": lambda s: isinstance(s, bool),
                  "String": lambda s: isinstance(s, str) and len(s.encode()) < STRING_MAX
                  and not any(ord(ch) < 0x20 or ord(ch) == 0x7f for ch in s)}[typ]
            if not ok(start):
                raise TableError(f"{where}: start = {start!r} is not a valid {typ}")
        for key in ("dependencies", "initial_dependencies"):
            val = v.get(key)
            if val is not None and (caus != "output" or not _names(val)):
                raise TableError(f"{where}: {key} = {val!r}: only an output has them, as a list "
                                 "of input names ([] = none)")
        deps = ideps = None
        if caus == "output":
            deps = v.get("dependencies", default_deps)
            ideps = v.get("initial_dependencies",
                          v["dependencies"] if "dependencies" in v else default_ideps)
            if deps is None and ideps is not None:
                raise TableError(f"{where}: initial_dependencies without dependencies")
        c_name = v.get("c_name", _c_name(name))
        if c_name in seen:
            raise TableError(f"{where}: C name {c_name} also used by {seen[c_name]!r}")
        seen[c_name] = name
        table.variables.append(Variable(
            vr=i, name=name, type=typ, causality=caus, variability=var,
            description=v.get("description", ""), unit=unit, start=start,
            min=v.get("min"), max=v.get("max"), c_name=c_name, dependencies=deps,
            initial_dependencies=ideps, declared_type=declared))
    names = [x.name for x in table.variables]
    if len(set(names)) != len(names):
        raise TableError(f"{path}: duplicate variable names")
    inputs = {x.name for x in table.variables if x.causality == "input"}
    for x in table.variables:
        bad = [d for d in (x.dependencies or []) + (x.initial_dependencies or []) if d not in inputs]
        if bad:
            raise TableError(f"{path}: variable {x.name!r}: dependencies {bad} are not inputs "
                             f"(inputs: {sorted(inputs)})")
    return table


def interface_token(table: Table) -> str:
    """The GUID / instantiationToken: a name-based UUID of the interface (identifier, and per
    variable its name, value reference, type, causality, variability, unit with base units;
    an Enumeration's type also with its item names and values).
    Descriptions, start values and bounds do not enter: they change no importer's wiring."""
    parts = [table.identifier]
    for v in table.variables:
        base = ",".join(f"{k}={e}" for k, e in sorted(UNITS[v.unit].items())) if v.unit else ""
        typ = v.type
        if v.declared_type:
            e = table.enumerations[v.declared_type]
            typ += f":{e.name}(" + ",".join(f"{x.name}={x.value}" for x in e.items) + ")"
        parts.append("|".join((str(v.vr), v.name, typ, v.causality, v.variability,
                               v.unit or "", base)))
    return "{" + str(uuid.uuid5(_TOKEN_NAMESPACE, "\n".join(parts))) + "}"


def _fmt(x: float | int | bool | str) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def _attrs(d: dict[str, Any]) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in d.items() if v is not None)


def _units_xml(table: Table) -> list[str]:
    used = sorted({v.unit for v in table.variables if v.unit} | {"s"})
    out = ["  <UnitDefinitions>"]
    for u in used:
        base = _attrs({k: str(e) for k, e in UNITS[u].items()})
        out.append(f"    <Unit name={quoteattr(u)}><BaseUnit{base}/></Unit>")
    out.append("  </UnitDefinitions>")
    return out


def _types_xml(table: Table, fmi3: bool) -> list[str]:
    """TypeDefinitions: the enumerations (FMI 2 SimpleType/Enumeration, FMI 3 EnumerationType)."""
    if not table.enumerations:
        return []
    out = ["  <TypeDefinitions>"]
    for e in table.enumerations.values():
        head = _attrs({"name": e.name, "description": e.description or None})
        pad = " " * (6 if fmi3 else 8)
        items = [f"{pad}<Item{_attrs({'name': x.name, 'value': str(x.value), 'description': x.description or None})}/>"
                 for x in e.items]
        if fmi3:
            out += [f"    <EnumerationType{head}>", *items, "    </EnumerationType>"]
        else:
            out += [f"    <SimpleType{head}>", "      <Enumeration>", *items, "      </Enumeration>",
                    "    </SimpleType>"]
    out.append("  </TypeDefinitions>")
    return out


def _log_xml() -> list[str]:
    out = ["  <LogCategories>"]
    out += [f"    <Category name={quoteattr(n)} description={quoteattr(d)}/>"
            for n, d in LOG_CATEGORIES]
    out.append("  </LogCategories>")
    return out


def _experiment_xml(table: Table) -> list[str]:
    exp = table.model.get("defaultExperiment")
    if not exp:
        return []
    return [f"  <DefaultExperiment{_attrs({k: _fmt(v) for k, v in exp.items()})}/>"]


def _caps(table: Table, fmi3: bool) -> dict[str, str]:
    m = table.model
    st = "State" if fmi3 else "state"
    return {
        "modelIdentifier": table.identifier,
        "canHandleVariableCommunicationStepSize":
            _fmt(bool(m.get("canHandleVariableCommunicationStepSize", True))),
        f"canGetAndSetFMU{st}": _fmt(bool(m.get("canGetAndSetFMUstate", True))),
        f"canSerializeFMU{st}": _fmt(bool(m.get("canSerializeFMUstate", True))),
    }


def _header_attrs(table: Table) -> dict[str, Any]:
    m = table.model
    return {"modelName": m.get("modelName", table.identifier), "description": m["description"],
            "author": m.get("author"), "version": m.get("version"),
            "generationTool": "plant_fmu/tools/fmu_modeldesc.py",
            "variableNamingConvention": "structured"}


def _deps(table: Table, v: Variable, key: dict[int, int], initial: bool = False) -> str:
    """' dependencies="..."' of an output: its inputs as key[vr] (FMI 2: ModelVariables
    indices, FMI 3: value references), in initialization mode also the parameters (see the
    module doc); "" when undeclared (= depends on every known)."""
    if v.dependencies is None:
        return ""
    vr = {x.name: x.vr for x in table.variables}
    vrs = [vr[d] for d in (v.initial_dependencies if initial else v.dependencies) or []]
    if initial and table.model.get("initialDependsOnParameters", True):
        vrs += [x.vr for x in table.variables if x.causality == "parameter"]
    return f' dependencies="{" ".join(str(key[r]) for r in sorted(vrs))}"'


def fmi2_xml(table: Table) -> str:
    """FMI 2.0 Co-Simulation modelDescription.xml text."""
    head = _header_attrs(table)
    head = {"fmiVersion": "2.0", "modelName": head.pop("modelName"),
            "guid": interface_token(table), **head, "numberOfEventIndicators": "0"}
    # the FMU allocates with malloc, never through the importer's callbacks (which may be NULL)
    caps = {**_caps(table, False), "canNotUseMemoryManagementFunctions": "true"}
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<fmiModelDescription{_attrs(head)}>",
           f"  <CoSimulation{_attrs(caps)}/>"]
    out += _units_xml(table) + _types_xml(table, False) + _log_xml() + _experiment_xml(table)
    out.append("  <ModelVariables>")
    out.append('    <ScalarVariable name="time" valueReference="0" causality="independent" '
               'variability="continuous" description="Simulation time"><Real unit="s"/>'
               "</ScalarVariable>")
    for v in table.variables:
        sv = {"name": v.name, "valueReference": str(v.vr), "causality": v.causality,
              "variability": v.variability, "initial": v.initial, "description": v.description}
        tattr: dict[str, Any] = {"declaredType": v.declared_type}
        if v.type == "Real":
            tattr["unit"] = v.unit
        if v.type in ("Real", "Integer", "Enumeration"):
            tattr["min"] = None if v.min is None else _fmt(v.min)
            tattr["max"] = None if v.max is None else _fmt(v.max)
        if v.start is not None:
            tattr["start"] = _fmt(v.start)
        out.append(f"    <ScalarVariable{_attrs(sv)}><{v.type}{_attrs(tattr)}/></ScalarVariable>")
    out.append("  </ModelVariables>")
    # indices are 1-based positions in ModelVariables; "time" is index 1
    idx = {v.vr: k + 2 for k, v in enumerate(table.variables)}
    outs = [v for v in table.variables if v.causality == "output"]
    init = [v for v in table.variables if v.initial == "calculated"]
    out.append("  <ModelStructure>")
    out.append("    <Outputs>")
    out += [f'      <Unknown index="{idx[v.vr]}"{_deps(table, v, idx)}/>' for v in outs]
    out.append("    </Outputs>")
    out.append("    <InitialUnknowns>")
    out += [f'      <Unknown index="{idx[v.vr]}"{_deps(table, v, idx, initial=True)}/>' for v in init]
    out.append("    </InitialUnknowns>")
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def fmi3_xml(table: Table) -> str:
    """FMI 3.0 Co-Simulation modelDescription.xml text."""
    head = _header_attrs(table)
    head = {"fmiVersion": "3.0", "modelName": head.pop("modelName"),
            "instantiationToken": interface_token(table), **head}
    caps = _caps(table, True)
    caps["providesIntermediateUpdate"] = "false"
    caps["hasEventMode"] = "false"
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<fmiModelDescription{_attrs(head)}>",
           f"  <CoSimulation{_attrs(caps)}/>"]
    out += _units_xml(table) + _types_xml(table, True) + _log_xml() + _experiment_xml(table)
    out.append("  <ModelVariables>")
    out.append('    <Float64 name="time" valueReference="0" causality="independent" '
               'variability="continuous" description="Simulation time" unit="s"/>')
    t3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String",
          "Enumeration": "Enumeration"}
    for v in table.variables:
        a = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
             "causality": v.causality, "variability": v.variability, "initial": v.initial,
             "declaredType": v.declared_type}
        if v.type == "Real":
            a["unit"] = v.unit
        if v.type in ("Real", "Integer", "Enumeration"):
            a["min"] = None if v.min is None else _fmt(v.min)
            a["max"] = None if v.max is None else _fmt(v.max)
        if v.type == "String":  # FMI 3: the start value is a child element
            start = "" if v.start is None else f"<Start value={quoteattr(str(v.start))}/>"
            out.append(f"    <String{_attrs(a)}>{start}</String>")
            continue
        if v.start is not None:
            a["start"] = _fmt(v.start)
        out.append(f"    <{t3[v.type]}{_attrs(a)}/>")
    out.append("  </ModelVariables>")
    out.append("  <ModelStructure>")
    vrs = {v.vr: v.vr for v in table.variables}
    out += [f'    <Output valueReference="{v.vr}"{_deps(table, v, vrs)}/>'
            for v in table.variables if v.causality == "output"]
    out += [f'    <InitialUnknown valueReference="{v.vr}"{_deps(table, v, vrs, initial=True)}/>'
            for v in table.variables if v.initial == "calculated"]
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def _c_string(s: str) -> str:
    """A C string literal of s (UTF-8 bytes beyond ASCII as octal escapes)."""
    body = "".join(chr(b) if 0x20 <= b < 0x7f and chr(b) not in '"\\?' else f"\\{b:03o}"
                   for b in s.encode())
    return f'"{body}"'


def c_header(table: Table, source: str = "") -> str:
    """C header: value references, token, variable table and start values."""
    P = table.prefix
    g = f"{P}_VARIABLES_H"
    out = [f"/* Generated from {source or 'a variable table'} by plant_fmu/tools/fmu_modeldesc.py:"
           " do not edit. */",
           f"#ifndef {g}", f"#define {g}", '#include "fmu_model.h"', "",
           f'#define {P}_MODEL_IDENTIFIER "{table.identifier}"',
           f'#define {P}_INSTANTIATION_TOKEN "{interface_token(table)}"',
           f"#define {P}_VR_TIME 0u"]
    out += [f"#define {P}_VR_{v.c_name} {v.vr}u /* {v.name} */" for v in table.variables]
    for e in table.enumerations.values():
        out += ["", f"/* enumeration {e.name} */"]
        out += [f"#define {P}_ENUM_{_c_name(e.name)}_{_c_name(x.name)} {x.value} /* {x.name} */"
                for x in e.items]
    out += ["", f"static const fmu_var_info {P}_VARS[] = {{",
            '    {0u, "time", FMU_REAL, FMU_INDEPENDENT, FMU_CONTINUOUS, NULL},']
    for v in table.variables:
        sstart = _c_string(str(v.start or "")) if v.type == "String" else "NULL"
        out.append(f'    {{{v.vr}u, "{v.name}", {_C_TYPE[v.type]}, {_C_CAUS[v.causality]}, '
                   f"FMU_{v.variability.upper()}, {sstart}}},")
    out += ["};", f"#define {P}_N_VARS {len(table.variables) + 1}u", ""]
    starts = [v for v in table.variables if v.start is not None and v.type != "String"]
    out.append(f"static const struct {{ uint32_t vr; double start; }} {P}_STARTS[] = {{")
    out += [f"    {{{v.vr}u, {float(v.start)!r}}}, /* {v.name} */" for v in starts]
    out += ["};", f"#define {P}_N_STARTS {len(starts)}u", "", "#endif"]
    return "\n".join(out) + "\n"


def markdown_table(table: Table) -> str:
    """The variables as a Markdown table (for a README)."""
    rows = ["| vr | name | causality | type | unit | start | meaning |",
            "|---|---|---|---|---|---|---|"]
    for v in table.variables:
        start = "" if v.start is None else _fmt(v.start)
        if v.type == "String":
            start = f'"{start}"'
        typ = v.type
        if v.declared_type:
            items = ", ".join(f"{x.value} {x.name}" for x in table.enumerations[v.declared_type].items)
            typ = f"Enumeration {v.declared_type} ({items})"
        rows.append(f"| {v.vr} | `{v.name}` | {v.causality} | {typ} | {v.unit or ''} | {start} "
                    f"| {v.description} |")
    return "\n".join(rows) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("table")
    ap.add_argument("--params", help="fivebar_params file for start_param (default: reference)")
    ap.add_argument("--fmi2")
    ap.add_argument("--fmi3")
    ap.add_argument("--header")
    ap.add_argument("--markdown", help="write the variables as a Markdown table")
    a = ap.parse_args(argv)
    try:
        t = load_table(a.table, a.params)
    except TableError as e:
        print(f"fmu_modeldesc: {e}", file=sys.stderr)
        return 2
    for dest, text in ((a.fmi2, fmi2_xml), (a.fmi3, fmi3_xml)):
        if dest:
            Path(dest).parent.mkdir(parents=True, exist_ok=True)
            Path(dest).write_text(text(t))
    if a.markdown:
        Path(a.markdown).write_text(markdown_table(t))
    if a.header:
        Path(a.header).parent.mkdir(parents=True, exist_ok=True)
        Path(a.header).write_text(c_header(t, a.table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
