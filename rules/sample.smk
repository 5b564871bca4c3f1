# Stage: sample (rules to come)
