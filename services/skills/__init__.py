"""The symbolic skill server: the robot behind the skill interface, without simulation."""
