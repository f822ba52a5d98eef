"""The model descriptions (FMI 2.0 and 3.0) and the SSP files, generated from the variable table."""
from __future__ import annotations

import hashlib
from pathlib import Path
from xml.sax.saxutils import quoteattr

from fmu.variables import (
    DEFAULT_DESIGN,
    DESIGN_NAMES,
    ENUMS,
    LOG_CATEGORIES,
    MODEL_NAME,
    PAPER_CYCLES,
    PAPER_PERIOD_S,
    QUANTITY,
    SAMPLES_PER_PERIOD,
    SIGNAL_NAME,
    SOURCES,
    UNITS,
    Var,
    _design_values,
    metadata,
)
from rft_model import designs as D


def _fmt_start(v: Var) -> str:
    if v.type == "Boolean":
        return "true" if v.start else "false"
    if v.type in ("Integer", "Enumeration"):
        return str(int(v.start))
    return repr(float(v.start))


def _guid(V) -> str:
    """A hash of everything the binary depends on: the variable table and the design presets."""
    presets = [_design_values(D.DESIGNS[n]) for n in DESIGN_NAMES]
    h = hashlib.md5(repr(([vars(v) for v in V], presets, UNITS)).encode()).hexdigest()
    return "{%s-%s-%s-%s-%s}" % (h[:8], h[8:12], h[12:16], h[16:20], h[20:])


def _attrs(**kw) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None and v != "")


def _units_xml(ind, V=None) -> str:
    """UnitDefinitions: every unit of UNITS, or, given the variables V, the units they use."""
    used = None if V is None else {v.unit for v in V if v.unit}
    out = [f"{ind}<UnitDefinitions>"]
    for u, (base, disp) in UNITS.items():
        if used is not None and u not in used:
            continue
        out.append(f"{ind}  <Unit name={quoteattr(u)}>")
        out.append(f"{ind}    <BaseUnit{_attrs(**{k: v for k, v in base.items()})}/>")
        for dn, f in disp.items():
            out.append(f"{ind}    <DisplayUnit name={quoteattr(dn)} factor={quoteattr(repr(f))}/>")
        out.append(f"{ind}  </Unit>")
    out.append(f"{ind}</UnitDefinitions>")
    return "\n".join(out)


def _log_categories_xml(categories=None) -> str:
    return "\n".join(["  <LogCategories>"] + [f"    <Category{_attrs(name=n, description=d)}/>"
                                               for n, d in categories or LOG_CATEGORIES] + ["  </LogCategories>"])


def _bounds(v: Var):
    return (repr(float(v.min)) if v.min is not None else None, repr(float(v.max)) if v.max is not None else None)


BURROWER_DESCRIPTION = ("Quasi-static two-pair burrower with passive origami feet (Kim et al. 2023, RFT, exact "
                        "stroke split)")


def fmi2_xml(V, guid, name: str = MODEL_NAME, description: str = BURROWER_DESCRIPTION, enums: dict | None = None,
             sources: list | None = None, stop_s: float = PAPER_CYCLES * PAPER_PERIOD_S,
             step_s: float = PAPER_PERIOD_S / SAMPLES_PER_PERIOD, log_categories=None) -> str:
    """FMI 2.0 modelDescription.xml.  The independent variable (time) is not declared: it is optional in FMI
    2.0, and the FMI Library (libcosim, ecos) refuses its declaration without a start value."""
    enums = ENUMS if enums is None else enums
    V = [v for v in V if v.causality != "independent"]
    sources = SOURCES + ["fmi2.c"] if sources is None else sources
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{guid}"'
             f' description={quoteattr(description)} generationTool="fmu/generate.py" variableNamingConvention="flat"'
             f' numberOfEventIndicators="0"{_attrs(**metadata())}>',
             f'  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true"'
             ' canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"'
             ' canInterpolateInputs="false" maxOutputDerivativeOrder="0">',
             '    <SourceFiles>'] + [f'      <File name="{s}"/>' for s in sources] + [
             '    </SourceFiles>', '  </CoSimulation>', _units_xml("  ", V)]
    if enums:
        lines.append('  <TypeDefinitions>')
    for tname, items in enums.items():
        lines.append(f'    <SimpleType name="{tname}">')
        lines.append('      <Enumeration>')
        for i, (n, desc) in enumerate(items, start=1):
            lines.append(f'        <Item{_attrs(name=n, value=i, description=desc)}/>')
        lines += ['      </Enumeration>', '    </SimpleType>']
    lines += (['  </TypeDefinitions>'] if enums else []) + [
        _log_categories_xml(log_categories), f'  <DefaultExperiment startTime="0" stopTime="{stop_s!r}" stepSize="{step_s!r}"/>',
        '  <ModelVariables>']
    for v in V:
        lines.append(f'    <!-- {v.vr} -->')
        initial = "exact" if v.causality == "parameter" else None
        lines.append(f'    <ScalarVariable{_attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality, variability=v.variability, initial=initial)}>')
        start = _fmt_start(v) if v.causality not in ("output", "independent") else None
        lo, hi = _bounds(v)
        if v.type == "Real":
            lines.append(f'      <Real{_attrs(quantity=QUANTITY.get(v.unit), unit=v.unit, displayUnit=v.display, min=lo, max=hi, start=start)}/>')
        elif v.type == "Integer":
            lines.append(f'      <Integer{_attrs(min=int(v.min) if v.min is not None else None, max=int(v.max) if v.max is not None else None, start=start)}/>')
        elif v.type == "Boolean":
            lines.append(f'      <Boolean{_attrs(start=start)}/>')
        else:
            lines.append(f'      <Enumeration{_attrs(declaredType=v.declared, start=start)}/>')
        lines.append('    </ScalarVariable>')
    lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    # FMI 2.0's index is the 1-based position in ModelVariables (not the value reference)
    outs = [i for i, v in enumerate(V, start=1) if v.causality == "output"]
    lines += [f'      <Unknown index="{i}" dependencies=""/>' for i in outs]
    lines += ['    </Outputs>', '    <InitialUnknowns>']
    lines += [f'      <Unknown index="{i}"/>' for i in outs]
    lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def fmi3_xml(V, guid) -> str:
    T3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName="{MODEL_NAME}" instantiationToken="{guid}"'
             ' description="Quasi-static two-pair burrower with passive origami feet (Kim et al. 2023, RFT, exact'
             ' stroke split)" generationTool="fmu/generate.py" variableNamingConvention="flat"'
             f'{_attrs(**metadata())}>',
             f'  <CoSimulation modelIdentifier="{MODEL_NAME}" canHandleVariableCommunicationStepSize="true"'
             ' canGetAndSetFMUState="true" canSerializeFMUState="true" providesIntermediateUpdate="false"'
             ' canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>',
             _units_xml("  "), '  <TypeDefinitions>']
    for tname, items in ENUMS.items():
        lines.append(f'    <EnumerationType name="{tname}">')
        for i, (n, desc) in enumerate(items, start=1):
            lines.append(f'      <Item{_attrs(name=n, value=i, description=desc)}/>')
        lines.append('    </EnumerationType>')
    lines += ['  </TypeDefinitions>', _log_categories_xml(),
              f'  <DefaultExperiment startTime="0" stopTime="{PAPER_CYCLES * PAPER_PERIOD_S!r}"'
              f' stepSize="{PAPER_PERIOD_S / SAMPLES_PER_PERIOD!r}"/>', '  <ModelVariables>']
    for v in V:
        initial = "exact" if v.causality == "parameter" else None
        start = _fmt_start(v) if v.causality not in ("output", "independent") else None
        lo, hi = _bounds(v)
        extra = {}
        if v.type == "Real":
            extra = dict(quantity=QUANTITY.get(v.unit), unit=v.unit, displayUnit=v.display, min=lo, max=hi)
        elif v.type == "Integer":
            extra = dict(min=int(v.min) if v.min is not None else None, max=int(v.max) if v.max is not None else None)
        elif v.type == "Enumeration":
            extra = dict(declaredType=v.declared)
        lines.append(f'    <{T3[v.type]}{_attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality, variability=v.variability, initial=initial, **extra, start=start)}/>')
    lines += ['  </ModelVariables>', '  <ModelStructure>']
    outs = [v for v in V if v.causality == "output"]
    lines += [f'    <Output valueReference="{v.vr}" dependencies=""/>' for v in outs]
    lines += [f'    <InitialUnknown valueReference="{v.vr}"/>' for v in outs]
    lines += ['  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def build_description_xml() -> str:
    files = "\n".join(f'      <SourceFile name="{s}"/>' for s in SOURCES + ["fmi3.c"])
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{MODEL_NAME}">\n    <SourceFileSet language="C99">\n{files}\n'
            '      <IncludeDirectory name="."/>\n    </SourceFileSet>\n'
            '    <Library name="m" external="true" description="C math library (libm)"/>\n'
            '  </BuildConfiguration>\n</fmiBuildDescription>\n')


SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


def parameter_set_ssv(V, design: str, prefix: str = "") -> str:
    """One of the paper's designs as an SSP 1.0 parameter set (.ssv): every design parameter (the Real ones
    of the variable table that are design fields) with that design's value.  Applied after any start
    values, with design = parameters (the default), it gives that design's physics; no preset is involved.
    prefix: "<component>." for fmpy.ssp's naming (a set bound at system level)."""
    dv = _design_values(D.DESIGNS[design])
    rows = [f'    <ssv:Parameter name={quoteattr(prefix + v.name)}><ssv:Real value="{dv[v.name]!r}"/></ssv:Parameter>'
            for v in V if v.design_field]
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" version="1.0" name={quoteattr(design)}>',
                      '  <ssv:Parameters>', *rows, '  </ssv:Parameters>', '</ssv:ParameterSet>', ''])


SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}


#: The SSP systems (fmu/build.py packs them): the RFT-only burrower with the six designs' parameter sets,
#: and the coupling example, the rear pair's force input driven by ForceSignal.
SSP_BURROWER = "OrigamiBurrower.ssp"


SSP_COUPLING = "OrigamiBurrower_coupling.ssp"


#: the coupling example's parameter set (bound on the burrower): the rear pair's resistance is the force input
COUPLING_SET = "coupling"


COUPLING_PARAMETERS = {"rear_force_external": True}


#: burrower outputs offered as SSP connectors
SSP_OUTPUTS = ("x_front_m", "x_rear_m", "x_body_m", "theta_front_rad", "theta_rear_rad", "force_front_N",
               "force_rear_N", "actuator_force_N", "extension_m", "translation_ratio", "cycle_count")


def parameter_values_ssv(name: str, values: dict) -> str:
    """An SSP 1.0 parameter set (.ssv) of plain values (float -> Real, bool -> Boolean)."""
    def entry(v):
        return f'<ssv:Boolean value="{"true" if v else "false"}"/>' if isinstance(v, bool) else f'<ssv:Real value="{float(v)!r}"/>'
    rows = [f'    <ssv:Parameter name={quoteattr(k)}>{entry(v)}</ssv:Parameter>' for k, v in values.items()]
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" version="1.0" name={quoteattr(name)}>',
                      '  <ssv:Parameters>', *rows, '  </ssv:Parameters>', '</ssv:ParameterSet>', ''])


def _ssd_metadata() -> str:
    m = metadata()
    return _attrs(author=m["author"], fileversion=m["version"], copyright=m["copyright"], license=m["license"],
                  generationTool="fmu/generate.py",
                  generationDateAndTime=m["generationDateAndTime"])


def ssd_xml(name: str, description: str, components: list, connections: list) -> str:
    """SystemStructure.ssd (SSP 1.0).  components: (name, source, [(connector, kind, type)], [.ssv in the
    archive]) with the parameter sets bound on the Component (their names unprefixed, as libcosim and ecos read
    them; the first is libcosim's default, ecos applies one by its name); connections: (start element, start
    connector, end element, end connector)."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS["ssd"]}" xmlns:ssc="{SSD_NS["ssc"]}" version="1.0"'
           f' name={quoteattr(name)}{_ssd_metadata()}>',
           f'  <ssd:System name="system" description={quoteattr(description)}>']
    out.append('    <ssd:Elements>')
    for cname, source, connectors, bindings in components:
        out.append(f'      <ssd:Component name={quoteattr(cname)} type="application/x-fmu-sharedlibrary"'
                   f' source={quoteattr(source)}>')
        out.append('        <ssd:Connectors>')
        for n, kind, typ in connectors:
            out.append(f'          <ssd:Connector name={quoteattr(n)} kind="{kind}"><ssc:{typ}/></ssd:Connector>')
        out.append('        </ssd:Connectors>')
        if bindings:
            out.append('        <ssd:ParameterBindings>')
            out += [f'          <ssd:ParameterBinding source={quoteattr(b)}/>' for b in bindings]
            out.append('        </ssd:ParameterBindings>')
        out.append('      </ssd:Component>')
    out.append('    </ssd:Elements>')
    if connections:
        out.append('    <ssd:Connections>')
        out += [f'      <ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}"/>'
                for a, b, c, d in connections]
        out.append('    </ssd:Connections>')
    out += ['  </ssd:System>',
            f'  <ssd:DefaultExperiment startTime="0" stopTime="{PAPER_CYCLES * PAPER_PERIOD_S!r}"/>',
            '</ssd:SystemStructureDescription>', '']
    return "\n".join(out)


def burrower_connectors(extra=()) -> list:
    types = {"cycle_count": "Integer"}
    return [*extra, *((n, "output", types.get(n, "Real")) for n in SSP_OUTPUTS)]


#: The coupled burrower's structure (validation/hybrid.py), written beside the RFT-only system in
#: OrigamiBurrower.ssp (resources/coupled_system.md) and on the documentation page: which signals cross,
#: at what step.  The DEM side is not an FMU, so this is text, not an SSD connection.
COUPLED_SYSTEM = """# The coupled burrower: the structure of validation/hybrid.py

Components: `burrower` (this FMU, coupling_mode = dynamic, substeps = 1, front_force_external = true; the
rear pair internal RFT) and `dem` (one LIGGGHTS foot pair, validation/dem/hybrid_child.py, a child process
stepped through the library interface).  The master is the harness (fmpy).

Communication step H = n DEM steps (hybrid-test: n = 6 of the tiny bed's 53 us; H below the FMU's output
stable_step_s, validation/reference-data/hybrid/study.json measures the margin).  Each step, in order:

| # | from | signal | to | held over |
| --- | --- | --- | --- | --- |
| 1 | master | doStep(t, H), input front_force_input_N = F_k (N, signed, +x) | burrower | [t, t + H] |
| 2 | burrower | v_front_m_per_s = v_k+1 (the front pair's velocity over that step) | master | |
| 3 | master | the foot's x-velocity v_k+1 | dem | the same n DEM steps |
| 4 | dem | the grains' mean x-force on the foot over those steps, F_k+1 | master | next step |

Also read each step for the checks: x_front_m (= the DEM foot's displacement, to roundoff), v_rear_m_per_s,
actuator_force_N, medium_force_rear_N, kinetic_energy_J, medium_work_J, actuator_work_J, lost_travel_m.
Explicit and staggered: the burrower leads, the DEM force lags one step; nothing is iterated.
The rear pair never crosses: its RFT resistance is inside the burrower.
"""


#: The design sets in OrigamiBurrower.ssp's bindings: the default design first (libcosim applies the first)
SSP_DESIGN_ORDER = [DEFAULT_DESIGN] + [n for n in DESIGN_NAMES if n != DEFAULT_DESIGN]


#: The coupling example's documented fmpy behaviour (fmpy.ssp.simulate_ssp 0.3), measured by tests/test_fmu_ssp.py
FMPY_SSP_NOTE = ("fmpy's SSP runner (fmpy.ssp.simulate_ssp) does not apply the bindings: pass the set as parameter_set "
                 "with the names prefixed by the component (fmu.harness.fmpy_parameter_set does it); it feeds 0 N "
                 "(every connector's initial value) into rear_force_input_N in the first step, so the rear pair "
                 "gives way there (about 2 mm of travel) where libcosim and ecos, which pass the signal's initial "
                 "output, do not; and it steps while t < stop time with t summed step by step, so 48.8 s in steps "
                 "of 0.061 s takes 801 steps, not 800 (stop at 800 steps, or at 48.8 - 0.061 / 2 s)")


def write_ssp_files(out: Path, V):
    """The files of both SSPs besides the FMUs: OUT/ssp/<ssp name>/{SystemStructure.ssd, <design>.ssd,
    resources/*.ssv}."""
    base = out / "ssp" / SSP_BURROWER
    (base / "resources").mkdir(parents=True, exist_ok=True)
    for name in DESIGN_NAMES:
        (base / "resources" / f"{name}.ssv").write_text(parameter_set_ssv(V, name))
    (base / "resources" / "coupled_system.md").write_text(COUPLED_SYSTEM)
    component = ("burrower", f"resources/{MODEL_NAME}.fmu", burrower_connectors())
    (base / "SystemStructure.ssd").write_text(ssd_xml(
        MODEL_NAME, f"The RFT-only burrower (FMI 2.0) with the six designs' parameter sets bound on the component, "
        f"selectable by name ({', '.join(SSP_DESIGN_ORDER)}; {DEFAULT_DESIGN}, the first, is libcosim's default; "
        "ecos: init(parameter_set=name)); the variants <design>.ssd bind one set each",
        [(*component, [f"resources/{n}.ssv" for n in SSP_DESIGN_ORDER])], []))
    for name in DESIGN_NAMES:           # SSP variants: one system per design, for tools that apply every binding
        (base / f"{name}.ssd").write_text(ssd_xml(
            f"{MODEL_NAME}_{name}", f"The RFT-only burrower (FMI 2.0), design {name} (variant of SystemStructure.ssd)",
            [(*component, [f"resources/{name}.ssv"])], []))
    cpl = out / "ssp" / SSP_COUPLING
    (cpl / "resources").mkdir(parents=True, exist_ok=True)
    (cpl / "resources" / "coupling.ssv").write_text(parameter_values_ssv(COUPLING_SET, COUPLING_PARAMETERS))
    (cpl / "SystemStructure.ssd").write_text(ssd_xml(
        f"{MODEL_NAME}_coupling", "Coupling example: the rear pair's resistance is the force input "
        "rear_force_input_N, driven by the time-varying force of the component signal (ForceSignal); the "
        f"parameter set '{COUPLING_SET}' bound on the burrower (resources/coupling.ssv) switches the rear pair to the "
        "external force (libcosim applies it by itself, ecos with init(parameter_set='coupling')). " + FMPY_SSP_NOTE,
        [("signal", f"resources/{SIGNAL_NAME}.fmu", [("force_N", "output", "Real")], []),
         ("burrower", f"resources/{MODEL_NAME}.fmu", burrower_connectors([("rear_force_input_N", "input", "Real")]),
          ["resources/coupling.ssv"])],
        [("signal", "force_N", "burrower", "rear_force_input_N")]))
