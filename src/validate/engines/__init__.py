"""Adapters to the physics engines; the only modules that import MuJoCo or Pinocchio."""
