# Actuator command for one simulation step. Plain.
StepStamp stamp
float64 throttle        # [0, 1]
float64 brake           # [0, 1]
float64 steering_rad    # front-wheel angle, positive to the left
