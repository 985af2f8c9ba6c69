"""System identification of the top-mass plant from excitation records (pure, no rclpy).

``frf`` holds the estimators (periodic ``Y U^-1`` with measured uncertainty, Welch H1)
and the sampled model FRF; ``bagdata`` reads a measurement bag and cuts the excitation
records; ``cli`` is ``quad-ident``. docs/ident.md describes the method and the JSON.
"""

from .frf import (Frf, IdentError, PeriodicSpectra, estimate_frf, frf_welch,
                  periodic_spectra, sampled_plant_frf)

__all__ = ["Frf", "IdentError", "PeriodicSpectra", "estimate_frf", "frf_welch",
           "periodic_spectra", "sampled_plant_frf"]
