# Stage: figures (rules to come)
