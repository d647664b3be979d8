"""Groan maps of the BrakeGroan FMU: parameter sweeps at native speed on Dask (`brakegroan
sweep`), single runs with every output (`brakegroan run`, `simulate`)."""
from .single import Simulation, simulate
from .spec import Spec, SpecError
from .sweep import sweep

__all__ = ["Simulation", "Spec", "SpecError", "simulate", "sweep"]
