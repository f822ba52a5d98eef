"""DEM side of the validation (Kim et al. 2023, Sec. 3.3.2 and 4.2): LIGGGHTS decks in liggghts_inputs/ run in a
child process, beds cached by hash, results as pandas tables with units in the column names."""
from .runner import CorruptBedError, LiggghtsError, ensure_bed, run_scene
from .scene import TINY_BED, BedSpec, FootScene

__all__ = ["BedSpec", "FootScene", "TINY_BED", "LiggghtsError", "CorruptBedError", "ensure_bed", "run_scene"]
