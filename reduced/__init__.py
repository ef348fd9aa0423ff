"""Reduced-order model of an elongate legged robot: morphology, URDF, kinematics, gait, roll."""
