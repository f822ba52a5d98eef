"""The FMU's documentation page (documentation/index.html), generated from the variable table and fmu/readme.md."""
from __future__ import annotations

import html
import math

from fmu.descriptions import (
    COUPLED_SYSTEM,
    FMPY_SSP_NOTE,
    SSP_DESIGN_ORDER,
    _fmt_start,
)
from fmu.variables import (
    DESIGN_NAMES,
    ENUMS,
    GLIBC_FLOOR,
    GLIBC_FLOOR_SYMBOLS,
    GLIBC_PROMISED,
    INT_SUFFIX,
    LICENSE_FILE,
    LICENSE_ID,
    LOG_CATEGORIES,
    MODEL_NAME,
    PAPER_CYCLES,
    PAPER_PERIOD_S,
    SAMPLES_PER_PERIOD,
    SWITCHES,
    Var,
    _design_values,
    _items_text,
    dyn_stable_step_s,
    metadata,
)
from rft_model import designs as D

from . import make_golden


def _range_text(v: Var) -> str:
    if v.type == "Boolean":
        return "false / true"
    if v.type == "Enumeration":
        return ", ".join(f"{i}={n}" for i, (n, _) in enumerate(ENUMS[v.declared], start=1))
    twin = dict(SWITCHES).get(v.name[:-len(INT_SUFFIX)]) if v.name.endswith(INT_SUFFIX) else None
    if twin:
        return "0=follow " + v.name[:-len(INT_SUFFIX)] + ", " + ", ".join(
            f"{i}={n}" for i, (n, _) in enumerate(ENUMS[twin], start=1))
    if v.min is None and v.max is None:
        return ""
    lo = "-inf" if v.min is None else f"{v.min:g}"
    hi = "inf" if v.max is None else f"{v.max:g}"
    return f"[{lo}, {hi}]"


def index_html(V, readme: str) -> str:
    rows = []
    for v in V:
        start = "" if v.start is None else (_fmt_start(v) if v.type != "Real" else f"{v.start:.10g}")
        if v.type == "Enumeration" and v.start is not None:
            start = ENUMS[v.declared][int(v.start) - 1][0]
        rows.append(f"<tr><td>{v.vr}</td><td><code>{v.name}</code></td><td>{v.causality}</td><td>{v.type}</td>"
                    f"<td>{html.escape(v.unit)}{' (' + v.display + ')' if v.display else ''}</td><td>{html.escape(start)}</td>"
                    f"<td>{html.escape(_range_text(v))}</td><td>{html.escape(v.description)}</td></tr>")
    presets = []
    cols = [v.name for v in V if v.design_field][:9]
    for n in DESIGN_NAMES:
        dv = _design_values(D.DESIGNS[n])
        presets.append("<tr><td>" + n + "</td>" + "".join(
            f"<td>{math.degrees(dv[c]):.4g} deg</td>" if c.endswith("_rad") else f"<td>{dv[c]:.4g}</td>" for c in cols) + "</tr>")
    golden = "\n".join(
        f"<tr><td><a href=\"golden/{n}.csv\"><code>{n}</code></a></td><td>{html.escape(desc)}</td><td><code>{html.escape(repr(sv) if sv else 'defaults')}"
        f"</code></td><td>{nc}</td></tr>" for n, (desc, sv, nc) in make_golden.SCENARIOS.items())
    switches = "\n".join(f"<tr><td><code>{n}</code></td><td><code>{n}{INT_SUFFIX}</code></td><td>0 = follow {n}, "
                         f"{html.escape(_items_text(ENUMS[t]))}</td></tr>" for n, t in SWITCHES)
    m = metadata()
    body = DOC_TEMPLATE.format(
        switches=switches, glibc_promised=GLIBC_PROMISED, license_id=LICENSE_ID, copyright=html.escape(m["copyright"]),
        license_file=LICENSE_FILE, ssp_designs=", ".join(SSP_DESIGN_ORDER), fmpy_note=html.escape(FMPY_SSP_NOTE),
        golden=golden, glibc=GLIBC_FLOOR, glibc_symbols=", ".join(GLIBC_FLOOR_SYMBOLS), log_categories="; ".join(
        f"<code>{n}</code> ({html.escape(d)})" for n, d in LOG_CATEGORIES),
        model=MODEL_NAME, rows="\n".join(rows), preset_head="".join(f"<th>{c}</th>" for c in cols),
        presets="\n".join(presets), scaling=html.escape(D.SCALING_ASSUMPTION), readme=html.escape(readme),
        stop=PAPER_CYCLES * PAPER_PERIOD_S, step=PAPER_PERIOD_S / SAMPLES_PER_PERIOD,
        period=PAPER_PERIOD_S, cycles=PAPER_CYCLES, dyn_stable_ms=1e3 * dyn_stable_step_s(),
        coupled=html.escape(COUPLED_SYSTEM))
    return body


DOC_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{model}: quasi-static origami-foot burrower</title>
<style>body{{font-family:sans-serif;max-width:75em;margin:auto;padding:1em}} td,th{{border:1px solid #ccc;padding:2px 5px;font-size:90%}}
table{{border-collapse:collapse}} code{{background:#f4f4f4}} pre{{background:#f8f8f8;padding:.5em;white-space:pre-wrap}}</style></head><body>
<h1>{model}</h1>
<p>The quasi-static two-pair burrower of Kim, Treers, Huh, Stuart, <i>Efficient reciprocating burrowing with
anisotropic origami feet</i>, Front. Robot. AI 10:1214160 (2023): two pairs of passive origami feet joined by
a linear actuator, granular Resistive Force Theory stage forces (Sec. 3.3.1, Eq. 2-5), hysteretic foot
kinematics, and the exact split of the actuator travel between the pairs. It is a C port of the project's
Python reference <code>rft_model.locomotion</code> (Burrower, RftHalfStroke, split) and reproduces it to 1e-9
relative. Two FMUs from one C core: <code>OrigamiBurrower.fmu</code> (FMI 2.0 Co-Simulation) and
<code>OrigamiBurrower_fmi3.fmu</code> (FMI 3.0 Co-Simulation). SI units throughout (angles in rad, display unit deg).</p>

<h2>Quick start</h2>
<pre>fmpy simulate OrigamiBurrower.fmu            # the paper's run: 45-FJ, 100 mm stroke, {period:g} s, {cycles} cycles
fmpy simulate OrigamiBurrower_fmi3.fmu --start-values design 6 stroke_m 0.03</pre>
<p>Default experiment: 0 to {stop:g} s ({cycles} periods), step {step:g} s (period / 100).</p>

<h2>Drive modes</h2>
<ul>
<li><b>internal</b> (<code>drive_mode = internal</code>, default): the FMU maps time to extension itself.
<code>waveform = triangle</code>: constant-speed extension by <code>stroke_m</code> over the first half period,
contraction over the second (the switched DC actuator of Sec. 2.2); <code>sine</code>:
extension = stroke (1 - cos(2 pi t / period)) / 2. The turning points t = k period / 2 (from the start time)
start a new half-stroke exactly as <code>rft_model.burrow</code> does, also when one communication step spans
several of them: doStep steps through every turning point inside the step. A communication point that
lies within 1e-9 half-periods of a turning point is taken to be on it.</li>
<li><b>external</b> (<code>drive_mode = external</code>): the input <code>actuator_extension_m</code> is the actuator
extension (0 at the start). The value set before <code>doStep(t, h)</code> is held over the step (zero-order
hold): the actuator moves to it and the outputs at t + h are the state at that extension. A change of the
direction of motion starts a new half-stroke, as <code>rft_model.locomotion.drive</code> does. Use this to put a
motor / controller model in front of the burrower.</li>
</ul>

<h2>Coupling inputs (a pair's resistance from outside, e.g. DEM)</h2>
<p>With <code>front_force_external = true</code> (or <code>rear_force_external</code>), that pair's resistance is
|<code>front_force_input_N</code>| (or rear): direction-independent and constant over each communication step.
It behaves as a half-stroke law with cap = force, s_cap = 0, envelope = cap, s_of_force = 0: the pair does not
move while the actuator force is below it, and takes all the travel beyond the other pair's resistance once
reached. Its foot angle is not modelled (it keeps its last value). When the input changes between two
steps, the current half-stroke is closed and a new one opened at the current state (positions, angles and
mobilisation carry over), so the new force applies from that step on. The outputs have no direct dependency
on the inputs (the inputs act through doStep), so there is no algebraic loop in a coupled co-simulation.</p>

<h2>Dynamic coupling mode (coupling_mode = dynamic)</h2>
<p>For coupling with a granular code that takes motion and returns force (DEM), the FMU has a second mode; the
quasi-static mode stays the default and is unchanged. Each pair is a body of mass <code>pair_mass_kg</code>
(the same for both; the paper gives no mass, 0.1 kg is this project's choice); the actuator is a PD element
between them that tracks the commanded extension e(t) (the internal drive, or the input
<code>actuator_extension_m</code>, ramped linearly over each step):</p>
<pre>F_a = k (e - (x_front - x_rear)) + c (de/dt - (v_front - v_rear))      k = actuator_stiffness_N_per_m, c = actuator_damping_N_s_per_m
m dv_front/dt = +F_a + F_medium,front        m dv_rear/dt = -F_a + F_medium,rear</pre>
<p>F_medium of an external pair is its force input, the medium's force on the pair along +x, <b>signed</b>
(in this mode the input is not a magnitude), held over the step. F_medium of an RFT pair is rigid-plastic, as
in the quasi-static mode: the pair sticks while the push stays below its resistance R (Eq. 2-5 at its angle,
anchoring or penetrating by the direction it would move, with the hysteretic angle laws and mobilisation
of the quasi-static mode along each pair's own motion) and slips against R otherwise. Each substep
(<code>substeps</code> per communication step, default 1) is one semi-implicit Euler step: v' = v + h (F_a +
F_medium) / m with the forces at the step's start (the stick test projects the velocity to 0 when R can stop
the pair within the step), then x' = x + h v'. So with substeps = 1 the pair moves over the step at exactly
the velocity output at its end (<code>v_front_m_per_s</code>): a master that moves a DEM foot at that velocity
over the same step keeps DEM and FMU positions identical. Outputs: positions, velocities, the medium forces
over the last step (<code>medium_force_front_N</code>, signed), the actuator force over the last step, the
actuator's work on the pairs (<code>actuator_work_J</code>), <code>kinetic_energy_J</code>,
<code>medium_work_J</code> (work absorbed by the media), <code>lost_travel_m</code> (e - (x_front - x_rear)).
Each step satisfies m (v' - v) / h = F exactly, and actuator work = kinetic energy + medium work + the scheme's
sum of m dv^2 / 2 (tests/test_fmu_dynamic.py).</p>
<p><b>Stable step.</b> The stiffest motion is the two pairs oscillating against each other on the actuator:
omega = sqrt(k (1/m + 1/m)) = sqrt(2 k / m), damping ratio zeta = c / (2 sqrt(k m / 2)). The scheme is stable
for h omega &lt; 2 (sqrt(1 + zeta^2) - zeta) (the damping is explicit), so the largest stable communication step is
<code>stable_step_s</code> = substeps x 2 (sqrt(1 + zeta^2) - zeta) / omega (defaults: omega = 1414 rad/s, zeta = 0.49,
{dyn_stable_ms:.3g} ms). doStep <b>refuses</b> (error, logged sentence with the limit, nothing changed) a step past it,
and returns a <b>warning</b> (once per instance) for a step above half of it. A coupled partner that adds
stiffness k_g to a pair (grains in contact, about 1e4 N/m) raises omega to about sqrt(omega^2 + k_g / m): keep a
margin below stable_step_s (the project's measured study: <code>validation/reference-data/hybrid/</code>).</p>
<p><b>Quasi-static limit.</b> With internal RFT pairs the dynamic R_T converges to rft_model's quasi-static R_T in
two measured limits (tests/test_fmu_dynamic.py, 45-FJ, 30 mm at the paper's period for it, 2 cycles): first order in 1/k at a fixed mass,
and as sqrt(m) in the pair mass (a pair slipping at the drive speed overshoots the force balance by the
distance over which the rising anchoring force absorbs its kinetic energy). At the default 0.1 kg the
rigid-actuator R_T lies about 7 points below the quasi-static one at 30 mm: inertia matters to the
rigid-plastic model even at 17 mm/s.</p>

<h2>Designs: parameter sets, and the design selector</h2>
<p>The design parameters (theta_max_rad .. C4_per_m) are plain parameters: the value in use is the value
written, or the start value (the 45-FJ design's). Nothing changes them behind the importer's back. Two ways
to choose one of the paper's six designs (Sec. 3.1, from the project's one design table, rft_model.designs):</p>
<ul>
<li><b>Parameter sets</b> (any importer, also one that writes every start value first):
<code>resources/parameter_sets/&lt;design&gt;.ssv</code> in this FMU (SSP 1.0 parameter values), one per design,
setting every design parameter to that design's value. Apply it after the start values, with
<code>design = parameters</code> (the default).</li>
<li><b>The selector</b> <code>design</code>: <code>parameters</code> (default) uses the design parameters as set;
one of the six names uses that design's table values instead, and the design parameters are then not used.
If one of them was set to another value than its start value, the end of initialisation returns Warning and
logs which ones are not used.</li>
</ul>
<p>The opening/closing distances are not rescaled when theta_max_rad is changed (set them too). The kinematics
coefficients O1..C4 are used only with <code>use_fitted_coefficients = true</code>; otherwise they are calibrated
from the distances (rft_model.kinematics.FootKinematics.from_design) and the values given are the design's.
Scaling assumption of the design table: {scaling}.</p>
<table><tr><th>design</th>{preset_head}</tr>
{presets}
</table>

<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}
</table>
<p>Every range is closed and equals the declared min/max: each bound is an accepted value of the set call. A value
outside its range, NaN or Inf is refused: the set call returns fmi2Error / fmi3Error and the logger receives a
sentence naming the variable and its allowed range; the variable keeps its value. What a range cannot state is
checked at the end of initialisation, which then returns an error with one logged sentence (the instance stays
in initialisation, so a corrected value can be set): <b>theta_min_rad &lt;= theta_max_rad</b> (a constraint across
two parameters), the DEM law's c0 &gt; 0, c0 + c1 &gt; 0 and lambda &gt; 0 (their declared minimum 0 is refused
there), O2_rad_per_m &gt; 0 with use_fitted_coefficients unless theta_max_rad = theta_min_rad, and an Integer form
of a mode switch that names another item than its Enumeration. O1_rad_per_m2, O3_rad and C3_rad take any finite
value (no declared range); C1_rad has only a minimum and C2_per_m, C4_per_m only a maximum for the same reason.</p>

<h2>Mode switches as Integers</h2>
<p>FMI-Library-based importers (libcosim, ecos) drop Enumeration variables. Each mode switch therefore also has an
Integer form, <code>&lt;switch&gt;_int</code>, with the Enumeration's item numbers: 0 (its start value) follows the
Enumeration, n &gt; 0 selects item n instead. Set one of the two; if both name different items, the end of
initialisation refuses with a sentence naming both. The items:</p>
<table><tr><th>Enumeration</th><th>Integer form</th><th>values</th></tr>
{switches}
</table>

<h2>Set-up, status and logging</h2>
<ul>
<li><b>Stop time</b>: a stop time given at set-up (fmi2SetupExperiment / fmi3EnterInitializationMode) is
honoured: a doStep that would end past it (by more than 1e-9 (|stop| + 1) s, an importer's roundoff) returns
an error with a logged sentence, before anything changes. Without a stop time any step is accepted.</li>
<li><b>Step size</b>: communicationStepSize must be &gt; 0 (FMI 2.0 and 3.0); 0, negative or NaN steps are
errors. The communication point must equal the FMU's time.</li>
<li><b>fmi2GetStatus</b>: doStep is synchronous and never returns fmi2Pending, so fmi2DoStepStatus and
fmi2PendingStatus are errors (fmi2Error, logged at error level). fmi2GetRealStatus(fmi2LastSuccessfulTime) gives
the time reached, fmi2GetBooleanStatus(fmi2Terminated) false.</li>
<li><b>Log categories</b>: {log_categories}. Warnings and errors are reported unless switched off with
SetDebugLogging; the events need logging on (loggingOn at instantiation, or SetDebugLogging with logEvents).
An unknown category name is an error.</li>
<li><b>Ignored inputs</b>: an input that the current mode ignores (actuator_extension_m with the internal drive;
a force input whose pair is not external), set to another value than its start value, gives status Warning
and a logged sentence: at the set call in step mode, or at the end of initialisation if set before.</li>
</ul>

<h2>Step size advice</h2>
<p>Any communication step from 1e-6 s to 100 s is accepted (variable steps too). Because the split of the
actuator travel is solved exactly within each half-stroke (no time integration), the state at a given time
does not depend on the steps taken to reach it: different step sizes give the same values at common
communication points to roundoff (stated tolerance 1e-9 relative; the tests measure below 1e-15 for steps
from 1e-6 s to 100 s). Choose the step for the output resolution you want, e.g. period / 100. A step that
would cross more than 10^6 turning points is refused (before anything changes). A step must be &gt; 0. In the
quasi-static mode the FMU has no inertia, so there is no stability limit on the step; in the dynamic mode
the step is limited by <code>stable_step_s</code> (above).</p>

<h2>Numerically hard cases (each has a test through fmpy)</h2>
<ul>
<li><b>Reversal at any partial angle</b> (strokes 1-150 mm): a reversal continues along the other law from the
current angle without a jump (hysteresis, Sec. 3.3.1); results equal rft_model at every stroke.</li>
<li><b>theta_max = theta_min</b> (a foot that cannot fold): allowed; the angle stays fixed, the pair resists with
the constant anchoring and penetrating forces at that angle.</li>
<li><b>stroke -> 0</b>: any stroke in [1e-9, 10] m; 0 is refused with an error. Tiny strokes (1e-6 m) stay finite.</li>
<li><b>depth -> 0</b>: no resistance. depth_m below 1e-9 m (0, or a depth so small that the force scale would
underflow) is refused at the set call with an error naming depth_m; never NaN.</li>
<li><b>theta up to 89.9 deg</b> and the edge of atanh's domain: theta_max_rad and theta_min_rad are at most 89.9 deg
(1.569 rad); the normal speed in
f_23 is clamped to [0, 1], so atanh's argument stays in [-0.974, 0.638].</li>
<li><b>Equal resistances at both pairs (a tie)</b>: caps within 1e-12 relative are a tie, and the travel beyond
them is split equally: deterministic, no chatter.</li>
<li><b>Communication steps across 8 orders of magnitude</b> (1e-6 s to 100 s): same values at common points.</li>
<li><b>10,000 cycles</b>: R_T of the last cycle does not drift (cycle bookkeeping is O(1) memory).</li>
<li><b>get/set FMU state</b> and serialisation: continuing from a restored state gives bitwise the same outputs
as no interruption; a serialised state can be restored into another instance.</li>
<li><b>NaN / Inf inputs and out-of-range parameters</b>: error status and a logged sentence naming the variable.
If a computed output would not be finite, doStep returns an error instead.</li>
<li><b>Calls out of order</b> (doStep before initialisation or after terminate, setting a fixed parameter
after initialisation, ...): error status and a logged sentence, never a crash.</li>
</ul>
<p>With the DEM-calibrated law (<code>force_law = dem_calibrated</code>) and the series compliance
(<code>compliance_n_per_m</code>), each against rft_model to 1e-9 relative:</p>
<ul>
<li><b>d = 0</b> (d_0 = d_inf = 0: no mobilisation ramp, the steady curve from the first millimetre), on
both sides or one.</li>
<li><b>Very long strokes</b> (1 m, 10 m, the largest allowed): beyond the half-stroke's table (which ends where
the angle has settled) the force is constant; R_T tends to 1.</li>
<li><b>Communication steps from 1e-5 s to 100 s</b>, and steps of 0.7 and 3.3 periods that hold one or more
reversals inside them: the same values at common points (the table is fixed per half-stroke, the split
exact).</li>
<li><b>Compliance very stiff and very soft</b>: 1e9 N/m (the largest allowed) gives the rigid R_T to 1e-6;
1 N/m leaves the pairs creeping along their mobilisation ramps (which start from zero force) by tens of
micrometres while the spring takes the stroke, R_T near 0.</li>
<li><b>Invalid constants</b>: c0 &lt;= 0 or c0 + c1 &lt;= 0, d_0 &lt; 0, d_inf &lt; 0, lambda &lt;= 0, or the
law with coupling_mode = dynamic: initialisation returns an error with one logged line naming the values
and what is allowed (never a crash or a NaN); the instance stays in initialisation, and a corrected value
initialises. Without an archived calibration and without all ten dem_* parameters set: one line naming
rft_model/calibration/dem_calibrated.json and <code>make dem-calibration</code>.</li>
<li><b>FMU state</b>: the half-stroke's table travels in the state; a restored (or deserialised) state
continues bitwise.</li>
</ul>

<h2>Reference scenarios (golden CSVs)</h2>
<p>Each scenario's output (output interval period / 100) travels in this archive as
<code>documentation/golden/&lt;name&gt;.csv</code> (in the project: <code>fmu/golden/</code>), written from one
call of the Python reference rft_model.locomotion.burrow, and the FMUs are tested against it to 1e-9 relative.
A scenario's start values are given with the design by name (<code>design</code>). At a turning point the row holds the left limits (the end of the
half-stroke that ends there) and the cycle that closes there is already counted.</p>
<table><tr><th>name</th><th>scenario</th><th>start values</th><th>cycles</th></tr>
{golden}
</table>

<h2>Platforms</h2>
<p>Binaries for Linux x86_64 (<code>binaries/linux64</code>, FMI 3.0 <code>binaries/x86_64-linux</code>) and Windows
x86_64 (<code>binaries/win64</code>, FMI 3.0 <code>binaries/x86_64-windows</code>, cross-built with Debian's
mingw-w64, libgcc linked statically: the DLL needs only KERNEL32.dll and msvcrt.dll). The Linux library needs
glibc {glibc} or newer ({glibc_symbols}: GLIBC_{glibc}; exp and log are bound to their
GLIBC_2.2.5 versions, not the GLIBC_2.29 ones a current toolchain picks; everything else GLIBC_2.2.5), measured
with <code>objdump -T</code> on every build: no symbol version above GLIBC_{glibc_promised}, so it loads on
glibc {glibc_promised} (CentOS 7, RHEL 7) and later. It was built and tested on glibc 2.36 only. For another
platform, rebuild from <code>sources/</code> (C99, libm only).</p>

<h2>Licence</h2>
<p>{license_id}: {copyright}. The full text travels in this archive as <code>{license_file}</code> (and in each
SSP).</p>

<h2>SSP: parameter sets and a coupling example</h2>
<p>Beside the FMUs the project builds two SSP 1.0 archives (FMI 2.0 inside):</p>
<p>The parameter sets are bound on the component <code>burrower</code> (SSP ParameterBindings of the Component)
and name the FMU's variables without a prefix, which is how libcosim and ecos read them. Tested in libcosim
(libcosimpy), ecos (ecospy) and fmpy (tests/test_fmu_masters.py, tests/test_fmu_ssp.py).</p>
<ul>
<li><code>OrigamiBurrower.ssp</code>: this FMU as component <code>burrower</code> with the six designs' parameter
sets <code>resources/&lt;design&gt;.ssv</code> bound on it, each selectable by its name ({ssp_designs}; the first,
45-FJ, is the default), and the default experiment (8 periods). Beside <code>SystemStructure.ssd</code> the archive
holds one SSP variant per design, <code>&lt;design&gt;.ssd</code>, binding that design's set only (for a tool
that applies every binding it reads, and for libcosim's C API, which applies the first).
libcosim: <code>CosimExecution.from_ssp_file("OrigamiBurrower.ssp", step_size=61_000_000)</code> applies 45-FJ;
another design: extract the archive and pass its <code>60-noFJ.ssd</code>. ecos:
<code>EcosSimulation(ssp_path="OrigamiBurrower.ssp", step_size=0.061).init(parameter_set="60-noFJ")</code>.
fmpy: <code>simulate_ssp("OrigamiBurrower.ssp", stop_time=18.3, step_size=0.061,
parameter_set=fmu.harness.fmpy_parameter_set("OrigamiBurrower.ssp", "60-noFJ"))</code> (fmpy does not apply
the bindings and wants the names prefixed <code>burrower.</code>, which that helper adds).</li>
<li><code>OrigamiBurrower_coupling.ssp</code>: the coupling example. A second small FMU, <code>ForceSignal</code>
(force_N = offset_N + amplitude_N sin(2 pi t / period_s), default 3 +- 1.5 N over 4 s, the same co-simulation
layer as this FMU), is connected to <code>rear_force_input_N</code>; the parameter set <code>coupling</code>
(<code>resources/coupling.ssv</code>, bound on <code>burrower</code>) sets <code>rear_force_external = true</code>.
libcosim applies it by itself, ecos with <code>init(parameter_set="coupling")</code>, fmpy with
<code>parameter_set=fmpy_parameter_set(..., "coupling")</code>; over 8 periods at 0.061 s all three give the coupled
R_T 0.2423 (uncoupled, as before this binding moved onto the component: 0.888). The rear pair then resists
with the signal's force of each step (the external-force law above); the project's tests check every step
of it against rft_model's external-force law (<code>PerPairLaw</code>, <code>Burrower.set_external_force</code>)
to 1e-9 m. {fmpy_note}.</li>
</ul>

<h2>The coupled system (validation/hybrid.py)</h2>
<p>The project couples this FMU's dynamic mode to a LIGGGHTS foot pair; its structure travels in
<code>OrigamiBurrower.ssp</code> as <code>resources/coupled_system.md</code>:</p>
<pre>{coupled}</pre>

<h2>Instances and state</h2>
<p>Any number of instances in one process; there is no global state. canGetAndSetFMUstate and
canSerializeFMUstate are supported (a serialized state can be restored into any instance of the same
FMU); a restored state brings back the mode it was taken in (a state taken before initialisation gives an
instance that must be initialised again). Reset returns an instance to its just-instantiated state, with
all start values.</p>

<h2>Equations (fmu/readme.md)</h2>
<pre>{readme}</pre>
</body></html>
"""
