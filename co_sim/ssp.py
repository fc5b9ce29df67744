"""The SSP of plant + controller: co_sim/ssp/SystemStructure.ssd packed with both FMUs.

The .ssd names the components, their connectors and the connections (controller
torque -> plant torque, plant joints -> controller measurements, plant tauActed -> controller
tauApplied: the torque that acted over the last step, read by the controller only with
controller.modeAppliedTorque = true, false in the shipped SSP) and carries the start pose
inline. The controller FMU reads its trajectory from its own
resources/trajectory.csv, so the SSP holds a copy of that FMU with the trajectory
put there.

Running it: fmpy's SSP support reads it (fmpy.ssp.ssd.read_ssd validates it against
the SSP schema) and fmpy.ssp.simulation.simulate_ssp runs it, but that master starts
every connector at 0, so the controller's first measurement is q = (0, 0) and its
supervisor trips (following error). run_ssp() runs the same file with the same
Jacobi scheme (every component steps on the others' outputs of the previous step,
so the torque arrives one period late) but starts the connectors from the plant's
initial outputs.
"""
from __future__ import annotations

import io
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from lxml import etree

from . import trajectory_file
from .fmu import Fmu
from .master import CONTROLLER_FMU, PLANT_FMU

SSD_TEMPLATE = Path(__file__).resolve().parent / "ssp" / "SystemStructure.ssd"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
INITIAL_SOURCES = ("plant",)  # components whose initial outputs start the connectors
SETTLE_TIME = 0.2             # s simulated after the trajectory's end


class SspError(RuntimeError):
    """An SSP that cannot be built or run."""


def _set_parameter(root: etree._Element, name: str, value: float) -> None:
    """Set the inline <ssv:Parameter name=...> value of the system's parameter set."""
    for p in root.iterfind(".//ssv:Parameter", NS):
        if p.get("name") == name:
            child = p[0]
            child.set("value", repr(float(value)) if child.tag.endswith("Real") else str(int(value)))
            return
    raise SspError(f"{SSD_TEMPLATE}: no parameter {name!r} to set")


def _with_trajectory(fmu: Path, trajectory: Path) -> bytes:
    """The controller FMU's bytes with resources/trajectory.csv replaced."""
    buf = io.BytesIO()
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename != "resources/trajectory.csv":
                dst.writestr(item, src.read(item.filename))
        dst.write(trajectory, "resources/trajectory.csv")
    return buf.getvalue()


def _add_parameters(root: etree._Element, parameters: dict[str, Any]) -> None:
    """Append <ssv:Parameter name="component.variable"> entries to the system's parameter set
    (bool: ssv:Boolean, int: ssv:Integer, float: ssv:Real)."""
    params = root.find(".//ssv:ParameterSet/ssv:Parameters", NS)
    for name, value in parameters.items():
        if params.find(f"ssv:Parameter[@name='{name}']", NS) is not None:
            raise SspError(f"parameter {name!r} is already in {SSD_TEMPLATE}")
        kind, text = (("Boolean", str(value).lower()) if isinstance(value, bool) else
                      ("Integer", str(value)) if isinstance(value, int) else ("Real", repr(float(value))))
        p = etree.SubElement(params, f"{{{NS['ssv']}}}Parameter", name=name)
        etree.SubElement(p, f"{{{NS['ssv']}}}{kind}", value=text)


def build_ssp(out: Path, trajectory: str | Path | None, parameters: dict[str, Any] | None = None) -> Path:
    """Write the .ssp: the .ssd (start pose from the trajectory), both FMUs, the trajectory;
    parameters: more start values "component.variable" -> value (e.g.
    {"controller.modeEstimator": True, "controller.modeAppliedTorque": True})."""
    for f in (PLANT_FMU[2], CONTROLLER_FMU):
        if not f.exists():
            raise SspError(f"{f} is missing: run `make build`")
    if trajectory is None:
        raise SspError("the controller FMU needs a trajectory: pass --trajectory FILE.csv")
    trajectory = Path(trajectory)
    tr = trajectory_file.read(trajectory)
    root = etree.parse(str(SSD_TEMPLATE)).getroot()
    _set_parameter(root, "plant.q0[1]", tr.col("q1")[0])
    _set_parameter(root, "plant.q0[2]", tr.col("q2")[0])
    _set_parameter(root, "plant.assemblyMode0", 1 if tr.col("kappa")[0] > 0 else -1)
    _add_parameters(root, parameters or {})
    de = root.find("ssd:DefaultExperiment", NS)
    de.set("startTime", repr(tr.t_first))
    de.set("stopTime", repr(tr.t_last + SETTLE_TIME))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", etree.tostring(root, xml_declaration=True, encoding="UTF-8"))
        z.write(PLANT_FMU[2], "resources/FiveBar.fmu")
        z.writestr("resources/FiveBarController.fmu", _with_trajectory(CONTROLLER_FMU, trajectory))
    tmp.replace(out)
    return out


def experiment(ssp: Path) -> tuple[float, float]:
    """(startTime, stopTime) of the SSP's default experiment."""
    root = etree.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    de = root.find("ssd:DefaultExperiment", NS)
    return float(de.get("startTime", "0")), float(de.get("stopTime"))


def inline_parameters(ssd: Any) -> Any:
    """The system's inline parameter set (fmpy's ParameterSet)."""
    for b in ssd.system.parameterBindings:
        for ps in b.parameterValues:
            return ps
    raise SspError("the SSP's system has no inline parameter set")


def run_ssp(ssp: str | Path, step_size: float = 1e-3) -> dict[str, np.ndarray]:
    """Run the SSP (see the module docstring); returns 'time' and every output connector's
    values as 'component.connector' arrays: at time t, the plant's outputs at t and the
    controller's outputs computed at t (which reach the plant one period later)."""
    from fmpy.ssp.ssd import read_ssd

    ssp = Path(ssp)
    if not ssp.is_file():
        raise SspError(f"SSP {ssp} does not exist (make ssp-cosim builds build/ssp/FiveBarSystem.ssp)")
    try:
        ssd = read_ssd(str(ssp))  # schema-validated by fmpy
    except (zipfile.BadZipFile, KeyError, etree.LxmlError) as e:
        raise SspError(f"{ssp}: not a valid SSP: {e}") from None
    params = inline_parameters(ssd)
    t0, t_end = experiment(ssp)
    work = Path(tempfile.mkdtemp(prefix="fivebar-ssp-"))
    comps: dict[str, tuple[Any, Fmu, list[str], list[str]]] = {}
    try:
        with zipfile.ZipFile(ssp) as z:
            z.extractall(work)
        for c in ssd.system.elements:
            ins = [k.name for k in c.connectors if k.kind == "input"]
            outs = [k.name for k in c.connectors if k.kind == "output"]
            start = {}
            for p in params.parameters:
                if p.name.startswith(c.name + "."):
                    start[p.name[len(c.name) + 1:]] = (float(p.value) if p.type == "Real" else
                                                       p.value == "true" if p.type == "Boolean"
                                                       else int(p.value))
            comps[c.name] = (c, Fmu(work / c.source, ins, outs, start, c.name, start_time=t0), ins, outs)
        value: dict[str, float] = {}
        for name in INITIAL_SOURCES:
            _, f, _, outs = comps[name]
            value.update({f"{name}.{o}": v for o, v in zip(outs, f.outputs())})
        links = [(f"{k.startElement}.{k.startConnector}", f"{k.endElement}.{k.endConnector}")
                 for k in ssd.system.connections]
        for a, b in links:
            value[b] = value.get(a, 0.0)
        n = int(round((t_end - t0) / step_size))
        rows: list[dict[str, float]] = []
        t = t0
        for k in range(n + 1):
            if k:
                t += step_size
            new: dict[str, float] = {}
            for name, (_, f, ins, outs) in comps.items():
                y = f.step(t, step_size, [value.get(f"{name}.{i}", 0.0) for i in ins])
                new.update({f"{name}.{o}": v for o, v in zip(outs, y)})
            # row at t: the plant's outputs at t (before its step), the controller's computed at t
            rows.append({"time": t, **{kk: (value[kk] if kk.split(".")[0] in INITIAL_SOURCES else v)
                                       for kk, v in new.items()}})
            value.update(new)
            for a, b in links:
                value[b] = value[a]
        return {key: np.array([r[key] for r in rows]) for key in rows[0]}
    finally:
        for _, f, _, _ in comps.values():
            f.free()
        shutil.rmtree(work, ignore_errors=True)


def run_omsimulator(exe: Path, ssp: Path, work: Path) -> tuple[dict[str, np.ndarray], str]:
    """Run the SSP as shipped in OMSimulator (built outside the repository; its master
    oms-ma from the SSD's annotation solves the plant-controller loop, no delay) and read
    its CSV: 'time' and 'component.connector' arrays, the last row of each time (OMSimulator
    writes one row before and one after solving the loop), and its log (stdout + stderr)."""
    work.mkdir(parents=True, exist_ok=True)
    out = work / "omsimulator.csv"
    try:
        t0, t_end = experiment(Path(ssp))  # OMSimulator 2.1.3 runs to its own 1 s otherwise
        r = subprocess.run([str(exe), str(Path(ssp).resolve()), f"--resultFile={out}",
                            f"--startTime={t0!r}", f"--stopTime={t_end!r}", "--stripRoot=true",
                            f"--tempDir={work / 'tmp'}"], cwd=work,
                           capture_output=True, text=True, timeout=1800)
    except OSError as e:
        raise SspError(f"OMSimulator {exe}: cannot run: {e}") from None
    if r.returncode != 0 or not out.exists():
        raise SspError(f"OMSimulator {exe} on {ssp}: exit {r.returncode}, no {out}:\n"
                       f"{r.stdout[-2000:]}{r.stderr[-2000:]}")
    lines = out.read_text().splitlines()
    names = [h.strip().strip('"') for h in lines[0].split(",")]
    rows = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:] if ln.strip()])
    last = np.append(np.diff(rows[:, 0]) != 0, True)
    return {n: rows[last, i] for i, n in enumerate(names)}, r.stdout + r.stderr
