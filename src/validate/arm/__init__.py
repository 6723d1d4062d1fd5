"""The book's two-link point-mass arm in closed form: numpy only, no engines, no files.

Parameters (:mod:`.params`), kinematics (2.13)/(2.14), the torques (3.14)/(3.21) and their
regrouping as M, c and G, the printed intermediate equations (3.10)-(3.21), the point-mass
energy, and the two-link closed form with link inertias used by the cross-check.
"""
