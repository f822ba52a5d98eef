# DEM (LIGGGHTS) targets: see liggghts_inputs/README.md, docs/dem.md and validation/plans/README.md.
# make dem-smoke : the tiny opening-then-reversal scene (45FJ_reversal_tiny) through the harness's pipeline
#                  -> build/dem-smoke/summary.json and index.html (about a minute)
# make dem-paper : the paper suite (45-FJ / 45-noFJ opening, closing and a reversal) through the same pipeline
#                  -> build/dem-paper/ (hours; DEM_JOBS scenes at once)
# make bench-dem : particle-steps/s on 1 and 2 MPI ranks, library-loop vs in-deck hinge -> build/bench-dem/
# make dem-reference : build or resume the archived DEM reference set and its studies
#                      -> validation/reference-data/dem/ (each finished run written as it completes)
# make dem-reference-closed : build or resume the reference set on the closed-fold foot (two designs x four pours,
#                      hours per run on one core; not yet the reference: its plan says when it becomes it)
# make dem-studies : build or resume the closed fold's studies (fold, sensitivity, domain), one plan after another
# make dem-check : the DEM check of the calibrated law (needs make dem-calibration first): one foot
#                  pair driven through the calibrated model's predicted legs, four seeds, archived like the
#                  reference set; python -m validation check prints the comparison
.PHONY: dem-smoke dem-paper bench-dem dem-reference dem-reference-closed dem-studies dem-check
DEM_JOBS ?= 2

dem-smoke: setup
	$(VPY) -m validation run 45FJ_reversal_tiny --out build/dem-smoke

dem-paper: setup
	$(VPY) -m validation run paper --out build/dem-paper --jobs $(DEM_JOBS)

bench-dem: setup
	$(VPY) -m validation dem bench --out build/bench-dem
BENCH_DEPS += bench-dem

dem-reference: setup
	$(VPY) -m validation dem reference --jobs $(DEM_JOBS)

dem-reference-closed: setup
	$(VPY) -m validation dem reference --plan reference-closed --jobs $(DEM_JOBS)

dem-studies: setup
	$(VPY) -m validation dem reference --plan fold-study --jobs $(DEM_JOBS)
	$(VPY) -m validation dem reference --plan sensitivity-study --jobs $(DEM_JOBS)
	$(VPY) -m validation dem reference --plan domain-study --jobs $(DEM_JOBS)

dem-check: setup
	$(VPY) -m validation dem reference --plan check --jobs $(DEM_JOBS)
