"""validate: evidence that a simulator moves the textbook two-link arm as the book says.

The pipeline runs one way, arrays in and arrays out:
scenario -> path -> kinematics -> torques (analytic | Pinocchio | MuJoCo) -> simulation
-> checks -> results (JSON). Only :mod:`validate.engines` imports MuJoCo or Pinocchio;
only :mod:`validate.__main__` prints or exits.
"""

__version__ = "0.1.0"
