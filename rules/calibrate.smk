# Stage: calibrate (rules to come)
