"""Camera perception: AprilTag markers in the stationary cameras' frames to world-frame
object poses with an uncertainty (`perception/objects`)."""
