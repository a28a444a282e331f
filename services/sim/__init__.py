"""The SAPIEN simulation process: the world built from a scene file, the Fetch robot
running the domain's skills physically, stationary cameras, ground truth."""
