# Stage: discrepancy (rules to come)
