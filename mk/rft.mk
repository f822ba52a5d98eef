# RFT model targets.
.PHONY: golden-rft
# Rewrite rft_model/golden/headlines.json from the model (deliberate: review the diff before committing).
golden-rft: setup
	$(VPY) -m rft_model.headlines --write

.PHONY: dem-calibration
# Fit the DEM-calibrated force law to the archived DEM calibration runs (only the archive is read) and write
# rft_model/calibration/dem_calibrated.json, its one source; says which runs are missing if any.
dem-calibration: setup
	$(VPY) -m validation calibrate --write
