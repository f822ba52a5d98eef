# RFT model targets.
.PHONY: golden-rft
# Rewrite rft_model/golden/headlines.json from the model (deliberate: review the diff before committing).
golden-rft: setup
	$(VPY) -m rft_model.headlines --write
