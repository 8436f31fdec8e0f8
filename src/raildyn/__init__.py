"""raildyn: low-frequency (0-20 Hz) dynamics of articulated trains.

Public API::

    train = raildyn.load("examples/talgo_like_13.toml", overrides={"cars.end.mass": 17000})
    m = raildyn.modes(train, speed=50.0)          # ModalResult
    s = raildyn.stability(train, "10:150:1")      # StabilityResult
    r = raildyn.response(train, 25.0, track_psd="B176-high")   # ResponseResult (linear)
    m.plot("shapes"); s.to_netcdf("stability.nc")
    sim = raildyn.simulate(train, "examples/curve_R1500.toml", alat=1.2)   # Simulation
    st = raildyn.study("examples/study_intercar_yaw.toml", workers=2)     # StudyResult
    opt = raildyn.optimise(None, "examples/optimise_13_car.toml")        # OptimisationResult
"""

from .spec.vehicles import load
from .model.assembly import assemble
from .linear.modal import modes
from .linear.stability import stability
from .linear.statespace import state_space
from .linear.response import frequency_response, response
from .simulation import simulate          # the function; the subpackage stays importable
from .studies import study
from .optimisation import optimise

__version__ = "0.1.0"

__all__ = ["load", "assemble", "modes", "stability", "simulate", "study", "optimise",
           "state_space", "frequency_response", "response", "__version__"]
