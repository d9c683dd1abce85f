"""trunkfes: design a seated-posture neuroprosthesis (FES of trunk and hip muscles) from Python.

The library's stages as functions and read-only objects: models (:func:`load_model`), studies
(:func:`load_study`), single postures (:class:`Seated`) and the commands' analyses
(:func:`run_study`, :func:`select`, :func:`robustness`, :func:`export_controller`, :func:`track`,
:func:`simulate`). Results are numpy arrays with the names of their rows and columns beside them;
``to_pandas()`` gives a table where pandas is installed.

Units: angles in degrees at every interface (a name ending in ``_rad`` keeps radians), everything
else SI (m, N, N m, s). Errors are :class:`Error` and its subclasses, with the C++ message.
"""
from ._trunkfes import *  # noqa: F401,F403  (the compiled module is the API)
from ._trunkfes import __version__  # noqa: F401
