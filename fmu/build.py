"""Build the FMI 2.0 and FMI 3.0 Co-Simulation FMUs with gcc, offline.

    python -m fmu.build [--out build/fmu]

Writes OUT/OrigamiBurrower.fmu (FMI 2.0, binaries/linux64) and OUT/OrigamiBurrower_fmi3.fmu (FMI 3.0,
binaries/x86_64-linux), each with modelDescription.xml, sources/ (everything needed to rebuild, with the
generated headers and the FMI headers shipped by fmpy), documentation/index.html; FMI 3.0 also
sources/buildDescription.xml.  Also OUT/lib/ with the bare shared libraries and OUT/gen/ with the
generated files.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
from . import generate

SRC = HERE / "src"
GOLDEN = HERE / "golden"
CFLAGS = ["-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-fvisibility=hidden", "-Wall", "-Wextra", "-Werror"]
FMI_HEADERS = {"fmi2": ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"],
               "fmi3": ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"]}
PLATFORM_DIR = {"fmi2": "linux64", "fmi3": "x86_64-linux"}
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
    for f in generate.SOURCES + [f"{version}.c", f"static_{version}.c"] + ["burrower.h", "cosim.h", "model.h"]:
        shutil.copy2(SRC / f, dest / f)
    for f in ("model_vars.h", "rft_constants.h"):
        shutil.copy2(gen / "include" / f, dest / f)
    for f in FMI_HEADERS[version]:
        copy_fmi_header(f, dest)
    if version == "fmi3":
        shutil.copy2(gen / "fmi3" / "buildDescription.xml", dest / "buildDescription.xml")


def compile_shared(sources_dir: Path, version: str, out_so: Path, cc: str = "gcc"):
    out_so.parent.mkdir(parents=True, exist_ok=True)
    srcs = [str(sources_dir / f) for f in generate.SOURCES + [f"{version}.c"]]
    cmd = [cc, *CFLAGS, "-shared", "-I", str(sources_dir), *srcs, "-o", str(out_so), "-lm"]
    subprocess.run(cmd, check=True)


def zip_dir(src: Path, fmu: Path):
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for p in sorted(src.rglob("*")):
            if p.is_file():
                z.write(p, p.relative_to(src).as_posix())
    os.replace(tmp, fmu)          # atomic: a reader never sees a half-written FMU


def build(out: Path, cc: str = "gcc"):
    out.mkdir(parents=True, exist_ok=True)
    gen = out / "gen"
    generate.main(str(gen))
    for version in ("fmi2", "fmi3"):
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
        so = stage / "binaries" / PLATFORM_DIR[version] / f"{generate.MODEL_NAME}.so"
        compile_shared(stage / "sources", version, so, cc)
        (out / "lib").mkdir(exist_ok=True)
        shutil.copy2(so, out / "lib" / f"{generate.MODEL_NAME}_{version}.so")
        zip_dir(stage, out / FMU_NAME[version])
        print(f"built {out / FMU_NAME[version]}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "build" / "fmu"))
    ap.add_argument("--cc", default=os.environ.get("CC", "gcc"))
    a = ap.parse_args()
    build(Path(a.out), a.cc)
