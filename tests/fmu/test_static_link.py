"""FMI2_FUNCTION_PREFIX / FMI3_FUNCTION_PREFIX are honoured by the shipped sources: two prefixed copies of the
FMU, each one translation unit (sources/static_fmi*.c), link statically into one program and run side by side
with different designs, each reproducing rft_model."""
import re
import subprocess
import zipfile
from pathlib import Path

import pytest

from fmu import harness as H
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror"]

DRIVER_FMI2 = r"""
#include <stdio.h>
#include "fmi2FunctionTypes.h"
#include "model_vars.h"
#define DECLARE(P) \
    extern fmi2InstantiateTYPE P##fmi2Instantiate; extern fmi2SetupExperimentTYPE P##fmi2SetupExperiment; \
    extern fmi2EnterInitializationModeTYPE P##fmi2EnterInitializationMode; \
    extern fmi2ExitInitializationModeTYPE P##fmi2ExitInitializationMode; extern fmi2SetIntegerTYPE P##fmi2SetInteger; \
    extern fmi2DoStepTYPE P##fmi2DoStep; extern fmi2GetRealTYPE P##fmi2GetReal; \
    extern fmi2FreeInstanceTYPE P##fmi2FreeInstance; extern fmi2GetVersionTYPE P##fmi2GetVersion;
DECLARE(CopyA_)
DECLARE(CopyB_)
#define RUN(P, DESIGN) do { \
    fmi2CallbackFunctions cb = {0}; \
    fmi2Component c = P##fmi2Instantiate(#P, fmi2CoSimulation, MODEL_GUID, "", &cb, fmi2False, fmi2False); \
    fmi2ValueReference d = VR_design, vr = VR_translation_ratio; fmi2Integer k = DESIGN; fmi2Real rt = 0.0; \
    int bad = !c || P##fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) \
        || P##fmi2SetInteger(c, &d, 1, &k) || P##fmi2EnterInitializationMode(c) \
        || P##fmi2ExitInitializationMode(c) || P##fmi2DoStep(c, 0.0, 3 * VARS[VR_period_s].start, fmi2True) \
        || P##fmi2GetReal(c, &vr, 1, &rt); \
    printf("%s %s %.17g\n", #P, bad ? "error" : P##fmi2GetVersion(), rt); \
    P##fmi2FreeInstance(c); } while (0)
int main(void) { RUN(CopyA_, DESIGN_30_FJ); RUN(CopyB_, DESIGN_60_NOFJ); return 0; }
"""

DRIVER_FMI3 = r"""
#include <stdio.h>
#include "fmi3FunctionTypes.h"
extern fmi3GetVersionTYPE CopyA_fmi3GetVersion;
extern fmi3GetVersionTYPE CopyB_fmi3GetVersion;
int main(void) { printf("%s %s\n", CopyA_fmi3GetVersion(), CopyB_fmi3GetVersion()); return 0; }
"""


def build_copies(version: int, tmp_path: Path) -> list:
    src = tmp_path / f"sources{version}"
    with zipfile.ZipFile(H.FMU_PATHS[version]) as z:
        for n in z.namelist():
            if n.startswith("sources/"):
                (src / Path(n).name).parent.mkdir(parents=True, exist_ok=True)
                (src / Path(n).name).write_bytes(z.read(n))
    objs = []
    for p in ("CopyA_", "CopyB_"):
        o = tmp_path / f"{p}fmi{version}.o"
        subprocess.run(["gcc", *CFLAGS, "-c", f"-DFMI{version}_FUNCTION_PREFIX={p}", "-I", str(src),
                        str(src / f"static_fmi{version}.c"), "-o", str(o)], check=True)
        syms = subprocess.run(["nm", "-g", "--defined-only", str(o)], capture_output=True, text=True,
                              check=True).stdout
        names = re.findall(r" T (\S+)", syms)
        assert names and all(n.startswith(f"{p}fmi{version}") for n in names), names[:5]
        objs.append(o)
    return [src, *objs]


def test_two_prefixed_fmi2_copies_link_statically_and_run(tmp_path):
    src, a, b = build_copies(2, tmp_path)
    (tmp_path / "main.c").write_text(DRIVER_FMI2)
    exe = tmp_path / "two_burrowers"
    subprocess.run(["gcc", *CFLAGS, "-I", str(src), str(tmp_path / "main.c"), str(a), str(b), "-o", str(exe), "-lm"],
                   check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    for line, design in zip(out, ("30-FJ", "60-noFJ")):
        prefix, version, rt = line.split()
        assert version == "2.0", line
        want = L.burrow(D.DESIGNS[design], 0.100, value("period_45FJ_100mm_s"), n_cycles=3).translation_ratio
        assert float(rt) == pytest.approx(want, rel=1e-9), (design, line)


def test_two_prefixed_fmi3_copies_link_statically(tmp_path):
    src, a, b = build_copies(3, tmp_path)
    (tmp_path / "main.c").write_text(DRIVER_FMI3)
    exe = tmp_path / "two_versions"
    subprocess.run(["gcc", *CFLAGS, "-I", str(src), str(tmp_path / "main.c"), str(a), str(b), "-o", str(exe), "-lm"],
                   check=True)
    assert subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.strip() == "3.0 3.0"
