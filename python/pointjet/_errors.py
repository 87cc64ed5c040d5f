"""The exceptions of pointjet (the compiled module raises these)."""


class Error(Exception):
    """Base of every pointjet error."""


class InputError(Error, ValueError):
    """Bad input: a wrong array (shape, dtype, layout), NaN coordinates, too few points,
    a malformed or missing file, a bad parameter value."""


class OpenCLError(Error, RuntimeError):
    """An OpenCL call failed (asked for with ``backend="opencl"``).

    Attributes: ``call`` (the OpenCL function), ``code`` (its cl_int status) and
    ``build_log`` (the compiler output when the kernels failed to build, else "").
    """

    call: str = ""
    code: int = 0
    build_log: str = ""


class Cancelled(Error):
    """The ``progress`` callable returned False: the call stopped, its input untouched."""
