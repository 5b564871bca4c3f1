# Stage: penetration (rules to come)
