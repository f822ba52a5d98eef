# The FMUs (fmu/): FMI 2.0 and FMI 3.0 Co-Simulation from one C core, built offline with gcc (and, for the
# Windows x86_64 binaries, Debian's mingw-w64 cross compiler from tools/setup-apt.sh).
#   make fmu        build/fmu/OrigamiBurrower.fmu (FMI 2.0), build/fmu/OrigamiBurrower_fmi3.fmu (FMI 3.0),
#                   build/fmu/ForceSignal.fmu and the SSPs OrigamiBurrower.ssp, OrigamiBurrower_coupling.ssp
#   make bench-fmu  C-core steps/s, the paper's 8-cycle run through fmpy, FMU / rft_model time ratio
FMU_OUT    := build/fmu
FMU_FILES  := $(FMU_OUT)/OrigamiBurrower.fmu $(FMU_OUT)/OrigamiBurrower_fmi3.fmu $(FMU_OUT)/ForceSignal.fmu \
              $(FMU_OUT)/OrigamiBurrower.ssp $(FMU_OUT)/OrigamiBurrower_coupling.ssp
# rft_model is an input: the design table and the constants of the C core are generated from it, and the
# DEM-calibrated law's start values from the archived calibration when it exists (make dem-calibration)
FMU_INPUTS := $(wildcard fmu/src/*.c fmu/src/*.h fmu/src/signal/*.c fmu/src/signal/*.h fmu/*.py fmu/golden/*.csv) \
              fmu/readme.md LICENSE \
              rft_model/designs.py rft_model/media.py rft_model/locomotion.py rft_model/kinematics.py \
              rft_model/dem_law.py $(wildcard rft_model/calibration/dem_calibrated.json)

.PHONY: fmu bench-fmu

fmu: $(FMU_FILES)

$(FMU_FILES) &: $(FMU_INPUTS) | $(STAMP) $(APT_STAMP)
	$(VPY) -m fmu.build --out $(FMU_OUT)

bench-fmu: fmu
	$(VPY) -m fmu.bench --out $(FMU_OUT)

TEST_DEPS  += fmu
BENCH_DEPS += bench-fmu
