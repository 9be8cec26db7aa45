"""The classical baselines: PID, LQR, MPC and the joystick operator (registered controllers).

Installed as `heliman_gym.baselines`; in a source checkout `baselines` is the same package (heliman_gym)."""

if __name__ == "baselines":  # the source checkout's old top-level name: the modules of heliman_gym.baselines
    import heliman_gym

    heliman_gym.alias(__name__)
