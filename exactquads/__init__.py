"""exactquads: exact convex quadrangulations of planar point sets."""

from exactquads.errors import CertificationError, ExactQuadsError, InputError

__version__ = "0.1.0"

__all__ = ["CertificationError", "ExactQuadsError", "InputError", "__version__"]
