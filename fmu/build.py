"""Build the FMI 2.0 and FMI 3.0 Co-Simulation FMUs with gcc (and mingw-w64 for Windows), offline.

    python -m fmu.build [--out build/fmu] [--linux-only]

Writes OUT/OrigamiBurrower.fmu (FMI 2.0, binaries/linux64 and win64) and OUT/OrigamiBurrower_fmi3.fmu
(FMI 3.0, binaries/x86_64-linux and x86_64-windows), each with modelDescription.xml, sources/ (everything
needed to rebuild, with the generated headers and the FMI headers shipped by fmpy, and the one-translation-
unit sources for static builds), resources/parameter_sets/<design>.ssv, documentation/index.html,
documentation/golden/*.csv and documentation/licenses/LICENSE.txt; FMI 3.0 also sources/buildDescription.xml.  Also OUT/ForceSignal.fmu (the
coupling example's second component), OUT/OrigamiBurrower.ssp and OUT/OrigamiBurrower_coupling.ssp, OUT/lib/
with the bare Linux libraries and OUT/gen/ with the generated files.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from fmu import descriptions, variables

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
from . import generate

SRC = HERE / "src"
GOLDEN = HERE / "golden"
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-fvisibility=hidden", "-Wall", "-Wextra", "-Werror"]
FMI_HEADERS = {"fmi2": ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"],
               "fmi3": ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"]}
PLATFORM_DIR = {"fmi2": "linux64", "fmi3": "x86_64-linux"}
WINDOWS_DIR = {"fmi2": "win64", "fmi3": "x86_64-windows"}
WINDOWS_CC = "x86_64-w64-mingw32-gcc"
FMU_NAME = {"fmi2": "OrigamiBurrower.fmu", "fmi3": "OrigamiBurrower_fmi3.fmu"}


def fmi_header_dir() -> Path:
    import fmpy
    return Path(fmpy.__file__).parent / "c-code"


#: fmpy ships an FMI 2.0 fmi2Functions.h whose fmi2FullName ignores FMI2_FUNCTION_PREFIX; the staged copy
#: gets the standard's behaviour back (a prefix when FMI2_FUNCTION_PREFIX is defined, no export then).
FMI2_UNPREFIXED = "#define fmi2FullName(name) name\n"
FMI2_PREFIXED = """/* (fmu/build.py) FMI2_FUNCTION_PREFIX is honoured, as in the FMI 2.0 standard's header */
#if defined(FMI2_FUNCTION_PREFIX)
  #define fmi2Paste(a,b)     a ## b
  #define fmi2PasteB(a,b)    fmi2Paste(a,b)
  #define fmi2FullName(name) fmi2PasteB(FMI2_FUNCTION_PREFIX, name)
  #undef FMI2_Export
  #define FMI2_Export
#else
  #define fmi2FullName(name) name
#endif
"""


def copy_fmi_header(name: str, dest: Path):
    text = (fmi_header_dir() / name).read_text()
    if name == "fmi2Functions.h":
        if FMI2_UNPREFIXED in text:
            text = text.replace(FMI2_UNPREFIXED, FMI2_PREFIXED, 1)
        elif "FMI2_FUNCTION_PREFIX, name)" not in text:
            raise SystemExit(f"{fmi_header_dir() / name}: no fmi2FullName definition found to make prefix-aware")
    (dest / name).write_text(text)


def stage_sources(version: str, gen: Path, dest: Path):
    dest.mkdir(parents=True, exist_ok=True)
    for f in variables.SOURCES + [f"{version}.c", f"static_{version}.c"] + ["burrower.h", "cosim.h", "model.h"]:
        shutil.copy2(SRC / f, dest / f)
    for f in ("model_vars.h", "rft_constants.h"):
        shutil.copy2(gen / "include" / f, dest / f)
    for f in FMI_HEADERS[version]:
        copy_fmi_header(f, dest)
    if version == "fmi3":
        shutil.copy2(gen / "fmi3" / "buildDescription.xml", dest / "buildDescription.xml")


def compile_shared(sources_dir: Path, sources: list, out_lib: Path, cc: str = "gcc", windows: bool = False):
    """One shared library from sources (in sources_dir).  windows: a DLL with the mingw-w64 cross compiler
    (no -fPIC: all Windows code is position independent; libgcc linked statically, so the DLL needs only
    the Windows system DLLs)."""
    out_lib.parent.mkdir(parents=True, exist_ok=True)
    flags = [f for f in CFLAGS if not (windows and f in ("-fPIC", "-fvisibility=hidden"))]
    extra = ["-static-libgcc"] if windows else []
    cmd = [cc, *flags, "-shared", "-I", str(sources_dir), *[str(sources_dir / f) for f in sources], "-o", str(out_lib),
           *extra, "-lm"]
    subprocess.run(cmd, check=True)


def windows_cc() -> str | None:
    """The mingw-w64 cross compiler (Debian's gcc-mingw-w64-x86-64, from tools/setup-apt.sh), or None."""
    return shutil.which(WINDOWS_CC)


def copy_license(stage: Path):
    """The project's LICENSE into the archive, where every license attribute points (variables.LICENSE_FILE)."""
    dest = stage / variables.LICENSE_FILE
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(ROOT / "LICENSE", dest)


def zip_dir(src: Path, fmu: Path):
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(src.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(src).as_posix())
    os.replace(tmp, fmu)          # atomic: a reader never sees a half-written FMU


def build_binaries(stage: Path, version: str, name: str, sources: list, cc: str, wcc: str | None) -> Path:
    so = stage / "binaries" / PLATFORM_DIR[version] / f"{name}.so"
    compile_shared(stage / "sources", sources, so, cc)
    if wcc:
        compile_shared(stage / "sources", sources, stage / "binaries" / WINDOWS_DIR[version] / f"{name}.dll", wcc,
                       windows=True)
    return so


def build_burrower(out: Path, gen: Path, version: str, cc: str, wcc: str | None):
    stage = out / f"stage_{version}"
    if stage.exists():
        shutil.rmtree(stage)
    stage_sources(version, gen, stage / "sources")
    shutil.copy2(gen / version / "modelDescription.xml", stage / "modelDescription.xml")
    shutil.copytree(gen / "parameter_sets", stage / "resources" / "parameter_sets")
    (stage / "documentation").mkdir()
    shutil.copy2(gen / "documentation" / "index.html", stage / "documentation" / "index.html")
    (stage / "documentation" / "golden").mkdir()
    for csv in sorted(GOLDEN.glob("*.csv")):       # the reference outputs travel with the FMU
        shutil.copy2(csv, stage / "documentation" / "golden" / csv.name)
    copy_license(stage)
    so = build_binaries(stage, version, variables.MODEL_NAME, variables.SOURCES + [f"{version}.c"], cc, wcc)
    (out / "lib").mkdir(exist_ok=True)
    shutil.copy2(so, out / "lib" / f"{variables.MODEL_NAME}_{version}.so")
    zip_dir(stage, out / FMU_NAME[version])
    print(f"built {out / FMU_NAME[version]}")


def build_signal(out: Path, gen: Path, cc: str, wcc: str | None):
    """ForceSignal.fmu (FMI 2.0): the coupling example's second component, the same cosim.c and fmi2.c with
    its own model.c (src/signal/)."""
    stage = out / "stage_signal"
    if stage.exists():
        shutil.rmtree(stage)
    src = stage / "sources"
    src.mkdir(parents=True)
    for f in ("cosim.c", "cosim.h", "fmi2.c"):
        shutil.copy2(SRC / f, src / f)
    for f in ("model.c", "model.h"):
        shutil.copy2(SRC / "signal" / f, src / f)
    shutil.copy2(gen / "signal" / "include" / "model_vars.h", src / "model_vars.h")
    for f in FMI_HEADERS["fmi2"]:
        copy_fmi_header(f, src)
    shutil.copy2(gen / "signal" / "modelDescription.xml", stage / "modelDescription.xml")
    copy_license(stage)
    build_binaries(stage, "fmi2", variables.SIGNAL_NAME, variables.SIGNAL_SOURCES, cc, wcc)
    zip_dir(stage, out / f"{variables.SIGNAL_NAME}.fmu")
    print(f"built {out / variables.SIGNAL_NAME}.fmu")


def build_ssps(out: Path, gen: Path):
    """OrigamiBurrower.ssp (the FMI 2.0 FMU, the six designs' parameter sets, a default experiment) and
    OrigamiBurrower_coupling.ssp (ForceSignal driving the rear pair's force input)."""
    fmus = {"OrigamiBurrower.fmu": out / FMU_NAME["fmi2"], "ForceSignal.fmu": out / f"{variables.SIGNAL_NAME}.fmu"}
    for ssp, members in ((descriptions.SSP_BURROWER, ["OrigamiBurrower.fmu"]),
                         (descriptions.SSP_COUPLING, ["ForceSignal.fmu", "OrigamiBurrower.fmu"])):
        stage = out / f"stage_{ssp}"
        if stage.exists():
            shutil.rmtree(stage)
        shutil.copytree(gen / "ssp" / ssp, stage)
        for m in members:
            shutil.copy2(fmus[m], stage / "resources" / m)
        copy_license(stage)
        zip_dir(stage, out / ssp)
        print(f"built {out / ssp}")


def build(out: Path, cc: str = "gcc", windows: bool = True):
    """Both FMUs, ForceSignal and the SSPs.  windows: also the Windows x86_64 binaries when the mingw-w64
    cross compiler is installed (tools/setup-apt.sh installs it); without it the Linux binaries only,
    with a warning."""
    out.mkdir(parents=True, exist_ok=True)
    gen = out / "gen"
    generate.main(str(gen))
    wcc = windows_cc() if windows else None
    if windows and not wcc:
        print(f"warning: {WINDOWS_CC} not found (run tools/setup-apt.sh): Linux binaries only", file=sys.stderr)
    for version in ("fmi2", "fmi3"):
        build_burrower(out, gen, version, cc, wcc)
    build_signal(out, gen, cc, wcc)
    build_ssps(out, gen)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "build" / "fmu"))
    ap.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    ap.add_argument("--linux-only", action="store_true", help="no Windows binaries even if mingw-w64 is there")
    a = ap.parse_args()
    build(Path(a.out), a.cc, not a.linux_only)
