# Stage: report (rules to come)
