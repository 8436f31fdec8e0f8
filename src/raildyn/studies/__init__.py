"""Parametric studies: sweep parameters of a train description, run one analysis per case
(locally in parallel or on a Dask cluster), collect one xarray Dataset (docs/design.md §7.6).

    result = raildyn.studies.study("examples/study_intercar_yaw.toml", workers=2, out="out/s")
    result.to_netcdf("out/s/study.nc"); result.plot("critical_speed")
"""

from .analyses import ANALYSES, Analysis, Output, register_analysis
from .catalogue import get_analysis
from .run import StudyResult, study
from .spec import Parameter, Study, load_study, parse_study

__all__ = ["study", "StudyResult", "Study", "Parameter", "load_study", "parse_study",
           "ANALYSES", "Analysis", "Output", "register_analysis", "get_analysis"]
