# Stage: opening (rules to come)
