"""Validation harness: runs scenes across the fidelities (rft_model, the FMU as a co-simulation,
LIGGGHTS DEM), aligns theta(x) and force curves with the references and reports the discrepancy at
the loading reversal."""
