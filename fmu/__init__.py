"""The burrower as FMI 2.0 / 3.0 Co-Simulation FMUs (see fmu/readme.md): generate (one variable table ->
model descriptions, C headers, documentation, parameter sets), build (gcc, offline), harness (drives the
built FMUs through fmpy), make_golden (reference outputs from rft_model), bench.  Run the scripts as
modules from the repository root: ``python -m fmu.build``, ``python -m fmu.make_golden``, ``python -m fmu.bench``."""
