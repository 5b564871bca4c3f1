# Stage: bench (rules to come)
