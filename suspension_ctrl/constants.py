"""Physical and numerical constants, defined once for the whole package."""

import math

#: Standard gravity [m/s^2].
G = 9.80665
#: ``2 pi``.
TWO_PI = 2.0 * math.pi
