# The coupled burrower (validation/hybrid.py: the FMU's dynamic mode as fmpy master, the front pair in LIGGGHTS).
# make hybrid-test  : the tiny-bed scene through the harness -> build/hybrid-test/ (under a minute; also in make test)
# make hybrid-study : the stability and step-convergence studies -> validation/reference-data/hybrid/study.json
#                     (the FMU-only study in seconds, the coupled runs a few minutes)
# make hybrid-heavy : hybrid-45fj-30mm, hybrid-45fj-100mm and hybrid-45fj-30mm-step12 (heavy: each designed for
#                     at most 60 min on one core),
#                     archived in validation/reference-data/hybrid/runs/ (python -m validation archive)
.PHONY: hybrid-test hybrid-study hybrid-heavy

hybrid-test: setup fmu
	$(VPY) -m validation run hybrid-test --out build/hybrid-test

hybrid-study: setup fmu
	$(VPY) -m validation study hybrid

hybrid-heavy: setup fmu
	$(VPY) -m validation run hybrid-heavy --out build/hybrid-heavy --jobs $(DEM_JOBS); st=$$?; \
	  $(VPY) -m validation archive add build/hybrid-heavy; exit $$st
