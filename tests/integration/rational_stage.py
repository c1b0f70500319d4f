"""The rational two-mass stage of tests/unit/two_mass_setup.hpp (12 kg motor, 10 kg load, 60 Hz
anti-resonance, the paper's loop), exactly in the model set, as config lines for the integration
tests: the [basis] and [plant] sections, the [tuning] lines (theta_init: the rigid body, A = 1,
so every denominator parameter starts at 0) and the [limits] section."""

NAMES = ["a", "j", "s", "d1", "d2"]

BASIS_PLANT = """
[basis]
functions = [{ name = "a", difference = 2 },
             { name = "j", difference = 3 }, { name = "s", difference = 4 }]
denominator = [{ name = "d1", difference = 1 }, { name = "d2", difference = 2 }]
[plant]
theta0 = [0.7493958891996114, 7.951337339924297e-05, 2.8761241860002593e-06,
          3.6142442454201355e-06, 2.396770155000216e-07]
"""

TUNING = "theta_init = [20.0, 0.0, 0.0, 0.0, 0.0]"

LIMITS = """
[limits]
min_step = [1.0, 1e-3, 1e-4, 1e-3, 1e-5]
"""
