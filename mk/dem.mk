# DEM (LIGGGHTS) targets: see liggghts_inputs/README.md and validation/dem/.
# make dem-smoke : tiny opening-then-reversal scene -> build/dem-smoke/summary.json (about a minute)
# make dem-paper : paper-scale 45-FJ / 45-noFJ opening, closing and a reversal -> build/dem-paper/ (tens of minutes)
# make bench-dem : particle-steps/s on 1 and 2 MPI ranks, library-loop vs in-deck hinge -> build/bench-dem/
# make dem-reference : build or resume the archived DEM reference set and its studies
#                      -> validation/reference-data/dem/ (each finished run written as it completes)
.PHONY: dem-smoke dem-paper bench-dem dem-reference
DEM_JOBS ?= 2

dem-smoke: setup
	$(VPY) -m validation.dem smoke --out build/dem-smoke

dem-paper: setup
	$(VPY) -m validation.dem paper --out build/dem-paper --jobs $(DEM_JOBS)

bench-dem: setup
	$(VPY) -m validation.dem bench --out build/bench-dem
BENCH_DEPS += bench-dem

dem-reference: setup
	$(VPY) -m validation.dem reference --jobs $(DEM_JOBS)
